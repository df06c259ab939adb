"""Accuracy through fmpy on the synthetic single-mode tower, for both estimators.

The truth (thrust and wind) is computed here in numpy, independently of the crate: the
tower is discretised exactly and simulated, the thrust follows from the wind through the
analytic Ct. Reference in Rust (``tests/estimator_synthetic.rs``, ChaCha seed 7): akf
thrust corr 0.951, RMSE 9.9 kN, lag 0.21 s; kf-rls corr 0.905, RMSE 13.5 kN, lag 0.65 s.
"""

import numpy as np
import pytest

import helpers

SKIP_S = 20.0

# (estimator, how it is selected) -> bounds: min thrust corr, max thrust RMSE [N],
# max thrust lag [s], max wind RMSE [m/s], min wind corr.
BOUNDS = {
    "akf": (0.93, 12.5e3, 0.40, 0.35, 0.93),
    "kf-rls": (0.87, 16.5e3, 0.90, 0.48, 0.87),
}


def test_numpy_tower_is_the_packaged_one(calibration):
    """The case's tower, discretised here, is the one the calibration was made for."""
    a, b = helpers.tower_zoh(**helpers.TOWER)
    m = calibration["tower_model"]
    np.testing.assert_allclose(np.array(m["a"]), a, rtol=1e-12, atol=1e-15)
    # B is in scaled units: b_phys * input_scale / output_scale.
    b_scaled = b * m["input_scale_n"] / m["output_scale"][0]
    np.testing.assert_allclose(np.array(m["b"])[:, 0], b_scaled, rtol=1e-12)
    assert calibration["turbine"]["rotor_radius_m"] == helpers.RADIUS


def run(unzipped, case, integers=None):
    n = len(case["thrust"])
    with helpers.slave(unzipped) as s:
        s.initialise(reals={"air_density": helpers.RHO}, integers=integers)
        method = s.fmu.getInteger([s.vr["thrust_estimator"]])[0]
        out = s.run(case, 0, n, outputs=("thrust", "wind_speed", "tip_speed_ratio"))
        valid = s.fmu.getBoolean([s.vr["valid"]])[0]
    return method, out, valid


VARIANTS = {
    # label: (which FMU, integer start values, expected enumeration value, bounds)
    "akf (default)": ("default", None, 2, "akf"),
    "kf-rls (thrust_estimator = 1)": ("default", {"thrust_estimator": 1}, 1, "kf-rls"),
    "kf-rls (calibration method kf-rls)": ("kf_rls", None, 1, "kf-rls"),
}


@pytest.fixture(scope="module")
def runs(unzipped, kf_rls_fmu, build_dir, case):
    """Each variant run once over the whole case: label -> metrics."""
    skip = int(SKIP_S / case["ts"])
    true_t, true_w = case["thrust"][skip:], case["wind"][skip:]
    kf_dir = helpers.extract_to(kf_rls_fmu, build_dir / "unzipped-kf-rls")
    res = {}
    for label, (which, integers, _, _) in VARIANTS.items():
        method, out, valid = run(kf_dir if which == "kf_rls" else unzipped, case, integers)
        est_t, est_w = out[skip:, 0], out[skip:, 1]
        res[label] = dict(
            method=method, valid=valid, out=out[skip:],
            corr=helpers.corr(est_t, true_t), rmse=helpers.rmse(est_t, true_t),
            lag=helpers.lag_s(est_t, true_t, case["ts"]),
            wind_corr=helpers.corr(est_w, true_w), wind_rmse=helpers.rmse(est_w, true_w),
            wind_lag=helpers.lag_s(est_w, true_w, case["ts"]),
        )
        r = res[label]
        print(f"\n{label}: thrust corr {r['corr']:.4f} RMSE {r['rmse'] / 1e3:.2f} kN "
              f"lag {r['lag']:.3f} s | wind corr {r['wind_corr']:.4f} "
              f"RMSE {r['wind_rmse']:.3f} m/s lag {r['wind_lag']:.3f} s")
    return res


@pytest.mark.parametrize("label", list(VARIANTS))
def test_thrust_and_wind_track_the_truth(runs, label):
    _, _, method, bounds = VARIANTS[label]
    r = runs[label]
    assert r["method"] == method
    assert r["valid"]
    c_min, e_max, lag_max, ew_max, cw_min = BOUNDS[bounds]
    assert r["corr"] > c_min
    assert r["rmse"] < e_max
    assert r["lag"] < lag_max
    assert r["wind_rmse"] < ew_max
    assert r["wind_corr"] > cw_min
    # The packaged inverter is exact and the rotor speed is 2 rad/s: lambda = omega R / v.
    out = r["out"]
    np.testing.assert_allclose(out[:, 2], helpers.OMEGA * helpers.RADIUS / out[:, 1], rtol=1e-9)


def test_both_ways_of_selecting_kf_rls_agree(runs):
    a = runs["kf-rls (thrust_estimator = 1)"]["out"]
    b = runs["kf-rls (calibration method kf-rls)"]["out"]
    assert np.array_equal(a, b)


def test_akf_beats_kf_rls(runs):
    akf, kf = runs["akf (default)"], runs["kf-rls (thrust_estimator = 1)"]
    assert akf["rmse"] < kf["rmse"]
    assert akf["lag"] < kf["lag"]


def test_declared_sensor_noise_widens_the_thrust_uncertainty_and_smooths(unzipped, case):
    """A larger `deflection_noise_std` makes the filter trust the deflection less: the
    reported thrust standard deviation grows and the estimate's sample-to-sample jitter
    shrinks."""
    n = len(case["thrust"])
    skip = int(SKIP_S / case["ts"])
    res = {}
    for sigma in (0.0, 0.03):
        with helpers.slave(unzipped) as s:
            s.initialise(reals={"air_density": helpers.RHO, "deflection_noise_std": sigma})
            assert s.fmu.getReal([s.vr["deflection_noise_std"]])[0] == sigma
            out = s.run(case, 0, n, outputs=("thrust", "thrust_std"))
        res[sigma] = (out[-1, 1], np.std(np.diff(out[skip:, 0])))
    (std0, jitter0), (std1, jitter1) = res[0.0], res[0.03]
    assert std1 > 1.2 * std0, res  # measured 20.6 kN against 14.2 kN
    assert jitter1 < 0.3 * jitter0, res  # measured 0.46 kN against 3.45 kN per step
