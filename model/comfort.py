"""ISO 2631-1 whole-body ride metrics and the EU 2002/44/EC daily exposure.

Weighted r.m.s., crest factor, VDV, MSDV, motion-sickness incidence and the
Annex C comfort class of a seat acceleration record; A(8) and the VDV action
and limit values.  The weightings themselves are in :mod:`model.weighting`.

Units: SI throughout (s, Hz, m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from .weighting import validate_sample_rate, weighting_filter

__all__ = [
    "ComfortBand",
    "COMFORT_BANDS",
    "comfort_class",
    "EU_A8_ACTION",
    "EU_A8_LIMIT",
    "EU_VDV_ACTION",
    "EU_VDV_LIMIT",
    "MSI_K_M",
    "CREST_FACTOR_BASIC_LIMIT",
    "RideComfort",
    "ride_comfort",
]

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

    Attributes
    ----------
    label : str
        The class, e.g. ``"a little uncomfortable"``.
    iso_lower, iso_upper : float
        The range printed in the standard, a_w in m/s².
    lower, upper : float
        The thresholds :func:`comfort_class` uses, a_w in m/s².
    """

    label: str
    iso_lower: float
    iso_upper: float
    lower: float
    upper: float


#: The comfort classes of ISO 2631-1 Annex C by a_w, in order; :func:`comfort_class` picks one.
COMFORT_BANDS: tuple[ComfortBand, ...] = (
    ComfortBand("not uncomfortable", 0.0, 0.315, 0.0, 0.315),
    ComfortBand("a little uncomfortable", 0.315, 0.63, 0.315, 0.63),
    ComfortBand("fairly uncomfortable", 0.5, 1.0, 0.63, 1.0),
    ComfortBand("uncomfortable", 0.8, 1.6, 1.0, 1.6),
    ComfortBand("very uncomfortable", 1.25, 2.5, 1.6, 2.5),
    ComfortBand("extremely uncomfortable", 2.0, math.inf, 2.5, math.inf),
)

#: EU Directive 2002/44/EC whole-body daily exposure action value, A(8) [m/s²].
EU_A8_ACTION = 0.5
#: EU Directive 2002/44/EC whole-body daily exposure limit value, A(8) [m/s²].
EU_A8_LIMIT = 1.15
#: EU Directive 2002/44/EC whole-body exposure action value, VDV [m/s^1.75].
EU_VDV_ACTION = 9.1
#: EU Directive 2002/44/EC whole-body exposure limit value, VDV [m/s^1.75].
EU_VDV_LIMIT = 21.0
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
    v = _checks.nonnegative(a_w, "a_w", "m/s²")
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
    duration, fs_hz : float
        Measured duration (N samples x dt) and sample rate.
    a_w : float
        Wk-weighted r.m.s. acceleration (m/s^2).
    peak : float
        Peak ``|a_w(t)|`` (m/s^2).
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

    duration: float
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
    t, dt = _checks.time_grid(t)
    a = np.asarray(a, dtype=float)
    if a.shape != t.shape:
        raise ValueError(f"a must have the same shape as t {t.shape}, got {a.shape}")
    a = _checks.array(a, "a", "m/s²")
    fs = validate_sample_rate(1.0 / dt, "sample rate 1/dt of t")
    return t, a, fs


def ride_comfort(t, a, exposure_hours: float = 8.0, *, settle_time: float = 0.0) -> RideComfort:
    """ISO 2631-1 ride metrics of a seat vertical acceleration record.

    The Wk and Wf filters start from rest at ``t[0]``, as an instrument
    switched on at the start of the record.  By default nothing is
    discarded; ``settle_time`` excludes an initial segment of the *weighted*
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
    settle_time : float, optional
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
    t_exp_h = _checks.positive(exposure_hours, "exposure_hours", "h", 24.0)

    dt = 1.0 / fs
    settle = _checks.nonnegative(settle_time, "settle_time", "s")
    # Small slack so that settle_time = k*dt drops exactly k samples.
    n_skip = math.ceil(settle * fs - 1e-6)
    if a.size - n_skip < 2:
        raise ValueError(
            f"settle_time must leave at least 2 samples: it must be < {(a.size - 2) * dt:g} s"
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
        duration=duration,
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
