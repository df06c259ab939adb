"""Session fixtures: build the crate and the FMU once, and derived FMUs.

``cargo build --release`` runs first unless ``TOWERWSE_SKIP_BUILD=1``; then
``target/release/towerwse build-fmu --calibration`` packages the synthetic test
calibration (written by the ``synthetic_calibration`` example). Test
calibrations are made from Python: the packaged ``resources/calibration.json`` is loaded,
edited, and a copy of the FMU zip is written with it (``helpers.repackage``).
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

import helpers


@pytest.fixture(scope="session")
def build_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def fmu(build_dir) -> Path:
    """The FMU as ``towerwse build-fmu --calibration`` packages the synthetic test
    calibration (akf): the tower these tests model in numpy (``helpers``)."""
    if os.environ.get("TOWERWSE_SKIP_BUILD") != "1":
        subprocess.run(["cargo", "build", "--release"], cwd=helpers.ROOT, check=True)
    return build_fmu(build_dir / "TowerWSE.fmu", synthetic_calibration(build_dir))


@pytest.fixture(scope="session")
def default_fmu(build_dir) -> Path:
    """The FMU ``towerwse build-fmu`` packages with no calibration (the shipped
    WindPACT 1.5 MW default)."""
    return build_fmu(build_dir / "TowerWSE-default.fmu")


def synthetic_calibration(build_dir: Path) -> Path:
    """Write the synthetic test calibration with the ``synthetic_calibration`` example
    (``cargo test`` builds it; built here if it is missing)."""
    exe = helpers.ROOT / "target" / "release" / "examples" / "synthetic_calibration"
    if not exe.is_file():
        subprocess.run(
            ["cargo", "build", "--release", "--example", "synthetic_calibration"],
            cwd=helpers.ROOT,
            check=True,
        )
    out = build_dir / "synthetic-calibration.json"
    subprocess.run([str(exe), str(out)], cwd=helpers.ROOT, check=True)
    return out


@pytest.fixture(scope="session")
def fmu3(fmu, build_dir) -> Path:
    """The FMI 3.0 FMU of the same synthetic calibration (``build-fmu --fmi-version 3``)."""
    return build_fmu(build_dir / "TowerWSE-fmi3.fmu", build_dir / "synthetic-calibration.json", 3)


@pytest.fixture(scope="session")
def unzipped3(fmu3, build_dir) -> Path:
    """The FMI 3.0 FMU extracted once."""
    return helpers.extract_to(fmu3, build_dir / "unzipped-fmi3")


@pytest.fixture(scope="session")
def default_fmu3(build_dir) -> Path:
    """The FMI 3.0 FMU of the shipped WindPACT 1.5 MW default calibration."""
    return build_fmu(build_dir / "TowerWSE-default-fmi3.fmu", fmi_version=3)


@pytest.fixture(scope="session")
def fused_fmus(fmu, build_dir) -> tuple[Path, Path]:
    """The FMI 2.0 and FMI 3.0 FMUs of the synthetic fused calibration (the example's
    ``fused``: analytic Ct/Cp table, 3.2e6 kg m2 drivetrain, gearbox ratio 88)."""
    exe = helpers.ROOT / "target" / "release" / "examples" / "synthetic_calibration"
    cal = build_dir / "synthetic-fused-calibration.json"
    subprocess.run([str(exe), str(cal), "fused"], cwd=helpers.ROOT, check=True)
    return (build_fmu(build_dir / "TowerWSE-fused.fmu", cal, 2),
            build_fmu(build_dir / "TowerWSE-fused-fmi3.fmu", cal, 3))


@pytest.fixture(scope="session")
def calibration(fmu) -> dict:
    """The packaged calibration, as JSON (copy before editing)."""
    return helpers.read_calibration(fmu)


@pytest.fixture(scope="session")
def unzipped(fmu, build_dir) -> Path:
    """The FMU extracted once, for tests that only read it."""
    return helpers.extract_to(fmu, build_dir / "unzipped")


def build_fmu(out: Path, calibration_file: Path | None = None, fmi_version: int = 2) -> Path:
    """Run ``towerwse build-fmu`` (with ``--calibration`` if given, and
    ``--fmi-version``)."""
    exe = helpers.ROOT / "target" / "release" / "towerwse"
    cmd = [str(exe), "build-fmu", "--out", str(out), "--fmi-version", str(fmi_version)]
    if calibration_file is not None:
        cmd += ["--calibration", str(calibration_file)]
    subprocess.run(cmd, cwd=helpers.ROOT, check=True, capture_output=True)
    assert out.is_file()
    return out


@pytest.fixture(scope="session")
def kf_rls_fmu(fmu, calibration, build_dir) -> Path:
    """An FMU built by ``build-fmu --calibration`` from the packaged calibration with
    ``thrust_estimator.method = kf-rls`` (so its model description says so too)."""
    cal = dict(calibration)
    cal["thrust_estimator"] = dict(cal["thrust_estimator"], method="kf-rls")
    path = build_dir / "calibration-kf-rls.json"
    path.write_text(json.dumps(cal, indent=2))
    return build_fmu(build_dir / "TowerWSE-kf-rls.fmu", path)


@pytest.fixture(scope="session")
def case() -> dict:
    """The synthetic tower case, 120 s at 80 Hz."""
    return helpers.synthetic_case(120.0, seed=7)


# ---------------------------------------------------------------------------------------
# The plant FMU and the closed loop (``towerwse build-fmu --plant``, ``build-ssp``). The
# plant's library is target/fmu-plant/libtowerwse.so (built by scripts/test.sh, or by
# towerwse itself if it is missing).

# The closed loop's case: unseen by the default calibrations (their records use seeds
# from 5000 and IEC classes).
CLOSED_LOOP = dict(wind_speed=15.0, turbulence_intensity=0.14, seed=7, duration=300.0)


def towerwse(*args) -> None:
    exe = helpers.ROOT / "target" / "release" / "towerwse"
    subprocess.run([str(exe), *map(str, args)], cwd=helpers.ROOT, check=True, capture_output=True)


@pytest.fixture(scope="session")
def plant_fmu(build_dir, fmu) -> Path:
    """``towerwse build-fmu --plant --turbine windpact-1.5mw`` (after the ``fmu`` fixture,
    which builds the crate)."""
    out = build_dir / "TowerPlant.fmu"
    towerwse("build-fmu", "--plant", "--turbine", "windpact-1.5mw", "--out", out)
    return out


@pytest.fixture(scope="session")
def plant_unzipped(plant_fmu, build_dir) -> Path:
    return helpers.extract_to(plant_fmu, build_dir / "plant-unzipped")


@pytest.fixture(scope="session")
def plant_fmu3(build_dir, fmu) -> Path:
    """``towerwse build-fmu --plant --fmi-version 3 --turbine windpact-1.5mw``."""
    out = build_dir / "TowerPlant-fmi3.fmu"
    towerwse("build-fmu", "--plant", "--fmi-version", "3", "--turbine", "windpact-1.5mw",
             "--out", out)
    return out


@pytest.fixture(scope="session")
def plant_unzipped3(plant_fmu3, build_dir) -> Path:
    return helpers.extract_to(plant_fmu3, build_dir / "plant-unzipped-fmi3")


def closed_loop_ssp(build_dir: Path, turbine: str) -> Path:
    out = build_dir / f"closed-loop-{turbine}.ssp"
    args = ["build-ssp", "--turbine", turbine, "--out", out]
    for k, v in CLOSED_LOOP.items():
        args += ["--" + k.replace("_", "-"), v]
    towerwse(*args)
    return out


@pytest.fixture(scope="session")
def windpact_ssp(build_dir, fmu) -> Path:
    """``towerwse build-ssp --turbine windpact-1.5mw`` with the ``CLOSED_LOOP`` case."""
    return closed_loop_ssp(build_dir, "windpact-1.5mw")
