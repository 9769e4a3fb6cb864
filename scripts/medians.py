#!/usr/bin/env python3
"""The medians of the last criterion run of every benchmark (target/criterion/*/new), the figure
the README's performance tables quote. criterion's console line shows the slope estimate
(closer to a mean); the median is in estimates.json.

    cargo bench --bench solvers && python3 scripts/medians.py
"""

import json
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion"
if not root.is_dir():
    sys.exit(f"no criterion results under {root}: run cargo bench first")


def human(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


rows = []
for estimates in sorted(root.glob("*/new/estimates.json")):
    e = json.loads(estimates.read_text())
    median = e["median"]
    rows.append((estimates.parent.parent.name, median["point_estimate"], median["confidence_interval"]))
width = max((len(r[0]) for r in rows), default=0)
for name, m, ci in rows:
    print(f"{name:{width}}  median {human(m):>10}   95 % CI {human(ci['lower_bound'])} – {human(ci['upper_bound'])}")
