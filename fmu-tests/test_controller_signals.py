"""The controller signals of the FMU (issue 22): ``wind_speed_notched`` (the estimate
with the tower's fore-aft frequency notched out) and ``wind_speed_filtered`` (that
low-passed at ``wind_filter_corner_frequency``).

Each is measured as a controller designer would: the tower-top deflection is driven
with a sine (about the synthetic case's mean), so the raw estimate ``wind_speed``
carries that frequency, and the amplitude of each signal at it is read off the last
whole periods by a single-frequency DFT.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description

import helpers

SIGNALS = ("wind_speed", "wind_speed_notched", "wind_speed_filtered")


def amplitude(x: np.ndarray, ts: float, f: float) -> float:
    """Amplitude of ``x`` at ``f`` [Hz] over a whole number of its periods."""
    n = int(round(math.floor(len(x) * ts * f) / f / ts))
    x = x[len(x) - n:]
    t = np.arange(n) * ts
    return 2.0 * abs(np.mean((x - x.mean()) * np.exp(-2j * math.pi * f * t)))


def drive(unzipped, f_hz: float, reals: dict, seconds: float = 240.0):
    """The three signals over the last half of ``seconds`` of a deflection sine at
    ``f_hz`` (10 % of the synthetic case's mean deflection)."""
    case = helpers.synthetic_case(60.0)
    mean = float(np.mean(case["deflection"]))
    with helpers.slave(unzipped) as s:
        s.initialise(reals={"air_density": helpers.RHO, **reals})
        vrs = [s.vr[n] for n in SIGNALS]
        n = int(round(seconds / s.ts))
        out = np.empty((n, len(vrs)))
        for k in range(n):
            d = mean * (1.0 + 0.1 * math.sin(2.0 * math.pi * f_hz * k * s.ts))
            s.set_inputs(d, helpers.OMEGA, helpers.PITCH)
            s.fmu.doStep(k * s.ts, s.ts)
            out[k] = s.get_real_vr(vrs)
        ts = s.ts
    return out[n // 2:], ts


def test_defaults_in_the_model_description(unzipped):
    """The corner defaults to ROSCO's F_WECornerFreq; the notch to the calibration's
    tower mode (the synthetic tower's 0.4 Hz)."""
    md = read_model_description(str(unzipped))
    v = {x.name: x for x in md.modelVariables}
    corner = v["wind_filter_corner_frequency"]
    assert (corner.causality, corner.unit) == ("parameter", "rad/s")
    assert float(corner.start) == pytest.approx(0.20944)
    notch = v["tower_notch_frequency"]
    assert notch.unit == "rad/s"
    w_t = 2.0 * math.pi * helpers.TOWER["frequency_hz"]
    assert float(notch.start) == pytest.approx(w_t, rel=0.03)
    for name in ("wind_speed_notched", "wind_speed_filtered"):
        assert (v[name].causality, v[name].unit) == ("output", "m/s")


def test_notch_takes_out_the_tower_frequency(unzipped):
    """At the notch's centre the notched estimate keeps < 0.1 % of the raw one's
    amplitude (measured: 1e-11); an octave below it keeps most (> 90 %; the section's gain
    there is 0.949, measured 0.949)."""
    f_t = 0.4
    w_t = 2.0 * math.pi * f_t
    out, ts = drive(unzipped, f_t, {"tower_notch_frequency": w_t})
    raw, notched = (amplitude(out[:, i], ts, f_t) for i in (0, 1))
    assert raw > 1e-3, raw  # the sine reaches the estimate
    assert notched < 1e-3 * raw, (raw, notched)
    out, ts = drive(unzipped, f_t / 2.0, {"tower_notch_frequency": w_t})
    raw, notched = (amplitude(out[:, i], ts, f_t / 2.0) for i in (0, 1))
    assert notched > 0.9 * raw, (raw, notched)
    # Moving the notch moves the attenuation: centred at 0.3 Hz, 0.4 Hz passes.
    out, ts = drive(unzipped, f_t, {"tower_notch_frequency": 2.0 * math.pi * 0.3})
    raw, notched = (amplitude(out[:, i], ts, f_t) for i in (0, 1))
    assert notched > 0.3 * raw, (raw, notched)


@pytest.mark.parametrize("corner", [0.20944, 1.0])
def test_filtered_has_its_corner(unzipped, corner):
    """``wind_speed_filtered`` over ``wind_speed_notched`` is a first-order low pass at
    the corner: −3 dB (1/√2) at ω_c, within 3 %, and 1/√(1 + 16) at 4 ω_c."""
    f_c = corner / (2.0 * math.pi)
    for mult, expect in ((1.0, 1.0 / math.sqrt(2.0)), (4.0, 1.0 / math.sqrt(17.0))):
        f = mult * f_c
        # Whole-period windows of at least 4 periods at the slowest frequency.
        out, ts = drive(unzipped, f, {"wind_filter_corner_frequency": corner},
                        seconds=max(240.0, 12.0 / f))
        notched, filtered = (amplitude(out[:, i], ts, f) for i in (1, 2))
        assert filtered / notched == pytest.approx(expect, rel=0.03), (corner, mult)


def test_signals_follow_the_mean_and_refuse_bad_settings(unzipped):
    """On a constant input the three signals agree; a corner above the Nyquist
    frequency is refused at initialisation naming the parameter."""
    case = helpers.synthetic_case(60.0)
    mean = float(np.mean(case["deflection"]))
    with helpers.slave(unzipped) as s:
        s.initialise(reals={"air_density": helpers.RHO})
        for k in range(int(120.0 / s.ts)):
            s.set_inputs(mean, helpers.OMEGA, helpers.PITCH)
            s.fmu.doStep(k * s.ts, s.ts)
        raw, notched, filtered = s.get(*SIGNALS)
        assert notched == pytest.approx(raw, abs=1e-6)
        assert filtered == pytest.approx(raw, abs=1e-4)
    with helpers.slave(unzipped) as s:
        s.enter_initialisation()
        s.set("wind_filter_corner_frequency", 1.0e4)
        helpers.expect_error(s.fmu.exitInitializationMode)
        assert any("wind_filter_corner_frequency" in m for m in s.log(helpers.ERROR)), s.log()
