"""The closed loop as an SSP (``towerwse build-ssp``): libcosim loads the file as it
stands and runs it for 300 s; after 60 s the estimator's ``wind_speed`` tracks the plant's
``rotor_effective_wind_speed``. fmpy runs the same two FMUs coupled in a script (the same
fixed-step Jacobi scheme: both step from t, then the plant's outputs at t + h go to the
estimator) and agrees with libcosim."""

import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

import helpers
from conftest import CLOSED_LOOP

libcosimpy = pytest.importorskip("libcosimpy")
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

log_output_level(CosimLogLevel.ERROR)

H = 0.0125
STEP_NS = 12_500_000
N = int(round(CLOSED_LOOP["duration"] / H))
SETTLE = int(round(60.0 / H))
CONNECTED = ("tower_top_deflection", "tower_top_acceleration", "tower_base_moment", "rotor_speed",
             "blade_pitch", "generator_torque", "air_density")


def libcosim_run(ssp: Path):
    """(estimator wind_speed, plant rotor_effective_wind_speed, plant mean_wind_speed) per
    step, from the SSP as it stands (libcosimpy 0.0.6 needs the step size given)."""
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=STEP_NS)
    idx = {i.name.decode(): i.index for i in ex.slave_infos()}
    assert set(idx) == {"plant", "estimator"}
    ref = {(n, v.name.decode()): v.reference for n in idx for v in ex.slave_variables(idx[n])}
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(observer=obs)
    wind_vr = [ref[("estimator", "wind_speed")]]
    truth_vr = [ref[("plant", "rotor_effective_wind_speed")], ref[("plant", "mean_wind_speed")]]
    out = np.empty((N, 3))
    for k in range(N):
        assert ex.step()
        out[k, 0] = obs.last_real_values(idx["estimator"], wind_vr)[0]
        out[k, 1:] = obs.last_real_values(idx["plant"], truth_vr)
    return out


def metrics(estimate, truth):
    e, t = estimate[SETTLE:], truth[SETTLE:]
    return float(np.sqrt(np.mean((e - t) ** 2))), float(np.corrcoef(e, t)[0, 1])


@pytest.fixture(scope="module")
def windpact_run(windpact_ssp):
    return libcosim_run(windpact_ssp)


def test_the_ssp_holds_both_fmus_and_the_connections(windpact_ssp):
    with zipfile.ZipFile(windpact_ssp) as z:
        names = set(z.namelist())
        ssd = z.read("SystemStructure.ssd").decode()
    assert names == {"SystemStructure.ssd", "resources/TowerPlant.fmu", "resources/TowerWSE.fmu"}
    for c in CONNECTED:
        assert (f'startElement="plant" startConnector="{c}" endElement="estimator" '
                f'endConnector="{c}"') in ssd


def test_libcosim_closed_loop_tracks_the_wind(windpact_run):
    wind, truth, mean = windpact_run.T
    # The SSD's parameter binding reached the plant.
    assert np.all(mean == CLOSED_LOOP["wind_speed"])
    rmse, corr = metrics(wind, truth)
    print(f"windpact-1.5mw closed loop (libcosim): RMSE {rmse:.3f} m/s, corr {corr:.3f}")
    assert rmse <= 0.5 and corr >= 0.95


def fmpy_run(ssp: Path, tmp: Path):
    """The same two FMUs, extracted from the SSP, coupled by this script."""
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp)
    plant_dir = helpers.extract_to(tmp / "resources" / "TowerPlant.fmu", tmp / "plant")
    est_dir = helpers.extract_to(tmp / "resources" / "TowerWSE.fmu", tmp / "estimator")
    with helpers.slave(plant_dir) as p, helpers.slave(est_dir) as e:
        for s in (p, e):
            s.fmu.setupExperiment(startTime=0.0, stopTime=CLOSED_LOOP["duration"])
            s.fmu.enterInitializationMode()
        p.fmu.setReal([p.vr[k] for k in ("mean_wind_speed", "turbulence_intensity", "shear_exponent",
                                        "wind_duration")],
                      [CLOSED_LOOP["wind_speed"], CLOSED_LOOP["turbulence_intensity"], 0.2,
                       CLOSED_LOOP["duration"]])
        p.fmu.setInteger([p.vr["seed"]], [CLOSED_LOOP["seed"]])
        src = [p.vr[c] for c in CONNECTED]
        dst = [e.vr[c] for c in CONNECTED]
        e.fmu.setReal(dst, p.fmu.getReal(src))
        for s in (p, e):
            s.fmu.exitInitializationMode()
        e.fmu.setReal(dst, p.fmu.getReal(src))
        out = np.empty((N, 2))
        for k in range(N):
            p.fmu.doStep(k * H, H)
            e.fmu.doStep(k * H, H)
            e.fmu.setReal(dst, p.fmu.getReal(src))
            out[k] = [e.get("wind_speed")[0], p.get("rotor_effective_wind_speed")[0]]
    return out


def test_fmpy_coupling_agrees_with_libcosim(windpact_ssp, windpact_run, tmp_path):
    ours = fmpy_run(windpact_ssp, tmp_path)
    # The plant is the same run (no inputs), the estimate the same to rounding.
    np.testing.assert_array_equal(ours[:, 1], windpact_run[:, 1])
    diff = np.abs(ours[:, 0] - windpact_run[:, 0])
    print(f"fmpy vs libcosim: max |wind_speed difference| {diff.max():.3g} m/s")
    assert diff.max() <= 1e-9 * np.abs(windpact_run[:, 0]).max()
    rmse_a, corr_a = metrics(*windpact_run[:, :2].T)
    rmse_b, corr_b = metrics(*ours.T)
    assert abs(rmse_a - rmse_b) < 1e-9 and abs(corr_a - corr_b) < 1e-9
