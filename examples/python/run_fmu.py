#!/usr/bin/env python3
"""Run the TowerWSE FMU from fmpy over an OpenFAST output file and compare its wind
estimate with OpenFAST's rotor-averaged wind ``RtVAvgxh``.

    towerwse build-fmu --out TowerWSE.fmu          # the shipped WindPACT 1.5 MW default
    .venv/bin/python examples/python/run_fmu.py --fmu TowerWSE.fmu --record RUN.outb \\
        --plot estimate.png

The record is an OpenFAST ``.outb`` or ``.out`` (``towerwse simulate --out run.out``
writes one), read with ``openfast_io`` (pinned in fmu-tests/requirements.txt). Each FMU
input is set every step from its OpenFAST channel, converted to the SI unit the FMU
declares (see docs/fmu.md). A record whose time step is not a multiple of the FMU's
sample time (0.0125 s for the defaults; OpenFAST's DT_Out, e.g. 0.01 s) is interpolated
linearly onto the FMU's step first, as ``towerwse evaluate`` does.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from openfast_io.FAST_output_reader import FASTOutputFile

# FMU input <- OpenFAST channel. OpenFAST writes the channels in the units of the second
# column; the FMU wants SI (third column). The factor converts one to the other.
CHANNELS = {
    # FMU input               OpenFAST channel  OpenFAST unit -> SI
    "tower_top_deflection": ("TTDspFA", "m"),  # m, as it is
    "tower_top_acceleration": ("YawBrTAxp", "m/s^2"),  # m/s^2, as it is
    "tower_base_moment": ("TwrBsMyt", "kN-m"),  # kN.m x 1000 -> N.m
    "rotor_speed": ("RotSpeed", "rpm"),  # rpm x pi/30 -> rad/s
    "blade_pitch": ("BldPitch1", "deg"),  # deg x pi/180 -> rad
    "generator_torque": ("GenTq", "kN-m"),  # kN.m x 1000 -> N.m
}
TO_SI = {
    "m": 1.0,
    "m/s": 1.0,
    "m/s^2": 1.0,
    "rad": 1.0,
    "rad/s": 1.0,
    "N": 1.0,
    "N-m": 1.0,
    "kN": 1e3,
    "kN-m": 1e3,
    "rpm": math.pi / 30.0,
    "deg": math.pi / 180.0,
}
TRUTH = "RtVAvgxh"  # AeroDyn's rotor-averaged axial wind [m/s]


def read_record(path: Path, duration: float | None) -> dict[str, np.ndarray]:
    """Every channel of an OpenFAST output file, in SI, up to ``duration`` seconds."""
    f = FASTOutputFile(str(path))
    names, units = f.info["attribute_names"], f.info["attribute_units"]
    data = np.asarray(f.data, dtype=float)
    if duration is not None:
        data = data[data[:, 0] <= data[0, 0] + duration + 1e-9]
    out = {}
    for i, (name, unit) in enumerate(zip(names, units)):
        unit = unit.strip().replace("sec", "s")
        scale = TO_SI.get(unit)
        if scale is not None:
            out[name] = data[:, i] * scale
        elif name == "Time" or unit in ("-", "(-)", ""):
            out[name] = data[:, i]
    return out


def on_step(record: dict[str, np.ndarray], ts: float) -> dict[str, np.ndarray]:
    """The record as it is if its step is a multiple of ``ts`` [s], else every channel
    interpolated linearly onto a ``ts`` grid over the record's span."""
    t = record["Time"]
    h = float(np.median(np.diff(t)))
    k = round(h / ts)
    if k >= 1 and abs(h - k * ts) <= 1e-6 * ts:
        return record
    grid = t[0] + ts * np.arange(int(np.floor((t[-1] - t[0]) / ts + 1e-9)) + 1)
    print(f"the record's step {h:g} s is not a multiple of the FMU's {ts:g} s: "
          f"interpolated linearly onto {ts:g} s")
    return {name: np.interp(grid, t, v) for name, v in record.items()}


def run(fmu: Path, record: dict[str, np.ndarray], air_density: float = 1.225) -> dict:
    """Step the FMU over the record; returns time, wind estimate and ``valid`` per sample."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ts = float(md.defaultExperiment.stepSize)
    t = record["Time"]
    h = round(float(np.median(np.diff(t))) / ts) * ts
    inputs = [(name, ch) for name, (ch, _) in CHANNELS.items() if ch in record]
    missing = [ch for _, (ch, _) in CHANNELS.items() if ch not in record]
    if missing:
        print(f"not in the record (inputs left at their start values): {missing}")
    in_vrs = [vr[name] for name, _ in inputs]
    columns = np.column_stack([record[ch] for _, ch in inputs])

    unzipdir = extract(str(fmu), tempfile.mkdtemp())
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="towerwse")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([vr["air_density"]], [air_density])  # kg/m3: not an OpenFAST channel
        slave.exitInitializationMode()
        wind = np.empty(len(t))
        valid = np.empty(len(t), dtype=bool)
        for i in range(len(t)):
            slave.setReal(in_vrs, list(columns[i]))
            slave.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
            wind[i] = slave.getReal([vr["wind_speed"]])[0]
            valid[i] = slave.getBoolean([vr["valid"]])[0]
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    return {"time": t, "wind_speed": wind, "valid": valid, "step": h}


def lag_s(estimate: np.ndarray, truth: np.ndarray, dt: float, max_lag: float = 5.0) -> float:
    """The delay of ``estimate`` behind ``truth`` at the peak of their cross-correlation
    (within +-max_lag s), refined by a parabola through the peak; as towerwse reports it."""
    n, m = len(truth), int(round(max_lag / dt))
    lags = np.arange(-m, m + 1)
    # Pearson correlation of the overlapping parts, estimate shifted back by each lag.
    c = np.array([np.corrcoef(estimate[l:], truth[:n - l])[0, 1] if l >= 0
                  else np.corrcoef(estimate[:n + l], truth[-l:])[0, 1] for l in lags])
    i = int(np.argmax(c))
    frac = 0.0
    if 0 < i < len(c) - 1:
        den = c[i - 1] - 2 * c[i] + c[i + 1]
        frac = 0.5 * (c[i - 1] - c[i + 1]) / den if den < 0 else 0.0
    return float((lags[i] + frac) * dt)


def score(result: dict, truth: np.ndarray, score_from: float) -> dict:
    """RMSE, bias, correlation and lag of the wind estimate from ``score_from`` s on."""
    keep = result["time"] >= score_from
    e, x = result["wind_speed"][keep], truth[keep]
    return {
        "rmse_m_s": float(np.sqrt(np.mean((e - x) ** 2))),
        "bias_m_s": float(np.mean(e - x)),
        "correlation": float(np.corrcoef(e, x)[0, 1]),
        "lag_s": lag_s(e, x, result["step"]),
        "valid_fraction": float(np.mean(result["valid"][keep])),
        "samples": int(keep.sum()),
    }


def plot(result: dict, truth: np.ndarray, path: Path, title: str,
         window: tuple[float, float] | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4))
    t = result["time"]
    keep = (t >= window[0]) & (t <= window[1]) if window else np.ones(len(t), dtype=bool)
    ax.plot(t[keep], truth[keep], label=f"OpenFAST {TRUTH}", lw=1.0)
    ax.plot(t[keep], result["wind_speed"][keep], label="towerwse wind_speed", lw=1.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("rotor-effective wind [m/s]")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu", type=Path, required=True, help="TowerWSE.fmu (FMI 2.0)")
    p.add_argument("--record", type=Path, required=True, help="OpenFAST .outb or .out")
    p.add_argument("--duration", type=float, help="use only the first S seconds")
    p.add_argument("--score-from", type=float, default=60.0, help="score from S s (60)")
    p.add_argument("--air-density", type=float, default=1.225, help="kg/m3 (1.225)")
    p.add_argument("--plot", type=Path, help="write the estimate against RtVAvgxh as PNG")
    p.add_argument("--plot-window", type=float, nargs=2, metavar=("START", "END"),
                   help="plot only from START to END s")
    p.add_argument("--json", type=Path, help="write the scores as JSON")
    a = p.parse_args(argv)
    record = on_step(read_record(a.record, a.duration),
                     float(read_model_description(str(a.fmu)).defaultExperiment.stepSize))
    if TRUTH not in record:
        raise SystemExit(f"{a.record}: no {TRUTH} channel to compare with")
    result = run(a.fmu, record, a.air_density)
    s = score(result, record[TRUTH], a.score_from)
    print(f"{a.record.name}: wind RMSE {s['rmse_m_s']:.3f} m/s, bias {s['bias_m_s']:+.3f} m/s, "
          f"corr. {s['correlation']:.3f}, lag {s['lag_s']:.2f} s, valid "
          f"{100 * s['valid_fraction']:.1f} % (from {a.score_from:g} s, {s['samples']} samples)")
    if a.plot:
        title = (f"{a.fmu.name} on {a.record.name}: RMSE {s['rmse_m_s']:.3f} m/s, "
                 f"corr. {s['correlation']:.3f}, lag {s['lag_s']:.2f} s")
        plot(result, record[TRUTH], a.plot, title, a.plot_window)
        print(f"wrote {a.plot}")
    if a.json:
        a.json.write_text(json.dumps(s, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
