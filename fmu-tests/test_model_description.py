"""The FMU as a file: fmpy validates it, its model description agrees with the packaged
calibration, and ``simulate_fmu`` runs it on an input array."""

import json
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import helpers


def test_validate_fmu_finds_no_problems(fmu, kf_rls_fmu):
    for f in (fmu, kf_rls_fmu):
        problems = validate_fmu(str(f))
        assert problems == [], problems


def test_archive_layout(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
    assert {
        "modelDescription.xml",
        "binaries/linux64/TowerWSE.so",
        "resources/calibration.json",
        "documentation/index.html",
    } <= names


def test_default_step_is_the_sample_time(fmu, calibration):
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert float(md.defaultExperiment.stepSize) == calibration["tower_model"]["sample_time_s"]
    assert calibration["tower_model"]["sample_time_s"] == 0.0125


def test_start_values_come_from_the_calibration(fmu, kf_rls_fmu, calibration):
    for f, method in ((fmu, 2), (kf_rls_fmu, 1)):
        md = read_model_description(str(f))
        v = {x.name: x for x in md.modelVariables}
        assert int(v["thrust_estimator"].start) == method
        te = helpers.read_calibration(f)["thrust_estimator"]
        assert float(v["forgetting_factor"].start) == te["forgetting_factor"]
        assert float(v["thrust_process_noise"].start) == te["thrust_process_noise_n2_per_s"]
        assert float(v["deflection_noise_std"].start) == te.get("deflection_noise_std_m", 0.0)
        assert float(v["min_rotor_speed"].start) == calibration["limits"]["min_rotor_speed_rad_s"]


def test_variables_match_the_single_source_of_truth(fmu):
    spec = json.loads((helpers.ROOT / "modelDescription" / "variables.json").read_text())
    md = read_model_description(str(fmu))
    got = [(v.name, v.valueReference, v.causality) for v in md.modelVariables]
    want = [(v["name"], v["vr"], v["causality"]) for v in spec["variables"]]
    assert got == want
    outputs = [md.modelVariables.index(u.variable) for u in md.outputs]
    assert [md.modelVariables[i].name for i in outputs] == [
        v["name"] for v in spec["variables"] if v["causality"] == "output"
    ]


def test_simulate_fmu_with_an_input_array(fmu, unzipped, case):
    n = 2000  # 25 s
    ts = case["ts"]
    signals = np.zeros(
        n,
        dtype=[("time", np.float64), ("tower_top_deflection", np.float64),
               ("rotor_speed", np.float64), ("blade_pitch", np.float64),
               ("air_density", np.float64)],
    )
    signals["time"] = np.arange(n) * ts
    signals["tower_top_deflection"] = case["deflection"][:n]
    signals["rotor_speed"] = case["rotor_speed"][:n]
    signals["blade_pitch"] = case["pitch"][:n]
    signals["air_density"] = helpers.RHO
    outputs = ["thrust", "thrust_std", "wind_speed", "tip_speed_ratio", "valid"]
    res = simulate_fmu(
        str(fmu), start_time=0.0, stop_time=(n - 1) * ts, output_interval=ts,
        input=signals, output=outputs,
    )
    assert list(res.dtype.names) == ["time"] + outputs
    assert len(res) == n
    np.testing.assert_allclose(res["time"], signals["time"], rtol=0, atol=1e-9)
    # Row k + 1 is the estimate after the sample at t_k: exactly what stepping the FMU
    # by hand gives.
    with helpers.slave(unzipped) as s:
        s.initialise()
        by_hand = s.run(case, 0, n - 1, outputs=("thrust", "wind_speed"))
    assert np.array_equal(res["thrust"][1:], by_hand[:, 0])
    assert np.array_equal(res["wind_speed"][1:], by_hand[:, 1])
    # After 10 s the filter has converged onto the truth.
    skip = 800
    est, truth = res["thrust"][skip + 1:], case["thrust"][skip:n - 1]
    assert helpers.rmse(est, truth) < 0.07 * np.mean(truth)
    assert np.max(np.abs(est - truth)) < 0.2 * np.mean(truth)
    assert helpers.rmse(res["wind_speed"][skip + 1:], case["wind"][skip:n - 1]) < 0.6
    assert np.all(res["valid"][1:])
    assert np.all(res["thrust_std"][skip:] > 0)
    lam = 2.0 * 35.0 / res["wind_speed"][skip + 1:]
    np.testing.assert_allclose(res["tip_speed_ratio"][skip + 1:], lam, rtol=1e-9)


def test_the_default_fmu_is_the_shipped_windpact_calibration(default_fmu):
    """``build-fmu`` with no calibration packages calibrations/windpact-1.5mw.json, with
    the model's exact sample time as the default step."""
    cal = helpers.read_calibration(default_fmu)
    assert cal["turbine"]["name"] == "windpact-1.5mw"
    assert cal["tower_model"]["sample_time_s"] == 0.0125
    md = read_model_description(str(default_fmu))
    assert float(md.defaultExperiment.stepSize) == 0.0125
    assert validate_fmu(str(default_fmu)) == []
