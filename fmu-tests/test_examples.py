"""The worked examples in examples/python/ run as a user runs them (a subprocess, their
command line), on short durations, and their results hold: the fmpy example on a shared
OpenFAST run with the shipped default FMU, the libcosim example on build-ssp's file."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import helpers

EXAMPLES = helpers.ROOT / "examples" / "python"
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
