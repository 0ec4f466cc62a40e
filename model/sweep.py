"""Ride metrics of several variants over a range of speeds, and the highest safe speed.

Everything goes through the frequency domain: the transfer matrix H_i of each
variant does not depend on speed, so it is computed once; each speed changes
only the axle delays s_i/v and the road.

* A random road (an ISO 8608 class letter or a :class:`~model.road.RandomRoad`)
  gives the stationary Gaussian metrics of :mod:`model.spectral` at every
  speed from one integration grid.
* A road defined in distance (:class:`~model.road.Bump`,
  :class:`~model.road.ProfileRoad`) is crossed once at every speed: the
  feature under axle 1 is transformed by one FFT per speed, multiplied by the
  delayed sum Σ_i H_i e^{−sτ_i} and brought back to time by an inverse FFT,
  all speeds at once (:mod:`model._sweep_profile`).

:func:`~model.sweep_results.max_safe_speed` turns the per-speed metrics into the highest speed
that is both comfortable and keeps every tire on the ground; the result types are in
:mod:`model.sweep_results`.

Pure numerics: numpy and scipy.
"""

from __future__ import annotations

import threading
import time
from typing import Sequence

import numpy as np

from . import _checks
from ._sweep_profile import MAX_RECORD_TIME, profile_crossings
from .comfort import comfort_class
from .loads import static_axle_loads
from .road import DistanceRoad, RandomRoad, TimeRoad
from .spectral import CORE_OUTPUTS, random_road_band, random_road_spectra
from .stochastic import N_POINTS_RANGE, stationary_msdv, stationary_vdv
from .sweep_results import DEFAULT_COMFORT_THRESHOLD, SpeedLimit, SpeedSweep, VariantSweep, max_safe_speed

__all__ = [
    "DEFAULT_COMFORT_THRESHOLD",
    "SpeedLimit",
    "max_safe_speed",
    "VariantSweep",
    "SpeedSweep",
    "speed_sweep",
]

def _variant_result(variant, speeds, a_w, a_wf, vdv, msdv, dlc, imb_dyn, min_total, static, threshold, record=None,
                    light_share=None, light=()):
    S = static.forces
    if light_share is None:
        light_share = {"a_w": np.zeros(speeds.size), "dlc": np.zeros(speeds.size)}
    margin = np.min(min_total / S[None, :], axis=1)
    return VariantSweep(
        variant=variant,
        speeds=speeds,
        a_w=a_w,
        a_wf=a_wf,
        vdv=vdv,
        msdv=msdv,
        comfort=tuple(comfort_class(x) for x in a_w),
        dlc=dlc,
        worst_dlc=dlc.max(axis=1),
        imbalance_dynamic_rms=imb_dyn,
        imbalance_static=float((S[1] - S[2]) / static.mean_rear),
        min_total_load=min_total,
        tires_on_ground=np.all(min_total > 0, axis=1),
        comfort_ok=a_w < threshold,
        tire_margin=margin,
        static=static,
        limit=max_safe_speed(speeds, a_w, margin, threshold),
        record_duration=record,
        light_share=light_share,
        light_modes=tuple(light),
    )


def _random_sweep_variant(model, speeds, road_class, lo, hi, n_points, route_length, threshold) -> VariantSweep:
    spectra = random_road_spectra(model, road_class, speeds, lo, hi, n_points, CORE_OUTPUTS)
    static = static_axle_loads(model)
    S = static.forces
    tire = np.column_stack([spectra.rms(n) for n in ("F_t1", "F_t2", "F_t3")])
    a_w, a_wf = spectra.rms("Wk·a_z_s"), spectra.rms("Wf·a_z_s")
    T = route_length / speeds
    share = spectra.light_share()  # (n_s, n_ch); only the few grid cells of the light bands
    channel = {name: j for j, name in enumerate(spectra.channels)}
    light_share = {
        "a_w": share[:, channel["Wk·a_z_s"]],
        "dlc": share[:, [channel[n] for n in ("F_t1", "F_t2", "F_t3")]].max(axis=1),
    }
    return _variant_result(
        model.variant, speeds, a_w, a_wf,
        stationary_vdv(a_w, T), stationary_msdv(a_wf, T),
        tire / S[None, :], spectra.rms("F_t2−F_t3") / static.mean_rear,
        S[None, :] - 3.0 * tire, static, threshold, None, light_share, spectra.light_modes,
    )


def _random_sweep_on(model, road_class, speeds, lo, hi, n_points, route_length, threshold) -> VariantSweep:
    """:func:`_random_sweep_variant` with the road second, as :func:`_once` calls it."""
    return _random_sweep_variant(model, speeds, road_class, lo, hi, n_points, route_length, threshold)


def _profile_sweep_variant(model, road, speeds, dt, lead_time, settle_time, phase, threshold,
                           record_time=None) -> VariantSweep:
    """One crossing of a distance road at every speed, by FFT, from rest (:mod:`model._sweep_profile`)."""
    c = profile_crossings(model, road, speeds, dt, lead_time, settle_time, phase, record_time)
    return _variant_result(model.variant, speeds, c.a_w, c.a_wf, c.vdv, c.msdv, c.dlc, c.imbalance, c.min_total_load,
                           c.static, threshold, c.record, c.light_share, c.light_modes)


#: Sweeps of a variant already computed, newest last: (settings key, model, road, result).  The road is kept so
#: that an id in a key cannot be reused by another object.  A few dozen designs (a class on one server).
_SWEEPS: list[tuple] = []
_SWEEPS_KEPT = 32
_SWEEPS_LOCK = threading.Lock()


def _road_key(road):
    """A road by value when it is a value (a Bump, a seeded RandomRoad, a class letter), else by identity."""
    if isinstance(road, RandomRoad) and road.seed is None:
        return ("id", id(road))  # fresh entropy: equal fields, different roads
    try:
        hash(road)
    except TypeError:  # a ProfileRoad holds arrays
        return ("id", id(road))
    return ("value", road)


def _once(sweep, model, road, speeds, *args) -> VariantSweep:
    """``sweep(model, road, speeds, *args)``, computed once per model (by what it computes), road and settings.

    Every session showing a design on a road shares its sweep, and a parameter
    a variant does not read (k_Ls in 8dof) leaves that variant's sweep as it was
    (:meth:`~model.system.TruckModel.equivalent`).
    """
    key = (sweep.__name__, _road_key(road), tuple(np.asarray(speeds, float).tolist()), args)

    def found(entry) -> bool:
        k, m, r, _ = entry
        return k == key and (key[1][0] == "value" or r is road) and (m is model or m.equivalent(model))

    with _SWEEPS_LOCK:
        hit = next((i for i, entry in enumerate(_SWEEPS) if found(entry)), None)
        if hit is not None:
            entry = _SWEEPS.pop(hit)
            _SWEEPS.append(entry)
            return entry[3]
    result = sweep(model, road, speeds, *args)
    with _SWEEPS_LOCK:
        _SWEEPS.append((key, model, road, result))
        del _SWEEPS[:-_SWEEPS_KEPT]
    return result


def speed_sweep(
    parameters=None,
    variants: Sequence[str] = ("8dof", "9dof"),
    speeds=None,
    road="C",
    comfort_threshold: float = DEFAULT_COMFORT_THRESHOLD,
    route_length: float = 10_000.0,
    *,
    n_min: float | None = None,
    n_max: float | None = None,
    n_points: int = 2000,
    dt: float = 0.004,
    lead_time: float = 1.0,
    settle_time: float = 5.0,
    weighting_phase: str | None = None,
    record_time: float | None = None,
) -> SpeedSweep:
    """Seat comfort, motion sickness and tire loads of several variants over a range of speeds.

    Everything goes through the frequency domain: H_i(f) is computed once per
    variant; each speed changes only the axle delays s_i/v and the road
    spectrum.

    Random road (``road`` a class letter or a :class:`~model.road.RandomRoad`,
    of which only the class and band matter).  Stationary Gaussian response
    on the ISO 8608 band n_min..n_max (see
    :func:`~model.stochastic.random_road_response`): a_w = σ of the
    Wk-weighted seat acceleration, a_wf of the Wf-weighted one; over the
    travel time T = route_length / v, VDV = a_w·(3T)^¼ (Gaussian: E[a⁴] = 3σ⁴)
    and MSDV = a_wf·√T.  A tire counts as "on the ground" when S_i − 3σ_i > 0,
    i.e. DLC < 1/3 (a Gaussian load then drops below zero less than 0.13 % of
    the time).

    Road defined in distance (``road`` a :class:`~model.road.Bump` or
    :class:`~model.road.ProfileRoad`: anything with ``height_at`` and
    ``extent``).  The truck starts at rest on level road at the height where
    the feature starts, x_start = ``road.extent[0]``; axle 1 reaches x_start
    ``lead_time`` after the start at every speed (so a bump's own ``start``
    does not matter), and the record runs until ``settle_time`` after axle 3
    has left the feature, T_rec = lead_time + (feature length + s_3)/v +
    settle_time.  The road under axle 1 is sampled at ``dt`` for every speed
    and transformed by one FFT; the responses return to time by an inverse
    FFT, all speeds at once.  An exponential window e^{−σt} (wrap-around
    attenuated 1e-6) stops lightly damped ringing from wrapping onto the start
    of the periodic FFT record, which is padded 20 s beyond the longest
    record.  The ISO weightings are applied in the frequency domain:
    ``weighting_phase="zero"`` (default without ``record_time``) multiplies
    by ``|W(f)|``, a zero-phase, non-causal filter; ``"causal"`` (default with
    ``record_time``) by the complex analog W(j2πf), as an instrument would.
    The weighted energy, and so a_w and MSDV, is the same for both
    (Parseval); VDV (fourth power) depends on the phase.  VDV and
    MSDV are doses of the whole crossing; a_w = sqrt(weighted energy / T_rec).
    DLC, the imbalance and the minimum total tire load (lift-off when
    <= 0) are taken over the record.

    One record for sweep and run: with ``record_time`` every speed's record
    is exactly [0, record_time] (axle 1 still meets the feature at
    ``lead_time``; ``settle_time`` is not used), and every metric is taken
    over that record's samples t_k = k·dt <= record_time, as for a time
    simulation of that duration: a_w = sqrt(mean of the Wk-weighted seat
    acceleration²), a_wf likewise, VDV and MSDV sums over the record, DLC
    the record r.m.s. over S_i.  The weightings are then causal unless
    ``weighting_phase`` says otherwise: a record cut off at a fixed time
    keeps only what a causal filter has put into it (the zero-phase Wf
    differs by about 0.5 % over 25 s, VDV by 2 %).  So
    ``speed_sweep(p, ..., road=bump, record_time=duration,
    lead_time=start_time, dt=run_dt)`` gives, at the run's speed, the a_w,
    a_wf, VDV and MSDV of ``model.comfort.ride_comfort`` and the DLC of
    ``model.loads.tire_load_report`` of ``simulate`` on
    ``time_grid(duration, run_dt)`` (to a few 1e-4: the run's weightings are
    digital filters).  A record shorter than the crossing cuts it off, as
    the run would.  Without ``record_time`` (the default) the record ends
    ``settle_time`` after axle 3 leaves the feature and a_w is the weighted
    energy of the whole crossing over that duration.

    Light damping.  Each :class:`VariantSweep` carries ``light_share``, the
    share of the variance (random road) or energy (profile) of a_w and of
    the tire loads (the worst tire) in the bands f_d·(1 ± 3ζ) of its lightly
    damped modes (ζ < 0.02), and ``light_flags``, that share >= 0.10.

    Parameters
    ----------
    parameters : TruckParameters, optional
        Default: the T810 estimate.
    variants : sequence of str
        Any of "8dof", "9dof-paper", "9dof", "10dof".
    speeds : array_like, optional
        Strictly increasing, m/s, in (0, 100]; default 50 speeds 2..30 m/s.
    road : str, RandomRoad, Bump or ProfileRoad
        ISO 8608 class "A".."H" (default "C"), a random road, or a road
        defined in distance.  A :class:`~model.road.TimeRoad` is the same at
        every speed and cannot be swept.
    comfort_threshold : float
        a_w limit, m/s² (default 0.63, top of "a little uncomfortable").
    route_length : float
        Random road: distance driven for VDV/MSDV, m, in (0, 1e7].
    n_min, n_max : float, optional
        Class letter: spatial band, cycles/m (default ISO 8608's
        0.011..2.83).  A RandomRoad carries its own band: do not give them.
    n_points : int
        Random road: log-grid points over the swept band, in [200, 200000].
    dt : float
        Profile: sampling step, s, in (0, 0.02].
    lead_time, settle_time : float
        Profile: time before axle 1 meets the feature and after axle 3
        leaves it, s, in [0, 600].
    weighting_phase : {"zero", "causal"}, optional
        Profile: how the weightings are applied (see above); default "zero",
        or "causal" with ``record_time``.
    record_time : float, optional
        Profile: the record length of every speed, s, in [dt, 3600]
        (default: lead_time + crossing + settle_time).  Not for a random road.

    Returns
    -------
    SpeedSweep
        ``sweep["9dof"].a_w``, ``.worst_dlc``, ``.limit.speed``, ...

    Raises
    ------
    ValueError
        For a bad argument (the message names it), an unknown variant, a
        road that cannot be swept in speed, or, on a random road, an undamped
        mode (ζ < 1e-6) inside the road's band, whose variance is infinite
        (see :func:`model.modal.check_random_road_damping`).
    """
    from .parameters import TruckParameters
    from .system import build_model

    start = time.perf_counter()
    parameters = TruckParameters() if parameters is None else parameters
    if isinstance(variants, str):
        variants = (variants,)
    variants = tuple(dict.fromkeys(variants))
    if not variants:
        raise ValueError("variants must name at least one variant")
    v = _checks.speeds(np.linspace(2.0, 30.0, 50) if speeds is None else speeds)
    threshold = _checks.positive(comfort_threshold, "comfort_threshold", "m/s²", 100.0)
    models = {name: build_model(parameters, name) for name in variants}

    if isinstance(road, (str, RandomRoad)):
        if record_time is not None:
            raise ValueError("record_time applies to a road defined in distance (Bump, ProfileRoad); "
                             "a random-road sweep is stationary (its VDV/MSDV use route_length)")
        cls, lo, hi = random_road_band(road, n_min, n_max)
        road = road if isinstance(road, RandomRoad) else cls
        n_points = _checks.integer(n_points, "n_points", *N_POINTS_RANGE)
        route = _checks.positive(route_length, "route_length", "m", 1e7)
        kind = "random road"
        results = {
            name: _once(_random_sweep_on, m, cls, v, lo, hi, n_points, route, threshold) for name, m in models.items()
        }
    elif isinstance(road, DistanceRoad):
        dt = _checks.positive(dt, "dt", "s", 0.02)
        lead_time = _checks.nonnegative(lead_time, "lead_time", "s", 600.0)
        settle_time = _checks.nonnegative(settle_time, "settle_time", "s", 600.0)
        if weighting_phase is None:
            weighting_phase = "zero" if record_time is None else "causal"
        _checks.choice(weighting_phase, "weighting_phase", ("zero", "causal"))
        if record_time is not None:
            record_time = _checks.number(record_time, "record_time", "s", low=dt, high=MAX_RECORD_TIME)
        route, kind = None, "profile"
        results = {
            name: _once(_profile_sweep_variant, m, road, v, dt, lead_time, settle_time, weighting_phase, threshold, record_time)
            for name, m in models.items()
        }
    elif isinstance(road, TimeRoad):
        raise ValueError("road: a time-history road (TimeRoad) is the same at every speed and cannot be swept in speed")
    else:
        raise ValueError(
            f"road must be an ISO 8608 class letter 'A'..'H', a RandomRoad, or a road defined in distance "
            f"(Bump, ProfileRoad); got {road!r}"
        )
    return SpeedSweep(
        speeds=v,
        road=road,
        kind=kind,
        comfort_threshold=threshold,
        route_length=route,
        results=results,
        elapsed=time.perf_counter() - start,
    )
