"""Faults at the FMU's boundary (issue 23): the default WindPACT FMU over a window of a
shared OpenFAST run, with a 2 s deflection dropout (NaN) and then 20 s of rotor speed in
rpm. Every call returns OK or Warning, `status` flags the fault, `valid` drops for the
unit mistake, the log names it, the run recovers, and no output is non-finite or
physically impossible while `valid` is true."""

import ctypes
import math
import sys

import numpy as np
import pytest

import helpers

sys.path.insert(0, str(helpers.ROOT / "examples" / "python"))
from run_fmu import CHANNELS, read_record  # noqa: E402

RECORD = (helpers.ROOT.parent / "shared" / "reference" / "openfast-runs" / "WP1.5MW"
          / "U14_B_s2003" / "U14_B_s2003.outb")
START_S = 100.0  # the window of the run: record time 100..300 s is FMU time 0..200 s
DURATION_S = 200.0
DROPOUT = (60.0, 62.0)  # tower_top_deflection = NaN
RPM = (110.0, 130.0)  # rotor_speed in rpm
DROPOUT_BIT, OK, WARNING = 64, 0, 1
OUTPUTS = ("thrust", "thrust_std", "wind_speed", "tip_speed_ratio", "deflection_innovation",
           "normalised_thrust", "deflection_prediction", "wind_speed_std", "aerodynamic_torque")


def _run(unzipped):
    rec = read_record(RECORD, START_S + DURATION_S)
    keep = rec["Time"] >= START_S - 1e-9
    inputs = [(n, rec[ch][keep]) for n, (ch, _) in CHANNELS.items() if ch in rec]
    n = int(keep.sum())
    with helpers.slave(unzipped, logging_on=True) as s:
        s.initialise()
        h = float(np.median(np.diff(rec["Time"])))
        assert abs(h - s.ts) < 1e-9
        names = [k for k, _ in inputs]
        vrs = (ctypes.c_uint * len(names))(*[s.vr[k] for k in names])
        values = (ctypes.c_double * len(names))()
        col = {k: v for k, v in inputs}
        out_vrs = [s.vr[k] for k in OUTPUTS]
        t = np.arange(n) * h
        res = {"t": t, "set": np.empty(n, int), "step": np.empty(n, int),
               "status": np.empty(n, int), "valid": np.empty(n, bool),
               "out": np.empty((n, len(OUTPUTS)))}
        for i in range(n):
            for j, k in enumerate(names):
                x = col[k][i]
                if k == "tower_top_deflection" and DROPOUT[0] <= t[i] < DROPOUT[1]:
                    x = math.nan
                if k == "rotor_speed" and RPM[0] <= t[i] < RPM[1]:
                    x *= 30.0 / math.pi
                values[j] = x
            # The raw calls, for their status (fmpy raises above Warning only).
            res["set"][i] = s.fmu.fmi2SetReal(s.fmu.component, vrs, len(names), values)
            res["step"][i] = s.fmu.fmi2DoStep(s.fmu.component, t[i], h, 1)
            res["status"][i] = s.get_integer_vr([s.vr["status"]])[0]
            res["valid"][i] = s.valid()
            res["out"][i] = s.get_real_vr(out_vrs)
        res["log"] = s.log(helpers.WARNING)
    res["truth"] = rec["RtVAvgxh"][keep]
    return res


@pytest.fixture(scope="module")
def faulty(default_fmu, tmp_path_factory):
    if not RECORD.is_file():
        pytest.skip(f"{RECORD} is not here")
    return _run(helpers.extract_to(default_fmu, tmp_path_factory.mktemp("faults")))


def _first(t, mask, after):
    """The first time >= after where mask holds (inf if never)."""
    hit = np.nonzero(mask & (t >= after))[0]
    return t[hit[0]] if len(hit) else math.inf


def test_every_call_returns_ok_or_warning(faulty):
    assert set(faulty["set"]) <= {OK, WARNING} and set(faulty["step"]) <= {OK, WARNING}
    t = faulty["t"]
    drop = (t >= DROPOUT[0]) & (t < DROPOUT[1])
    # SetReal warns exactly on the samples without a measurement, naming the input.
    assert np.array_equal(faulty["set"] == WARNING, drop)
    assert any("tower_top_deflection` = NaN" in m and "no measurement" in m
               for m in faulty["log"])


def test_a_deflection_dropout_is_flagged_and_recovered(faulty):
    t, st, valid = faulty["t"], faulty["status"], faulty["valid"]
    drop = (t >= DROPOUT[0]) & (t < DROPOUT[1])
    assert valid[(t > 40) & (t < DROPOUT[0])].all()  # a clean run before it
    assert (st[drop] & DROPOUT_BIT != 0).all()
    assert _first(t, valid, DROPOUT[1]) - DROPOUT[1] < 30.0
    # The dropout's start is a new event: DoStep warns there.
    assert faulty["step"][np.argmax(drop)] == WARNING


def test_rotor_speed_in_rpm_is_flagged_named_and_recovered(faulty):
    t, valid = faulty["t"], faulty["valid"]
    assert valid[(t > RPM[0] - 10) & (t < RPM[0])].all()
    flagged = _first(t, ~valid, RPM[0]) - RPM[0]
    assert flagged < 5.0
    # It stays flagged while the fault lasts.
    assert not valid[(t >= RPM[0] + 5.0) & (t < RPM[1])].any()
    assert any("rotor_speed looks like rpm" in m for m in faulty["log"])
    assert _first(t, valid, RPM[1]) - RPM[1] < 30.0
    assert (faulty["step"][(t >= RPM[0]) & (t < RPM[0] + 5.0)] == WARNING).any()


def test_no_confident_nonsense(faulty):
    out, valid = faulty["out"], faulty["valid"]
    assert np.isfinite(out).all()
    thrust, wind = out[:, OUTPUTS.index("thrust")], out[:, OUTPUTS.index("wind_speed")]
    assert (thrust[valid] >= 0).all()
    assert ((wind[valid] > 0) & (wind[valid] <= 40)).all()


def test_fault_table(faulty):
    """The figures of docs/validation.md's fault table (printed; run with -s)."""
    t, valid, st = faulty["t"], faulty["valid"], faulty["status"]
    wind = faulty["out"][:, OUTPUTS.index("wind_speed")]
    wrong = valid & (np.abs(wind - faulty["truth"]) > 2.0)
    for name, (a, b), flag in [("deflection NaN 2 s", DROPOUT, st & DROPOUT_BIT != 0),
                               ("rotor speed in rpm 20 s", RPM, ~valid)]:
        during = (t >= a) & (t < b + 30.0)
        print(f"| {name} | {_first(t, flag, a) - a:.3f} | {int(wrong[during].sum())} "
              f"| {_first(t, valid, b) - b:.3f} |")
    # Confident nonsense: valid with the wind more than 2 m/s off the truth, from the
    # fault's start to 30 s after its end.
    assert not wrong[(t >= DROPOUT[0]) & (t < RPM[1] + 30.0)].any()
