"""ISO 2631-1:1997 frequency weightings Wk, Wd and Wf (Annex A).

Pure numerics (numpy + scipy):

* the analog weightings as complex responses and gains;
* a causal digital implementation for time signals;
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

from . import _checks

__all__ = [
    "WeightingParams",
    "WEIGHTINGS",
    "MIN_SAMPLE_RATE_HZ",
    "weighting_response",
    "weighting_gain",
    "WeightingFilter",
    "weighting_filter",
    "apply_weighting",
    "weighted_rms_from_psd",
    "validate_sample_rate",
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
    return _checks.array(f_hz, arg, "Hz", ndim=None, min_size=0, low=0.0)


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
    """Gain ``|W(f)|`` of an ISO 2631-1 frequency weighting.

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
        x = _checks.array(x, "x", "m/s²", ndim=None)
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


def validate_sample_rate(fs_hz: float, arg: str = "fs_hz") -> float:
    # the tiny slack accepts a rate estimated from a float time grid
    fs = _checks.number(fs_hz, arg, "Hz", low=MIN_SAMPLE_RATE_HZ * (1.0 - 1e-9))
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
    fs = validate_sample_rate(fs_hz)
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
    f = _checks.array(f_hz, "f_hz", "Hz", min_size=2, low=0.0, increasing=True)
    g = np.asarray(psd, dtype=float)
    if g.shape != f.shape:
        raise ValueError(f"psd must have the same shape as f_hz {f.shape}, got {g.shape}")
    g = _checks.array(g, "psd", "unit²/Hz", low=0.0)
    w2 = weighting_gain(name, f) ** 2
    return float(math.sqrt(max(trapezoid(w2 * g, f), 0.0)))
