"""Shared helpers for the FMU tests: repackaging, a capturing logger, a slave wrapper,
the synthetic tower case, and the accuracy metrics.

The synthetic case mirrors ``towerwse::synthetic::case`` (Rust): a single lightly damped
fore-aft mode (0.4 Hz, 2 % damping, 100 t modal mass) discretised exactly (zero-order
hold) at Ts = 0.0125 s, driven by the thrust of the analytic rotor
``Ct(lambda, beta) = 0.9 (1 - exp(-0.35 lambda)) exp(-beta / 0.25)`` (R = 35 m,
rho = 1.225 kg/m^3) in a wind of mean 11 m/s with slow turbulence and a 1-cos gust, plus a
3P ripple; 3 mm white noise on the measured deflection. Random numbers come from numpy,
so the numbers differ slightly from the Rust case with the same seed.
"""

from __future__ import annotations

import contextlib
import json
import math
import shutil
import zipfile
from ctypes import byref
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2LastSuccessfulTime,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
)
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy
from fmpy.fmi3 import FMU3Slave

ROOT = Path(__file__).resolve().parent.parent
CALIBRATION_ENTRY = "resources/calibration.json"

# FMI status codes.
OK, WARNING, DISCARD, ERROR, FATAL = range(5)

# ---------------------------------------------------------------------------------------
# Packaging


def read_calibration(fmu: Path) -> dict:
    """The calibration packaged in an FMU, as JSON."""
    with zipfile.ZipFile(fmu) as z:
        return json.loads(z.read(CALIBRATION_ENTRY))


def repackage(src: Path, dst: Path, calibration: dict | str | None) -> Path:
    """Copy the FMU ``src`` to ``dst`` with ``resources/calibration.json`` replaced by
    ``calibration`` (a dict is dumped as JSON, a str written verbatim, None removes it)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if item.filename == CALIBRATION_ENTRY:
                continue
            # Stored, not recompressed: the library is large and this runs per test.
            zout.writestr(item.filename, zin.read(item.filename), zipfile.ZIP_STORED)
        if calibration is not None:
            text = calibration if isinstance(calibration, str) else json.dumps(calibration, indent=2)
            zout.writestr(CALIBRATION_ENTRY, text)
    return dst


# ---------------------------------------------------------------------------------------
# Logging: fmpy's native proxy formats the variadic message and calls ONE Python logger
# (it keeps it in a global), so every instance logs here, keyed by instance name.

LOG: list[tuple[str, int, str, str]] = []


def _logger(env, instance_name, status, category, message):
    LOG.append(
        (
            (instance_name or b"").decode("utf-8", "replace"),
            status,
            (category or b"").decode("utf-8", "replace"),
            (message or b"").decode("utf-8", "replace"),
        )
    )


CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = fmi2CallbackLoggerTYPE(_logger)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(byref(CALLBACKS))


def messages(instance: str, min_status: int = OK) -> list[str]:
    """Messages logged by ``instance`` with at least ``min_status``."""
    return [m for (i, s, _c, m) in LOG if i == instance and s >= min_status]


_counter = 0


def unique(prefix: str) -> str:
    """A fresh instance name, so log messages can be told apart."""
    global _counter
    _counter += 1
    return f"{prefix}-{_counter}"


# ---------------------------------------------------------------------------------------
# Slaves


class _Slave:
    """What the FMI 2.0 and FMI 3.0 slaves share: variables by name, inputs, outputs,
    stepping, the log. ``vr`` maps variable names to value references (from the model
    description); ``prefix`` is the FMI functions' prefix (``fmi2``, ``fmi3``) that
    messages start with. Subclasses supply the typed calls (``*_vr``)."""

    prefix = ""

    def _open(self, unzipped: Path, slave_class, name: str, guid: str | None):
        self.md = read_model_description(str(unzipped))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.name = name
        self.fmu = slave_class(
            guid=guid or self.md.guid,
            unzipDirectory=str(unzipped),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.ts = float(self.md.defaultExperiment.stepSize)

    def _instantiate(self, **kw):
        try:
            self.fmu.instantiate(**kw)
        except Exception:
            self.fmu.freeLibrary()
            raise

    def log(self, min_status: int = OK) -> list[str]:
        return messages(self.name, min_status)

    def initialise(self, reals: dict | None = None, integers: dict | None = None):
        self.enter_initialisation()
        for k, v in (reals or {}).items():
            self.set_real_vr([self.vr[k]], [v])
        for k, v in (integers or {}).items():
            self.set_integer_vr([self.vr[k]], [v])
        self.fmu.exitInitializationMode()

    def set_inputs(self, deflection, rotor_speed, pitch):
        self.set_real_vr(
            [self.vr["tower_top_deflection"], self.vr["rotor_speed"], self.vr["blade_pitch"]],
            [deflection, rotor_speed, pitch],
        )

    def set(self, name: str, value: float):
        """Set the real variable ``name``."""
        self.set_real_vr([self.vr[name]], [value])

    def get(self, *names) -> list[float]:
        return self.get_real_vr([self.vr[n] for n in names])

    def valid(self) -> bool:
        return bool(self.get_boolean_vr([self.vr["valid"]])[0])

    def run(self, case: dict, start: int, stop: int, outputs=("thrust", "wind_speed")):
        """Step over samples ``start..stop`` of ``case``; one row of ``outputs`` per step."""
        vrs = [self.vr[n] for n in outputs]
        out = np.empty((stop - start, len(vrs)))
        for k in range(start, stop):
            self.set_inputs(case["deflection"][k], case["rotor_speed"][k], case["pitch"][k])
            self.fmu.doStep(k * self.ts, self.ts)
            out[k - start] = self.get_real_vr(vrs)
        return out

    def free(self):
        with contextlib.suppress(Exception):
            self.fmu.terminate()
        self.fmu.freeInstance()


class Slave(_Slave):
    """An instantiated FMU2Slave on an extracted FMU, logging into ``LOG``."""

    prefix = "fmi2"

    def __init__(self, unzipped: Path, name: str | None = None, guid: str | None = None,
                 logging_on: bool = False):
        self._open(unzipped, FMU2Slave, name or unique("tw"), guid)
        self._instantiate(callbacks=CALLBACKS, loggingOn=logging_on)

    def enter_initialisation(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()

    def step(self, t: float, h: float) -> float:
        """One doStep; the communication point reached (fmi2LastSuccessfulTime) [s]."""
        self.fmu.doStep(t, h)
        return self.fmu.getRealStatus(fmi2LastSuccessfulTime)

    def set_real_vr(self, vrs, values):
        self.fmu.setReal(vrs, values)

    def get_real_vr(self, vrs):
        return self.fmu.getReal(vrs)

    def set_integer_vr(self, vrs, values):
        self.fmu.setInteger(vrs, values)

    def get_integer_vr(self, vrs):
        return self.fmu.getInteger(vrs)

    def set_string_vr(self, vrs, values):
        self.fmu.setString(vrs, values)

    def get_string_vr(self, vrs) -> list[str]:
        return [v.decode() for v in self.fmu.getString(vrs)]

    def get_boolean_vr(self, vrs):
        return self.fmu.getBoolean(vrs)


class Slave3(_Slave):
    """An instantiated FMU3Slave (FMI 3.0 co-simulation) on an extracted FMU, logging
    into ``LOG``, with the same methods as ``Slave``.

    FMI 3.0 passes ``logMessage`` no instance name, so each slave has its own callback
    that records its name.
    """

    prefix = "fmi3"

    def __init__(self, unzipped: Path, name: str | None = None, guid: str | None = None,
                 logging_on: bool = False, event_mode_used: bool = False):
        self._open(unzipped, FMU3Slave, name or unique("tw3"), guid)
        me = self.name

        def log_message(env, status, category, message):
            LOG.append((me, status, (category or b"").decode("utf-8", "replace"),
                        (message or b"").decode("utf-8", "replace")))

        self._instantiate(loggingOn=logging_on, eventModeUsed=event_mode_used,
                          logMessage=log_message)

    def enter_initialisation(self):
        self.fmu.enterInitializationMode(startTime=0.0)

    def step(self, t: float, h: float) -> float:
        """One doStep; the communication point reached (lastSuccessfulTime) [s]."""
        return self.fmu.doStep(t, h)[3]

    def set_real_vr(self, vrs, values):
        self.fmu.setFloat64(vrs, values)

    def get_real_vr(self, vrs):
        return self.fmu.getFloat64(vrs)

    def set_integer_vr(self, vrs, values):
        self.fmu.setInt64(vrs, values)

    def get_integer_vr(self, vrs):
        return self.fmu.getInt64(vrs)

    def set_string_vr(self, vrs, values):
        self.fmu.setString(vrs, values)

    def get_string_vr(self, vrs) -> list[str]:
        return list(self.fmu.getString(vrs))  # fmpy decodes FMI 3 strings

    def get_boolean_vr(self, vrs):
        return self.fmu.getBoolean(vrs)


@contextlib.contextmanager
def slave(unzipped: Path, version: int = 2, **kw):
    """An FMI ``version`` (2 or 3) slave on ``unzipped``, freed on exit."""
    s = (Slave if version == 2 else Slave3)(unzipped, **kw)
    try:
        yield s
    finally:
        s.free()


def slave3(unzipped: Path, **kw):
    return slave(unzipped, version=3, **kw)


def expect_error(call, *args, status=ERROR):
    """Run an fmpy call that must fail with ``status``."""
    try:
        call(*args)
    except FMICallException as e:
        assert e.status == status, f"{e.function} returned {e.status}, expected {status}"
        return e
    raise AssertionError(f"{call.__name__}{args} succeeded, expected status {status}")


def extract_to(fmu: Path, directory: Path) -> Path:
    """Extract ``fmu`` into ``directory`` (created fresh)."""
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)
    return Path(extract(str(fmu), unzipdir=str(directory)))


# ---------------------------------------------------------------------------------------
# The synthetic case


def expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with a Taylor series (small matrices)."""
    norm = np.linalg.norm(m, 1)
    s = max(0, int(math.ceil(math.log2(norm))) + 1) if norm > 0.5 else 0
    a = m / 2.0**s
    e = np.eye(m.shape[0])
    term = np.eye(m.shape[0])
    for k in range(1, 25):
        term = term @ a / k
        e = e + term
    for _ in range(s):
        e = e @ e
    return e


TOWER = dict(frequency_hz=0.4, damping_ratio=0.02, modal_mass_kg=1.0e5, ts=0.0125)
RHO, RADIUS, OMEGA, PITCH = 1.225, 35.0, 2.0, 0.02


def tower_zoh(frequency_hz, damping_ratio, modal_mass_kg, ts):
    """Exact zero-order-hold discretisation (A, B) of one mode, state [q, q'], input N."""
    wn = 2.0 * math.pi * frequency_hz
    aug = np.zeros((3, 3))
    aug[0, 1] = 1.0
    aug[1, 0] = -wn * wn
    aug[1, 1] = -2.0 * damping_ratio * wn
    aug[1, 2] = 1.0 / modal_mass_kg
    e = expm(aug * ts)
    return e[:2, :2], e[:2, 2]


def synthetic_ct(tsr, pitch):
    return 0.9 * (1.0 - np.exp(-0.35 * tsr)) * np.exp(-pitch / 0.25)


def synthetic_case(duration_s: float = 120.0, seed: int = 7) -> dict:
    """The synthetic tower case (see the module doc): arrays per sample."""
    ts = TOWER["ts"]
    n = int(round(duration_s / ts))
    rng = np.random.default_rng(seed)
    t = np.arange(n) * ts
    tau, sigma = 5.0, 0.8
    phi = math.exp(-ts / tau)
    white = rng.standard_normal(n)
    turb = np.empty(n)
    acc = 0.0
    for k in range(n):
        acc = phi * acc + sigma * math.sqrt(1.0 - phi * phi) * white[k]
        turb[k] = acc
    gust = np.where((t >= 40.0) & (t < 48.0), 1.5 * (1.0 - np.cos(2 * math.pi * (t - 40.0) / 8.0)), 0.0)
    wind = 11.0 + turb + gust
    ct = synthetic_ct(OMEGA * RADIUS / wind, PITCH)
    aero = 0.5 * RHO * math.pi * RADIUS**2 * ct * wind**2
    f3p = 3.0 * OMEGA / (2.0 * math.pi)
    thrust = aero * (1.0 + 0.02 * np.sin(2 * math.pi * f3p * t))
    a, b = tower_zoh(**TOWER)
    wn = 2.0 * math.pi * TOWER["frequency_hz"]
    x = np.array([thrust[0] / (TOWER["modal_mass_kg"] * wn * wn), 0.0])
    noise = 0.003 * rng.standard_normal(n)
    deflection = np.empty(n)
    for k in range(n):
        deflection[k] = x[0] + noise[k]
        x = a @ x + b * thrust[k]
    return dict(
        ts=ts, time=t, wind=wind, thrust=thrust, deflection=deflection,
        rotor_speed=np.full(n, OMEGA), pitch=np.full(n, PITCH),
    )


# ---------------------------------------------------------------------------------------
# Metrics


def corr(a, b) -> float:
    return float(np.corrcoef(a, b)[0, 1])


def rmse(a, b) -> float:
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def lag_s(est, truth, ts, max_lag_s=5.0) -> float:
    """Delay [s] maximising the correlation of est[k] with truth[k - lag]."""
    best, best_c = 0, -2.0
    for lag in range(int(max_lag_s / ts) + 1):
        c = corr(est[lag:], truth[: len(truth) - lag])
        if c > best_c:
            best, best_c = lag, c
    return best * ts
