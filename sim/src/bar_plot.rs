//! Grouped bar charts of the evaluation tables: one group per x category (a scenario, a
//! condition), one bar per series (a method) in each group, written as `.svg` or `.png`
//! with the text layout and the PNG font of [`crate::plot`].

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{
    DrawResult, GRID_BOLD, LegendEntry, Mark, PlotError, PlotFormat, TextBackend, check_output, draw_error,
    draw_legend, loaded_png_font, text_style, tick,
};

/// Size of a bar chart in pixels (SVG user units).
pub const BAR_FIGURE_SIZE_PX: (u32, u32) = (1000, 500);

/// Series colours in order: the first three for the methods ours, pij and vs (blue,
/// orange, grey), then the rest of matplotlib's "tab10" and its light tints.
const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(127, 127, 127),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    // Then the light tints of "tab20", in the same order.
    RGBColor(174, 199, 232),
    RGBColor(255, 187, 120),
    RGBColor(199, 199, 199),
    RGBColor(152, 223, 138),
    RGBColor(255, 152, 150),
    RGBColor(197, 176, 213),
    RGBColor(196, 156, 148),
    RGBColor(247, 182, 210),
    RGBColor(219, 219, 141),
    RGBColor(158, 218, 229),
];

/// Share of a group's width taken by its bars (the rest separates the groups).
const GROUP_FILL: f64 = 0.8;
/// Bars narrower than this get no value label.
const MIN_LABELLED_BAR_PX: i32 = 18;
/// Longest rotated group name, in px, before the font shrinks and then the name is cut.
const MAX_ROTATED_LABEL_PX: u32 = 150;

/// One series of bars (e.g. a method), one value per group; None = no bar (e.g. no data).
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    pub name: String,
    pub values: Vec<Option<f64>>,
}

/// A grouped bar chart: for each group (x category) one bar per series, side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    pub title: String,
    pub y_label: String,
    /// Upper end of the y axis; None = 110 % of the largest value (at least 1).
    pub y_max: Option<f64>,
    pub groups: Vec<String>,
    pub series: Vec<BarSeries>,
}

/// Writes `chart` to `path` (.svg or .png, as plot::check_output decides). Errors: wrong
/// extension, series whose value count differs from the group count (PlotError with a clear
/// message), non-finite values, drawing or I/O failures.
pub fn plot_bars(chart: &BarChart, path: &Path) -> Result<(), PlotError> {
    let format = check_output(path)?;
    let y = y_range(chart)?;
    let write_error = |message: String| PlotError::Write { path: path.to_path_buf(), message };
    match format {
        PlotFormat::Svg => {
            let mut svg = String::new();
            {
                let backend = TextBackend { inner: SVGBackend::with_string(&mut svg, BAR_FIGURE_SIZE_PX), font: None };
                let root = backend.into_drawing_area();
                draw_bar_chart(&root, chart, y).map_err(draw_error)?;
                root.present().map_err(draw_error)?;
            }
            std::fs::write(path, svg).map_err(|e| write_error(e.to_string()))
        }
        PlotFormat::Png => {
            let font = &loaded_png_font()?.font;
            // The encoder reports I/O errors poorly: try the file first.
            std::fs::File::create(path).map_err(|e| write_error(e.to_string()))?;
            let root = TextBackend { inner: BitMapBackend::new(path, BAR_FIGURE_SIZE_PX), font: Some(font) }
                .into_drawing_area();
            let drawn = draw_bar_chart(&root, chart, y)
                .map_err(draw_error)
                .and_then(|()| root.present().map_err(|e| write_error(e.to_string())));
            if drawn.is_err() {
                std::fs::remove_file(path).ok();
            }
            drawn
        }
    }
}

/// The colour of the `k`-th series: the palette, then hues spaced by the golden ratio
/// (all different, but no longer far apart: more than 20 series are hard to read anyway).
fn series_color(k: usize) -> RGBColor {
    if let Some(c) = PALETTE.get(k) {
        return *c;
    }
    let hue = (0.05 + (k - PALETTE.len()) as f64 * 0.618_033_988_749_895).fract();
    let (r, g, b) = HSLColor(hue, 0.7, 0.38).rgb();
    RGBColor(r, g, b)
}

/// Checks `chart` and returns the y range: from 0 (110 % of the smallest value if
/// negative) to `y_max` or 110 % of the largest value, at least 1.
fn y_range(chart: &BarChart) -> Result<Range<f64>, PlotError> {
    let invalid = |message: String| Err(PlotError::InvalidInput(message));
    let n = chart.groups.len();
    if n == 0 {
        return invalid(format!("the bar chart `{}` has no groups", chart.title));
    }
    let (mut lo, mut hi) = (0.0_f64, f64::NEG_INFINITY);
    for s in &chart.series {
        if s.values.len() != n {
            return invalid(format!(
                "bar series `{}` has {} values but the chart has {n} groups ({})",
                s.name,
                s.values.len(),
                chart.groups.join(", ")
            ));
        }
        for (group, v) in chart.groups.iter().zip(&s.values) {
            if let Some(v) = *v {
                if !v.is_finite() {
                    return invalid(format!("bar series `{}` has the non-finite value {v} for `{group}`", s.name));
                }
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    let y_min = if lo < 0.0 { 1.1 * lo } else { 0.0 };
    let y_max = match chart.y_max {
        None => (1.1 * hi).max(1.0),
        Some(m) if m.is_finite() && m > y_min => m,
        Some(m) => return invalid(format!("y_max = {m} must be finite and above the bottom of the axis ({y_min})")),
    };
    Ok(y_min..y_max)
}

/// How the group names are written under the x axis.
struct GroupLabels {
    texts: Vec<String>,
    size: f64,
    /// Reading upwards, ending at the axis (when horizontal names would overlap).
    rotated: bool,
    /// Height of the label area under the axis, px.
    area_px: u32,
}

type AreaResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn widest<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, texts: &[String], size: f64) -> AreaResult<u32, DB> {
    let style = text_style(size);
    let mut w = 0;
    for t in texts {
        w = w.max(area.estimate_text_size(t, &style)?.0);
    }
    Ok(w)
}

/// Horizontal names at the largest size at which they fit their group; otherwise rotated,
/// shrunk (and at worst cut) to at most [`MAX_ROTATED_LABEL_PX`].
fn group_labels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    groups: &[String],
    group_px: f64,
) -> AreaResult<GroupLabels, DB> {
    for size in [14.0, 13.0, 12.0, 11.0] {
        if f64::from(widest(area, groups, size)?) <= group_px - 6.0 {
            let (_, h) = area.estimate_text_size("Xg", &text_style(size))?;
            return Ok(GroupLabels { texts: groups.to_vec(), size, rotated: false, area_px: h + 14 });
        }
    }
    // Rotated names stand side by side: their height must fit the group.
    let mut size = (1.24 * (group_px - 2.0)).clamp(8.0, 13.0);
    while size > 10.0 && widest(area, groups, size)? > MAX_ROTATED_LABEL_PX {
        size -= 1.0;
    }
    let style = text_style(size);
    let mut texts = Vec::with_capacity(groups.len());
    for g in groups {
        let mut t = g.clone();
        while area.estimate_text_size(&t, &style)?.0 > MAX_ROTATED_LABEL_PX && t.chars().count() > 1 {
            let mut cut: String = t.chars().take(t.chars().count() - 2).collect();
            cut.push('…');
            t = cut;
        }
        texts.push(t);
    }
    let area_px = widest(area, &texts, size)? + 14;
    Ok(GroupLabels { texts, size, rotated: true, area_px })
}

/// Rows [`draw_legend`] needs for `names` on `area` (its layout: from x = 8 px, a 26 px
/// sample, 6 px, the name, 18 px to the next entry, wrapping 4 px before the edge).
fn legend_rows<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, names: &[&str]) -> AreaResult<u32, DB> {
    let style = text_style(14.0);
    let (w, _) = area.dim_in_pixel();
    let (mut rows, mut x) = (0, 8);
    for (i, name) in names.iter().enumerate() {
        let entry_w = 26 + 6 + area.estimate_text_size(name, &style)?.0 as i32;
        if i == 0 {
            rows = 1;
        } else if x + entry_w > w as i32 - 4 {
            rows += 1;
            x = 8;
        }
        x += entry_w + 18;
    }
    Ok(rows)
}

fn draw_bar_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &BarChart,
    y: Range<f64>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root.margin(4, 4, 8, 8).titled(&chart.title, text_style(20.0))?;
    let (_, h) = body.dim_in_pixel();
    let names: Vec<&str> = chart.series.iter().map(|s| s.name.as_str()).collect();
    let rows = legend_rows(&body, &names)?;
    let legend_px = if rows == 0 { 0 } else { 22 * rows + 6 };
    let (plot_area, legend_area) = body.split_vertically(h.saturating_sub(legend_px));

    let n = chart.groups.len();
    let mut builder = ChartBuilder::on(&plot_area);
    builder.margin(10).margin_right(20).y_label_area_size(72);
    let (pw, _) = builder.build_cartesian_2d(0.0..1.0, 0.0..1.0)?.plotting_area().dim_in_pixel();
    let labels = group_labels(&plot_area, &chart.groups, f64::from(pw) / n as f64)?;
    builder.x_label_area_size(labels.area_px);
    let mut cc = builder.build_cartesian_2d(0.0..n as f64, y.clone())?;
    cc.configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(chart.y_label.as_str())
        .y_labels(10)
        .y_label_formatter(&tick)
        .label_style(text_style(13.0))
        .axis_desc_style(text_style(15.0))
        // No minor grid: it would be noise behind the bars.
        .light_line_style(TRANSPARENT)
        .bold_line_style(GRID_BOLD)
        .draw()?;

    let base = 0.0_f64.clamp(y.start, y.end);
    if y.start < 0.0 {
        cc.draw_series(std::iter::once(PathElement::new(vec![(0.0, 0.0), (n as f64, 0.0)], BLACK.stroke_width(1))))?;
    }
    // Bar `j` of group `i` spans [left, left + bar_w), with a thin gap to its neighbours.
    let bar_w = GROUP_FILL / chart.series.len().max(1) as f64;
    let left = |i: usize, j: usize| i as f64 + 0.5 * (1.0 - GROUP_FILL) + j as f64 * bar_w;
    let gap = 0.04 * bar_w;
    for (j, s) in chart.series.iter().enumerate() {
        let color = series_color(j);
        cc.draw_series(s.values.iter().enumerate().filter_map(|(i, v)| {
            let x0 = left(i, j);
            v.map(|v| Rectangle::new([(x0 + gap, base), (x0 + bar_w - gap, v.clamp(y.start, y.end))], color.filled()))
        }))?;
    }

    let (bx, by) = plot_area.get_base_pixel();
    let px = |x: f64, v: f64| {
        let (u, w) = cc.backend_coord(&(x, v));
        (u - bx, w - by)
    };
    let (plot_top, plot_bottom) = (px(0.0, y.end).1, px(0.0, y.start).1);

    // The values, one decimal, above the bars (below if negative; inside if at the edge).
    let bar_px = px(left(0, 0) + bar_w - gap, 0.0).0 - px(left(0, 0) + gap, 0.0).0;
    if bar_px >= MIN_LABELLED_BAR_PX {
        let texts: Vec<Vec<Option<String>>> =
            chart.series.iter().map(|s| s.values.iter().map(|v| v.map(|v| format!("{v:.1}"))).collect()).collect();
        let all: Vec<String> = texts.iter().flatten().flatten().cloned().collect();
        let mut size = 12.0;
        while size > 10.0 && widest(&plot_area, &all, size)? as i32 > bar_px + 4 {
            size -= 1.0;
        }
        let style = text_style(size);
        let (_, text_h) = plot_area.estimate_text_size("0.", &style)?;
        let text_h = text_h as i32;
        for (j, (s, texts)) in chart.series.iter().zip(&texts).enumerate() {
            for (i, (v, text)) in s.values.iter().zip(texts).enumerate() {
                let (Some(v), Some(text)) = (v, text) else { continue };
                if plot_area.estimate_text_size(text, &style)?.0 as i32 > bar_px + 4 {
                    continue;
                }
                let cx = px(left(i, j) + 0.5 * bar_w, 0.0).0;
                let (end, start) = (px(0.0, v.clamp(y.start, y.end)).1, px(0.0, base).1);
                let up = *v >= 0.0;
                let (outside, (inside, room)) = if up {
                    (end - 3 - text_h >= plot_top, (end + 3, start - end))
                } else {
                    (end + 3 + text_h <= plot_bottom, (end - 3, end - start))
                };
                let (y_px, v_pos, color) = match (outside, up) {
                    (true, true) => (end - 3, VPos::Bottom, BLACK),
                    (true, false) => (end + 3, VPos::Top, BLACK),
                    (false, _) if room >= text_h + 6 => (inside, if up { VPos::Top } else { VPos::Bottom }, WHITE),
                    (false, _) => continue,
                };
                let style = style.clone().color(&color).pos(Pos::new(HPos::Center, v_pos));
                plot_area.draw(&Text::new(text.clone(), (cx, y_px), style))?;
            }
        }
    }

    // The group names and ticks between the groups.
    let tick_style = BLACK.stroke_width(1);
    for i in 0..=n {
        let (x, y0) = px(i as f64, y.start);
        plot_area.draw(&PathElement::new(vec![(x, y0), (x, y0 + 5)], tick_style))?;
    }
    let name_style = if labels.rotated {
        text_style(labels.size).transform(FontTransform::Rotate270).pos(Pos::new(HPos::Right, VPos::Center))
    } else {
        text_style(labels.size).pos(Pos::new(HPos::Center, VPos::Top))
    };
    for (i, name) in labels.texts.iter().enumerate() {
        let (x, y0) = px(i as f64 + 0.5, y.start);
        plot_area.draw(&Text::new(name.clone(), (x, y0 + 7), name_style.clone()))?;
    }

    let entries: Vec<LegendEntry> = chart
        .series
        .iter()
        .enumerate()
        .map(|(k, s)| LegendEntry::new(Mark::Patch, series_color(k), s.name.clone()))
        .collect();
    draw_legend(&legend_area, &entries, false, 13)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::png_font;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn temp_file(ext: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        std::env::temp_dir().join(format!(
            "rgc-bar-plot-test-{}-{nanos}-{}.{ext}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ))
    }

    fn series(name: &str, values: &[Option<f64>]) -> BarSeries {
        BarSeries { name: name.into(), values: values.to_vec() }
    }

    fn methods_chart() -> BarChart {
        BarChart {
            title: "Success rate per scenario".into(),
            y_label: "success [%]".into(),
            y_max: None,
            groups: ["conveyor", "static", "obstacle", "moving"].map(String::from).to_vec(),
            series: vec![
                series("ours", &[Some(98.5), Some(100.0), Some(91.25), Some(87.0)]),
                series("pij", &[Some(80.0), Some(99.0), Some(42.0), Some(61.5)]),
                series("vs", &[Some(75.5), Some(97.0), Some(12.0), Some(0.0)]),
            ],
        }
    }

    /// Writes `chart` as SVG and returns the text (the file is removed).
    fn svg_of(chart: &BarChart) -> String {
        let path = temp_file("svg");
        plot_bars(chart, &path).expect("SVG bar chart");
        let text = std::fs::read_to_string(&path).expect("SVG written");
        std::fs::remove_file(&path).ok();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "not an SVG document");
        text
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Number of opaque filled `<rect>`s of colour `c`: the bars (the legend patches are
    /// translucent, their outlines unfilled).
    fn bars_of(svg: &str, c: RGBColor) -> usize {
        let fill = format!("fill=\"{}\"", hex(c));
        svg.split("<rect")
            .skip(1)
            .filter_map(|r| r.split("/>").next())
            .filter(|r| r.contains(&fill) && r.contains("opacity=\"1\""))
            .count()
    }

    /// The `<text>` elements: (attributes, content) (plotters writes the content on its own line).
    fn texts(svg: &str) -> Vec<(&str, &str)> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let (attrs, rest) = t.split_once('>')?;
                Some((attrs, rest.split("</text>").next()?.trim()))
            })
            .collect()
    }

    fn has_text(svg: &str, content: &str) -> bool {
        texts(svg).iter().any(|(_, t)| *t == content)
    }

    #[test]
    fn svg_has_every_group_series_and_bar() {
        let chart = methods_chart();
        let svg = svg_of(&chart);
        for name in chart.groups.iter().chain(chart.series.iter().map(|s| &s.name)) {
            assert!(has_text(&svg, name), "`{name}` missing");
        }
        assert!(has_text(&svg, "Success rate per scenario") && has_text(&svg, "success [%]"));
        for j in 0..3 {
            assert_eq!(bars_of(&svg, series_color(j)), 4, "bars of series {j}");
        }
        // The values with one decimal, the zero one included.
        for v in ["98.5", "100.0", "91.2", "42.0", "0.0"] {
            assert!(has_text(&svg, v), "value label {v} missing");
        }
        // Short names fit horizontally.
        for g in &chart.groups {
            assert!(texts(&svg).iter().any(|(a, t)| t == g && !a.contains("rotate(")), "`{g}` rotated");
        }
    }

    #[test]
    fn a_missing_value_draws_no_bar() {
        let mut chart = methods_chart();
        chart.series[1].values[2] = None;
        let svg = svg_of(&chart);
        assert_eq!(bars_of(&svg, series_color(0)), 4);
        assert_eq!(bars_of(&svg, series_color(1)), 3);
        assert_eq!(bars_of(&svg, series_color(2)), 4);
        assert!(!has_text(&svg, "42.0"));
        assert!(has_text(&svg, "80.0"));
    }

    #[test]
    fn a_mismatched_value_count_is_an_error_and_writes_nothing() {
        let mut chart = methods_chart();
        chart.series[2].values.pop();
        let path = temp_file("svg");
        let e = plot_bars(&chart, &path).unwrap_err();
        assert!(matches!(e, PlotError::InvalidInput(_)), "{e}");
        let message = e.to_string();
        assert!(message.contains("`vs`") && message.contains("3 values") && message.contains("4 groups"), "{message}");
        assert!(!path.exists());
    }

    #[test]
    fn invalid_values_and_axes_are_errors() {
        let mut chart = methods_chart();
        chart.series[0].values[1] = Some(f64::NAN);
        let path = temp_file("svg");
        assert!(matches!(plot_bars(&chart, &path), Err(PlotError::InvalidInput(m)) if m.contains("non-finite")));
        let mut chart = methods_chart();
        chart.y_max = Some(0.0);
        assert!(matches!(plot_bars(&chart, &path), Err(PlotError::InvalidInput(_))));
        chart.y_max = Some(f64::INFINITY);
        assert!(matches!(plot_bars(&chart, &path), Err(PlotError::InvalidInput(_))));
        let chart = BarChart { groups: vec![], series: vec![], ..methods_chart() };
        assert!(matches!(plot_bars(&chart, &path), Err(PlotError::InvalidInput(_))));
        assert!(!path.exists());
        let e = plot_bars(&methods_chart(), &temp_file("pdf")).unwrap_err();
        assert!(matches!(e, PlotError::UnsupportedFormat(_)), "{e}");
    }

    #[test]
    fn png_when_a_font_is_available() {
        if let Err(e) = png_font() {
            eprintln!("note: skipping the PNG test: {e}");
            return;
        }
        let path = temp_file("png");
        plot_bars(&methods_chart(), &path).expect("PNG bar chart");
        let bytes = std::fs::read(&path).expect("PNG written");
        std::fs::remove_file(&path).ok();
        assert!(bytes.len() > 1000);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }

    #[test]
    fn many_long_groups_are_rotated_and_narrow_bars_unlabelled() {
        let groups: Vec<String> = (1..=15).map(|k| format!("scenario-with-a-long-name-{k}")).collect();
        let series: Vec<BarSeries> = (0..5)
            .map(|j| BarSeries {
                name: format!("method {j}"),
                values: (0..15).map(|k| Some(10.0 + f64::from(k + j))).collect(),
            })
            .collect();
        let chart = BarChart { title: "many".into(), y_label: "y".into(), y_max: Some(40.0), groups, series };
        let svg = svg_of(&chart);
        for g in &chart.groups {
            assert!(
                texts(&svg).iter().any(|(a, t)| t == g && a.contains("rotate(270")),
                "`{g}` missing or not rotated"
            );
        }
        for j in 0..5 {
            assert_eq!(bars_of(&svg, series_color(j)), 15);
        }
        // 75 bars in about 900 px: too narrow for their values.
        assert!(!has_text(&svg, "10.0") && !has_text(&svg, "24.0"));
    }

    #[test]
    fn default_y_range() {
        let r = y_range(&methods_chart()).unwrap();
        assert_eq!(r.start, 0.0);
        assert!((r.end - 110.0).abs() < 1e-9);
        let small = BarChart { series: vec![series("a", &[Some(0.2), None, None, Some(0.1)])], ..methods_chart() };
        assert_eq!(y_range(&small).unwrap(), 0.0..1.0);
        let negative = BarChart { series: vec![series("a", &[Some(-2.0), None, Some(3.0), None])], ..methods_chart() };
        let r = y_range(&negative).unwrap();
        assert!((r.start + 2.2).abs() < 1e-9 && (r.end - 3.3).abs() < 1e-9);
        let fixed = BarChart { y_max: Some(50.0), ..methods_chart() };
        assert_eq!(y_range(&fixed).unwrap(), 0.0..50.0);
    }

    #[test]
    fn series_colours_are_distinct() {
        assert_eq!(series_color(0), RGBColor(31, 119, 180));
        assert_eq!(series_color(1), RGBColor(255, 127, 14));
        assert_eq!(series_color(2), RGBColor(127, 127, 127));
        let distance = |a: RGBColor, b: RGBColor| {
            [(a.0, b.0), (a.1, b.1), (a.2, b.2)].iter().map(|&(u, v)| u.abs_diff(v) as u32).sum::<u32>()
        };
        let colors: Vec<RGBColor> = (0..40).map(series_color).collect();
        for (a, &ca) in colors.iter().enumerate() {
            for (b, &cb) in colors.iter().enumerate().skip(a + 1) {
                assert_ne!(ca, cb, "series {a} and {b}");
                if b < PALETTE.len() {
                    assert!(distance(ca, cb) >= 30, "series {a} and {b} look alike: {ca:?} {cb:?}");
                }
            }
        }
    }
}
