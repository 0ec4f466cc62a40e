"""Tests of model.weighting and model.comfort against ISO 2631-1 tables and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from model.comfort import (
    COMFORT_BANDS,
    EU_A8_ACTION,
    EU_A8_LIMIT,
    EU_VDV_ACTION,
    EU_VDV_LIMIT,
    MSI_K_M,
    RideComfort,
    comfort_class,
    ride_comfort,
)
from model.weighting import (
    WEIGHTINGS,
    apply_weighting,
    weighted_rms_from_psd,
    weighting_filter,
    weighting_gain,
    weighting_response,
)

# ---------------------------------------------------------------------------
# ISO 2631-1:1997 Annex A, Table A.2: the weightings' constants, typed here from
# the standard (not read from model.weighting).  f in Hz; f3 = None is f3 → ∞
# (Wf's a-v transition has no numerator); f5 = None: no upward step (Wd).
# ---------------------------------------------------------------------------
ISO_TABLE_A2 = {
    #     f1     f2     f3    f4     Q4    f5      Q5    f6    Q6
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
    "Wf": (0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
}

# ---------------------------------------------------------------------------
# ISO 2631-1:1997 Table 3 (Wk, Wd) and Table 4 (Wf): weighting factors x 1000
# at the one-third-octave bands, as transcribed in public sources (the
# standard itself is not freely available).  Kept as printed strings so the
# test knows their rounding.
# Wd at 10 Hz is left out: two transcriptions print 212, which is 5 % off the
# transfer function and breaks the table's own 1/f trend (253 at 8 Hz,
# 161 at 12.5 Hz); another transcription prints 202.  Not verifiable here.
# ---------------------------------------------------------------------------
TABLE3_WK = {
    0.1: "31.2", 0.125: "48.6", 0.16: "79.0", 0.2: "121", 0.25: "182", 0.315: "263",
    0.4: "352", 0.5: "418", 0.63: "459", 0.8: "477", 1.0: "482", 1.25: "484",
    1.6: "494", 2.0: "531", 2.5: "631", 3.15: "804", 4.0: "967", 5.0: "1039",
    6.3: "1054", 8.0: "1036", 10.0: "988", 12.5: "902", 16.0: "768", 20.0: "636",
    25.0: "513", 31.5: "405", 40.0: "314", 50.0: "246", 63.0: "186", 80.0: "132",
    100.0: "88.7", 125.0: "54.0", 160.0: "28.5", 200.0: "15.2", 250.0: "7.90",
    315.0: "3.98", 400.0: "1.95",
}
TABLE3_WD = {
    0.1: "62.4", 0.125: "97.3", 0.16: "158", 0.2: "243", 0.25: "365", 0.315: "530",
    0.4: "713", 0.5: "853", 0.63: "944", 0.8: "992", 1.0: "1011", 1.25: "1008",
    1.6: "968", 2.0: "890", 2.5: "776", 3.15: "642", 4.0: "512", 5.0: "409",
    6.3: "323", 8.0: "253", 12.5: "161", 16.0: "125", 20.0: "100", 25.0: "80.0",
    31.5: "63.2", 40.0: "49.4", 50.0: "38.8", 63.0: "29.5", 80.0: "21.1",
}
TABLE4_WF = {
    0.02: "24.2", 0.025: "37.7", 0.0315: "59.7", 0.04: "97.1", 0.05: "157",
    0.063: "267", 0.08: "461", 0.1: "695", 0.125: "895", 0.16: "1006", 0.2: "992",
    0.25: "854", 0.315: "619", 0.4: "384", 0.5: "224", 0.63: "116", 0.8: "53.0",
    1.0: "23.5", 1.25: "9.98", 1.6: "3.77", 2.0: "1.55", 2.5: "0.64", 3.15: "0.25",
    4.0: "0.097",
}
TABLES = {"Wk": TABLE3_WK, "Wd": TABLE3_WD, "Wf": TABLE4_WF}


def _last_digit(printed: str) -> float:
    """One unit of the last printed digit."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 10.0**-decimals


def iso_weighting(name: str, f) -> np.ndarray:
    """The Annex A transfer function H = Hh·Hl·Ht·Hs at p = j2πf, from the standard's constants (ISO_TABLE_A2)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = ISO_TABLE_A2[name]
    p = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w4 = 2 * np.pi * f1, 2 * np.pi * f2, 2 * np.pi * f4
    hh = 1 / (1 + np.sqrt(2) * w1 / p + (w1 / p) ** 2)  # high pass (band limit)
    hl = 1 / (1 + np.sqrt(2) * p / w2 + (p / w2) ** 2)  # low pass (band limit)
    ht = (1 if f3 is None else 1 + p / (2 * np.pi * f3)) / (1 + p / (q4 * w4) + (p / w4) ** 2)  # a-v transition
    hs = 1
    if f5 is not None:  # upward step
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        hs = (1 + p / (q5 * w5) + (p / w5) ** 2) / (1 + p / (q6 * w6) + (p / w6) ** 2) * (w5 / w6) ** 2
    return hh * hl * ht * hs


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wf"])
def test_gain_matches_iso_tables_to_their_printed_digits(name):
    """The module's |W| against the standard's Tables 3 and 4, to one unit of the last printed digit.

    The tables are computed at the nominal band frequencies (1, 1.25, 1.6, ... Hz): there the
    worst entry of the three is 0.7 of a unit off (Wk at 16 Hz, 768.7 printed 768), while at the
    exact 10^(n/10) frequencies the printed values are up to 2.5 % (55 units) off.
    """
    table = TABLES[name]
    f = np.array(list(table))
    expected = np.array([float(v) for v in table.values()]) / 1000.0
    unit = np.array([_last_digit(v) for v in table.values()]) / 1000.0
    got = weighting_gain(name, f)
    assert np.all(np.abs(got - expected) <= unit), np.c_[f, got * 1000, expected * 1000]
    # the test's own closed form reads the tables the same way
    assert np.all(np.abs(np.abs(iso_weighting(name, f)) - expected) <= unit)


@pytest.mark.parametrize("name, bands", [("Wk", range(-10, 27)), ("Wd", range(-10, 20)), ("Wf", range(-17, 7))])
def test_response_equals_the_standards_closed_form_at_the_exact_bands(name, bands):
    """W(j2πf) at the exact one-third-octave frequencies 10^(n/10) (the tables' ranges), and on a dense grid,
    against the closed form written here from Table A.2: the same formula, so to round-off."""
    f = 10.0 ** (np.array(list(bands)) / 10.0)
    np.testing.assert_allclose(weighting_response(name, f), iso_weighting(name, f), rtol=1e-12)
    np.testing.assert_allclose(weighting_gain(name, f), np.abs(iso_weighting(name, f)), rtol=1e-12)
    dense = np.geomspace(0.01, 1000.0, 500)
    np.testing.assert_allclose(weighting_response(name, dense), iso_weighting(name, dense), rtol=1e-12)


def test_parameter_table_and_limits():
    assert set(WEIGHTINGS) == {"Wk", "Wd", "Wf"}
    wk, wd, wf = WEIGHTINGS["Wk"], WEIGHTINGS["Wd"], WEIGHTINGS["Wf"]
    for name, p in (("Wk", wk), ("Wd", wd), ("Wf", wf)):
        assert (p.f1, p.f2, p.f3, p.f4, p.q4, p.f5, p.q5, p.f6, p.q6) == ISO_TABLE_A2[name]
    # At f = 0 the band-limiting high pass is exactly zero (no division by s).
    assert weighting_gain("Wk", 0.0) == 0.0
    # Case-insensitive names; scalars give 0-d arrays.
    assert weighting_gain("wk", 4.0) == weighting_gain("Wk", 4.0)
    for bad in ("Wx", "", None):
        with pytest.raises(ValueError, match="name"):
            weighting_gain(bad, 1.0)
    for bad in (-1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="f_hz"):
            weighting_gain("Wk", [1.0, bad])


# ---------------------------------------------------------------------------
# Digital filter
# ---------------------------------------------------------------------------

BANDS = {"Wk": (0.1, 80.0), "Wd": (0.1, 80.0), "Wf": (0.02, 4.0)}


def _digital_response(flt, f):
    """Response of the filter's parts computed with scipy directly."""
    _, h = signal.sosfreqz(flt.sos, worN=f, fs=flt.fs_internal_hz)
    if flt.fir is not None:
        _, hf = signal.freqz(flt.fir, worN=f, fs=flt.fs_internal_hz)
        # Zero stuffing by L scales the baseband by 1/L.
        h = h * hf / flt.upsample
    return h


@pytest.mark.parametrize("fs", [250.0, 1000.0, 2000.0])
@pytest.mark.parametrize("name", ["Wk", "Wd", "Wf"])
def test_filter_response_within_1pct(name, fs):
    flt = weighting_filter(name, fs)
    f = np.geomspace(*BANDS[name], 600)
    h = _digital_response(flt, f)
    rel = np.abs(np.abs(h) / weighting_gain(name, f) - 1.0)
    assert rel.max() < 0.01, (f[rel.argmax()], rel.max())
    np.testing.assert_allclose(flt.response(f), h, rtol=1e-12)


@pytest.mark.parametrize("name", ["Wk", "Wf"])
def test_filter_sound_at_high_sample_rate(name):
    # Very low corners (Wf: 0.08 Hz) at a high rate: sos keeps it accurate.
    flt = weighting_filter(name, 20000.0)
    assert flt.upsample == 1 and flt.fir is None
    poles = np.concatenate([np.roots(sec[3:]) for sec in flt.sos])
    assert np.all(np.abs(poles) < 1.0)
    f = np.geomspace(*BANDS[name], 300)
    rel = np.abs(np.abs(_digital_response(flt, f)) / weighting_gain(name, f) - 1.0)
    assert rel.max() < 0.01


@pytest.mark.parametrize("f0", [1.0, 10.0, 80.0])
def test_apply_sine_steady_amplitude_at_250hz(f0):
    # Through apply() (interpolation + IIR + decimation) the steady amplitude
    # of a sine must be |Wk(f0)| times the input amplitude.
    fs, n = 250.0, 5000
    t = np.arange(n) / fs
    y = apply_weighting("Wk", np.sin(2 * np.pi * f0 * t), fs)
    tail = slice(n // 2, None)          # after >= 10 s of settling
    basis = np.c_[np.sin(2 * np.pi * f0 * t[tail]), np.cos(2 * np.pi * f0 * t[tail])]
    coef, *_ = np.linalg.lstsq(basis, y[tail], rcond=None)
    assert math.hypot(*coef) == pytest.approx(float(weighting_gain("Wk", f0)), rel=0.01)


def test_filter_is_causal_and_linear():
    fs = 250.0
    x = np.zeros(2000)
    x[500] = 1.0
    for name in ("Wk", "Wd", "Wf"):
        y = apply_weighting(name, x, fs)
        assert y.shape == x.shape
        assert np.all(y[:500] == 0.0)
        assert np.any(y[500:] != 0.0)
        np.testing.assert_allclose(apply_weighting(name, 3.0 * x, fs), 3.0 * y,
                                   rtol=1e-9, atol=1e-9 * np.abs(y).max())
    # 2-D input is filtered along the last axis, row by row.
    xx = np.vstack([x, 2 * x])
    yy = weighting_filter("Wk", fs).apply(xx)
    np.testing.assert_allclose(yy[1], 2 * yy[0], rtol=1e-9, atol=1e-9 * np.abs(yy).max())


def test_filter_rejects_bad_input():
    for fs in (249.0, 0.0, -250.0, np.nan, np.inf, "fast"):
        with pytest.raises(ValueError, match="fs_hz"):
            weighting_filter("Wk", fs)
    with pytest.raises(ValueError, match="name"):
        weighting_filter("Wz", 1000.0)
    with pytest.raises(ValueError, match="x must be finite"):
        apply_weighting("Wk", [0.0, np.nan, 1.0], 1000.0)


# ---------------------------------------------------------------------------
# Ride metrics: closed forms for sinusoids
# ---------------------------------------------------------------------------


def _sine_record(amp, f0, fs, settle_time, t_s):
    n = int(round((settle_time + t_s) * fs))
    t = np.arange(n) / fs
    return t, amp * np.sin(2 * np.pi * f0 * t)


@pytest.mark.parametrize("fs", [250.0, 1000.0])
def test_sine_4hz_aw_crest_vdv(fs):
    # 5 s of settling are discarded (slowest Wk mode: the 0.4 Hz high pass,
    # decay rate 0.707*2*pi*0.4 = 1.78 1/s, so e^-8.9 = 1e-4 left); the
    # analysed 60 s hold exactly 240 periods, over which the sampled sums of
    # sin^2 and sin^4 equal their continuous means 1/2 and 3/8.
    amp, f0, t_s = 1.3, 4.0, 60.0
    t, a = _sine_record(amp, f0, fs, 5.0, t_s)
    r = ride_comfort(t, a, settle_time=5.0)
    g = float(weighting_gain("Wk", f0))
    assert r.duration == pytest.approx(t_s)
    assert r.a_w == pytest.approx(g * amp / math.sqrt(2), rel=2e-3)
    # Sampling a 4 Hz peak at >= 250 Hz misses it by <= cos(2 pi 4/500) - 1 = 0.13 %.
    assert r.crest_factor == pytest.approx(math.sqrt(2), rel=2e-3)
    assert r.vdv == pytest.approx(g * amp * (3 * t_s / 8) ** 0.25, rel=2e-3)
    assert r.comfort == comfort_class(r.a_w)
    assert r.basic_method_sufficient


def test_sine_4hz_without_settling_is_close():
    # From rest with nothing discarded, the start-up transient lasts ~2 s of
    # 60 s, so a_w and VDV stay within 1 %; the peak includes the start-up
    # overshoot, so the crest factor is only bounded.
    amp, f0, fs, t_s = 1.0, 4.0, 250.0, 60.0
    t, a = _sine_record(amp, f0, fs, 0.0, t_s)
    r = ride_comfort(t, a)
    g = float(weighting_gain("Wk", f0))
    assert r.a_w == pytest.approx(g * amp / math.sqrt(2), rel=0.01)
    assert r.vdv == pytest.approx(g * amp * (3 * t_s / 8) ** 0.25, rel=0.01)
    assert math.sqrt(2) * 0.999 < r.crest_factor < math.sqrt(2) * 1.1


def test_sine_02hz_msdv_and_aw():
    # 60 s settling (slowest Wf mode: 0.08 Hz high pass, decay rate
    # 0.355 1/s, e^-21 left), then 300 s = 60 periods analysed.
    amp, f0, fs, t_s = 2.0, 0.2, 250.0, 300.0
    t, a = _sine_record(amp, f0, fs, 60.0, t_s)
    r = ride_comfort(t, a, settle_time=60.0)
    gf = float(weighting_gain("Wf", f0))
    gk = float(weighting_gain("Wk", f0))
    assert gk < 0.15  # Wk gives little weight at 0.2 Hz
    assert r.msdv == pytest.approx(gf * amp / math.sqrt(2) * math.sqrt(t_s), rel=2e-3)
    assert r.a_w == pytest.approx(gk * amp / math.sqrt(2), rel=2e-3)


def test_sine_02hz_msdv_from_rest():
    # Nothing discarded: the Wf start-up transient decays with time constants
    # <= 2.8 s; its effect on the integral of a_wf^2 is of order tau/T, i.e.
    # < 1 % of MSDV for T = 1000 s (observed about 0.13 %).
    amp, f0, fs, t_s = 2.0, 0.2, 250.0, 1000.0
    t, a = _sine_record(amp, f0, fs, 0.0, t_s)
    r = ride_comfort(t, a)
    gf = float(weighting_gain("Wf", f0))
    assert r.msdv == pytest.approx(gf * amp / math.sqrt(2) * math.sqrt(t_s), rel=0.01)


def test_exposure_scaling_and_eu_values():
    # a_w = 0.8 m/s^2 at 4 Hz: amplitude 0.8 sqrt(2)/|Wk(4)|.
    fs, t_s, f0 = 250.0, 20.0, 4.0
    amp = 0.8 * math.sqrt(2) / float(weighting_gain("Wk", f0))
    t, a = _sine_record(amp, f0, fs, 5.0, t_s)
    r8 = ride_comfort(t, a, settle_time=5.0)
    assert r8.a_w == pytest.approx(0.8, rel=2e-3)
    assert r8.a8 == pytest.approx(r8.a_w)          # A(8) = a_w for 8 h
    assert r8.a8_exceeds_action and not r8.a8_exceeds_limit
    assert r8.a8_status == "above action value"

    r2 = ride_comfort(t, a, exposure_hours=2.0, settle_time=5.0)
    assert r2.a8 == pytest.approx(r8.a_w * math.sqrt(2.0 / 8.0))   # 0.4 < 0.5
    assert not r2.a8_exceeds_action and r2.a8_status == "below action value"

    r24 = ride_comfort(t, a, exposure_hours=24.0, settle_time=5.0)
    assert r24.a8 == pytest.approx(r8.a_w * math.sqrt(3.0))        # 1.39 > 1.15
    assert r24.a8_exceeds_limit and r24.a8_status == "above limit value"

    # VDV and MSDV extrapolations: (T_exp/T)^(1/4) and (T_exp/T)^(1/2).
    t_exp = 8 * 3600.0
    assert r8.vdv_exposure == pytest.approx(r8.vdv * (t_exp / t_s) ** 0.25)
    assert r8.msdv_exposure == pytest.approx(r8.msdv * (t_exp / t_s) ** 0.5)
    # VDV for 8 h of a 4 Hz sine with a_w = 0.8: a_w sqrt2 (3 T/8)^(1/4) = 12.1 > 9.1.
    expected_vdv8 = 0.8 * math.sqrt(2) * (3 * t_exp / 8) ** 0.25
    assert r8.vdv_exposure == pytest.approx(expected_vdv8, rel=3e-3)
    assert r8.vdv_exceeds_action and not r8.vdv_exceeds_limit
    assert r8.vdv_status == "above action value"
    assert (EU_A8_ACTION, EU_A8_LIMIT, EU_VDV_ACTION, EU_VDV_LIMIT) == (0.5, 1.15, 9.1, 21.0)


def test_motion_sickness_incidence():
    assert MSI_K_M == pytest.approx(1.0 / 3.0)
    amp, f0, fs, t_s = 1.0, 0.2, 250.0, 100.0
    t, a = _sine_record(amp, f0, fs, 60.0, t_s)
    r = ride_comfort(t, a, exposure_hours=1.0, settle_time=60.0)
    msdv_1h = float(weighting_gain("Wf", f0)) * amp / math.sqrt(2) * math.sqrt(3600.0)
    assert r.msdv_exposure == pytest.approx(msdv_1h, rel=3e-3)
    assert r.motion_sickness_incidence_pct == pytest.approx(msdv_1h / 3.0, rel=3e-3)
    assert r.motion_sickness_incidence_record_pct == pytest.approx(r.msdv / 3.0)
    # Clipped to 100 % for a violent long exposure.
    big = ride_comfort(t, 20 * a, exposure_hours=24.0, settle_time=60.0)
    assert big.motion_sickness_incidence_pct == 100.0


def test_silent_record_has_no_nan():
    t = np.arange(1000) / 500.0
    r = ride_comfort(t, np.zeros_like(t))
    assert isinstance(r, RideComfort)
    for v in vars(r).values():
        if isinstance(v, float):
            assert math.isfinite(v)
    assert r.a_w == 0.0 and r.crest_factor == 0.0 and r.comfort == "not uncomfortable"


# ---------------------------------------------------------------------------
# Comfort classes
# ---------------------------------------------------------------------------


def test_comfort_class_thresholds():
    cases = [
        (0.0, "not uncomfortable"), (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"), (0.6299, "a little uncomfortable"),
        (0.63, "fairly uncomfortable"), (0.9999, "fairly uncomfortable"),
        (1.0, "uncomfortable"), (1.5999, "uncomfortable"),
        (1.6, "very uncomfortable"), (2.4999, "very uncomfortable"),
        (2.5, "extremely uncomfortable"), (40.0, "extremely uncomfortable"),
    ]
    for a_w, label in cases:
        assert comfort_class(a_w) == label, a_w
    for bad in (-0.1, np.nan, np.inf, "x"):
        with pytest.raises(ValueError, match="a_w"):
            comfort_class(bad)


def test_comfort_band_table():
    labels = [b.label for b in COMFORT_BANDS]
    assert labels == ["not uncomfortable", "a little uncomfortable", "fairly uncomfortable",
                      "uncomfortable", "very uncomfortable", "extremely uncomfortable"]
    # ISO 2631-1 Annex C ranges (overlapping) as printed.
    iso = [(b.iso_lower, b.iso_upper) for b in COMFORT_BANDS]
    assert iso == [(0.0, 0.315), (0.315, 0.63), (0.5, 1.0), (0.8, 1.6), (1.25, 2.5),
                   (2.0, math.inf)]
    # Deterministic bands tile [0, inf) without gaps or overlaps.
    assert COMFORT_BANDS[0].lower == 0.0 and COMFORT_BANDS[-1].upper == math.inf
    for lo_band, hi_band in zip(COMFORT_BANDS, COMFORT_BANDS[1:]):
        assert lo_band.upper == hi_band.lower
    assert [b.upper for b in COMFORT_BANDS[:-1]] == [0.315, 0.63, 1.0, 1.6, 2.5]


# ---------------------------------------------------------------------------
# Input validation of ride_comfort
# ---------------------------------------------------------------------------


def test_ride_comfort_rejects_bad_input():
    t = np.arange(1000) / 500.0
    a = np.sin(t)
    with pytest.raises(ValueError, match="at least 2"):
        ride_comfort(t[:1], a[:1])
    with pytest.raises(ValueError, match="same shape"):
        ride_comfort(t, a[:-1])
    with pytest.raises(ValueError, match="increasing"):
        ride_comfort(t[::-1], a)
    t_bad = t.copy()
    t_bad[500] += 0.3 / 500.0
    with pytest.raises(ValueError, match="uniform"):
        ride_comfort(t_bad, a)
    with pytest.raises(ValueError, match="250"):
        ride_comfort(np.arange(1000) / 200.0, a)
    a_bad = a.copy()
    a_bad[3] = np.nan
    with pytest.raises(ValueError, match="a must be finite"):
        ride_comfort(t, a_bad)
    t_nan = t.copy()
    t_nan[3] = np.nan
    with pytest.raises(ValueError, match="t must be finite"):
        ride_comfort(t_nan, a)
    for bad in (0.0, -1.0, 25.0, np.nan):
        with pytest.raises(ValueError, match="exposure_hours"):
            ride_comfort(t, a, exposure_hours=bad)
    for bad in (-1.0, np.nan, 2.0):
        with pytest.raises(ValueError, match="settle_time"):
            ride_comfort(t, a, settle_time=bad)


# ---------------------------------------------------------------------------
# Weighted r.m.s. from a PSD
# ---------------------------------------------------------------------------

SINES = [(0.8, 0.5), (2.0, 0.3), (5.0, 0.7), (12.0, 0.4), (30.0, 0.2)]  # (Hz, m/s^2)


def test_weighted_rms_from_psd_sum_of_sines():
    # Lines of power A^2/2 on grid bins: the trapezoid integral of the line
    # PSD is exactly sum |Wk(f_i)|^2 A_i^2/2, and the time-domain Wk r.m.s.
    # of the same sines (all with whole periods in 50 s) must agree.
    df = 0.02
    f = np.arange(0.0, 100.0 + df / 2, df)
    psd = np.zeros_like(f)
    for fi, ai in SINES:
        psd[int(round(fi / df))] = ai**2 / 2 / df
    closed = math.sqrt(sum(float(weighting_gain("Wk", fi)) ** 2 * ai**2 / 2 for fi, ai in SINES))
    assert weighted_rms_from_psd("Wk", f, psd) == pytest.approx(closed, rel=1e-9)

    fs, settle, t_s = 500.0, 10.0, 50.0
    t = np.arange(int((settle + t_s) * fs)) / fs
    a = sum(ai * np.sin(2 * np.pi * fi * t + fi) for fi, ai in SINES)
    r = ride_comfort(t, a, settle_time=settle)
    assert r.a_w == pytest.approx(closed, rel=3e-3)


def test_weighted_rms_from_psd_white_noise():
    # Gaussian white noise of variance s^2 at fs has the one-sided PSD
    # 2 s^2/fs on [0, fs/2].  With T = 400 s and an effective Wk bandwidth of
    # ~10 Hz, the sample r.m.s. has a relative standard deviation of about
    # 1/(2 sqrt(B T)) ~ 0.8 % (0.4 % observed over 20 seeds, mean -0.3 % from
    # the digital filter above 80 Hz); 2 % is > 2.5 sigma (fixed seed).
    fs, t_s, sigma = 500.0, 400.0, 1.5
    rng = np.random.default_rng(12345)
    a = sigma * rng.standard_normal(int(fs * t_s))
    y = apply_weighting("Wk", a, fs)[int(5 * fs):]
    time_rms = float(np.sqrt(np.mean(y**2)))
    f = np.linspace(0.0, fs / 2, 20001)
    psd_rms = weighted_rms_from_psd("Wk", f, np.full_like(f, 2 * sigma**2 / fs))
    assert time_rms == pytest.approx(psd_rms, rel=0.02)


def test_weighted_rms_from_psd_rejects_bad_input():
    f = np.linspace(0.0, 10.0, 11)
    g = np.ones_like(f)
    with pytest.raises(ValueError, match="increasing"):
        weighted_rms_from_psd("Wk", f[::-1], g)
    with pytest.raises(ValueError, match="same shape"):
        weighted_rms_from_psd("Wk", f, g[:-1])
    with pytest.raises(ValueError, match="psd"):
        weighted_rms_from_psd("Wk", f, -g)
    with pytest.raises(ValueError, match="f_hz"):
        weighted_rms_from_psd("Wk", f - 1.0, g)
    with pytest.raises(ValueError, match="at least 2"):
        weighted_rms_from_psd("Wk", [1.0], [1.0])
