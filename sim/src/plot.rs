//! Figures of one run, laid out like the paper's Figs. 12–13: the end-effector and
//! target paths in two views (from above, and from the side along the horizontal axis
//! the path spans most), the joint-velocity commands and the joint accelerations
//! (finite differences of the commands over the 1 ms stream period, drawn as their
//! 50 ms mean with the band of their 1 ms extremes), with every joint's Franka limit as
//! a dashed line.
//!
//! The format follows the file extension: `.svg` (no font needed: the viewer renders
//! the text) or `.png` (rasterised here, so a TrueType font is loaded at run time from
//! `$RGC_FONT` or [`DEFAULT_FONT_PATH`], from the Debian package `fonts-dejavu-core`).

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, ScaleFont};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
// Named by path, not imported: their methods would clash with `Color`'s.
use plotters_backend::{self as backend, BackendColor, BackendCoord, DrawingErrorKind};
use reactive_grasp::model::JointLimits;

use crate::simulate::{RunResult, Trace};

/// Size of the figure in pixels (SVG user units).
pub const FIGURE_SIZE_PX: (u32, u32) = (1500, 1000);
/// The window of the acceleration panel's mean (and of the band of its extremes).
pub const ACCELERATION_WINDOW_S: f64 = 0.050;
/// Environment variable naming the TrueType/OpenType font used for PNG output.
pub const FONT_ENV: &str = "RGC_FONT";
/// The font used for PNG output when `$RGC_FONT` is not set (package `fonts-dejavu-core`).
pub const DEFAULT_FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

const FONT: &str = "sans-serif";
const TOOL_COLOR: RGBColor = RGBColor(31, 119, 180);
/// The end effector's path while the obstacle is there (it clears the obstacle then, not the
/// region the obstacle occupied before it appeared or after it left).
const TOOL_NEAR_OBSTACLE_COLOR: RGBColor = RGBColor(8, 48, 107);
const TARGET_COLOR: RGBColor = RGBColor(255, 127, 14);
const OBSTACLE_COLOR: RGBColor = RGBColor(214, 39, 40);
const LIMIT_COLOR: RGBColor = RGBColor(110, 110, 110);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
pub(crate) const GRID_BOLD: RGBColor = RGBColor(212, 212, 212);
/// One colour per joint (matplotlib's "tab10").
const JOINT_COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// Why a figure could not be written.
#[derive(Debug)]
pub enum PlotError {
    /// The run was simulated without `SimOptions::record_trace`.
    NoTrace,
    /// The file name does not end in `.svg` or `.png`.
    UnsupportedFormat(PathBuf),
    /// No usable font for PNG output.
    Font(String),
    /// The data cannot be plotted (e.g. a bar series with the wrong number of values).
    InvalidInput(String),
    /// Plotters failed while drawing.
    Draw(String),
    /// The file could not be written.
    Write { path: PathBuf, message: String },
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::NoTrace => {
                write!(f, "the run has no trace to plot (simulate with SimOptions::record_trace = true)")
            }
            PlotError::UnsupportedFormat(p) => {
                write!(f, "cannot plot to `{}`: unsupported file extension (use .svg or .png)", p.display())
            }
            PlotError::Font(message) => f.write_str(message),
            PlotError::InvalidInput(message) => write!(f, "cannot plot the data: {message}"),
            PlotError::Draw(message) => write!(f, "drawing the plot failed: {message}"),
            PlotError::Write { path, message } => write!(f, "cannot write the plot to `{}`: {message}", path.display()),
        }
    }
}

impl std::error::Error for PlotError {}

/// Output format, from the file extension (case-insensitive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    Svg,
    Png,
}

impl PlotFormat {
    pub fn from_path(path: &Path) -> Result<Self, PlotError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("svg") => Ok(PlotFormat::Svg),
            Some("png") => Ok(PlotFormat::Png),
            _ => Err(PlotError::UnsupportedFormat(path.to_path_buf())),
        }
    }
}

/// The PNG font, loaded once per process.
pub(crate) struct LoadedFont {
    path: PathBuf,
    pub(crate) font: FontRef<'static>,
}

static PNG_FONT: OnceLock<Result<LoadedFont, String>> = OnceLock::new();

pub(crate) fn loaded_png_font() -> Result<&'static LoadedFont, PlotError> {
    PNG_FONT.get_or_init(load_png_font).as_ref().map_err(|message| PlotError::Font(message.clone()))
}

/// Loads the font for PNG text, `$RGC_FONT` or [`DEFAULT_FONT_PATH`], and registers it
/// with plotters as "sans-serif" (once per process: later changes of `$RGC_FONT` are not
/// seen). Returns the font file used.
pub fn png_font() -> Result<&'static Path, PlotError> {
    loaded_png_font().map(|f| f.path.as_path())
}

fn load_png_font() -> Result<LoadedFont, String> {
    let from_env = std::env::var_os(FONT_ENV).filter(|v| !v.is_empty());
    let path = from_env.clone().map_or_else(|| PathBuf::from(DEFAULT_FONT_PATH), PathBuf::from);
    let bytes = match std::fs::read(&path) {
        Ok(bytes) => bytes,
        Err(e) if from_env.is_some() => {
            return Err(format!("PNG output: cannot read the font {FONT_ENV}={}: {e}", path.display()));
        }
        Err(_) => {
            return Err(format!(
                "PNG output needs a TrueType font and none was found at {DEFAULT_FONT_PATH}: install the Debian \
                 package fonts-dejavu-core (apt-get install fonts-dejavu-core), set {FONT_ENV} to a .ttf file, \
                 or write the plot as .svg"
            ));
        }
    };
    let invalid = || {
        format!(
            "PNG output: `{}` is not a usable TrueType/OpenType font (set {FONT_ENV} to another .ttf, or write the plot as .svg)",
            path.display()
        )
    };
    // plotters keeps `&'static` font data; this happens once per process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    let font = FontRef::try_from_slice(bytes).map_err(|_| invalid())?;
    register_font(FONT, FontStyle::Normal, bytes).map_err(|_| invalid())?;
    Ok(LoadedFont { path, font })
}

/// Checks before a run that [`plot_run`] can draw to `path`: a known extension and,
/// for PNG, a font.
pub fn check_output(path: &Path) -> Result<PlotFormat, PlotError> {
    let format = PlotFormat::from_path(path)?;
    if format == PlotFormat::Png {
        png_font()?;
    }
    Ok(format)
}

/// Draws the figure of `result` (which must carry a trace) to `path`, `.svg` or `.png`.
/// `limits` are the joint limits drawn as dashed lines (the robot the run used).
pub fn plot_run(result: &RunResult, limits: &JointLimits<7>, path: &Path) -> Result<(), PlotError> {
    let format = check_output(path)?;
    let trace = result.trace.as_ref().filter(|t| !t.t_s.is_empty()).ok_or(PlotError::NoTrace)?;
    let write_error = |message: String| PlotError::Write { path: path.to_path_buf(), message };
    match format {
        PlotFormat::Svg => {
            let mut svg = String::new();
            {
                let backend = TextBackend { inner: SVGBackend::with_string(&mut svg, FIGURE_SIZE_PX), font: None };
                let root = backend.into_drawing_area();
                draw_figure(&root, result, trace, limits).map_err(draw_error)?;
                root.present().map_err(draw_error)?;
            }
            std::fs::write(path, svg).map_err(|e| write_error(e.to_string()))
        }
        PlotFormat::Png => {
            let font = &loaded_png_font()?.font;
            // The encoder reports I/O errors poorly: try the file first.
            std::fs::File::create(path).map_err(|e| write_error(e.to_string()))?;
            let root =
                TextBackend { inner: BitMapBackend::new(path, FIGURE_SIZE_PX), font: Some(font) }.into_drawing_area();
            let drawn = draw_figure(&root, result, trace, limits)
                .map_err(draw_error)
                .and_then(|()| root.present().map_err(|e| write_error(e.to_string())));
            if drawn.is_err() {
                std::fs::remove_file(path).ok();
            }
            drawn
        }
    }
}

pub(crate) fn draw_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// A backend with our own text layout and, for bitmaps, glyph rendering:
/// - without a font (SVG), text sizes are estimated from the character count: with
///   plotters' `ab_glyph` feature the stock SVG backend needs a registered font just to
///   lay out labels, although the viewer draws the text;
/// - with a font (PNG), glyphs are placed with their side bearings (plotters 0.3.7's
///   `ab_glyph` renderer drops them, which squeezes e.g. "cl" into "d").
pub(crate) struct TextBackend<'f, B> {
    pub(crate) inner: B,
    pub(crate) font: Option<&'f FontRef<'static>>,
}

/// Width, ascent and height (ascent − descent) of `text` in px.
fn text_metrics(font: &FontRef<'static>, size: f64, text: &str) -> (f32, f32, f32) {
    let scaled = font.as_scaled(size as f32);
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        prev = Some(id);
    }
    (width, scaled.ascent(), scaled.height())
}

impl<B: DrawingBackend> DrawingBackend for TextBackend<'_, B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<S: backend::BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let Some(font) = self.font else { return self.inner.draw_text(text, style, pos) };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let (width, ascent, height) = text_metrics(font, style.size(), text);
        let anchor = style.anchor();
        let x0 = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * width,
            HPos::Right => -width,
        };
        let top = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -0.5 * height,
            VPos::Bottom => -height,
        };
        // Coverage of every pixel, relative to `pos` before the rotation.
        let scaled = font.as_scaled(style.size() as f32);
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        let mut pen = x0;
        let mut prev = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                pen += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scaled.scale(), ab_glyph::point(pen, top + ascent));
            if let Some(outline) = scaled.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|x, y, coverage| {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, coverage))
                });
            }
            pen += scaled.h_advance(id);
            prev = Some(id);
        }
        let transform = style.transform();
        for (x, y, coverage) in pixels {
            if coverage > 0.0 {
                let (dx, dy) = transform.transform(x, y);
                let c = BackendColor { alpha: color.alpha * f64::from(coverage.min(1.0)), rgb: color.rgb };
                self.inner.draw_pixel((pos.0 + dx, pos.1 + dy), c)?;
            }
        }
        Ok(())
    }

    fn estimate_text_size<S: backend::BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        if let Some(font) = self.font {
            let (width, _, height) = text_metrics(font, style.size(), text);
            return Ok((width.ceil() as u32, height.ceil() as u32));
        }
        // The SVG text is `size / 1.24` px high (plotters' convention); sans-serif glyphs
        // average about 0.62 em.
        let em = style.size() / 1.24;
        let width: f64 = text
            .chars()
            .map(|c| if matches!(c, ' ' | '.' | ',' | ':' | '-' | '(' | ')' | '[' | ']') { 0.35 } else { 0.62 })
            .sum();
        Ok(((width * em).ceil() as u32, em.ceil() as u32))
    }
}

pub(crate) type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// Times of the events marked on the time plots.
struct Events {
    grasp_s: Option<f64>,
    obstacle_s: Option<(f64, f64)>,
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    result: &RunResult,
    trace: &Trace,
    limits: &JointLimits<7>,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let outcome = if result.success {
        match result.grasp_event_s {
            Some(te) => format!("success: grasp event at {te:.2} s, gripper closed at {:.2} s", result.time_s),
            None => format!("success at {:.2} s", result.time_s),
        }
    } else {
        format!("failure at {:.2} s: {}", result.time_s, result.failure.unwrap_or("unknown reason"))
    };
    let body =
        root.margin(4, 4, 8, 8).titled(&format!("rgc run {}  —  {outcome}", result.scenario), text_style(22.0))?;
    let (w, h) = body.dim_in_pixel();
    let (left, right) = body.split_horizontally(w * 2 / 5);
    draw_path_panel(&left, result, trace)?;
    let (top, bottom) = right.split_vertically(h / 2);
    let t_end = trace.t_s.last().copied().unwrap_or(0.0);
    let events = Events {
        grasp_s: result.grasp_event_s,
        obstacle_s: result.obstacle.map(|o| (o.appear_s, o.leave_s.min(t_end))),
    };
    draw_joint_panel(
        &top,
        JointPanel {
            caption: "Joint velocity commands",
            y_desc: "joint velocity [rad/s]",
            data: &trace.qd_cmd_rad_s,
            limits: &limits.qd_max_rad_s,
            mean_window_s: 0.0,
        },
        &trace.t_s,
        &events,
    )?;
    draw_joint_panel(
        &bottom,
        JointPanel {
            caption: "Joint accelerations (1 ms finite differences of the commands): 50 ms mean, band: their range",
            y_desc: "joint acceleration [rad/s²]",
            data: &trace.qdd_cmd_rad_s2,
            limits: &limits.qdd_max_rad_s2,
            mean_window_s: ACCELERATION_WINDOW_S,
        },
        &trace.t_s,
        &events,
    )?;
    Ok(())
}

/// Tick labels: shortest decimal form, without "-0".
pub(crate) fn tick(v: &f64) -> String {
    let r = (v * 1e6).round() / 1e6 + 0.0;
    format!("{r}")
}

/// Smallest and largest finite values, or `None` if there are none.
fn finite_bounds(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values.into_iter().filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Ranges around `x` × `y` with the same metres per pixel on both axes of a
/// `w` × `h` px plotting area, with a margin.
fn equal_ranges(x: (f64, f64), y: (f64, f64), w: u32, h: u32) -> (Range<f64>, Range<f64>) {
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    let (sx, sy) = ((x.1 - x.0).max(1e-3), (y.1 - y.0).max(1e-3));
    let pad = 0.08 * sx.max(sy);
    let scale = ((sx + 2.0 * pad) / w).max((sy + 2.0 * pad) / h);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    let (hx, hy) = (0.5 * scale * w, 0.5 * scale * h);
    (cx - hx..cx + hx, cy - hy..cy + hy)
}

/// Every `k`-th point so that at most about `max` remain, the last one included.
fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    let step = v.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<T> = v.iter().step_by(step).copied().collect();
    if let Some(last) = v.last() {
        if (v.len() - 1) % step != 0 {
            out.push(*last);
        }
    }
    out
}

/// Min/max envelope of `(t, y)` in `buckets` buckets: at most `2 × buckets` points that
/// keep every peak (a plain stride could skip a one-sample spike).
fn envelope(t: &[f64], y: impl Fn(usize) -> f64, buckets: usize) -> Vec<(f64, f64)> {
    let n = t.len();
    if n <= 2 * buckets.max(1) {
        return (0..n).map(|k| (t[k], y(k))).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let (lo, hi) = (b * n / buckets, ((b + 1) * n / buckets).max(b * n / buckets + 1));
        let (mut kmin, mut kmax) = (lo, lo);
        for k in lo..hi {
            if y(k) < y(kmin) {
                kmin = k;
            }
            if y(k) > y(kmax) {
                kmax = k;
            }
        }
        let (a, c) = (kmin.min(kmax), kmin.max(kmax));
        out.push((t[a], y(a)));
        if c != a {
            out.push((t[c], y(c)));
        }
    }
    out
}

pub(crate) enum Mark {
    Line,
    Dashed,
    Dot,
    Cross,
    Patch,
}

pub(crate) struct LegendEntry {
    mark: Mark,
    color: RGBColor,
    label: String,
}

impl LegendEntry {
    pub(crate) fn new(mark: Mark, color: RGBColor, label: impl Into<String>) -> Self {
        Self { mark, color, label: label.into() }
    }
}

/// Draws legend entries left to right, wrapping to a new row when the area is full, or
/// one per row (`vertical`).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    vertical: bool,
    top: i32,
) -> DrawResult<DB> {
    let style = text_style(14.0).pos(Pos::new(HPos::Left, VPos::Center));
    let (w, _) = area.dim_in_pixel();
    let (row_h, sample_w, gap) = (22, 26, 18);
    let (mut x, mut y) = (8, top);
    for (i, e) in entries.iter().enumerate() {
        let (tw, _) = area.estimate_text_size(&e.label, &style)?;
        let entry_w = sample_w + 6 + tw as i32;
        if i > 0 && (vertical || x + entry_w > w as i32 - 4) {
            x = 8;
            y += row_h;
        }
        let (x0, x1, xm) = (x + 2, x + sample_w - 2, x + sample_w / 2);
        match e.mark {
            Mark::Line => area.draw(&PathElement::new(vec![(x0, y), (x1, y)], e.color.stroke_width(2)))?,
            Mark::Dashed => {
                for (a, b) in [(x0, x0 + 6), (x0 + 9, x0 + 15), (x0 + 18, x1)] {
                    area.draw(&PathElement::new(vec![(a, y), (b, y)], e.color.stroke_width(1)))?;
                }
            }
            Mark::Dot => area.draw(&Circle::new((xm, y), 5, e.color.filled()))?,
            Mark::Cross => area.draw(&Cross::new((xm, y), 6, e.color.stroke_width(3)))?,
            Mark::Patch => {
                area.draw(&Rectangle::new([(x0, y - 7), (x1, y + 7)], e.color.mix(0.2).filled()))?;
                area.draw(&Rectangle::new([(x0, y - 7), (x1, y + 7)], e.color.stroke_width(1)))?;
            }
        }
        area.draw(&Text::new(e.label.clone(), (x + sample_w + 6, y), style.clone()))?;
        x += entry_w + gap;
    }
    Ok(())
}

/// The two views of the path panel: from above (x–y), and from the side: the horizontal
/// axis along which the end effector's path spans most, against z.
fn path_views(trace: &Trace) -> [(usize, usize); 2] {
    let span = |axis: usize| finite_bounds(trace.tool_m.iter().map(|p| p[axis])).map_or(0.0, |(lo, hi)| hi - lo);
    let side = if span(1) > span(0) { 1 } else { 0 };
    [(0, 1), (side, 2)]
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

fn draw_path_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    result: &RunResult,
    trace: &Trace,
) -> DrawResult<DB> {
    let (_, h) = area.dim_in_pixel();
    let (views, legend_area) = area.split_vertically(h.saturating_sub(56));
    let (_, hv) = views.dim_in_pixel();
    let (top, side) = views.split_vertically(hv / 2);
    let [top_axes, side_axes] = path_views(trace);
    let legend = draw_path_view(&top, result, trace, top_axes, "End-effector and target path: top view")?;
    let side_title = format!("Side view ({}–z)", AXIS_NAMES[side_axes.0]);
    draw_path_view(&side, result, trace, side_axes, &side_title)?;
    draw_legend(&legend_area, &legend, false, 12)
}

/// One view of the paths: coordinates `axes` of the base frame, equal scales. Returns the
/// legend entries.
fn draw_path_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    result: &RunResult,
    trace: &Trace,
    axes: (usize, usize),
    caption: &str,
) -> Result<Vec<LegendEntry>, DrawingAreaErrorKind<DB::ErrorType>> {
    let chart_area = area.titled(caption, text_style(16.0))?;
    let (a, b) = axes;
    let view = |p: &[f64; 3]| (p[a], p[b]);
    let tool: Vec<(f64, f64)> = thin(&trace.tool_m, 2000).iter().map(view).collect();
    let target: Vec<(f64, f64)> = thin(&trace.target_m, 2000).iter().map(view).collect();
    // The obstacle is a sphere: a circle of its radius in every view.
    let circle: Option<Vec<(f64, f64)>> = result.obstacle.map(|o| {
        let c = [o.center_m.x, o.center_m.y, o.center_m.z];
        (0..=72)
            .map(|k| {
                let t = f64::from(k) * std::f64::consts::TAU / 72.0;
                (c[a] + o.radius_m * t.cos(), c[b] + o.radius_m * t.sin())
            })
            .collect()
    });
    let all = || tool.iter().chain(&target).chain(circle.iter().flatten());
    let bx = finite_bounds(all().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let by = finite_bounds(all().map(|p| p.1)).unwrap_or((0.0, 1.0));

    let mut builder = ChartBuilder::on(&chart_area);
    builder.margin(8).margin_right(20).x_label_area_size(40).y_label_area_size(64);
    let (pw, ph) = builder.build_cartesian_2d(0.0..1.0, 0.0..1.0)?.plotting_area().dim_in_pixel();
    let (xr, yr) = equal_ranges(bx, by, pw, ph);
    let mut chart = builder.build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} [m]", AXIS_NAMES[a]))
        .y_desc(format!("{} [m]", AXIS_NAMES[b]))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(text_style(13.0))
        .axis_desc_style(text_style(15.0))
        .light_line_style(GRID_LIGHT)
        .bold_line_style(GRID_BOLD)
        .draw()?;

    let mut legend = vec![
        LegendEntry::new(Mark::Line, TOOL_COLOR, "end effector"),
        LegendEntry::new(Mark::Line, TARGET_COLOR, "target"),
    ];
    if let (Some(pts), Some(o)) = (&circle, &result.obstacle) {
        chart.draw_series(std::iter::once(Polygon::new(pts.clone(), OBSTACLE_COLOR.mix(0.2).filled())))?;
        chart.draw_series(LineSeries::new(pts.iter().copied(), OBSTACLE_COLOR.stroke_width(1)))?;
        legend.push(LegendEntry::new(
            Mark::Patch,
            OBSTACLE_COLOR,
            format!("obstacle (r = {:.0} mm, {:.1}–{:.1} s)", o.radius_m * 1e3, o.appear_s, o.leave_s),
        ));
    }
    chart.draw_series(LineSeries::new(target.iter().copied(), TARGET_COLOR.stroke_width(2)))?;
    chart.draw_series(LineSeries::new(tool.iter().copied(), TOOL_COLOR.stroke_width(2)))?;
    if let Some(o) = &result.obstacle {
        let (k0, k1) = (trace.t_s.partition_point(|&t| t < o.appear_s), trace.t_s.partition_point(|&t| t < o.leave_s));
        if k1 > k0 {
            let present: Vec<(f64, f64)> = thin(&trace.tool_m[k0..k1], 2000).iter().map(view).collect();
            chart.draw_series(LineSeries::new(present, TOOL_NEAR_OBSTACLE_COLOR.stroke_width(4)))?;
            legend.push(LegendEntry::new(
                Mark::Line,
                TOOL_NEAR_OBSTACLE_COLOR,
                "end effector while the obstacle is there",
            ));
        }
    }

    let marks = [(&trace.tool_m, TOOL_COLOR), (&trace.target_m, TARGET_COLOR)];
    for (path, color) in marks {
        chart.draw_series(std::iter::once(Circle::new(view(&path[0]), 6, color.filled())))?;
    }
    legend.push(LegendEntry::new(Mark::Dot, BLACK, "start"));
    if let Some(te) = result.grasp_event_s {
        let k = trace.t_s.partition_point(|&t| t < te).min(trace.t_s.len() - 1);
        for (path, color) in marks {
            chart.draw_series(std::iter::once(Cross::new(view(&path[k]), 7, color.stroke_width(3))))?;
        }
        legend.push(LegendEntry::new(Mark::Cross, BLACK, format!("grasp event ({te:.2} s)")));
    }
    Ok(legend)
}

struct JointPanel<'a> {
    caption: &'a str,
    y_desc: &'a str,
    data: &'a [[f64; 7]],
    limits: &'a [f64; 7],
    /// Draw each joint as its mean over windows of this many seconds with the band of its
    /// extremes in each window (a signal that changes every sample, read at a glance); 0:
    /// the samples themselves (their min/max envelope, every peak kept).
    mean_window_s: f64,
}

/// Per window of `width` samples of `y`: the middle time, the mean, the minimum and the maximum.
fn window_stats(t: &[f64], y: impl Fn(usize) -> f64, width: usize) -> Vec<(f64, f64, f64, f64)> {
    let width = width.max(1);
    (0..t.len())
        .step_by(width)
        .map(|lo| {
            let hi = (lo + width).min(t.len());
            let (mut sum, mut min, mut max) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
            for k in lo..hi {
                let v = y(k);
                sum += v;
                min = min.min(v);
                max = max.max(v);
            }
            (0.5 * (t[lo] + t[hi - 1]), sum / (hi - lo) as f64, min, max)
        })
        .collect()
}

/// "J1–4", "J1,5", "J6–7": the joints sharing one limit value.
fn joint_list(joints: &[usize]) -> String {
    let contiguous = joints.windows(2).all(|w| w[1] == w[0] + 1);
    match joints {
        [j] => format!("J{}", j + 1),
        [first, .., last] if contiguous => format!("J{}–{}", first + 1, last + 1),
        _ => format!("J{}", joints.iter().map(|j| (j + 1).to_string()).collect::<Vec<_>>().join(",")),
    }
}

fn draw_joint_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: JointPanel<'_>,
    t: &[f64],
    events: &Events,
) -> DrawResult<DB> {
    let body = area.titled(panel.caption, text_style(17.0))?;
    let (w, _) = body.dim_in_pixel();
    let (chart_area, legend_area) = body.split_horizontally(w.saturating_sub(120));
    let peak = finite_bounds(panel.data.iter().flat_map(|row| row.iter().map(|v| v.abs()))).map_or(0.0, |b| b.1);
    // Every joint's limit is in the range: a peak is read against its own joint's limit.
    let highest_limit = finite_bounds(panel.limits.iter().copied()).map_or(0.0, |b| b.1);
    let y_max = 1.08 * peak.max(highest_limit).max(1e-6);
    let t_end = t.last().copied().filter(|v| *v > 0.0).unwrap_or(1e-3);

    let mut chart = ChartBuilder::on(&chart_area)
        .margin(10)
        .margin_right(84)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_end, -y_max..y_max)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(panel.y_desc)
        .x_labels(12)
        .y_labels(9)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(text_style(13.0))
        .axis_desc_style(text_style(15.0))
        .light_line_style(GRID_LIGHT)
        .bold_line_style(GRID_BOLD)
        .draw()?;

    let mut legend: Vec<LegendEntry> =
        (0..7).map(|j| LegendEntry::new(Mark::Line, JOINT_COLORS[j], format!("J{}", j + 1))).collect();
    if let Some((a, b)) = events.obstacle_s {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, -y_max), (b, y_max)],
            OBSTACLE_COLOR.mix(0.08).filled(),
        )))?;
        legend.push(LegendEntry::new(Mark::Patch, OBSTACLE_COLOR, "obstacle"));
    }

    // The limits, one dashed pair per distinct value within the range.
    let mut values: Vec<(f64, Vec<usize>)> = Vec::new();
    for (j, &v) in panel.limits.iter().enumerate() {
        match values.iter_mut().find(|(u, _)| (u - v).abs() <= 1e-9 * v.abs()) {
            Some((_, joints)) => joints.push(j),
            None => values.push((v, vec![j])),
        }
    }
    // Labelled in the right margin, outside the data.
    let label_style = text_style(12.0).color(&LIMIT_COLOR).pos(Pos::new(HPos::Left, VPos::Center));
    let (bx, by) = body.get_base_pixel();
    for (v, joints) in values.iter().filter(|(v, _)| v.is_finite()) {
        for s in [1.0, -1.0] {
            chart.draw_series(DashedLineSeries::new(
                vec![(0.0, s * v), (t_end, s * v)],
                7,
                5,
                LIMIT_COLOR.stroke_width(1),
            ))?;
            let (px, py) = chart.backend_coord(&(t_end, s * v));
            let label = format!("{}{} {}", if s > 0.0 { "+" } else { "−" }, tick(v), joint_list(joints));
            body.draw(&Text::new(label, (px - bx + 5, py - by), label_style.clone()))?;
        }
    }
    legend.push(LegendEntry::new(Mark::Dashed, LIMIT_COLOR, "limit"));

    if let Some(te) = events.grasp_s {
        chart.draw_series(DashedLineSeries::new(vec![(te, -y_max), (te, y_max)], 4, 4, BLACK.stroke_width(1)))?;
        legend.push(LegendEntry::new(Mark::Dashed, BLACK, "grasp"));
    }
    let dt_s = if t.len() > 1 { (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64 } else { 1.0 };
    let window = if panel.mean_window_s > 0.0 { (panel.mean_window_s / dt_s).round() as usize } else { 0 };
    if window > 1 {
        let stats: Vec<_> = (0..7).map(|j| window_stats(t, |k| panel.data[k][j], window)).collect();
        for (j, s) in stats.iter().enumerate() {
            let band: Vec<(f64, f64)> =
                s.iter().map(|w| (w.0, w.3)).chain(s.iter().rev().map(|w| (w.0, w.2))).collect();
            chart.draw_series(std::iter::once(Polygon::new(band, JOINT_COLORS[j].mix(0.18).filled())))?;
        }
        for (j, s) in stats.iter().enumerate() {
            chart.draw_series(LineSeries::new(s.iter().map(|w| (w.0, w.1)), JOINT_COLORS[j].stroke_width(2)))?;
        }
    } else {
        for j in 0..7 {
            let s = envelope(t, |k| panel.data[k][j], 1000);
            chart.draw_series(LineSeries::new(s, JOINT_COLORS[j].stroke_width(1)))?;
        }
    }
    // One entry per row: the strip is narrow.
    draw_legend(&legend_area, &legend, true, 24)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ScenarioKind, ScenarioParams};
    use crate::simulate::{SimOptions, run};
    use reactive_grasp::model::panda;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A short real run with a trace (the default conveyor trial, about 4 s).
    fn traced_run() -> &'static RunResult {
        static RUN: OnceLock<RunResult> = OnceLock::new();
        RUN.get_or_init(|| {
            let p = ScenarioParams::new(ScenarioKind::Conveyor);
            run(&p, &SimOptions { record_trace: true, ..SimOptions::for_scenario(p.kind) })
        })
    }

    fn temp_file(ext: &str) -> PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        std::env::temp_dir().join(format!(
            "rgc-plot-test-{}-{nanos}-{}.{ext}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ))
    }

    #[test]
    fn svg_of_a_real_run() {
        let r = traced_run();
        assert!(r.trace.as_ref().is_some_and(|t| !t.t_s.is_empty()));
        let path = temp_file("svg");
        plot_run(r, &panda().limits, &path).expect("SVG plot");
        let text = std::fs::read_to_string(&path).expect("SVG written");
        std::fs::remove_file(&path).ok();
        assert!(!text.is_empty());
        assert!(text.contains("<svg"));
        assert!(text.contains("joint velocity [rad/s]"));
        // Every joint's limit is drawn and labelled, both signs: J6 and J7's 20 rad/s² too.
        let limits = panda().limits;
        for (values, joints) in [(limits.qd_max_rad_s, "J5–7"), (limits.qdd_max_rad_s2, "J6–7")] {
            let v = values[6];
            for sign in ["+", "−"] {
                let label = format!("{sign}{} {joints}", tick(&v));
                assert!(text.contains(&label), "no limit label {label:?}");
            }
        }
        // Two views of the path: the conveyor moves along y, so the side view is y–z.
        assert!(text.contains("top view") && text.contains("Side view (y–z)"));
        assert!(text.contains("z [m]"));
    }

    #[test]
    fn the_side_view_is_along_the_axis_the_path_spans_most() {
        let r = traced_run();
        let trace = r.trace.as_ref().unwrap();
        let span = |axis: usize| {
            let (lo, hi) = finite_bounds(trace.tool_m.iter().map(|p| p[axis])).unwrap();
            hi - lo
        };
        let [top, side] = path_views(trace);
        assert_eq!(top, (0, 1));
        assert_eq!(side.1, 2);
        assert!(span(side.0) >= span(1 - side.0));
    }

    #[test]
    fn window_stats_are_the_mean_and_the_extremes_of_each_window() {
        // y = k mod 4 over 10 samples in windows of 4: [0,1,2,3], [0,1,2,3], [0,1].
        let t: Vec<f64> = (0..10).map(|k| k as f64 * 1e-3).collect();
        let w = window_stats(&t, |k| (k % 4) as f64, 4);
        assert_eq!(w.len(), 3);
        assert_eq!((w[0].1, w[0].2, w[0].3), (1.5, 0.0, 3.0));
        assert!((w[0].0 - 1.5e-3).abs() < 1e-15);
        assert_eq!((w[2].1, w[2].2, w[2].3), (0.5, 0.0, 1.0));
        assert!((w[2].0 - 8.5e-3).abs() < 1e-15);
        // The extremes bound every sample; the means are those of the samples.
        let y = |k: usize| (k as f64 * 0.7).sin();
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-3).collect();
        for (i, (_, mean, min, max)) in window_stats(&t, y, 10).into_iter().enumerate() {
            let samples: Vec<f64> = (10 * i..10 * i + 10).map(y).collect();
            assert!(samples.iter().all(|v| (min..=max).contains(v)));
            assert!((mean - samples.iter().sum::<f64>() / 10.0).abs() < 1e-12);
        }
    }

    #[test]
    fn png_of_a_real_run_when_a_font_is_available() {
        if let Err(e) = png_font() {
            eprintln!("note: skipping the PNG test: {e}");
            return;
        }
        let path = temp_file("png");
        plot_run(traced_run(), &panda().limits, &path).expect("PNG plot");
        let bytes = std::fs::read(&path).expect("PNG written");
        std::fs::remove_file(&path).ok();
        assert!(bytes.len() > 1000);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }

    #[test]
    fn unknown_extension_is_an_error() {
        for name in ["pdf", "svgz"] {
            let path = temp_file(name);
            let e = plot_run(traced_run(), &panda().limits, &path).unwrap_err();
            assert!(matches!(e, PlotError::UnsupportedFormat(_)), "{e}");
            assert!(e.to_string().contains(".svg or .png"));
            assert!(!path.exists());
        }
        assert!(PlotFormat::from_path(Path::new("figure")).is_err());
        assert_eq!(PlotFormat::from_path(Path::new("a/b.PNG")).unwrap(), PlotFormat::Png);
    }

    #[test]
    fn a_run_without_trace_is_an_error() {
        let mut r = traced_run().clone();
        r.trace = None;
        assert!(matches!(plot_run(&r, &panda().limits, &temp_file("svg")), Err(PlotError::NoTrace)));
    }

    #[test]
    fn envelope_keeps_the_peaks_and_thin_keeps_the_ends() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let y = |k: usize| {
            if k == 4321 {
                5.0
            } else if k == 777 {
                -3.0
            } else {
                0.0
            }
        };
        let e = envelope(&t, y, 100);
        assert!(e.len() <= 200);
        assert!(e.iter().any(|p| p.1 == 5.0) && e.iter().any(|p| p.1 == -3.0));
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
        let v: Vec<usize> = (0..1001).collect();
        let th = thin(&v, 300);
        assert!(th.len() <= 302 && th[0] == 0 && *th.last().unwrap() == 1000);
    }

    #[test]
    fn equal_ranges_have_equal_scales() {
        let (x, y) = equal_ranges((0.3, 0.55), (-0.45, 0.45), 400, 600);
        let (sx, sy) = ((x.end - x.start) / 400.0, (y.end - y.start) / 600.0);
        assert!((sx - sy).abs() < 1e-12);
        assert!(x.start < 0.3 && x.end > 0.55 && y.start < -0.45 && y.end > 0.45);
    }

    #[test]
    fn joint_lists() {
        assert_eq!(joint_list(&[0, 1, 2, 3]), "J1–4");
        assert_eq!(joint_list(&[0, 4]), "J1,5");
        assert_eq!(joint_list(&[1]), "J2");
    }
}
