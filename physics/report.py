"""The physics suite across seeds: `python -m physics.report DIR [DIR ...]`, each DIR one seed's `--out` of
physics.bench (its seed from the CSVs). Prints, per suite and cell, the lifted % of each seed and of all, the
trials without finger contact before closing and with peak force < 20 N, the stream limit violations and the
failure causes over all seeds (Markdown, from the CSVs only)."""

import argparse
import csv
import glob
import os
import sys

from . import bench

SUITE_FILES = ["conveyor_sweep", "table2", "table1", "table3", "obstacle", "motions"]


def _label(key):
    return key if isinstance(key, str) else f"{key[0] * 100:g} cm, {key[1]:g} m/min, {key[2]:g} Hz"


def load(dirs):
    """{suite: {seed: (items, results)}} of the CSVs found in `dirs`."""
    out = {}
    for d in dirs:
        for name in SUITE_FILES:
            path = os.path.join(d, f"{name}_trials.csv")
            if not os.path.exists(path):
                continue
            items, results = bench.load_csv(path)
            seed = _seed_of(path)
            out.setdefault(name, {})[seed] = (items, results)
    return out


def _seed_of(path):
    """The report seed of a CSV (trial seeds are bench.trial_seed(base, ...): base = seed // 1_000_003 for
    the suite's small bases)."""
    with open(path, newline="") as f:
        row = next(csv.DictReader(f))
    return int(row["seed"]) // 1_000_003


def markdown(data):
    lines = []
    for suite, by_seed in data.items():
        seeds = sorted(by_seed)
        lines.append(f"### {suite} (seeds {', '.join(map(str, seeds))})\n")
        lines.append("| Method | Cell | Trials per seed | Lifted % per seed | Lifted % all | No finger contact "
                     "before closing [%] | Peak force < 20 N [%] | Stream limit violations | Failure causes (all seeds) |")
        lines.append("|---|---|---:|---:|---:|---:|---:|---:|---|")
        groups = {}
        for seed in seeds:
            for key, rs in bench.cells(*by_seed[seed]).items():
                groups.setdefault(key, {})[seed] = rs
        # Named conditions in the plan's order (their first appearance), cells by cube, speed and rate.
        first = {}
        for key in groups:
            first.setdefault(key[1], len(first))

        def order(k):
            m, key = k
            c = (0, first[key], 0, 0) if isinstance(key, str) else (1, -key[0], key[1], -key[2])
            return (c, list(bench.LAWS).index(m))

        for key in sorted(groups, key=order):
            per = groups[key]
            rs_all = [r for s in seeds for r in per.get(s, [])]
            st = bench._stats(rs_all)
            n = "/".join(str(len(per.get(s, []))) for s in seeds)
            pct = " / ".join(f"{bench._stats(per[s])['pct']:.0f}" if s in per else "-" for s in seeds)
            clean = 100.0 * (1.0 - st["pre"] / st["n"])
            lines.append(f"| {bench.LABELS[key[0]]} | {_label(key[1])} | {n} | {pct} | {st['pct']:.0f} | {clean:.0f} | "
                         f"{st['under20']:.0f} | {st['viol']} | {st['causes']} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m physics.report", description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="physics.bench --out directories (globs allowed), one per seed")
    a = ap.parse_args(argv)
    dirs = [p for d in a.dirs for p in (sorted(glob.glob(d)) or [d])]
    data = load(dirs)
    if not data:
        ap.error("no suite CSVs found")
    sys.stdout.write(markdown(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
