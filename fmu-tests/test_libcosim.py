"""A second master: the Open Simulation Platform's libcosim (through libcosimpy) loads
the FMU, steps it with an integer-nanosecond step size, sets its inputs by value
reference (initial values, then an override manipulator) and reads its outputs with a
time-series observer. The outputs agree with fmpy's run of the same inputs."""

import numpy as np
import pytest
from fmpy import read_model_description

import helpers

libcosimpy = pytest.importorskip("libcosimpy")
from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

log_output_level(CosimLogLevel.WARNING)

N1, N2 = 400, 400  # steps before and after the input change
STEP_NS = 12_500_000  # Ts = 0.0125 s
# Inputs: deflection [m], rotor speed [rad/s], pitch [rad]; the deflection jumps by 5 cm.
INPUTS_1 = (0.30, 2.0, 0.02)
DEFLECTION_2 = 0.35
OUTPUTS = ("thrust", "thrust_std", "wind_speed", "tip_speed_ratio")


def fmpy_run(unzipped):
    with helpers.slave(unzipped) as s:
        assert s.ts * 1e9 == STEP_NS
        s.initialise()
        rows = []
        for k in range(N1 + N2):
            d = INPUTS_1[0] if k < N1 else DEFLECTION_2
            s.set_inputs(d, INPUTS_1[1], INPUTS_1[2])
            s.fmu.doStep(k * s.ts, s.ts)
            rows.append(s.get(*OUTPUTS))
    return np.array(rows)


def test_libcosim_agrees_with_fmpy(fmu, unzipped):
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}

    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    local = CosimLocalSlave(fmu_path=str(fmu), instance_name="tower")
    idx = execution.add_local_slave(local_slave=local)
    assert idx >= 0
    names = {v.name.decode(): v.reference for v in execution.slave_variables(idx)}
    # libcosim ignores FMI 2.0 Enumeration variables (it logs "Enumeration variable type
    # not supported"): it sees every variable but `thrust_estimator`.
    assert names == {k: v for k, v in vr.items() if k != "thrust_estimator"}

    for name, value in zip(("tower_top_deflection", "rotor_speed", "blade_pitch"), INPUTS_1):
        assert execution.real_initial_value(idx, vr[name], value)
    manipulator = CosimManipulator.create_override()
    assert execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_time_series()
    assert execution.add_observer(observer=observer)
    for name in OUTPUTS:
        assert observer.start_time_series(idx, vr[name], CosimVariableType.REAL)
    last = CosimObserver.create_last_value()
    assert execution.add_observer(observer=last)

    assert execution.step(step_count=N1)
    assert manipulator.slave_real_values(idx, [vr["tower_top_deflection"]], [DEFLECTION_2])
    assert execution.step(step_count=N2)
    status = execution.status()
    assert status.current_time == (N1 + N2) * STEP_NS

    cosim = {}
    for name in OUTPUTS:
        times, steps, values = observer.time_series_real_samples(
            idx, vr[name], from_step=1, sample_count=N1 + N2)
        assert list(steps) == list(range(1, N1 + N2 + 1))
        assert times[0] == STEP_NS and times[-1] == (N1 + N2) * STEP_NS
        cosim[name] = np.array(values)
    cosim = np.column_stack([cosim[n] for n in OUTPUTS])
    ref = fmpy_run(unzipped)
    print(f"\nlibcosim vs fmpy over {N1 + N2} steps: max |thrust difference| "
          f"{np.max(np.abs(cosim[:, 0] - ref[:, 0])):.3g} N; thrust before/after the "
          f"deflection step {ref[N1 - 1, 0] / 1e3:.1f} / {ref[-1, 0] / 1e3:.1f} kN")
    np.testing.assert_array_equal(cosim, ref)
    # A held deflection is a static thrust: deflection / compliance, 1 / (m wn^2).
    compliance = 1.0 / (helpers.TOWER["modal_mass_kg"] * (2 * np.pi * helpers.TOWER["frequency_hz"]) ** 2)
    assert ref[N1 - 1, 0] == pytest.approx(INPUTS_1[0] / compliance, rel=0.01)
    assert ref[-1, 0] == pytest.approx(DEFLECTION_2 / compliance, rel=0.01)
    assert last.last_real_values(idx, [vr["thrust"]]) == [ref[-1, 0]]
    assert last.last_real_values(idx, [vr["sample_time"], vr["rotor_radius"]]) == [0.0125, 35.0]
    execution.stop()
