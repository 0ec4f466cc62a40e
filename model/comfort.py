"""ISO 2631-1:1997 frequency weightings and whole-body ride metrics.

Pure numerics (numpy + scipy).  The module provides

* the analog weightings Wk (vertical, seated), Wd (horizontal) and Wf
  (motion sickness) of ISO 2631-1 Annex A, as complex responses and gains;
* a causal digital implementation of those weightings for time signals;
* the ride metrics of ISO 2631-1 (weighted r.m.s., crest factor, VDV, MSDV,
  motion-sickness incidence, Annex C comfort class) and the daily exposure
  of EU Directive 2002/44/EC (A(8), VDV action and limit values);
* the weighted r.m.s. of a one-sided acceleration PSD, for stochastic
  frequency-domain responses.

Units: SI throughout (s, Hz, m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.integrate import trapezoid

__all__ = [
    "WeightingParams",
    "WEIGHTINGS",
    "weighting_response",
    "weighting_gain",
    "WeightingFilter",
    "weighting_filter",
    "apply_weighting",
    "weighted_rms_from_psd",
    "ComfortBand",
    "COMFORT_BANDS",
    "comfort_class",
    "EU_A8_ACTION",
    "EU_A8_LIMIT",
    "EU_VDV_ACTION",
    "EU_VDV_LIMIT",
    "MSI_K_M",
    "CREST_FACTOR_BASIC_LIMIT",
    "MIN_SAMPLE_RATE_HZ",
    "RideComfort",
    "ride_comfort",
]

# ---------------------------------------------------------------------------
# Weighting parameters (ISO 2631-1:1997 Table A.2; identical in ISO 8041)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class WeightingParams:
    """Parameters of one ISO 2631-1 Annex A frequency weighting.

    Frequencies in Hz.  ``f3 is None`` means the a-v transition has no
    numerator term (Wf); ``f5 is None`` means there is no upward step (Wd).
    ``design_f_max_hz`` is not a parameter of the standard: it is the top of
    the band over which the digital filter is required to match the analog
    weighting within 1 % (80 Hz for Wk/Wd, 4 Hz for Wf).
    """

    f1: float
    f2: float
    f3: float | None
    f4: float
    q4: float
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    design_f_max_hz: float
    description: str


WEIGHTINGS: dict[str, WeightingParams] = {
    "Wk": WeightingParams(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91,
                          80.0, "vertical (z), seated/standing/recumbent"),
    "Wd": WeightingParams(0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None,
                          80.0, "horizontal (x, y)"),
    "Wf": WeightingParams(0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80,
                          4.0, "motion sickness (vertical)"),
}

#: Lowest sample rate accepted by the digital filters and ride_comfort (Hz).
MIN_SAMPLE_RATE_HZ = 250.0

_TWO_PI = 2.0 * math.pi
_SQRT2 = math.sqrt(2.0)


def _canonical_name(name: str) -> str:
    if isinstance(name, str):
        for key in WEIGHTINGS:
            if name.strip().lower() == key.lower():
                return key
    raise ValueError(f"name must be one of {sorted(WEIGHTINGS)}, got {name!r}")


def _analog_sections(name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The weighting as a cascade of analog (b, a) polynomials in s.

    Each section is written with polynomials (no 1/s terms) so that it can be
    evaluated at f = 0 and handed to the bilinear transform unchanged.
    """
    p = WEIGHTINGS[_canonical_name(name)]
    w1, w2, w4 = _TWO_PI * p.f1, _TWO_PI * p.f2, _TWO_PI * p.f4
    # High pass  Hh = 1/(1 + sqrt2 w1/s + (w1/s)^2) = s^2/(s^2 + sqrt2 w1 s + w1^2)
    sections = [(np.array([1.0, 0.0, 0.0]), np.array([1.0, _SQRT2 * w1, w1 * w1]))]
    # Low pass   Hl = 1/(1 + sqrt2 s/w2 + (s/w2)^2) = w2^2/(s^2 + sqrt2 w2 s + w2^2)
    sections.append((np.array([w2 * w2]), np.array([1.0, _SQRT2 * w2, w2 * w2])))
    # a-v transition  Ht = (1 + s/w3)/(1 + s/(Q4 w4) + (s/w4)^2), times w4^2/w4^2
    a_t = np.array([1.0, w4 / p.q4, w4 * w4])
    if p.f3 is None:
        b_t = np.array([w4 * w4])
    else:
        w3 = _TWO_PI * p.f3
        b_t = np.array([w4 * w4 / w3, w4 * w4])
    sections.append((b_t, a_t))
    # Upward step  Hs = (1 + s/(Q5 w5) + (s/w5)^2)/(1 + s/(Q6 w6) + (s/w6)^2) (w5/w6)^2
    #             = (s^2 + w5 s/Q5 + w5^2)/(s^2 + w6 s/Q6 + w6^2)
    if p.f5 is not None:
        w5, w6 = _TWO_PI * p.f5, _TWO_PI * p.f6
        sections.append((np.array([1.0, w5 / p.q5, w5 * w5]),
                         np.array([1.0, w6 / p.q6, w6 * w6])))
    return sections


def _as_frequencies(f_hz, arg: str = "f_hz") -> np.ndarray:
    f = np.asarray(f_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError(f"{arg} must be finite and >= 0 Hz")
    return f


def weighting_response(name: str, f_hz) -> np.ndarray:
    """Complex analog frequency response W(j 2 pi f) of an ISO 2631-1 weighting.

    Parameters
    ----------
    name : str
        ``"Wk"`` (vertical, seated), ``"Wd"`` (horizontal) or ``"Wf"``
        (motion sickness); case-insensitive.
    f_hz : array_like
        Frequencies in Hz, finite and >= 0.

    Returns
    -------
    numpy.ndarray
        Complex response, same shape as ``f_hz``.

    Raises
    ------
    ValueError
        Unknown weighting name or negative / non-finite frequency.
    """
    f = _as_frequencies(f_hz)
    s = 1j * _TWO_PI * f
    h = np.ones_like(s)
    for b, a in _analog_sections(name):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return h


def weighting_gain(name: str, f_hz) -> np.ndarray:
    """Gain |W(f)| of an ISO 2631-1 frequency weighting.

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"`` or ``"Wf"`` (case-insensitive).
    f_hz : array_like
        Frequencies in Hz, finite and >= 0.

    Returns
    -------
    numpy.ndarray
        Non-negative gain, same shape as ``f_hz``.
    """
    return np.abs(weighting_response(name, f_hz))


# ---------------------------------------------------------------------------
# Digital filter
# ---------------------------------------------------------------------------

# The bilinear transform warps frequency by tan(pi f/fs)/(pi f/fs) ~ 1 + (pi f/fs)^2/3,
# which on the 1/f roll-off of Wk above 12.5 Hz is a gain error of the same size.
# Running the IIR at >= 50 x the top design frequency keeps that below 0.15 %.
_OVERSAMPLE_FACTOR = 50.0
# Stop-band attenuation of the interpolation FIR: images leak back at <= 1e-4.
_FIR_ATTENUATION_DB = 80.0


@dataclass(frozen=True, eq=False)
class WeightingFilter:
    """Causal digital ISO 2631-1 weighting filter.

    The filter runs at ``fs_internal_hz = upsample * fs_hz``.  When
    ``upsample > 1`` the input is first interpolated by the linear-phase FIR
    ``fir`` (zero stuffing + low pass, gain ``upsample``), the IIR ``sos`` is
    run at the internal rate and every ``upsample``-th sample is kept.  No
    decimation filter is needed: the FIR has already removed the images and
    the IIR, being linear and time invariant, creates no new frequencies.

    The effective response at the input rate is
    ``freqz(fir, f, fs_internal) * sosfreqz(sos, f, fs_internal) / upsample``
    (zero stuffing scales the baseband by 1/upsample); the FIR
    adds a pure delay of ``delay_samples`` input samples (0 when
    ``upsample == 1``), as an oversampling instrument would.

    Attributes
    ----------
    name : str
        Weighting name.
    fs_hz : float
        Sample rate of the signals the filter is applied to.
    upsample : int
        Internal oversampling factor (>= 1).
    fs_internal_hz : float
        Rate at which ``sos`` runs.
    sos : numpy.ndarray
        Second-order sections of the IIR weighting at ``fs_internal_hz``.
    fir : numpy.ndarray or None
        Interpolation FIR at ``fs_internal_hz`` (None when ``upsample == 1``).
    delay_samples : int
        Pure delay of the FIR stage, in input samples.
    """

    name: str
    fs_hz: float
    upsample: int
    fs_internal_hz: float
    sos: np.ndarray
    fir: np.ndarray | None
    delay_samples: int

    def apply(self, x, axis: int = -1) -> np.ndarray:
        """Filter ``x`` causally from rest along ``axis``.

        Parameters
        ----------
        x : array_like
            Finite samples at ``fs_hz``.
        axis : int, optional
            Time axis (default last).

        Returns
        -------
        numpy.ndarray
            Weighted signal, same shape as ``x``.
        """
        x = np.asarray(x, dtype=float)
        if x.ndim == 0 or x.shape[axis] == 0:
            raise ValueError("x must have at least one sample along axis")
        if not np.all(np.isfinite(x)):
            raise ValueError("x must be finite")
        if self.fir is None:
            return signal.sosfilt(self.sos, x, axis=axis)
        n = x.shape[axis]
        u = signal.upfirdn(self.fir, x, up=self.upsample, axis=axis)
        # upfirdn is causal from index 0; keep the n*L samples aligned with x.
        u = np.take(u, np.arange(n * self.upsample), axis=axis)
        y = signal.sosfilt(self.sos, u, axis=axis)
        return np.take(y, np.arange(0, n * self.upsample, self.upsample), axis=axis)

    def response(self, f_hz) -> np.ndarray:
        """Complex frequency response of the digital filter at ``f_hz``.

        Parameters
        ----------
        f_hz : array_like
            Frequencies in Hz, 0 <= f <= fs_hz / 2.

        Returns
        -------
        numpy.ndarray
            Complex response including the FIR delay.
        """
        f = _as_frequencies(f_hz)
        if np.any(f > self.fs_hz / 2.0):
            raise ValueError(f"f_hz must be <= fs_hz/2 = {self.fs_hz / 2.0:g} Hz")
        flat = np.atleast_1d(f).ravel()
        _, h = signal.sosfreqz(self.sos, worN=flat, fs=self.fs_internal_hz)
        if self.fir is not None:
            _, hf = signal.freqz(self.fir, worN=flat, fs=self.fs_internal_hz)
            # Zero stuffing scales the baseband by 1/L; the FIR gain L restores it.
            h = h * hf / self.upsample
        return h.reshape(f.shape)


def _validate_fs(fs_hz: float, arg: str = "fs_hz") -> float:
    try:
        fs = float(fs_hz)
    except (TypeError, ValueError):
        raise ValueError(f"{arg} must be a number >= {MIN_SAMPLE_RATE_HZ:g} Hz") from None
    # The tiny slack accepts a rate estimated from a float time grid.
    if not math.isfinite(fs) or fs < MIN_SAMPLE_RATE_HZ * (1.0 - 1e-9):
        raise ValueError(f"{arg} must be finite and >= {MIN_SAMPLE_RATE_HZ:g} Hz, got {fs_hz!r}")
    return fs


def weighting_filter(name: str, fs_hz: float) -> WeightingFilter:
    """Design the causal digital filter of an ISO 2631-1 weighting.

    Method: each analog section (high pass, low pass, a-v transition, upward
    step) is mapped by the bilinear transform, pre-warped at the section's
    pole frequency, into one second-order section.  Because bilinear warping
    is only negligible well below Nyquist, the IIR runs at an internal rate
    of at least 50 x the top design frequency (4 kHz for Wk/Wd, 200 Hz for
    Wf); a lower ``fs_hz`` is raised to it by an integer factor with a
    causal Kaiser-window interpolation FIR (80 dB) whose pass band covers the
    design band and whose stop band starts at the first image of its top
    edge, so images leak back at <= 1e-4.  Above the design band the
    response is only approximate (interpolator transition band, bilinear
    warping), where the weightings are already small.  The
    result matches :func:`weighting_gain` within 1 % over 0.1-80 Hz (Wk, Wd)
    and 0.02-4 Hz (Wf) for any ``fs_hz >= 250``.

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"`` or ``"Wf"`` (case-insensitive).
    fs_hz : float
        Sample rate of the signals to filter, >= 250 Hz.

    Returns
    -------
    WeightingFilter
        Object with ``.apply(x)``, ``.response(f)``, ``.sos`` and ``.fir``.

    Raises
    ------
    ValueError
        Unknown name or ``fs_hz < 250``.
    """
    key = _canonical_name(name)
    fs = _validate_fs(fs_hz)
    f_top = WEIGHTINGS[key].design_f_max_hz
    upsample = max(1, math.ceil(_OVERSAMPLE_FACTOR * f_top / fs))
    fs_int = upsample * fs

    sos_list = []
    for b, a in _analog_sections(key):
        z, p, k = signal.tf2zpk(b, a)
        # Pre-warp so the digital section is exact at its pole frequency.
        w0 = math.sqrt(a[-1] / a[0])
        fs_warp = w0 / (2.0 * math.tan(w0 / (2.0 * fs_int)))
        zd, pd, kd = signal.bilinear_zpk(z, p, k, fs_warp)
        sos_list.append(signal.zpk2sos(zd, pd, kd))
    sos = np.vstack(sos_list)

    fir = None
    delay = 0
    if upsample > 1:
        # Pass band to f_top, stop band from its first image fs - f_top.
        width = (fs - 2.0 * f_top) / (fs_int / 2.0)
        numtaps, beta = signal.kaiserord(_FIR_ATTENUATION_DB, width)
        # Odd length with a delay of a whole number of input samples.
        delay = math.ceil((numtaps - 1) / (2 * upsample))
        numtaps = 2 * delay * upsample + 1
        fir = upsample * signal.firwin(numtaps, fs / 2.0, window=("kaiser", beta), fs=fs_int)
    return WeightingFilter(key, fs, upsample, fs_int, sos, fir, delay)


def apply_weighting(name: str, a, fs_hz: float) -> np.ndarray:
    """Weight an acceleration time signal with an ISO 2631-1 weighting.

    Causal filtering from rest, as a measuring instrument does (see
    :func:`weighting_filter` for the method).

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"`` or ``"Wf"``.
    a : array_like
        Acceleration samples (m/s^2) along the last axis, finite.
    fs_hz : float
        Sample rate, >= 250 Hz.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration (m/s^2), same shape as ``a``.
    """
    return weighting_filter(name, fs_hz).apply(a)


def weighted_rms_from_psd(name: str, f_hz, psd) -> float:
    """Weighted r.m.s. from a one-sided acceleration PSD.

    Computes sqrt( integral |W(f)|^2 G(f) df ) by the trapezoid rule on the
    given grid.

    Parameters
    ----------
    name : str
        ``"Wk"``, ``"Wd"`` or ``"Wf"``.
    f_hz : array_like
        Strictly increasing frequencies (Hz), >= 0, at least 2 points.
    psd : array_like
        One-sided acceleration PSD G(f) (m^2/s^4/Hz), finite and >= 0, same
        length as ``f_hz``.

    Returns
    -------
    float
        Weighted r.m.s. acceleration (m/s^2).
    """
    f = _as_frequencies(f_hz)
    g = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2:
        raise ValueError("f_hz must be a 1-D array with at least 2 points")
    if np.any(np.diff(f) <= 0):
        raise ValueError("f_hz must be strictly increasing")
    if g.shape != f.shape:
        raise ValueError(f"psd must have the same shape as f_hz {f.shape}, got {g.shape}")
    if not np.all(np.isfinite(g)) or np.any(g < 0):
        raise ValueError("psd must be finite and >= 0")
    w2 = weighting_gain(name, f) ** 2
    return float(math.sqrt(max(trapezoid(w2 * g, f), 0.0)))


# ---------------------------------------------------------------------------
# Comfort classes (ISO 2631-1 Annex C.2.3) and exposure limits
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ComfortBand:
    """One verbal comfort class of ISO 2631-1 Annex C.

    ``iso_lower``/``iso_upper`` are the (overlapping) ranges printed in the
    standard; ``lower``/``upper`` are the non-overlapping thresholds used by
    :func:`comfort_class` (lower inclusive, upper exclusive).  ``math.inf``
    marks an open upper end.
    """

    label: str
    iso_lower: float
    iso_upper: float
    lower: float
    upper: float


COMFORT_BANDS: tuple[ComfortBand, ...] = (
    ComfortBand("not uncomfortable", 0.0, 0.315, 0.0, 0.315),
    ComfortBand("a little uncomfortable", 0.315, 0.63, 0.315, 0.63),
    ComfortBand("fairly uncomfortable", 0.5, 1.0, 0.63, 1.0),
    ComfortBand("uncomfortable", 0.8, 1.6, 1.0, 1.6),
    ComfortBand("very uncomfortable", 1.25, 2.5, 1.6, 2.5),
    ComfortBand("extremely uncomfortable", 2.0, math.inf, 2.5, math.inf),
)

#: EU Directive 2002/44/EC whole-body daily exposure values.
EU_A8_ACTION = 0.5      # m/s^2
EU_A8_LIMIT = 1.15      # m/s^2
EU_VDV_ACTION = 9.1     # m/s^1.75
EU_VDV_LIMIT = 21.0     # m/s^1.75
#: ISO 2631-1 Annex D: percent of a mixed adult population who may vomit per m/s^1.5.
MSI_K_M = 1.0 / 3.0
#: ISO 2631-1 6.2.1: above this crest factor the basic (r.m.s.) method may
#: underestimate, and VDV should be reported as well.
CREST_FACTOR_BASIC_LIMIT = 9.0


def comfort_class(a_w: float) -> str:
    """ISO 2631-1 Annex C verbal comfort class of a weighted r.m.s. value.

    The standard's ranges overlap (e.g. 0.5-1 "fairly uncomfortable" and
    0.8-1.6 "uncomfortable"); this function uses the deterministic
    thresholds 0.315, 0.63, 1.0, 1.6 and 2.5 m/s^2, each value belonging to
    the higher class at a threshold.  See :data:`COMFORT_BANDS`.

    Parameters
    ----------
    a_w : float
        Frequency-weighted r.m.s. acceleration (m/s^2), finite and >= 0.

    Returns
    -------
    str
        One of the ``COMFORT_BANDS`` labels.
    """
    try:
        v = float(a_w)
    except (TypeError, ValueError):
        raise ValueError("a_w must be a finite number >= 0 m/s^2") from None
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"a_w must be finite and >= 0 m/s^2, got {a_w!r}")
    for band in COMFORT_BANDS:
        if v < band.upper:
            return band.label
    return COMFORT_BANDS[-1].label  # unreachable: last upper is inf


def _exposure_status(value: float, action: float, limit: float) -> str:
    if value > limit:
        return "above limit value"
    if value > action:
        return "above action value"
    return "below action value"


# ---------------------------------------------------------------------------
# Ride metrics
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RideComfort:
    """Ride metrics of a seat vertical acceleration record (ISO 2631-1).

    Attributes
    ----------
    duration_s, fs_hz : float
        Measured duration (N samples x dt) and sample rate.
    a_w : float
        Wk-weighted r.m.s. acceleration (m/s^2).
    peak : float
        Peak |a_w(t)| (m/s^2).
    crest_factor : float
        peak / a_w (0 for a silent record).
    basic_method_sufficient : bool
        crest factor <= 9 (ISO 2631-1 6.2.1).
    vdv : float
        Vibration dose value over the record (m/s^1.75), Wk-weighted.
    vdv_exposure : float
        VDV extrapolated to the exposure, vdv (T_exp/T_meas)^(1/4).
    msdv : float
        Motion sickness dose value over the record (m/s^1.5), Wf-weighted.
    msdv_exposure : float
        MSDV extrapolated to the exposure, msdv (T_exp/T_meas)^(1/2).
    motion_sickness_incidence_pct : float
        K_m * msdv_exposure with K_m = 1/3 (percent who may vomit, ISO
        2631-1 Annex D, mixed adult population), clipped to 100 %.
    motion_sickness_incidence_record_pct : float
        Same, for the measured record only (K_m * msdv).
    comfort : str
        Annex C verbal class of ``a_w`` (see :func:`comfort_class`).
    exposure_hours : float
        Daily exposure duration used for A(8) and the extrapolations.
    a8 : float
        A(8) = a_w sqrt(T_exp / 8 h) (m/s^2).
    a8_exceeds_action, a8_exceeds_limit : bool
        A(8) > 0.5 m/s^2 / > 1.15 m/s^2 (Directive 2002/44/EC).
    vdv_exceeds_action, vdv_exceeds_limit : bool
        vdv_exposure > 9.1 / > 21 m/s^1.75.
    a8_status, vdv_status : str
        "below action value", "above action value" or "above limit value".
    """

    duration_s: float
    fs_hz: float
    a_w: float
    peak: float
    crest_factor: float
    basic_method_sufficient: bool
    vdv: float
    vdv_exposure: float
    msdv: float
    msdv_exposure: float
    motion_sickness_incidence_pct: float
    motion_sickness_incidence_record_pct: float
    comfort: str
    exposure_hours: float
    a8: float
    a8_exceeds_action: bool
    a8_exceeds_limit: bool
    vdv_exceeds_action: bool
    vdv_exceeds_limit: bool
    a8_status: str
    vdv_status: str


def _validate_time_signal(t, a) -> tuple[np.ndarray, np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("t must be a 1-D array with at least 2 samples")
    if a.shape != t.shape:
        raise ValueError(f"a must have the same shape as t {t.shape}, got {a.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t must be finite")
    if not np.all(np.isfinite(a)):
        raise ValueError("a must be finite")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("t must be strictly increasing")
    dt_mean = (t[-1] - t[0]) / (t.size - 1)
    # Relative slack covers the rounding of arange/linspace grids.
    if np.max(np.abs(dt - dt_mean)) > 1e-6 * dt_mean:
        raise ValueError("t must be uniformly spaced (relative spacing error <= 1e-6)")
    fs = _validate_fs(1.0 / dt_mean, "sample rate 1/dt of t")
    return t, a, fs


def ride_comfort(t, a, exposure_hours: float = 8.0, *, settle_s: float = 0.0) -> RideComfort:
    """ISO 2631-1 ride metrics of a seat vertical acceleration record.

    The Wk and Wf filters start from rest at ``t[0]``, as an instrument
    switched on at the start of the record.  By default nothing is
    discarded; ``settle_s`` excludes an initial segment of the *weighted*
    signals from every metric (useful for simulated records whose start is
    a filter or model transient: the slowest weighting modes decay with time
    constants of about 0.6 s for Wk and 2.8 s for Wf).  Integrals are sums
    over the analysed samples times dt; the measured duration is
    (number of analysed samples) x dt.

    Parameters
    ----------
    t : array_like
        Uniform, strictly increasing time grid (s), >= 2 samples, sample rate
        1/dt >= 250 Hz.
    a : array_like
        Seat vertical acceleration (m/s^2), finite, same length as ``t``.
    exposure_hours : float, optional
        Daily exposure duration in hours, 0 < T_exp <= 24 (default 8).
    settle_s : float, optional
        Initial settling time (s) excluded from the metrics, >= 0 and leaving
        at least 2 samples (default 0).

    Returns
    -------
    RideComfort
        Frozen dataclass of metrics (see its docstring).

    Raises
    ------
    ValueError
        Bad ``t``, ``a`` or ``exposure_hours``.
    """
    t, a, fs = _validate_time_signal(t, a)
    try:
        t_exp_h = float(exposure_hours)
    except (TypeError, ValueError):
        raise ValueError("exposure_hours must be a number in (0, 24]") from None
    if not math.isfinite(t_exp_h) or not 0.0 < t_exp_h <= 24.0:
        raise ValueError(f"exposure_hours must be in (0, 24] h, got {exposure_hours!r}")

    dt = 1.0 / fs
    try:
        settle = float(settle_s)
    except (TypeError, ValueError):
        raise ValueError("settle_s must be a number >= 0 s") from None
    if not math.isfinite(settle) or settle < 0.0:
        raise ValueError(f"settle_s must be finite and >= 0 s, got {settle_s!r}")
    # Small slack so that settle_s = k*dt drops exactly k samples.
    n_skip = math.ceil(settle * fs - 1e-6)
    if a.size - n_skip < 2:
        raise ValueError(
            f"settle_s must leave at least 2 samples: it must be < {(a.size - 2) * dt:g} s"
        )
    duration = (a.size - n_skip) * dt
    t_exp_s = t_exp_h * 3600.0

    awk = weighting_filter("Wk", fs).apply(a)[n_skip:]
    awf = weighting_filter("Wf", fs).apply(a)[n_skip:]

    a_w = float(math.sqrt(np.mean(awk * awk)))
    peak = float(np.max(np.abs(awk)))
    crest = peak / a_w if a_w > 0.0 else 0.0
    vdv = float((np.sum(awk**4) * dt) ** 0.25)
    msdv = float(math.sqrt(np.sum(awf * awf) * dt))

    vdv_exp = vdv * (t_exp_s / duration) ** 0.25
    msdv_exp = msdv * math.sqrt(t_exp_s / duration)
    a8 = a_w * math.sqrt(t_exp_h / 8.0)

    return RideComfort(
        duration_s=duration,
        fs_hz=fs,
        a_w=a_w,
        peak=peak,
        crest_factor=crest,
        basic_method_sufficient=crest <= CREST_FACTOR_BASIC_LIMIT,
        vdv=vdv,
        vdv_exposure=vdv_exp,
        msdv=msdv,
        msdv_exposure=msdv_exp,
        # A population percentage cannot exceed 100 %.
        motion_sickness_incidence_pct=min(100.0, MSI_K_M * msdv_exp),
        motion_sickness_incidence_record_pct=min(100.0, MSI_K_M * msdv),
        comfort=comfort_class(a_w),
        exposure_hours=t_exp_h,
        a8=a8,
        a8_exceeds_action=a8 > EU_A8_ACTION,
        a8_exceeds_limit=a8 > EU_A8_LIMIT,
        vdv_exceeds_action=vdv_exp > EU_VDV_ACTION,
        vdv_exceeds_limit=vdv_exp > EU_VDV_LIMIT,
        a8_status=_exposure_status(a8, EU_A8_ACTION, EU_A8_LIMIT),
        vdv_status=_exposure_status(vdv_exp, EU_VDV_ACTION, EU_VDV_LIMIT),
    )
