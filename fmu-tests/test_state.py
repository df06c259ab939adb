"""FMU state: get/set and serialise/deserialise reproduce the outputs bit for bit,
fmi2Reset gives a fresh run, and instances do not share state."""

import numpy as np
import pytest

import helpers

OUTPUTS = ("thrust", "thrust_std", "wind_speed", "tip_speed_ratio", "deflection_innovation",
           "normalised_thrust", "deflection_prediction")


@pytest.fixture(params=[2, 1], ids=["akf", "kf-rls"])
def method(request):
    return request.param


def test_get_set_state_round_trip(unzipped, case, method):
    with helpers.slave(unzipped) as s:
        s.initialise(integers={"thrust_estimator": method})
        s.run(case, 0, 500, OUTPUTS)
        state = s.fmu.getFMUstate()
        first = s.run(case, 500, 1000, OUTPUTS)
        s.fmu.setFMUstate(state)
        again = s.run(case, 500, 1000, OUTPUTS)
        s.fmu.freeFMUstate(state)
    assert np.array_equal(first, again)  # bit for bit
    assert np.ptp(first[:, 0]) > 1e3  # and the outputs did move


def test_serialise_round_trip(unzipped, case, method):
    with helpers.slave(unzipped) as s:
        s.initialise(integers={"thrust_estimator": method})
        s.run(case, 0, 500, OUTPUTS)
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        s.fmu.freeFMUstate(state)
        first = s.run(case, 500, 1000, OUTPUTS)
    assert bytes(blob[:4]) == b"TWSE"
    # Restore into a different, fresh instance.
    with helpers.slave(unzipped) as s2:
        s2.initialise()
        restored = s2.fmu.deSerializeFMUstate(blob)
        s2.fmu.setFMUstate(restored)
        assert s2.fmu.getInteger([s2.vr["thrust_estimator"]]) == [method]
        again = s2.run(case, 500, 1000, OUTPUTS)
        s2.fmu.freeFMUstate(restored)
    assert np.array_equal(first, again)


def test_truncated_serialised_state_is_refused(unzipped):
    with helpers.slave(unzipped) as s:
        s.initialise()
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        s.fmu.freeFMUstate(state)
        helpers.expect_error(s.fmu.deSerializeFMUstate, blob[:-3])
        assert "truncated" in s.log(helpers.ERROR)[0]


def test_reset_reruns_identically(unzipped, case, method):
    with helpers.slave(unzipped) as s:
        s.initialise(integers={"thrust_estimator": method})
        first = s.run(case, 0, 800, OUTPUTS)
        s.fmu.reset()
        # Reset returns every parameter to its default: select the method again.
        s.initialise(integers={"thrust_estimator": method})
        again = s.run(case, 0, 800, OUTPUTS)
    assert np.array_equal(first, again)


def test_reset_restores_default_parameters(unzipped):
    with helpers.slave(unzipped) as s:
        s.initialise(integers={"thrust_estimator": 1}, reals={"forgetting_factor": 0.9})
        s.fmu.reset()
        s.initialise()
        assert s.fmu.getInteger([s.vr["thrust_estimator"]]) == [2]
        assert s.get("forgetting_factor") == [0.97]


def test_two_instances_do_not_share_state(unzipped, case):
    single = {}
    for sign in (1, -1):
        with helpers.slave(unzipped) as s:
            s.initialise()
            single[sign] = _run_scaled(s, case, sign)
    a = helpers.Slave(unzipped)
    b = helpers.Slave(unzipped)
    try:
        a.initialise()
        b.initialise()
        out_a, out_b = [], []
        for k in range(600):  # interleaved steps
            for s, sign, out in ((a, 1, out_a), (b, -1, out_b)):
                s.set_inputs(_defl(case, k, sign), case["rotor_speed"][k], case["pitch"][k])
                s.fmu.doStep(k * s.ts, s.ts)
                out.append(s.get(*OUTPUTS))
    finally:
        a.free()
        b.free()
    assert np.array_equal(np.array(out_a), single[1])
    assert np.array_equal(np.array(out_b), single[-1])
    assert not np.array_equal(single[1], single[-1])


def _defl(case, k, sign):
    """The deflection, or its mirror about its mean: a different input per instance."""
    d = case["deflection"]
    return d[k] if sign > 0 else 2 * d[:600].mean() - d[k]


def _run_scaled(s, case, sign):
    rows = []
    for k in range(600):
        s.set_inputs(_defl(case, k, sign), case["rotor_speed"][k], case["pitch"][k])
        s.fmu.doStep(k * s.ts, s.ts)
        rows.append(s.get(*OUTPUTS))
    return np.array(rows)


def _run_with_dropout(s, case, start, stop, dropout):
    """Like ``Slave.run``, with the deflection NaN on samples ``dropout`` (a range);
    rows of OUTPUTS plus `status` and `valid`."""
    vrs = [s.vr[n] for n in OUTPUTS]
    out = np.empty((stop - start, len(vrs) + 2))
    for k in range(start, stop):
        d = np.nan if k in dropout else case["deflection"][k]
        s.set_inputs(d, case["rotor_speed"][k], case["pitch"][k])
        s.fmu.doStep(k * s.ts, s.ts)
        out[k - start, :-2] = s.get_real_vr(vrs)
        out[k - start, -2] = s.get_integer_vr([s.vr["status"]])[0]
        out[k - start, -1] = s.valid()
    return out


def test_state_saved_during_a_dropout_restores_the_same_run(unzipped, case):
    dropout = range(450, 560)  # NaN deflection across the save point (sample 500)
    with helpers.slave(unzipped) as s:
        s.initialise()
        _run_with_dropout(s, case, 0, 500, dropout)
        state = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(state)
        first = _run_with_dropout(s, case, 500, 900, dropout)
        s.fmu.setFMUstate(state)
        again = _run_with_dropout(s, case, 500, 900, dropout)
        s.fmu.freeFMUstate(state)
    with helpers.slave(unzipped) as s2:
        s2.initialise()
        restored = s2.fmu.deSerializeFMUstate(blob)
        s2.fmu.setFMUstate(restored)
        serialised = _run_with_dropout(s2, case, 500, 900, dropout)
        s2.fmu.freeFMUstate(restored)
    assert np.array_equal(first, again) and np.array_equal(first, serialised)
    status = first[:, -2].astype(int)
    assert (status[:60] & 64 != 0).all()  # the dropout was active after the restore
    assert (status[100:] & 64 == 0).all() and first[-1, -1] == 1  # and is over
