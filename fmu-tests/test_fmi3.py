"""The FMI 3.0 co-simulation FMU (``towerwse build-fmu --fmi-version 3``) through
fmpy's FMI 3 support (``FMU3Slave``, ``simulate_fmu``): it validates, its model
description is the FMI 2.0 one's variables in FMI 3.0 form, its outputs equal the FMI 2.0
FMU's on the same inputs, and it keeps the FMI 2.0 FMU's state save and restore and its
error discipline (fmi3Error and a logged message, never a crash)."""

import json
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi3 import fmi3Error
from fmpy.validation import validate_fmu

import helpers
from helpers import ERROR

OUTPUTS = ("thrust", "thrust_std", "wind_speed", "tip_speed_ratio", "deflection_innovation",
           "normalised_thrust", "deflection_prediction", "wind_speed_std", "aerodynamic_torque")


@pytest.fixture(autouse=True)
def host_survives(unzipped3):
    """After every test a fresh FMI 3.0 instance is created and stepped."""
    yield
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        s.set_inputs(0.3, 2.0, 0.02)
        _, _, _, t = s.fmu.doStep(0.0, s.ts)
        assert t == s.ts


def errors(s):
    return s.log(ERROR)


# ---------------------------------------------------------------------------------------
# The FMU as a file


def test_validate_fmu_finds_no_problems(fmu3, default_fmu3):
    for f in (fmu3, default_fmu3):
        problems = validate_fmu(str(f))
        assert problems == [], problems


def test_one_binary_serves_both_versions(fmu, fmu3):
    """The FMI 3.0 FMU ships the FMI 2.0 FMU's library (it exports fmi2* and fmi3*)."""
    with zipfile.ZipFile(fmu) as z2, zipfile.ZipFile(fmu3) as z3:
        names = set(z3.namelist())
        assert {"modelDescription.xml", "binaries/x86_64-linux/TowerWSE.so",
                "resources/calibration.json", "documentation/index.html"} <= names
        assert not any(n.startswith("binaries/linux64/") for n in names)
        lib2 = z2.read("binaries/linux64/TowerWSE.so")
        lib3 = z3.read("binaries/x86_64-linux/TowerWSE.so")
        assert lib2 == lib3
        assert z2.read("resources/calibration.json") == z3.read("resources/calibration.json")


def test_the_library_is_lean_and_exports_both_versions(unzipped3):
    """Measured: 1064 kB stripped with both ABIs, 1029 kB without the FMI 3.0 one."""
    import ctypes
    lib_path = unzipped3 / "binaries" / "x86_64-linux" / "TowerWSE.so"
    assert lib_path.stat().st_size < 1.5e6
    lib = ctypes.CDLL(str(lib_path))
    for name in ("fmi2Instantiate", "fmi2DoStep", "fmi2GetReal", "fmi3InstantiateCoSimulation",
                 "fmi3DoStep", "fmi3GetFloat64", "fmi3GetInt64", "fmi3SerializeFMUState"):
        assert hasattr(lib, name), name
    lib.fmi3GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    assert (lib.fmi2GetVersion(), lib.fmi3GetVersion()) == (b"2.0", b"3.0")


def test_model_description_is_the_fmi2_one_in_fmi3_form(fmu, fmu3):
    md2 = read_model_description(str(fmu))
    md3 = read_model_description(str(fmu3))
    assert md3.fmiVersion == "3.0"
    assert md3.coSimulation is not None and md3.modelExchange is None
    assert md3.guid == md2.guid  # instantiationToken
    cs = md3.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate  # fmpy's field names
    assert not cs.hasEventMode
    assert float(cs.fixedInternalStepSize) == float(md2.defaultExperiment.stepSize) == 0.0125
    assert float(md3.defaultExperiment.stepSize) == 0.0125

    spec = json.loads((helpers.ROOT / "modelDescription" / "variables.json").read_text())
    v3 = {v.name: v for v in md3.modelVariables}
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.valueReference, time.type, time.unit) == ("time", 0, "Float64", "s")
    types = {"Real": "Float64", "Integer": "Int64", "Boolean": "Boolean",
             "Enumeration": "Enumeration", "String": "String"}
    for want in spec["variables"]:
        got = v3[want["name"]]
        assert (got.valueReference, got.causality, got.variability) == (
            want["vr"], want["causality"], want["variability"])
        assert got.type == types[want["type"]]
        assert got.unit == want.get("unit")
        assert got.displayUnit == want.get("displayUnit")
    # The same units, display units and start values as the FMI 2.0 FMU.
    v2 = {v.name: v for v in md2.modelVariables}
    for name, a in v2.items():
        b = v3[name]
        assert (a.unit, a.start, a.min, a.max) == (b.unit, b.start, b.min, b.max), name
    units2 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md2.unitDefinitions}
    units3 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md3.unitDefinitions}
    assert units3 == units2
    # The enumeration type of the thrust estimator.
    (enum,) = [t for t in md3.typeDefinitions if t.name == "ThrustEstimator"]
    assert enum.type == "Enumeration"
    items = spec["enumerations"]["ThrustEstimator"]["items"]
    assert [(i.name, int(i.value)) for i in enum.items] == [(i["name"], i["value"]) for i in items]
    assert v3["thrust_estimator"].declaredType.name == "ThrustEstimator"
    # Outputs of the model structure, in the variables' order.
    assert [u.variable.name for u in md3.outputs] == [
        v["name"] for v in spec["variables"] if v["causality"] == "output"]


# ---------------------------------------------------------------------------------------
# The same outputs as the FMI 2.0 FMU


def _both(unzipped, unzipped3, case, n, method=None, expected=None):
    """Run both FMUs over ``case``; ``expected``: the thrust_estimator value the FMI 3.0
    one must report (``method``, or the synthetic calibration's akf, 2)."""
    ints = None if method is None else {"thrust_estimator": method}
    with helpers.slave(unzipped) as s2:
        s2.initialise(reals={"air_density": helpers.RHO}, integers=ints)
        out2 = s2.run(case, 0, n, OUTPUTS)
        valid2 = s2.fmu.getBoolean([s2.vr["valid"]])[0]
    with helpers.slave3(unzipped3) as s3:
        s3.initialise(reals={"air_density": helpers.RHO}, integers=ints)
        assert s3.fmu.getInt64([s3.vr["thrust_estimator"]]) == [expected or method or 2]
        out3 = s3.run(case, 0, n, OUTPUTS)
        valid3 = s3.fmu.getBoolean([s3.vr["valid"]])[0]
    return out2, out3, valid2, valid3


@pytest.mark.parametrize("method", [2, 1], ids=["akf", "kf-rls"])
def test_outputs_equal_the_fmi2_fmus(unzipped, unzipped3, case, method):
    n = 4000  # 50 s
    out2, out3, valid2, valid3 = _both(unzipped, unzipped3, case, n, method)
    rel = np.max(np.abs(out3 - out2) / np.maximum(np.abs(out2), 1e-300))
    print(f"\nmethod {method}: largest relative difference FMI 3 - FMI 2 over {n} steps "
          f"and {len(OUTPUTS)} outputs: {rel:.3g}")
    np.testing.assert_allclose(out3, out2, rtol=1e-9, atol=0)
    assert valid2 and valid3 is True
    assert np.ptp(out2[:, 0]) > 1e4  # the thrust moved


def test_default_fmus_agree_too(default_fmu, default_fmu3, build_dir, case):
    """The shipped WindPACT calibration, FMI 2.0 against FMI 3.0."""
    d2 = helpers.extract_to(default_fmu, build_dir / "unzipped-default")
    d3 = helpers.extract_to(default_fmu3, build_dir / "unzipped-default-fmi3")
    # The shipped defaults' own estimator (fused since they were made with it).
    method = {"kf-rls": 1, "akf": 2, "fused": 3}[
        helpers.read_calibration(default_fmu)["thrust_estimator"]["method"]]
    out2, out3, _, _ = _both(d2, d3, case, 1600, expected=method)
    np.testing.assert_allclose(out3, out2, rtol=1e-9, atol=0)


def test_fused_estimators_agree(fused_fmus, build_dir, case):
    """The fused estimator (thrust_estimator = 3), which also reads generator_torque."""
    d2 = helpers.extract_to(fused_fmus[0], build_dir / "unzipped-fused")
    d3 = helpers.extract_to(fused_fmus[1], build_dir / "unzipped-fused-fmi3")
    # The synthetic rotor at 2 rad/s: the generator torque of Cp 0.45 at 11 m/s, ratio 88.
    tg = 0.5 * helpers.RHO * math.pi * helpers.RADIUS**2 * 11.0**3 * 0.45 / helpers.OMEGA / 88.0
    n = 1600
    outs = []
    for d, make, setter in ((d2, helpers.Slave, "setReal"), (d3, helpers.Slave3, "setFloat64")):
        s = make(d)
        try:
            s.initialise()
            getattr(s.fmu, setter)([s.vr["generator_torque"]], [tg])
            outs.append(s.run(case, 0, n, OUTPUTS))
        finally:
            s.free()
    out2, out3 = outs
    np.testing.assert_allclose(out3, out2, rtol=1e-9, atol=0)
    wind_std = out3[:, OUTPUTS.index("wind_speed_std")]
    assert np.all(wind_std[100:] > 0)  # the fused filter ran (0 for akf and kf-rls)


def test_simulate_fmu_agrees_with_fmi2(fmu, fmu3, case):
    """fmpy's own master loop (simulate_fmu) on an input array, both versions."""
    n = 1600  # 20 s
    ts = case["ts"]
    signals = np.zeros(n, dtype=[("time", np.float64), ("tower_top_deflection", np.float64),
                                 ("rotor_speed", np.float64), ("blade_pitch", np.float64)])
    signals["time"] = np.arange(n) * ts
    signals["tower_top_deflection"] = case["deflection"][:n]
    signals["rotor_speed"] = case["rotor_speed"][:n]
    signals["blade_pitch"] = case["pitch"][:n]
    outputs = ["thrust", "wind_speed", "tip_speed_ratio", "valid"]
    kw = dict(start_time=0.0, stop_time=(n - 1) * ts, output_interval=ts, input=signals,
              output=outputs)
    r2 = simulate_fmu(str(fmu), **kw)
    r3 = simulate_fmu(str(fmu3), **kw)
    assert len(r3) == len(r2) == n
    np.testing.assert_allclose(r3["time"], r2["time"], rtol=0, atol=1e-12)
    for name in ("thrust", "wind_speed", "tip_speed_ratio"):
        np.testing.assert_allclose(r3[name], r2[name], rtol=1e-9, atol=0)
    assert np.array_equal(r3["valid"], r2["valid"]) and r3["valid"][1:].all()
    # And it estimates: after 10 s the thrust is within 7 % RMS of the truth.
    skip = 800
    est, truth = r3["thrust"][skip + 1:], case["thrust"][skip:n - 1]
    assert helpers.rmse(est, truth) < 0.07 * np.mean(truth)


# ---------------------------------------------------------------------------------------
# FMU state


@pytest.mark.parametrize("method", [2, 1], ids=["akf", "kf-rls"])
def test_get_set_state_round_trip(unzipped3, case, method):
    with helpers.slave3(unzipped3) as s:
        s.initialise(integers={"thrust_estimator": method})
        s.run(case, 0, 500, OUTPUTS)
        state = s.fmu.getFMUState()
        first = s.run(case, 500, 1000, OUTPUTS)
        s.fmu.setFMUState(state)
        again = s.run(case, 500, 1000, OUTPUTS)
        s.fmu.freeFMUState(state)
    assert np.array_equal(first, again)  # bit for bit
    assert np.ptp(first[:, 0]) > 1e3


def test_serialise_round_trip_into_another_instance(unzipped3, case):
    with helpers.slave3(unzipped3) as s:
        s.initialise(integers={"thrust_estimator": 1})
        s.run(case, 0, 500, OUTPUTS)
        state = s.fmu.getFMUState()
        blob = s.fmu.serializeFMUState(state)
        s.fmu.freeFMUState(state)
        first = s.run(case, 500, 1000, OUTPUTS)
    assert blob[:4] == b"TWSE"
    with helpers.slave3(unzipped3) as s2:
        s2.initialise()
        restored = s2.fmu.deserializeFMUState(blob)
        s2.fmu.setFMUState(restored)
        s2.fmu.freeFMUState(restored)
        assert s2.fmu.getInt64([s2.vr["thrust_estimator"]]) == [1]
        again = s2.run(case, 500, 1000, OUTPUTS)
    assert np.array_equal(first, again)


def test_a_state_serialised_by_the_fmi2_fmu_restores_in_the_fmi3_fmu(unzipped, unzipped3, case):
    """Both ABIs serve one instance type, so their serialised states are the same bytes."""
    with helpers.slave(unzipped) as s2:
        s2.initialise()
        s2.run(case, 0, 400, OUTPUTS)
        state = s2.fmu.getFMUstate()
        blob = bytes(s2.fmu.serializeFMUstate(state))
        s2.fmu.freeFMUstate(state)
        first = s2.run(case, 400, 800, OUTPUTS)
    with helpers.slave3(unzipped3) as s3:
        s3.initialise()
        restored = s3.fmu.deserializeFMUState(blob)
        s3.fmu.setFMUState(restored)
        s3.fmu.freeFMUState(restored)
        again = s3.run(case, 400, 800, OUTPUTS)
    assert np.array_equal(first, again)


def test_truncated_serialised_state_is_refused(unzipped3):
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        state = s.fmu.getFMUState()
        blob = s.fmu.serializeFMUState(state)
        s.fmu.freeFMUState(state)
        helpers.expect_error(s.fmu.deserializeFMUState, blob[:-3])
        (msg,) = errors(s)
        assert msg.startswith("fmi3DeserializeFMUState:") and "truncated" in msg


# ---------------------------------------------------------------------------------------
# Terminate and reset


def test_terminate_then_reset_reruns_identically(unzipped3, case):
    with helpers.slave3(unzipped3) as s:
        s.initialise(integers={"thrust_estimator": 1}, reals={"forgetting_factor": 0.95})
        first = s.run(case, 0, 600, OUTPUTS)
        s.fmu.terminate()
        # Outputs may be read after fmi3Terminate; stepping is an illegal call.
        assert s.get("thrust") == [first[-1, 0]]
        helpers.expect_error(s.fmu.doStep, 600 * s.ts, s.ts)
        assert "fmi3DoStep: illegal call sequence: not allowed in state Terminated" in errors(s)
        s.fmu.reset()
        s.initialise()
        # Reset returns every parameter to its default.
        assert s.fmu.getInt64([s.vr["thrust_estimator"]]) == [2]
        assert s.get("forgetting_factor") == [0.97]
        s.fmu.reset()
        s.initialise(integers={"thrust_estimator": 1}, reals={"forgetting_factor": 0.95})
        again = s.run(case, 0, 600, OUTPUTS)
    assert np.array_equal(first, again)


# ---------------------------------------------------------------------------------------
# Errors: fmi3Error and a logged message


def test_event_mode_is_refused_at_instantiation(unzipped3):
    name = helpers.unique("events")
    with pytest.raises(Exception, match="Failed to instantiate"):
        helpers.Slave3(unzipped3, name=name, event_mode_used=True)
    (msg,) = helpers.messages(name, ERROR)
    assert "hasEventMode = false" in msg and "eventModeUsed" in msg


def test_an_int64_beyond_int32_is_refused_whole(unzipped3):
    """FMI 3.0's Int64 carries values FMI 2.0's Integer cannot: named in full."""
    with helpers.slave3(unzipped3) as s:
        s.enter_initialisation()
        helpers.expect_error(s.fmu.setInt64, [s.vr["thrust_estimator"]], [2**40])
        (msg,) = errors(s)
        assert msg.startswith("fmi3SetInt64:") and "= 1099511627776" in msg, msg
        assert "must be 1 (kf_rls), 2 (akf) or 3 (fused)" in msg


@pytest.mark.parametrize("kind", ["getInt32", "getFloat32"])
def test_bad_value_references_of_the_fmi3_types(unzipped3, kind):
    """Types FMI 2.0 does not have (the common ones are in test_errors.py)."""
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        helpers.expect_error(getattr(s.fmu, kind), [9999])
        (msg,) = errors(s)
        assert "9999" in msg and "value reference" in msg and msg.startswith(f"fmi3{kind[0].upper()}{kind[1:]}:")


def test_the_boolean_is_no_float64(unzipped3):
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        assert s.fmu.getBoolean([s.vr["valid"]]) == [False]
        helpers.expect_error(s.fmu.getFloat64, [s.vr["valid"]])
        assert f"no Float64 variable has value reference {s.vr['valid']}" in errors(s)[0]


def test_the_independent_time_is_read_only(unzipped3):
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        for k in range(3):
            s.fmu.doStep(k * s.ts, s.ts)
        assert s.fmu.getFloat64([s.vr["time"], s.vr["thrust"]])[0] == 3 * s.ts
        helpers.expect_error(s.fmu.setFloat64, [s.vr["time"]], [1.0])
        (msg,) = errors(s)
        assert "independent variable `time`, which cannot be set" in msg
        # Not a variable of the other types.
        helpers.expect_error(s.fmu.getInt64, [s.vr["time"]])


def test_n_values_must_match_the_value_references(unzipped3):
    from ctypes import c_double
    from fmpy.fmi3 import fmi3ValueReference
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        vr = (fmi3ValueReference * 2)(s.vr["thrust"], s.vr["wind_speed"])
        values = (c_double * 3)()
        helpers.expect_error(s.fmu.fmi3GetFloat64, s.fmu.component, vr, 2, values, 3)
        assert "nValues = 3 but nValueReferences = 2" in errors(s)[0]


def test_functions_of_capabilities_it_does_not_have(unzipped3):
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        helpers.expect_error(s.fmu.enterEventMode)
        assert "fmi3EnterEventMode: this FMU has no event mode" in errors(s)[0]
    with helpers.slave3(unzipped3) as s:
        s.initialise()
        helpers.expect_error(s.fmu.fmi3EnterContinuousTimeMode, s.fmu.component)
        assert "co-simulation only" in errors(s)[0]


def test_debug_logging_categories(unzipped3):
    with helpers.slave3(unzipped3) as s:
        s.fmu.setDebugLogging(True, ["logEvents"])
        s.initialise()
        assert any(m.startswith("initialised:") for m in s.log())
        helpers.expect_error(s.fmu.setDebugLogging, True, ["logNoSuchThing"])
        (msg,) = errors(s)
        assert msg.startswith("fmi3SetDebugLogging: unknown log category `logNoSuchThing`")
        assert "logStatusError" in msg
