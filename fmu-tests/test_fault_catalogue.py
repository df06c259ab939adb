"""The fault catalogue through the C ABI (issue 23): both default FMUs (`build-fmu
--turbine windpact-1.5mw | nrel-5mw`) over a cut of the shared U14 runs, one fault at a
time (FMI 2.0 for every fault, FMI 3.0 for two). Each fault is flagged within 5 s
(`status` bit, or `valid` false for the rotor's unit mistakes), gives no confident
nonsense (`valid` with the wind more than 3 m/s off RtVAvgxh or a negative thrust) and is
recovered within 30 s of its end; every call returns OK or Warning (fmpy raises above).

The record is cut to 30 s of warm-up, the fault and 30 s after it, so that the 22 runs
take a few seconds. `tests/fault_catalogue.rs` runs the longer catalogue on the estimator
itself (docs/validation.md, issue 23)."""

import math
import subprocess
import sys

import numpy as np
import pytest

import helpers

sys.path.insert(0, str(helpers.ROOT / "examples" / "python"))
from run_fmu import CHANNELS, read_record  # noqa: E402

RUNS = {"windpact-1.5mw": "WP1.5MW/U14_B_s2003/U14_B_s2003",
        "nrel-5mw": "NREL5MW/U14_B_s1003/U14_B_s1003"}
SHARED = helpers.ROOT.parent / "shared" / "reference" / "openfast-runs"
START_S, FAULT_AT_S, AFTER_S = 40.0, 70.0, 30.0  # record time
FLAG_S, RECOVER_S, NONSENSE_M_S = 5.0, 30.0, 3.0
OUT_OF_RANGE, INCONSISTENT_TOWER, INCONSISTENT_ROTOR, STUCK, DROPOUT = 4, 8, 16, 32, 64


def _spikes(x, k, dt):
    return x + (0.3 if k % 160 == 0 else -0.3) if k % 80 == 0 else x


# name: (input, duration [s], status bit, invalidates, fault(value, sample, time since start))
FAULTS = {
    "torque_knm": ("generator_torque", 20.0, INCONSISTENT_ROTOR, True, lambda x, k, dt: x * 1e-3),
    "rotor_speed_rpm": ("rotor_speed", 20.0, OUT_OF_RANGE, True,
                        lambda x, k, dt: x * 30.0 / math.pi),
    "deflection_mm": ("tower_top_deflection", 20.0, OUT_OF_RANGE, False, lambda x, k, dt: x * 1e3),
    "pitch_degrees": ("blade_pitch", 20.0, OUT_OF_RANGE, True, lambda x, k, dt: math.degrees(x)),
    "deflection_stuck": ("tower_top_deflection", 30.0, STUCK, False, None),
    "deflection_nan_2s": ("tower_top_deflection", 2.0, DROPOUT, False, lambda x, k, dt: math.nan),
    "deflection_spikes": ("tower_top_deflection", 10.0, DROPOUT, False, _spikes),
    "deflection_drift": ("tower_top_deflection", 20.0, INCONSISTENT_TOWER, False,
                         lambda x, k, dt: x + 0.02 * dt),
    "deflection_one_sample_nan": ("tower_top_deflection", 10.0, DROPOUT, False,
                                  lambda x, k, dt: math.nan if k % 8 == 0 else x),
}
FMI3_FAULTS = ("torque_knm", "deflection_nan_2s")


@pytest.fixture(scope="module")
def records():
    out = {}
    for turbine, run in RUNS.items():
        path = SHARED / f"{run}.outb"
        if not path.is_file():
            pytest.skip(f"{path} is not here")
        rec = read_record(path, FAULT_AT_S + 30.0 + AFTER_S + 1.0)
        keep = rec["Time"] >= START_S - 1e-9
        out[turbine] = {k: v[keep] for k, v in rec.items()}
    return out


@pytest.fixture(scope="module")
def unzipped(default_fmu, tmp_path_factory):
    """Extracted default FMUs by (turbine, FMI version); `default_fmu` builds the crate."""
    exe = helpers.ROOT / "target" / "release" / "towerwse"
    cache = {}

    def get(turbine, version):
        if (turbine, version) not in cache:
            d = tmp_path_factory.mktemp(f"{turbine}-{version}")
            fmu = d / f"{turbine}.fmu"
            subprocess.run([str(exe), "build-fmu", "--turbine", turbine, "--out", str(fmu),
                            "--fmi-version", str(version)], check=True, capture_output=True)
            cache[(turbine, version)] = helpers.extract_to(fmu, d / "x")
        return cache[(turbine, version)]
    return get


def _run(unzipped_dir, version, rec, fault):
    name, duration, _, _, f = FAULTS[fault]
    t_rec = rec["Time"]
    h = float(np.median(np.diff(t_rec)))
    n = int(round((FAULT_AT_S - START_S + duration + AFTER_S) / h))
    k_fault = int(round((FAULT_AT_S - START_S) / h))
    k_end = k_fault + int(round(duration / h))
    inputs = [(k, rec[ch]) for k, (ch, _) in CHANNELS.items() if ch in rec]
    names = [k for k, _ in inputs]
    col = dict(inputs)
    held = col[name][k_fault]
    res = {"status": np.empty(n, int), "valid": np.empty(n, bool), "wind": np.empty(n),
           "thrust": np.empty(n)}
    with helpers.slave(unzipped_dir, version=version) as s:
        assert abs(h - s.ts) < 1e-9
        s.initialise()
        vrs = [s.vr[k] for k in names]
        outs = [s.vr["wind_speed"], s.vr["thrust"]]
        for i in range(n):
            values = [col[k][i] for k in names]
            if k_fault <= i < k_end:
                j = names.index(name)
                dt = (i - k_fault) * h
                values[j] = held if f is None else f(values[j], i - k_fault, dt)
            s.set_real_vr(vrs, values)
            s.fmu.doStep(i * h, h) if version == 2 else s.step(i * h, h)
            res["status"][i] = s.get_integer_vr([s.vr["status"]])[0]
            res["valid"][i] = s.valid()
            res["wind"][i], res["thrust"][i] = s.get_real_vr(outs)
    res["truth"] = rec["RtVAvgxh"][:n]
    res["t"] = np.arange(n) * h
    res["window"] = (k_fault * h, k_end * h)
    return res


def _check(res, fault):
    _, _, bit, invalidates, _ = FAULTS[fault]
    t, st, valid = res["t"], res["status"], res["valid"]
    a, b = res["window"]
    flag = (st & bit != 0) | (~valid if invalidates else False)
    during = (t >= a) & (t < b)
    hit = np.nonzero(flag & during)[0]
    assert len(hit) and t[hit[0]] - a <= FLAG_S, f"{fault}: not flagged within {FLAG_S} s"
    after = np.nonzero((t >= b) & valid & (st & bit == 0))[0]
    assert len(after) and t[after[0]] - b <= RECOVER_S, f"{fault}: not recovered in {RECOVER_S} s"
    judged = t >= a
    nonsense = valid & judged & ((np.abs(res["wind"] - res["truth"]) > NONSENSE_M_S)
                                 | (res["thrust"] < 0))
    assert not nonsense.any(), f"{fault}: {int(nonsense.sum())} confident-nonsense samples"
    assert np.isfinite(res["wind"]).all() and np.isfinite(res["thrust"]).all()


@pytest.mark.parametrize("turbine", sorted(RUNS))
@pytest.mark.parametrize("fault", list(FAULTS))
def test_fault_fmi2(records, unzipped, turbine, fault):
    _check(_run(unzipped(turbine, 2), 2, records[turbine], fault), fault)


@pytest.mark.parametrize("turbine", sorted(RUNS))
@pytest.mark.parametrize("fault", FMI3_FAULTS)
def test_fault_fmi3(records, unzipped, turbine, fault):
    _check(_run(unzipped(turbine, 3), 3, records[turbine], fault), fault)
