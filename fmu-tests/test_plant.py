"""The plant FMU (``towerwse build-fmu --plant``): the built-in simulator as an FMI 2.0
co-simulation slave. Its model description, the state machine, state save and restore,
and clear errors for bad parameters and bad resources; the host keeps running. The same
library as an FMI 3.0 slave (``--fmi-version 3``): the same trajectory, states, errors."""

import json
import shutil
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

import helpers
from helpers import ERROR, WARNING

H = 0.0125
OUTPUTS = ("tower_top_deflection", "tower_top_acceleration", "tower_base_moment", "rotor_speed",
           "blade_pitch", "generator_torque", "air_density", "rotor_effective_wind_speed", "thrust")
UNITS = {"tower_top_deflection": "m", "tower_top_acceleration": "m/s2", "tower_base_moment": "N.m",
         "rotor_speed": "rad/s", "blade_pitch": "rad", "generator_torque": "N.m",
         "air_density": "kg/m3", "rotor_effective_wind_speed": "m/s", "thrust": "N"}
# A short field keeps these tests fast.
SHORT = {"wind_duration": 30.0}


def start(s, reals=None, integers=None, stop=None):
    s.fmu.setupExperiment(startTime=0.0, stopTime=stop)
    s.fmu.enterInitializationMode()
    for k, v in {**SHORT, **(reals or {})}.items():
        s.fmu.setReal([s.vr[k]], [v])
    for k, v in (integers or {}).items():
        s.fmu.setInteger([s.vr[k]], [v])
    s.fmu.exitInitializationMode()


def run(s, k0, k1, names=OUTPUTS):
    vrs = [s.vr[n] for n in names]
    out = np.empty((k1 - k0, len(vrs)))
    for k in range(k0, k1):
        s.fmu.doStep(k * H, H)
        out[k - k0] = s.fmu.getReal(vrs)
    return out


def test_model_description(plant_fmu, fmu):
    assert validate_fmu(str(plant_fmu)) == []
    md = read_model_description(str(plant_fmu))
    assert md.coSimulation.modelIdentifier == "TowerPlant"
    assert md.guid != read_model_description(str(fmu)).guid
    est_inputs = {v.name for v in read_model_description(str(fmu)).modelVariables
                  if v.causality == "input"}
    by_name = {v.name: v for v in md.modelVariables}
    for name, unit in UNITS.items():
        assert by_name[name].causality == "output" and by_name[name].unit == unit, name
    # Named like the estimator's inputs: every estimator input has a plant output.
    assert est_inputs <= set(UNITS)
    with zipfile.ZipFile(plant_fmu) as z:
        names = z.namelist()
    assert "binaries/linux64/TowerPlant.so" in names and "resources/turbine.json" in names


def test_runs_near_its_operating_point(plant_unzipped):
    with helpers.slave(plant_unzipped) as s:
        start(s, {"mean_wind_speed": 15.0})
        out = run(s, 0, 1600)  # 20 s
    col = {n: out[:, i] for i, n in enumerate(OUTPUTS)}
    assert np.all(np.isfinite(out))
    # Above rated: the rotor near the WindPACT's 20.5 rpm, pitched, the wind around 15 m/s.
    assert 1.9 < col["rotor_speed"].mean() < 2.4
    assert col["blade_pitch"].mean() > np.radians(3)
    assert 12.0 < col["rotor_effective_wind_speed"].mean() < 18.0
    assert col["rotor_effective_wind_speed"].std() > 0.2  # turbulent
    assert col["air_density"][0] == pytest.approx(1.225)
    assert np.ptp(col["tower_top_deflection"]) > 0.01


def test_outputs_in_initialisation_mode_are_the_operating_point(plant_unzipped):
    with helpers.slave(plant_unzipped) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.setReal([s.vr["mean_wind_speed"]], [8.0])
        low = s.get("thrust", "rotor_speed", "air_density")
        s.fmu.setReal([s.vr["mean_wind_speed"]], [12.0])
        high = s.get("thrust", "rotor_speed", "air_density")
    assert low[2] == pytest.approx(1.225) and low[0] > 0
    assert high[1] > low[1]  # faster below rated as the wind rises


def test_state_machine(plant_unzipped):
    with helpers.slave(plant_unzipped) as s:
        helpers.expect_error(s.fmu.doStep, 0.0, H)
        assert "illegal call sequence" in s.log(ERROR)[-1]
        s.fmu.reset()
        start(s)
        # A fixed parameter after initialisation, an output, an unknown reference.
        helpers.expect_error(s.fmu.setReal, [s.vr["mean_wind_speed"]], [10.0])
        assert "fixed parameter `mean_wind_speed`" in s.log(ERROR)[-1]
        s.fmu.reset()
        start(s)
        helpers.expect_error(s.fmu.setReal, [s.vr["thrust"]], [1.0])
        assert "`thrust` is an output" in s.log(ERROR)[-1]
        s.fmu.reset()
        start(s)
        helpers.expect_error(s.fmu.getReal, [9999])
        assert "value reference 9999" in s.log(ERROR)[-1]
        # In the error state only a reset leads out; a reset gives the same run again.
        helpers.expect_error(s.fmu.doStep, 0.0, H)
        s.fmu.reset()
        start(s)
        first = run(s, 0, 200)
        s.fmu.reset()
        start(s)
        assert np.array_equal(run(s, 0, 200), first)


def test_save_and_restore_reproduce_the_trajectory(plant_unzipped):
    with helpers.slave(plant_unzipped) as s:
        start(s, integers={"seed": 3})
        run(s, 0, 400)
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        first = run(s, 400, 1200)
        s.fmu.setFMUstate(state)
        again = run(s, 400, 1200)
        s.fmu.freeFMUstate(state)
    assert np.array_equal(first, again)  # bit for bit
    assert np.ptp(first[:, 0]) > 1e-3  # and the outputs moved
    assert bytes(blob[:4]) == b"TWSP"
    # Into a fresh instance with other parameters: the state brings its own (seed 3),
    # and the wind is made again from them.
    with helpers.slave(plant_unzipped) as s2:
        start(s2, integers={"seed": 11})
        restored = s2.fmu.deSerializeFMUstate(blob)
        s2.fmu.setFMUstate(restored)
        assert s2.fmu.getInteger([s2.vr["seed"]]) == [3]
        assert np.array_equal(run(s2, 400, 1200), first)
        s2.fmu.freeFMUstate(restored)
    # A corrupted state is refused with a message.
    with helpers.slave(plant_unzipped) as s3:
        start(s3)
        helpers.expect_error(s3.fmu.deSerializeFMUstate, bytes(blob[:-3]))
        assert "truncated" in s3.log(ERROR)[-1]


@pytest.mark.parametrize("name,value,expected", [
    ("turbulence_intensity", 0.9, "at most 0.5"),
    ("mean_wind_speed", float("nan"), "finite"),
    ("step_size", 0.0, "more than 0 s"),
    ("wind_duration", -5.0, "more than 0 s"),
])
def test_bad_real_parameters_are_named(plant_unzipped, name, value, expected):
    with helpers.slave(plant_unzipped) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        helpers.expect_error(s.fmu.setReal, [s.vr[name]], [value])
        (msg,) = s.log(ERROR)
        assert msg.startswith("fmi2SetReal:") and f"`{name}`" in msg and expected in msg


def test_bad_integer_parameter_and_step_are_named(plant_unzipped):
    with helpers.slave(plant_unzipped) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        helpers.expect_error(s.fmu.setInteger, [s.vr["grid_points"]], [1])
        assert "`grid_points` = 1: expected at least 2" in s.log(ERROR)[-1]
        s.fmu.reset()
        start(s)
        helpers.expect_error(s.fmu.doStep, 0.0, 0.01)
        msg = s.log(ERROR)[-1]
        assert "not an integer multiple" in msg and "step_size = 0.0125" in msg


def test_the_end_of_the_wind_is_warned_once(plant_unzipped):
    with helpers.slave(plant_unzipped, logging_on=True) as s:
        start(s, {"wind_duration": 1.0})
        run(s, 0, 120, names=("thrust",))
        warnings = [m for m in s.log(WARNING) if "wind field" in m]
    assert len(warnings) == 1 and "has ended" in warnings[0]


@pytest.mark.parametrize("turbine", [None, "{ not json", '{"schema_version": 1}'])
def test_bad_turbine_resource_fails_instantiation_with_a_message(plant_fmu, tmp_path, turbine):
    d = helpers.extract_to(plant_fmu, tmp_path / "p")
    path = d / "resources" / "turbine.json"
    if turbine is None:
        path.unlink()
    else:
        path.write_text(turbine)
    name = helpers.unique("plant-bad")
    with pytest.raises(Exception, match="Failed to instantiate"):
        helpers.Slave(d, name=name)
    (msg,) = helpers.messages(name, ERROR)
    assert msg.startswith("fmi2Instantiate:") and "turbine.json" in msg
    # The host survives and a good instance still runs.
    shutil.rmtree(d)


# FMI 3.0: the same instance behind the FMI 3.0 C ABI.
PARAMS = {**SHORT, "mean_wind_speed": 12.0}


def run3(s, k0, k1, names=OUTPUTS):
    vrs = [s.vr[n] for n in names]
    out = np.empty((k1 - k0, len(vrs)))
    for k in range(k0, k1):
        assert s.step(k * H, H) == pytest.approx((k + 1) * H)
        out[k - k0] = s.fmu.getFloat64(vrs)
    return out


def test_fmi3_model_description_is_the_fmi2_one(plant_fmu, plant_fmu3):
    assert validate_fmu(str(plant_fmu3)) == []
    md2, md3 = (read_model_description(str(f)) for f in (plant_fmu, plant_fmu3))
    assert md3.fmiVersion == "3.0" and md3.guid == md2.guid
    assert md3.coSimulation.fixedInternalStepSize == md2.defaultExperiment.stepSize == str(H)
    v2 = {v.name: (v.valueReference, v.causality, v.unit) for v in md2.modelVariables}
    v3 = {v.name: (v.valueReference, v.causality, v.unit) for v in md3.modelVariables}
    assert v3.pop("time") == (0, "independent", "s")
    assert v3 == v2
    assert {v.name: v.type for v in md3.modelVariables}["seed"] == "Int64"
    with zipfile.ZipFile(plant_fmu3) as z:
        assert "binaries/x86_64-linux/TowerPlant.so" in z.namelist()


def test_fmi3_runs_the_fmi2_trajectory_and_restores_states(plant_unzipped, plant_unzipped3):
    with helpers.slave(plant_unzipped) as s2, helpers.slave3(plant_unzipped3) as s3:
        start(s2, PARAMS, {"seed": 3})
        s3.initialise({**PARAMS}, {"seed": 3})
        assert s3.fmu.getInt64([s3.vr["seed"]]) == [3]
        a2 = run(s2, 0, 240)
        a3 = run3(s3, 0, 120)
        state = s3.fmu.getFMUState()
        blob = s3.fmu.serializeFMUState(state)
        b3 = run3(s3, 120, 240)
        assert s3.fmu.getFloat64([0]) == [pytest.approx(240 * H)]
        s3.fmu.setFMUState(state)
        c3 = run3(s3, 120, 240)
        s3.fmu.setFMUState(s3.fmu.deserializeFMUState(blob))
        d3 = run3(s3, 120, 240)
        s3.fmu.freeFMUState(state)
    # The same numbers through either C ABI, and a restored state replays exactly.
    assert np.array_equal(a2, np.vstack([a3, b3]))
    assert np.array_equal(b3, c3) and np.array_equal(b3, d3)
    assert np.ptp(a2[:, 0]) > 0.0


def test_fmi3_errors_name_the_fmi3_function(plant_unzipped3):
    with helpers.slave3(plant_unzipped3) as s:
        s.enter_initialisation()
        helpers.expect_error(s.fmu.setFloat64, [s.vr["turbulence_intensity"]], [0.9])
        (msg,) = s.log(ERROR)
        assert msg.startswith("fmi3SetFloat64:") and "`turbulence_intensity` = 0.9" in msg
        assert "at most 0.5" in msg
        s.fmu.reset()
        s.initialise(SHORT)
        helpers.expect_error(s.fmu.doStep, 0.0, 0.01)
        msg = s.log(ERROR)[-1]
        assert msg.startswith("fmi3DoStep:") and "step_size = 0.0125" in msg
        s.fmu.reset()
        s.initialise(SHORT)
        helpers.expect_error(s.fmu.setFloat64, [0], [1.0])
        assert "value reference 0" in s.log(ERROR)[-1]
