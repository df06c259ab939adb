#!/usr/bin/env python3
"""Means of a `towerwse study` campaign from its shard files, also before every shard is
in (`study collect` needs them all): per variant, the change of the means over the
cases present for both the variant and its baseline, overall and per mean wind.

    python3 scripts/study_means.py STUDY_DIR [--pairs rosco-towerwse:rosco-ekf,...]
"""

from __future__ import annotations

import argparse
import collections
import csv
from pathlib import Path

METRICS = ("rotor_speed_std", "power_mean", "power_std", "tower_base_del_m4",
           "blade_root_del_m10", "pitch_travel", "max_overspeed")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("study", type=Path)
    ap.add_argument("--pairs", default="rosco-towerwse:rosco-ekf,builtin-ff:builtin,builtin-ff-lidar:builtin")
    ap.add_argument("--per-wind", action="store_true")
    a = ap.parse_args()
    rows = {}
    for p in sorted((a.study / "shards").glob("shard-*.csv")):
        with open(p, newline="") as f:
            for r in csv.DictReader(f):
                rows[(int(r["case_index"]), r["variant"])] = r
    cases = sorted({k[0] for k in rows})
    print(f"{len(cases)} cases: " + " ".join(
        f"U{float(rows[(c, next(v for (cc, v) in rows if cc == c))]['wind_m_s']):g}_s{rows[(c, next(v for (cc, v) in rows if cc == c))]['seed']}"
        for c in cases))
    head = ["variant", "against", "runs"] + list(METRICS)
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for pair in a.pairs.split(","):
        v, b = pair.split(":")
        groups = collections.defaultdict(list)
        for c in cases:
            if (c, v) in rows and (c, b) in rows:
                w = float(rows[(c, v)]["wind_m_s"])
                groups["all"].append(c)
                if a.per_wind:
                    groups[w].append(c)
        for g, cs in sorted(groups.items(), key=lambda x: (x[0] != "all", x[0] if x[0] != "all" else 0)):
            cells = [v if g == "all" else f"  {g:g} m/s", b, str(len(cs))]
            for m in METRICS:
                mv = sum(float(rows[(c, v)][m]) for c in cs) / len(cs)
                mb = sum(float(rows[(c, b)][m]) for c in cs) / len(cs)
                if m in ("max_overspeed",):
                    cells.append(f"{mb:.2f} → {mv:.2f} %")
                else:
                    cells.append(f"{100.0 * (mv / mb - 1.0):+.1f} %" if mb != 0 else "–")
            print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
