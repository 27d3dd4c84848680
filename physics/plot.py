"""The physics suite's plots: lifted % per cell, one bar per method, as a self-contained SVG (no plotting
library: the figure is a few rectangles, and the committed file stays byte-identical for the same CSV)."""

from xml.sax.saxutils import escape

COLORS = {"ours": "#1f77b4", "pij": "#ff7f0e", "vs": "#2ca02c", "pick": "#9467bd", "pij-open": "#8c564b",
          "vs-cap": "#7f7f7f"}
BAR_W, GAP, H, TOP, LEFT, BOTTOM = 10, 14, 200, 40, 50, 120


def _label(key):
    return key if isinstance(key, str) else f"{key[0] * 100:g} cm {key[1]:g} m/min {key[2]:g} Hz"


def lifted_bars(suite, groups, labels):
    """`groups`: {(method, cell key): [trial results]} (bench.cells); `labels`: method -> legend text."""
    methods = [m for m in labels if any(k[0] == m for k in groups)]
    keys = []
    for _, key in groups:
        if key not in keys:
            keys.append(key)
    keys.sort(key=lambda k: (0, k) if isinstance(k, str) else (1, -k[0], k[1], -k[2]))
    group_w = BAR_W * len(methods) + GAP
    width = LEFT + group_w * len(keys) + 20
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{TOP + H + BOTTOM}" '
        f'font-family="sans-serif" font-size="10">',
        f'<text x="{LEFT}" y="16" font-size="13">physics {escape(suite)}: lifted % per cell</text>',
    ]
    for pct in (0, 25, 50, 75, 100):
        y = TOP + H - H * pct / 100
        out.append(f'<line x1="{LEFT}" x2="{width - 20}" y1="{y:.1f}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{LEFT - 6}" y="{y + 3:.1f}" text-anchor="end">{pct}</text>')
    for i, key in enumerate(keys):
        x0 = LEFT + i * group_w + GAP / 2
        for j, m in enumerate(methods):
            rs = groups.get((m, key), [])
            if not rs:
                continue
            pct = 100.0 * sum(1 for r in rs if r["success"]) / len(rs)
            h = H * pct / 100
            out.append(
                f'<rect x="{x0 + j * BAR_W:.1f}" y="{TOP + H - h:.1f}" width="{BAR_W - 1}" height="{h:.1f}" '
                f'fill="{COLORS.get(m, "#888")}"><title>{escape(labels[m])} {escape(_label(key))}: {pct:.0f} %</title></rect>'
            )
        cx = x0 + BAR_W * len(methods) / 2
        out.append(
            f'<text transform="translate({cx:.1f},{TOP + H + 8}) rotate(60)" text-anchor="start">{escape(_label(key))}</text>'
        )
    for j, m in enumerate(methods):
        x = LEFT + 200 + j * 70
        out.append(f'<rect x="{x}" y="8" width="10" height="10" fill="{COLORS.get(m, "#888")}"/>')
        out.append(f'<text x="{x + 14}" y="17">{escape(labels[m])}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
