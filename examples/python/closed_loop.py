#!/usr/bin/env python3
"""Run the closed loop that ``towerwse build-ssp`` writes (the plant FMU feeding the
estimator FMU) in libcosim, and compare the estimate with the plant's true
rotor-effective wind.

    towerwse build-ssp --turbine windpact-1.5mw --wind-speed 14 --seed 1 --out loop.ssp
    .venv/bin/python examples/python/closed_loop.py loop.ssp --plot loop.png

libcosim (the Open Simulation Platform's master, through libcosimpy, pinned in
fmu-tests/requirements.txt) reads the SSP as it stands: both FMUs, the connections (every
plant output that is an estimator input of the same name), the plant's wind parameters and
the fixed step from the SSD's Open Simulation Platform annotation. libcosimpy 0.0.6 needs
that step given to ``from_ssp_file`` as well (without it, it crashes), so it is read here
from the SSD.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import zipfile
from pathlib import Path

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def experiment(ssp: Path) -> tuple[float, float]:
    """(fixed step [s], stop time [s]) from the SSP's SystemStructure.ssd."""
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
    step = re.search(r'FixedStepAlgorithm baseStepSize="([^"]+)"', ssd)
    stop = re.search(r'<ssd:DefaultExperiment[^>]*stopTime="([^"]+)"', ssd)
    if not step or not stop:
        raise SystemExit(f"{ssp}: no fixed step or stop time in SystemStructure.ssd")
    return float(step.group(1)), float(stop.group(1))


def run(ssp: Path, duration: float | None = None) -> dict:
    """Step the SSP in libcosim; the estimate and the truth per step."""
    h, stop = experiment(ssp)
    n = int(round((duration if duration is not None else stop) / h))
    step_ns = int(round(h * 1e9))
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=step_ns)
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    ref = {(s, v.name.decode()): v.reference for s in idx for v in ex.slave_variables(idx[s])}
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    est = [ref[("estimator", "wind_speed")]]
    truth = [ref[("plant", "rotor_effective_wind_speed")]]
    out = np.empty((n, 3))
    for k in range(n):
        if not ex.step():
            raise SystemExit(f"libcosim: step {k} (t = {k * h} s) failed")
        out[k, 0] = (k + 1) * h
        out[k, 1] = obs.last_real_values(idx["estimator"], est)[0]
        out[k, 2] = obs.last_real_values(idx["plant"], truth)[0]
    return {"time": out[:, 0], "wind_speed": out[:, 1], "truth": out[:, 2], "step": h}


def score(r: dict, settle: float) -> dict:
    keep = r["time"] > settle
    e, x = r["wind_speed"][keep], r["truth"][keep]
    return {
        "rmse_m_s": float(np.sqrt(np.mean((e - x) ** 2))),
        "bias_m_s": float(np.mean(e - x)),
        "correlation": float(np.corrcoef(e, x)[0, 1]),
        "samples": int(keep.sum()),
        "step_s": r["step"],
    }


def plot(r: dict, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(r["time"], r["truth"], label="plant rotor_effective_wind_speed", lw=1.0)
    ax.plot(r["time"], r["wind_speed"], label="estimator wind_speed", lw=1.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("wind [m/s]")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("ssp", type=Path, help="the file towerwse build-ssp wrote")
    p.add_argument("--duration", type=float, help="simulate S s (default: the SSP's stop time)")
    p.add_argument("--settle", type=float, default=60.0, help="score after S s (60)")
    p.add_argument("--plot", type=Path, help="write the estimate against the truth as PNG")
    p.add_argument("--json", type=Path, help="write the scores as JSON")
    a = p.parse_args(argv)
    r = run(a.ssp, a.duration)
    s = score(r, a.settle)
    print(f"{a.ssp.name} in libcosim, {r['time'][-1]:g} s at h = {r['step']:g} s: wind RMSE "
          f"{s['rmse_m_s']:.3f} m/s, bias {s['bias_m_s']:+.3f} m/s, corr. {s['correlation']:.3f} "
          f"(after {a.settle:g} s)")
    if a.plot:
        plot(r, a.plot, f"{a.ssp.name} (libcosim)")
        print(f"wrote {a.plot}")
    if a.json:
        a.json.write_text(json.dumps(s, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
