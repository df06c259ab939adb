"""The worked examples in examples/python/ run as a user runs them (a subprocess, their
command line), on short durations, and their results hold: the fmpy example on a shared
OpenFAST run with the shipped default FMU, the libcosim example on build-ssp's file, and
own_turbine.sh on a deck that is not one of the shipped turbines (the IEA-3.4-130-RWT),
whose FMU is then scored on that turbine's OpenFAST runs and in its closed loop."""

import gzip
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import helpers

EXAMPLES = helpers.ROOT / "examples" / "python"
IEA34 = helpers.ROOT.parent / "shared" / "reference" / "iea-3.4-130-rwt" / "openfast" / "IEA-3.4-130-RWT.fst"
IEA34_RUNS = helpers.ROOT.parent / "shared" / "reference" / "openfast-runs" / "IEA3.4MW"
RECORD = helpers.ROOT.parent / "shared" / "reference" / "openfast-runs" / "WP1.5MW" / "U08_B_s2001" / "U08_B_s2001.outb"


def example(name: str, *args) -> str:
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)],
                       cwd=helpers.ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_run_fmu_estimates_the_openfast_wind_from_the_default_fmu(default_fmu, tmp_path):
    if not RECORD.is_file():
        pytest.skip(f"{RECORD} is not here")
    scores, png = tmp_path / "s.json", tmp_path / "estimate.png"
    out = example("run_fmu.py", "--fmu", default_fmu, "--record", RECORD, "--duration", 150,
                  "--plot", png, "--json", scores)
    print(out)
    s = json.loads(scores.read_text())
    # 60-150 s of the run: 7201 samples at the FMU's 0.0125 s.
    assert s["samples"] == 7201
    # Measured 0.249 m/s, corr. 0.972, lag 0.19 s; a wrong unit conversion (rpm or deg
    # taken as SI, kN.m as N.m) puts the estimate metres per second off.
    assert s["rmse_m_s"] < 0.35 and abs(s["bias_m_s"]) < 0.2
    assert s["correlation"] > 0.95 and abs(s["lag_s"]) < 0.5
    assert s["valid_fraction"] > 0.99
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_closed_loop_runs_the_ssp_in_libcosim(windpact_ssp, tmp_path):
    pytest.importorskip("libcosimpy")
    scores = tmp_path / "s.json"
    out = example("closed_loop.py", windpact_ssp, "--duration", 180, "--json", scores)
    print(out)
    s = json.loads(scores.read_text())
    assert s["step_s"] == 0.0125
    assert s["samples"] == 9600  # (180 - 60) s / 0.0125 s
    # Measured: RMSE 0.311 m/s, corr. 0.968 (over 60-120 s alone the wind varies too
    # little for a correlation to mean much: 0.848). test_closed_loop.py holds the 300 s
    # run to RMSE <= 0.5 m/s and corr. >= 0.95.
    assert s["rmse_m_s"] <= 0.45 and s["correlation"] >= 0.93


@pytest.fixture(scope="session")
def own_turbine(build_dir, fmu) -> Path:
    """``examples/python/own_turbine.sh`` on the IEA-3.4-130-RWT deck: import, make-defaults
    (the simulator only; no OpenFAST record is used), build-fmu and build-ssp. Its
    output folder."""
    if not IEA34.is_file():
        pytest.skip(f"{IEA34} is not here")
    out = build_dir / "own-turbine-iea34"
    env = dict(os.environ, TOWERWSE=str(helpers.ROOT / "target" / "release" / "towerwse"))
    r = subprocess.run(["bash", str(EXAMPLES / "own_turbine.sh"), str(IEA34), str(out)],
                       cwd=helpers.ROOT, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-4000:]
    return out


def test_own_turbine_writes_the_four_files_with_the_decks_provenance(own_turbine):
    turbine = json.loads((own_turbine / "turbine.json").read_text())
    assert turbine["name"] == "IEA-3.4-130-RWT"
    assert "IEA-3.4-130-RWT.fst" in json.dumps(turbine.get("provenance", turbine))
    cal = own_turbine / "calibrations" / "IEA-3.4-130-RWT.json"
    assert json.loads(cal.read_text())["turbine"]["name"] == "IEA-3.4-130-RWT"
    for f in ("TowerWSE.fmu", "loop.ssp"):
        assert (own_turbine / f).read_bytes()[:2] == b"PK", f


def rosco_scores(run: Path, truth_t: np.ndarray, truth: np.ndarray, score_from: float) -> tuple:
    """RMSE [m/s] and lag [s] of ROSCO's own estimate WE_Vw (the run's rosco.csv.gz)."""
    import run_fmu

    with gzip.open(run / "rosco.csv.gz", "rt") as f:
        d = np.loadtxt(f, delimiter=",", skiprows=1)
    keep = truth_t >= score_from
    we = np.interp(truth_t, d[:, 0], d[:, 1])[keep]
    dt = float(np.median(np.diff(truth_t)))
    return float(np.sqrt(np.mean((we - truth[keep]) ** 2))), run_fmu.lag_s(we, truth[keep], dt)


@pytest.mark.parametrize("run", ["U14_A_s3502"])
def test_own_turbine_fmu_beats_roscos_estimate_on_the_turbines_openfast_run(own_turbine, run, tmp_path):
    """The FMU of a deck the project had never calibrated on, made from the simulator
    only, on an OpenFAST v3.4.1 run of that deck under ROSCO 2.10.6 at 100 Hz (not a
    multiple of the FMU's 0.0125 s, so run_fmu.py interpolates). Measured: wind RMSE
    0.465 m/s, corr. 0.957, lag 0.25 s; ROSCO's WE_Vw on the same run 0.576 m/s, lag
    1.70 s (1.58 s by a plain cross-correlation peak)."""
    sys.path.insert(0, str(EXAMPLES))
    import run_fmu

    record = IEA34_RUNS / run / f"{run}.outb"
    if not record.is_file():
        pytest.skip(f"{record} is not here")
    scores = tmp_path / "s.json"
    out = example("run_fmu.py", "--fmu", own_turbine / "TowerWSE.fmu", "--record", record,
                  "--json", scores)
    print(out)
    assert "interpolated linearly onto 0.0125 s" in out
    s = json.loads(scores.read_text())
    rec = run_fmu.read_record(record, None)
    rosco_rmse, rosco_lag = rosco_scores(IEA34_RUNS / run, rec["Time"], rec["RtVAvgxh"], 60.0)
    print(f"ROSCO WE_Vw: RMSE {rosco_rmse:.3f} m/s, lag {rosco_lag:.2f} s")
    assert s["rmse_m_s"] <= 0.5 and s["rmse_m_s"] < rosco_rmse
    assert s["correlation"] >= 0.95 and abs(s["lag_s"]) < 0.4 < rosco_lag
    assert s["valid_fraction"] > 0.99


def test_own_turbine_closed_loop_in_libcosim(own_turbine, tmp_path):
    """Issue 21's target for a new turbine: in the libcosim closed loop at 14 m/s, wind
    RMSE <= 0.5 m/s and corr. >= 0.95 after 60 s (measured 0.344 m/s, 0.967)."""
    pytest.importorskip("libcosimpy")
    scores = tmp_path / "s.json"
    print(example("closed_loop.py", own_turbine / "loop.ssp", "--json", scores))
    s = json.loads(scores.read_text())
    assert s["samples"] == 19200  # (300 - 60) s / 0.0125 s
    assert s["rmse_m_s"] <= 0.5 and s["correlation"] >= 0.95
