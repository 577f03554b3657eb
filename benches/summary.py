#!/usr/bin/env python3
"""Medians of criterion's saved baselines side by side, as a Markdown table.

    python3 benches/summary.py [--target DIR] BASELINE [BASELINE ...]

Reads DIR/criterion/<bench id>/<baseline>/estimates.json (DIR defaults to $CARGO_TARGET_DIR or ./target) and
prints one row per bench id with the median of each baseline; `new` is the last run.
"""

import json
import os
import sys
from pathlib import Path


def fmt(ns):
    if ns is None:
        return "-"
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.2f} us"
    return f"{ns:.1f} ns"


def main(argv):
    target = Path(os.environ.get("CARGO_TARGET_DIR", "target"))
    if len(argv) > 2 and argv[1] == "--target":
        target, argv = Path(argv[2]), argv[:1] + argv[3:]
    baselines = argv[1:] or ["new"]
    root = target / "criterion"
    rows = {}
    for est in root.glob("**/estimates.json"):
        baseline = est.parent.name
        if baseline not in baselines:
            continue
        bench = json.loads((est.parent / "benchmark.json").read_text())
        median = json.loads(est.read_text())["median"]["point_estimate"]
        rows.setdefault(bench["full_id"], {})[baseline] = median
    print("| bench | " + " | ".join(baselines) + " |")
    print("|---|" + "---:|" * len(baselines))
    for name in sorted(rows):
        print(f"| {name} | " + " | ".join(fmt(rows[name].get(b)) for b in baselines) + " |")


if __name__ == "__main__":
    main(sys.argv)
