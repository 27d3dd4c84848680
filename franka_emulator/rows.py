"""The measured rows' tables: `python -m franka_emulator.rows DIR [DIR ...]` reads each DIR's trials.jsonl
(scripts/franka_bench.sh: one emulator report per trial through the whole stack) and physics.jsonl
(franka_emulator/trials.py: the same trials in physics/ alone) and writes the markdown rows to the first
DIR's franka.md (and prints them)."""

import json
import math
import re
import sys
from pathlib import Path

ORDER = {"task2 nominal": (1, 0.0), "task3 nominal": (2, 0.0)}
LABEL = {"task2 nominal": "tabletop (Table 1 task 2)", "task3 nominal": "handover (Table 1 task 3)"}


def _key(row):
    if row.startswith("conveyor "):
        return (0, float(row.split()[1]))
    return ORDER.get(row, (9, 0.0))


def _label(row):
    if row.startswith("conveyor "):
        return f"conveyor {float(row.split()[1]):g} m/min"
    return LABEL.get(row, row)


def _median(v):
    v = sorted(x for x in v if x is not None and not (isinstance(x, float) and math.isnan(x)))
    if not v:
        return float("nan")
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def _load(paths):
    out = {}
    for p in paths:
        if not p.exists():
            continue
        for line in p.read_text().splitlines():
            if line.strip():
                rep = json.loads(line)
                out.setdefault(rep["row"], {})[rep["index"]] = rep  # a rerun of a trial replaces it
    return out


def _table(by_row, header, outcome, cells):
    """The markdown rows of one table: per row of the trials (conveyor speeds first), the number of trials,
    how many lifted, the table's own `cells(reps, lifted, peaks)`, and the other outcomes by `outcome(rep)`."""
    lines = list(header)
    for row in sorted(by_row, key=_key):
        reps = list(by_row[row].values())
        ok = [r for r in reps if r.get("lifted")]
        peaks = [r.get("peak_force_n", float("nan")) for r in reps]
        other = {}
        for r in reps:
            if not r.get("lifted"):
                other[outcome(r)] = other.get(outcome(r), 0) + 1
        lines.append(
            f"| {_label(row)} | {len(reps)} | {len(ok)}/{len(reps)} | {' | '.join(cells(reps, ok, peaks))} | "
            f"{', '.join(f'{k} ({v})' for k, v in sorted(other.items())) or '-'} |")
    return lines


def _peaks(peaks):
    return f"{_median(peaks):.1f} / {max(peaks):.1f}"


def stack_table(by_row):
    header = ["| row | trials | lifted | reflexes | robot errors (stream-caused) | franka_control ERROR lines | "
              "peak contact force [N] (median / max) | trial s to lifted (median) | wall s per trial (median) | "
              "other outcomes |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    return _table(
        by_row, header,
        lambda r: re.sub(r" at [0-9.]+ s$", "", r.get("outcome") or "40 s time cap"),
        lambda reps, ok, peaks: [
            f"{sum(r.get('reflexes', 0) for r in reps)}",
            f"{sum(len(r.get('errors', [])) for r in reps)} ({sum(r.get('stream_errors', 0) for r in reps)})",
            f"{sum(r.get('launch_error_lines', 0) for r in reps)}",
            _peaks(peaks),
            f"{_median([r.get('trial_t_s') for r in ok]):.2f}",
            f"{_median([r['wall_s'] for r in reps]):.0f}",
        ])


def physics_table(by_row):
    header = ["| row | trials | lifted | reflexes | limit violations | peak contact force [N] (median / max) | "
              "trial s to lifted (median) | other outcomes |",
              "|---|---:|---:|---:|---:|---:|---:|---|"]
    return _table(
        by_row, header,
        lambda r: r.get("cause") or "?",
        lambda reps, ok, peaks: [
            f"{sum(bool(r.get('reflex')) for r in reps)}",
            f"{sum(r.get('limit_violations', 0) for r in reps)}",
            _peaks(peaks),
            f"{_median([r.get('time_s') for r in ok]):.2f}",
        ])


def main(argv=None):
    dirs = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not dirs:
        print(__doc__, file=sys.stderr)
        return 2
    text = ["Through the whole stack (franka.launch, the emulated Panda):", ""]
    text += stack_table(_load([d / "trials.jsonl" for d in dirs]))
    phys = _load([d / "physics.jsonl" for d in dirs])
    if phys:
        text += ["", "The same trials in physics/ alone:", ""] + physics_table(phys)
    out = "\n".join(text) + "\n"
    (dirs[0] / "franka.md").write_text(out)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
