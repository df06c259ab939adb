#!/usr/bin/env python3
"""Frequency-domain view of a `towerwse study` campaign (issue 22).

For each run pair (variant, its baseline) of the same case it reads the `.out` series
and estimates, after the start-up, with Welch's method (Hann windows of 102.4 s, half
overlap; numpy only):

- the transfer from the rotor-averaged wind `RtVAvgxh` to the rotor speed `RotSpeed` and
  to the tower-base moment `TwrBsMyt`, |H| = |S_xy| / S_xx, and the coherence;
- the variance of the rotor speed and of the tower-base moment in two bands: the
  turbulence band 0.01-0.2 Hz (where a wind estimate can act), and the tower band
  f_t ± 0.05 Hz (f_t the tower's first fore-aft frequency, 0.32 Hz on the NREL 5 MW).

It prints, per mean wind speed (seeds averaged) and over all runs, the variant's change
against its baseline: of |H| averaged over each band, and of the band variances.

    python3 scripts/study_spectra.py STUDY_DIR [--pairs rosco-towerwse:rosco-ekf,...]
        [--skip 60] [--tower-frequency 0.32]
"""

from __future__ import annotations

import argparse
import collections
import re
from pathlib import Path

import numpy as np


def read_out(path: Path, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    with open(path) as f:
        for line in f:
            if line.split()[:1] == ["Time"]:
                header = line.split()
                next(f)
                break
        cols = [header.index(n) for n in ("Time",) + names]
        data = np.loadtxt(f, usecols=cols)
    return {n: data[:, i] for i, n in enumerate(("Time",) + names)}


def welch(x: np.ndarray, y: np.ndarray, dt: float, seg_s: float = 102.4):
    n = int(round(seg_s / dt))
    w = np.hanning(n)
    sxx = syy = sxy = 0.0
    count = 0
    for k in range(0, len(x) - n + 1, n // 2):
        X = np.fft.rfft((x[k:k + n] - x[k:k + n].mean()) * w)
        Y = np.fft.rfft((y[k:k + n] - y[k:k + n].mean()) * w)
        sxx = sxx + np.abs(X) ** 2
        syy = syy + np.abs(Y) ** 2
        sxy = sxy + np.conj(X) * Y
        count += 1
    scale = 2.0 * dt / (np.sum(w**2) * count)
    f = np.fft.rfftfreq(n, dt)
    return f, sxx * scale, syy * scale, sxy * scale


def band_figures(run: dict, bands: dict[str, tuple[float, float]], skip: float):
    t = run["Time"]
    keep = t >= skip
    dt = float(np.median(np.diff(t)))
    out = {}
    for ch in ("RotSpeed", "TwrBsMyt"):
        f, sxx, syy, sxy = welch(run["RtVAvgxh"][keep], run[ch][keep], dt)
        h = np.abs(sxy) / np.maximum(sxx, 1e-300)
        coh = np.abs(sxy) ** 2 / np.maximum(sxx * syy, 1e-300)
        df = f[1] - f[0]
        for b, (lo, hi) in bands.items():
            m = (f >= lo) & (f <= hi)
            out[(ch, b, "gain")] = float(np.mean(h[m]))
            out[(ch, b, "coherence")] = float(np.mean(coh[m]))
            out[(ch, b, "variance")] = float(np.sum(syy[m]) * df)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("study", type=Path)
    ap.add_argument("--pairs", default="rosco-towerwse:rosco-ekf,builtin-ff:builtin,builtin-ff-lidar:builtin")
    ap.add_argument("--skip", type=float, default=60.0)
    ap.add_argument("--tower-frequency", type=float, default=0.32)
    a = ap.parse_args()
    bands = {
        "0.01-0.2 Hz": (0.01, 0.2),
        "tower": (a.tower_frequency - 0.05, a.tower_frequency + 0.05),
    }
    series = a.study / "series"
    names = ("RtVAvgxh", "RotSpeed", "TwrBsMyt")
    cache: dict[Path, dict] = {}

    def figures(p: Path):
        if p not in cache:
            cache[p] = band_figures(read_out(p, names), bands, a.skip)
        return cache[p]

    for pair in a.pairs.split(","):
        variant, base = pair.split(":")
        per_wind = collections.defaultdict(list)
        for p in sorted(series.glob(f"*_{variant}.out")):
            case = p.name[: -len(f"_{variant}.out")]
            q = series / f"{case}_{base}.out"
            if not q.is_file():
                continue
            wind = float(re.match(r"U([0-9.]+)_s", case).group(1))
            per_wind[wind].append((figures(p), figures(q)))
        if not per_wind:
            continue
        print(f"\n## {variant} against {base}: change of the mean over the runs")
        keys = [(ch, b, k) for ch in ("RotSpeed", "TwrBsMyt") for b in bands for k in ("gain", "variance")]
        head = ["wind [m/s]", "runs"] + [f"{ch} {b} {k}" for ch, b, k in keys]
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        everything = []
        for wind in sorted(per_wind) + ["all"]:
            rows = everything if wind == "all" else per_wind[wind]
            if wind != "all":
                everything.extend(rows)
            cells = [str(wind), str(len(rows))]
            for k in keys:
                v = np.mean([r[0][k] for r in rows])
                b = np.mean([r[1][k] for r in rows])
                cells.append(f"{100.0 * (v / b - 1.0):+.1f} %")
            print("| " + " | ".join(cells) + " |")
        coh = {b: np.mean([r[1][("RotSpeed", b, "coherence")] for r in everything]) for b in bands}
        print("baseline coherence wind -> rotor speed: " + ", ".join(f"{b} {c:.2f}" for b, c in coh.items()))


if __name__ == "__main__":
    main()
