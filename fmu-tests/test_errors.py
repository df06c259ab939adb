"""Error paths, for the FMI 2.0 and the FMI 3.0 FMU alike (``version``): each gives the
documented status and a log message through the logger callback, and the host (this
pytest process) keeps running: after every test a fresh instance is created and stepped."""

import copy
import math
import json
import re
from pathlib import Path

import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime

import helpers
from helpers import ERROR, WARNING


@pytest.fixture(autouse=True)
def host_survives(unzipped):
    yield
    with helpers.slave(unzipped) as s:
        s.initialise()
        s.set_inputs(0.3, 2.0, 0.02)
        assert s.step(0.0, s.ts) == s.ts


@pytest.fixture(params=[2, 3], ids=["fmi2", "fmi3"])
def version(request) -> int:
    return request.param


@pytest.fixture
def any_fmu(request, version):
    """The FMU of this FMI version."""
    return request.getfixturevalue("fmu" if version == 2 else "fmu3")


@pytest.fixture
def any_unzipped(request, version):
    """The extracted FMU of this FMI version."""
    return request.getfixturevalue("unzipped" if version == 2 else "unzipped3")


def errors(s):
    return s.log(ERROR)


def refused_at_instantiation(unzipped, version, prefix="refused") -> str:
    """Instantiate ``unzipped``, which must fail; its one error message."""
    name = helpers.unique(prefix)
    with pytest.raises(Exception, match="Failed to instantiate"):
        (helpers.Slave if version == 2 else helpers.Slave3)(unzipped, name=name)
    (msg,) = helpers.messages(name, ERROR)
    return msg


# ---------------------------------------------------------------------------------------
# Instantiation

WRONG_GUID = {2: ["fmi2Instantiate:", "GUID"],
              3: ["fmi3InstantiateCoSimulation:", "instantiationToken"]}


def test_wrong_guid_gives_null_and_a_message(any_unzipped, version):
    name = helpers.unique("guid")
    with pytest.raises(Exception, match="Failed to instantiate"):
        (helpers.Slave if version == 2 else helpers.Slave3)(
            any_unzipped, name=name, guid="{00000000-0000-0000-0000-000000000000}")
    (msg,) = helpers.messages(name, ERROR)
    assert msg.startswith(WRONG_GUID[version][0]) and WRONG_GUID[version][1] in msg, msg
    assert "{00000000-0000-0000-0000-000000000000}" in msg


# ---------------------------------------------------------------------------------------
# Calls


def test_do_step_before_initialisation_is_an_illegal_call_sequence(any_unzipped, version):
    with helpers.slave(any_unzipped, version) as s:
        helpers.expect_error(s.fmu.doStep, 0.0, s.ts)
        (msg,) = errors(s)
        assert msg.startswith(f"{s.prefix}DoStep:") and "illegal call sequence" in msg
        assert "state Instantiated" in msg
        # An error only escalates: the instance stays in the error state until a reset.
        helpers.expect_error(s.fmu.doStep, 0.0, s.ts)
        s.fmu.reset()
        s.initialise()
        s.fmu.doStep(0.0, s.ts)


@pytest.mark.parametrize(
    "t, h, words",
    [
        (1.0, 0.0125, ["currentCommunicationPoint = 1 s", "current time 0.0125 s"]),
        (0.0125, 0.0, ["h = 0 s", "must be > 0"]),
        (0.0125, -0.0125, ["h = -0.0125 s", "must be > 0"]),
        (0.0125, 0.01, ["h = 0.01 s", "Ts = 0.0125 s", "integer multiple"]),
        (0.0125, 0.03, ["h = 0.03 s", "Ts = 0.0125 s", "integer multiple"]),
    ],
)
def test_bad_do_step_arguments(any_unzipped, version, t, h, words):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        s.set_inputs(0.3, 2.0, 0.02)
        s.fmu.doStep(0.0, s.ts)
        before = s.get("thrust", "thrust_std", "wind_speed")
        helpers.expect_error(s.fmu.doStep, t, h)
        (msg,) = errors(s)
        assert msg.startswith(f"{s.prefix}DoStep:"), msg
        for w in words:
            assert w in msg, msg
        # The failed step did nothing; the outputs may still be read in the error state.
        assert s.get("thrust", "thrust_std", "wind_speed") == before
        if version == 2:
            # fmi2GetRealStatus may not be called in the error state.
            helpers.expect_error(s.fmu.getRealStatus, fmi2LastSuccessfulTime)


def test_a_multiple_of_ts_is_one_step_of_k_samples(any_unzipped, version):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        s.set_inputs(0.3, 2.0, 0.02)
        assert s.step(0.0, 4 * s.ts) == pytest.approx(4 * s.ts, abs=1e-15)
        assert errors(s) == []


@pytest.mark.parametrize("kind", ["get", "set"])
def test_bad_value_reference(any_unzipped, version, kind):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        if kind == "get":
            helpers.expect_error(s.get_real_vr, [s.vr["thrust"], 9999])
        else:
            helpers.expect_error(s.set_real_vr, [9999], [1.0])
        (msg,) = errors(s)
        assert "9999" in msg and "value reference" in msg
        assert msg.startswith(f"{s.prefix}{kind.capitalize()}"), msg


def test_a_boolean_value_reference_is_not_a_real(any_unzipped, version):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        assert s.valid() is False
        helpers.expect_error(s.set_real_vr, [s.vr["valid"]], [1.0])
        assert f"value reference {s.vr['valid']}" in errors(s)[0]


def test_setting_an_output(any_unzipped, version):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        helpers.expect_error(s.set, "thrust", 1.0)
        (msg,) = errors(s)
        assert "`thrust` is an output" in msg


@pytest.mark.parametrize(
    "kind, name, value",
    [("real", "forgetting_factor", 0.9), ("integer", "thrust_estimator", 1),
     ("string", "calibration", "calibration.json")],
)
def test_fixed_parameter_after_initialisation(any_unzipped, version, kind, name, value):
    with helpers.slave(any_unzipped, version) as s:
        s.initialise()
        helpers.expect_error(getattr(s, f"set_{kind}_vr"), [s.vr[name]], [value])
        (msg,) = errors(s)
        assert f"fixed parameter `{name}`" in msg, msg
        assert f"{s.prefix}ExitInitializationMode" in msg, msg


@pytest.mark.parametrize(
    "kind, name, value, words",
    [("real", "forgetting_factor", 1.5, ["`forgetting_factor` = 1.5", "more than 0, at most 1"]),
     ("real", "air_density", -1.0, ["`air_density` = -1", "more than 0"]),
     ("real", "thrust_process_noise", float("nan"), ["`thrust_process_noise` = NaN"]),
     ("real", "deflection_noise_std", -0.001, ["`deflection_noise_std` = -0.001", "at least 0"]),
     ("integer", "thrust_estimator", 4, ["must be 1 (kf_rls), 2 (akf) or 3 (fused)"])],
)
def test_out_of_range_values(any_unzipped, version, kind, name, value, words):
    with helpers.slave(any_unzipped, version) as s:
        s.enter_initialisation()
        helpers.expect_error(getattr(s, f"set_{kind}_vr"), [s.vr[name]], [value])
        (msg,) = errors(s)
        assert msg.startswith(f"{s.prefix}Set"), msg
        for w in words:
            assert w in msg, msg


def test_fused_without_a_fused_section(any_unzipped, version):
    """3 (fused) is refused when the calibration has no fused section, naming it."""
    with helpers.slave(any_unzipped, version) as s:
        helpers.expect_error(s.set_integer_vr, [s.vr["thrust_estimator"]], [3])
        assert "no `fused` section" in errors(s)[0]


def test_calibration_parameter_with_a_missing_absolute_path(any_unzipped, version, tmp_path):
    missing = tmp_path / "no-such-calibration.json"
    with helpers.slave(any_unzipped, version) as s:
        helpers.expect_error(s.set_string_vr, [s.vr["calibration"]], [str(missing)])
        (msg,) = errors(s)
        assert str(missing) in msg


def test_calibration_parameter_with_another_file(any_unzipped, version, calibration, tmp_path):
    """The String parameter loads another calibration: kf-rls here."""
    cal = copy.deepcopy(calibration)
    cal["thrust_estimator"]["method"] = "kf-rls"
    path = tmp_path / "other.json"
    path.write_text(json.dumps(cal))
    with helpers.slave(any_unzipped, version) as s:
        s.set_string_vr([s.vr["calibration"]], [str(path)])
        s.initialise()
        assert s.get_integer_vr([s.vr["thrust_estimator"]]) == [1]
        assert s.get_string_vr([s.vr["calibration"]]) == [str(path)]


# ---------------------------------------------------------------------------------------
# Calibration files


def _set(cal, dotted, value):
    *head, last = dotted.split(".")
    d = cal
    for k in head:
        d = d[k]
    if value is _DELETE:
        del d[last]
    else:
        d[last] = value


_DELETE = object()

MLP_BAD_LAYERS = {
    "kind": "mlp",
    "network": {
        "input_min": [0.0, 0.0], "input_max": [0.1, 0.5], "output_min": 2.0, "output_max": 14.0,
        "hidden_weights": [[1.0, 0.5], [0.3, -0.2], [0.1, 0.1]],
        "hidden_biases": [0.0, 0.1, 0.2, 0.3],
        "output_weights": [0.5, 0.5, 0.5, 0.5],
        "output_bias": 0.0,
    },
    "domain": {"pitch_rad": [0.0, 0.5], "ratio_min": [0.0, 0.0], "ratio_max": [0.1, 0.1]},
}


def _unstable(cal):
    # A rotation with |z| = 1.0001: a growing oscillation.
    cal["tower_model"]["a"] = [[0.0, 1.0001], [-1.0001, 0.0]]


def _extra_row(cal):
    cal["tower_model"]["b"] = cal["tower_model"]["b"] + [[0.0]]


def _ragged(cal):
    cal["tower_model"]["a"][1] = cal["tower_model"]["a"][1] + [0.0]


CORRUPTIONS = {
    # name: (edit of the JSON dict, or raw text; words the message must contain)
    "invalid JSON": ('{"schema_version": 1, "turbine": {', ["EOF while parsing", "line 1"]),
    "missing field": (
        lambda c: _set(c, "thrust_estimator.forgetting_factor", _DELETE),
        ["missing field `forgetting_factor`"],
    ),
    "unknown field": (
        lambda c: _set(c, "tower_model.bogus_gain", 1.0),
        ["unknown field `bogus_gain`", "expected one of", "sample_time_s"],
    ),
    "unstable A": (_unstable, ["tower_model.a", "not stable", "spectral radius 1.0001"]),
    "forgetting factor 1.5": (
        lambda c: _set(c, "thrust_estimator.forgetting_factor", 1.5),
        ["thrust_estimator.forgetting_factor", "is 1.5", "(0, 1]"],
    ),
    "negative radius": (
        lambda c: _set(c, "turbine.rotor_radius_m", -35.0),
        ["turbine.rotor_radius_m", "is -35"],
    ),
    "string for a number": (
        lambda c: _set(c, "turbine.rotor_radius_m", "NaN"),
        ['invalid type: string "NaN"', "expected f64"],
    ),
    "huge number": (
        lambda c: _set(c, "thrust_estimator.initial_thrust_n", 1e400),
        ["number out of range"],
    ),
    "mismatched matrix dims": (
        _extra_row, ["tower_model.b has the wrong size", "expected 2×1", "found 3×1"]
    ),
    "ragged matrix": (_ragged, ["matrix row 1 has 3 entries but row 0 has 2"]),
    "network layer mismatch": (
        lambda c: _set(c, "inverter", MLP_BAD_LAYERS),
        [
            "inverter section",
            "network.hidden_weights has 3 entries, expected 4",
            "one per neuron of network.hidden_biases",
        ],
    ),
    "rotor radius 1e308": (
        lambda c: _set(c, "turbine.rotor_radius_m", 1e308),
        ["turbine.rotor_radius_m", "is 1e308", "plausible range [0.5, 300] m"],
    ),
    "sample time 1e308": (
        lambda c: _set(c, "tower_model.sample_time_s", 1e308),
        ["tower_model.sample_time_s", "is 1e308", "plausible range [1e-5, 1] s"],
    ),
    "akf without thrust process noise": (
        lambda c: (_set(c, "thrust_estimator.method", "akf"),
                   _set(c, "thrust_estimator.thrust_process_noise_n2_per_s", 0.0)),
        ["thrust estimator akf", "thrust_process_noise = 0", "> 0",
         "thrust_estimator.thrust_process_noise_n2_per_s"],
    ),
    "wrong schema version": (
        lambda c: _set(c, "schema_version", 99),
        ["schema_version", "is 99"],
    ),
}


def _line_of(text, needle):
    return next(i + 1 for i, line in enumerate(text.splitlines()) if needle in line)


INSTANTIATE = {2: "fmi2Instantiate", 3: "fmi3InstantiateCoSimulation"}


@pytest.mark.parametrize("what", list(CORRUPTIONS))
def test_corrupt_calibration_fails_instantiation(any_fmu, version, calibration, tmp_path, what):
    edit, words = CORRUPTIONS[what]
    if isinstance(edit, str):
        text = edit
    else:
        cal = copy.deepcopy(calibration)
        edit(cal)
        text = json.dumps(cal, indent=2).replace("Infinity", "1e400")
    bad = helpers.repackage(any_fmu, tmp_path / "bad.fmu", text)
    # A space and a percent in the path: FMI 2.0 passes it as a URI (decoded by the FMU),
    # FMI 3.0 as a native path.
    unzipped = helpers.extract_to(bad, tmp_path / "bad dir 100%")
    msg = refused_at_instantiation(unzipped, version, "corrupt")
    print(f"\n{what}: {msg}")
    assert msg.startswith(f"{INSTANTIATE[version]}: calibration "), msg
    assert str(Path(unzipped, "resources", "calibration.json")) in msg
    for w in words:
        assert w in msg, msg
    # Type errors carry serde's position: the line of the corrupted field.
    m = re.search(r"at line (\d+) column \d+", msg)
    if what == "string for a number":
        assert int(m.group(1)) == _line_of(text, '"rotor_radius_m"')
    if what == "huge number":
        assert int(m.group(1)) == _line_of(text, '"initial_thrust_n"')


@pytest.mark.parametrize("what, field", [("string for a number", "turbine.rotor_radius_m"),
                                         ("huge number", "thrust_estimator.initial_thrust_n")])
def test_type_errors_name_the_field(any_fmu, version, calibration, tmp_path, what, field):
    edit, _ = CORRUPTIONS[what]
    cal = copy.deepcopy(calibration)
    edit(cal)
    text = json.dumps(cal, indent=2).replace("Infinity", "1e400")
    bad = helpers.repackage(any_fmu, tmp_path / "bad.fmu", text)
    msg = refused_at_instantiation(helpers.extract_to(bad, tmp_path / "bad"), version, "typeerr")
    assert f"{field}: " in msg, msg


def test_missing_calibration_fails_instantiation(any_fmu, version, tmp_path):
    bad = helpers.repackage(any_fmu, tmp_path / "nocal.fmu", None)
    unzipped = helpers.extract_to(bad, tmp_path / "nocal")
    msg = refused_at_instantiation(unzipped, version, "missing")
    assert str(Path(unzipped, "resources", "calibration.json")) in msg
    assert "No such file" in msg


# ---------------------------------------------------------------------------------------
# Resource location


def test_resources_path_with_a_space_and_a_percent(fmu, tmp_path):
    unzipped = helpers.extract_to(fmu, tmp_path / "my dir 100%")
    uri = (unzipped / "resources").as_uri()
    assert "my%20dir%20100%25" in uri  # what fmpy passes as fmuResourceLocation
    with helpers.slave(unzipped, logging_on=True) as s:
        s.initialise()
        s.set_inputs(0.3, 2.0, 0.02)
        s.fmu.doStep(0.0, s.ts)
        assert errors(s) == []
        assert any("initialised: turbine synthetic" in m for m in s.log())


# ---------------------------------------------------------------------------------------
# Non-finite estimates


def test_outputs_stay_finite_hold_and_log_once(any_unzipped, version):
    """An air density of 1e-320 kg/m3 (accepted by the setter: > 0) would overflow the
    normalised thrust T / (0.5 rho pi R^4 omega^2). The consistency monitor finds it
    outside 0.5..1.6 kg/m3 and holds the last plausible density: the outputs stay finite
    and at their held operating point, valid is false, status says out of range, and one
    warning names air_density, however many steps it lasts."""
    names = ["thrust", "thrust_std", "wind_speed", "tip_speed_ratio", "deflection_innovation",
             "normalised_thrust", "deflection_prediction", "wind_speed_std", "aerodynamic_torque"]
    with helpers.slave(any_unzipped, version, logging_on=True) as s:
        s.initialise()
        t = 0.0
        for _ in range(200):
            s.set_inputs(0.3, 2.0, 0.02)
            s.fmu.doStep(t, s.ts)
            t += s.ts
        before = s.get(*names)
        assert all(math.isfinite(v) for v in before)
        assert s.get("normalised_thrust")[0] > 0
        s.set("air_density", 1e-320)
        for _ in range(50):
            s.fmu.doStep(t, s.ts)
            t += s.ts
            out = s.get(*names)
            assert all(math.isfinite(v) for v in out), out
            assert not s.valid()
            assert int(s.get_integer_vr([s.vr["status"]])[0]) & 4, "status: out of range"
        # The held density keeps the normalised thrust where it was.
        assert s.get("normalised_thrust")[0] == pytest.approx(
            before[names.index("normalised_thrust")], rel=0.1)
        warnings = [m for m in s.log(WARNING) if "air_density" in m]
        assert len(warnings) == 1, warnings
        assert warnings[0].startswith(f"{s.prefix}DoStep:"), warnings
        assert "outside 0.5..1.6 kg/m3" in warnings[0], warnings
        assert any("initialised: turbine synthetic" in m for m in s.log())
