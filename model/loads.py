"""Tire loads: static axle loads, dynamic load coefficients, lift-off.

The models are linear about static equilibrium, so their tire-force outputs
``F_t1..F_t3`` are *dynamic* loads (+ = more compression).  The total load of
tire i is static_i + dynamic_i(t).  A real tire cannot pull on the road: once
a total load reaches zero the tire leaves the ground and the linear model (which
keeps "pulling") is outside its range of validity.  This module reports that
plainly rather than hiding it.

Pure numerics (numpy only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks

__all__ = [
    "StaticLoads",
    "static_axle_loads",
    "TireLoadReport",
    "tire_load_report",
    "tire_loads_from_signals",
]

_TIRE_OUTPUTS = ("F_t1", "F_t2", "F_t3")


@dataclass(frozen=True)
class StaticLoads:
    """Static tire loads under gravity.

    Attributes
    ----------
    forces : ndarray (3,)
        Static load on the tire of axles 1, 2, 3, N (+ = compression).
    total_weight : float
        Weight carried by the three tires, N (equals ``forces.sum()``).
    variant : str
        The variant the loads were asked for.
    source_variant : str
        The variant whose statics were solved (differs for ``9dof-paper``).
    note : str
        Empty, or why the loads come from another variant.
    """

    forces: np.ndarray
    total_weight: float
    variant: str
    source_variant: str
    note: str = ""

    @property
    def mean_rear(self) -> float:
        """Mean static load of the rear axles, (F_2 + F_3)/2, N."""
        return float(0.5 * (self.forces[1] + self.forces[2]))


def static_axle_loads(model) -> StaticLoads:
    """Static load per axle tire from gravity, through the model's statics K q = f_g.

    Parameters
    ----------
    model : TruckModel
        Any variant.  ``9dof-paper`` has no static equilibrium (its chassis
        rests on axle 1 alone and pitches freely), so its loads are those of
        the coupled ``9dof`` model built from the same parameters; ``note``
        says so.

    Returns
    -------
    StaticLoads
    """
    from .system import build_model

    source, note = model, ""
    if model.variant == "9dof-paper":
        source = build_model(model.parameters, "9dof")
        note = (
            "9dof-paper has no static equilibrium (its chassis rests on axle 1 alone); "
            "these are the static loads of the coupled 9dof model with the same parameters"
        )
    eq = source.static_equilibrium()
    forces = np.asarray(eq.tire_forces, dtype=float).copy()
    return StaticLoads(forces, float(eq.total_weight), model.variant, source.variant, note)


def _static_array(static) -> np.ndarray:
    values = static.forces if isinstance(static, StaticLoads) else static
    values = _checks.array(values, "static", "N", shape=(3,))
    if np.any(values <= 0):
        raise ValueError(
            f"static tire loads must be > 0 N (a tire with no static load is already off the ground); got {values}"
        )
    return values


@dataclass(frozen=True, eq=False)
class TireLoadReport:
    """Dynamic tire-load statistics of one time record.

    All per-axle arrays have shape (3,) for axles 1, 2, 3.

    Attributes
    ----------
    static : ndarray
        Static loads S_i, N.
    dynamic_min, dynamic_max, dynamic_rms : ndarray
        Minimum, maximum and r.m.s. (about zero, not the mean) of the dynamic
        load F_i(t), N.
    dlc : ndarray
        Dynamic load coefficient, dynamic_rms / static.
    total_min, total_max : ndarray
        Extremes of the total load S_i + F_i(t), N.
    imbalance_static : float
        (S_2 − S_3) / S̄ with S̄ = (S_2 + S_3)/2, the mean static rear load.
    imbalance_dynamic_rms : float
        r.m.s. of (F_2 − F_3)(t) / S̄ (dynamic loads only).
    imbalance_rms : float
        r.m.s. of the total-load difference ((S_2 + F_2) − (S_3 + F_3))(t) / S̄.
    imbalance_peak : float
        max ``|(S_2 + F_2) − (S_3 + F_3)|`` / S̄ over the record.
    liftoff_fraction : ndarray
        Fraction of the record duration t[-1] − t[0] during which the total
        load is <= 0 (crossings by linear interpolation between samples).
    any_liftoff_fraction : float
        Fraction of the duration during which at least one tire is off.
    liftoff_intervals : tuple of 3 tuples of (start, end) pairs, s
        When each tire is off the ground.
    valid : bool
        False once any tire lifts off in a model that lets the tire pull on
        the road (the linear one): from then on it is outside its range.
    message : str
        Plain-language verdict.
    """

    static: np.ndarray
    dynamic_min: np.ndarray
    dynamic_max: np.ndarray
    dynamic_rms: np.ndarray
    dlc: np.ndarray
    total_min: np.ndarray
    total_max: np.ndarray
    imbalance_static: float
    imbalance_dynamic_rms: float
    imbalance_rms: float
    imbalance_peak: float
    liftoff_fraction: np.ndarray
    any_liftoff_fraction: float
    liftoff_intervals: tuple[tuple[tuple[float, float], ...], ...]
    valid: bool
    message: str

    @property
    def worst_dlc(self) -> float:
        """Largest dynamic load coefficient over the three axles."""
        return float(np.max(self.dlc))


def _nonpositive_intervals(t: np.ndarray, y: np.ndarray) -> list[tuple[float, float]]:
    """Intervals where the piecewise-linear y(t) is <= 0."""
    off = y <= 0
    if not np.any(off):
        return []
    intervals = []
    edges = np.flatnonzero(np.diff(off.astype(np.int8)))  # last sample before each change
    starts = ([0] if off[0] else []) + [k + 1 for k in edges if not off[k]]
    ends = [k for k in edges if off[k]] + ([t.size - 1] if off[-1] else [])

    def crossing(k: int) -> float:
        # zero of the line through samples k and k+1 (they have opposite signs)
        return float(t[k] + (t[k + 1] - t[k]) * y[k] / (y[k] - y[k + 1]))

    for a, b in zip(starts, ends):
        start = float(t[0]) if a == 0 else crossing(a - 1)
        end = float(t[-1]) if b == t.size - 1 else crossing(b)
        intervals.append((start, end))
    return intervals


def _merged_length(intervals: list[tuple[float, float]]) -> float:
    total, current = 0.0, None
    for a, b in sorted(intervals):
        if current is None or a > current[1]:
            if current is not None:
                total += current[1] - current[0]
            current = [a, b]
        else:
            current[1] = max(current[1], b)
    if current is not None:
        total += current[1] - current[0]
    return total


def tire_loads_from_signals(t, dynamic, static, lift_off_modelled: bool = False) -> TireLoadReport:
    """Tire-load statistics of dynamic tire loads given as arrays.

    Parameters
    ----------
    t : array_like (N,)
        Increasing sample times, s (N >= 2).
    dynamic : array_like (N, 3)
        Dynamic loads F_1..F_3, N (+ = more compression).
    static : StaticLoads or array_like (3,)
        Static loads, N, each > 0.
    lift_off_modelled : bool
        The loads come from a model in which a tire leaves the road
        (``simulate_nonlinear`` with lift_off): lift-off is then part of the
        answer, not a sign that the model is outside its range.

    Returns
    -------
    TireLoadReport
        See its docstring for the exact definitions.
    """
    t = _checks.array(t, "t", "s", min_size=2, increasing=True)
    F = _checks.array(dynamic, "dynamic", "N", ndim=2, shape=(t.size, 3))
    S = _static_array(static)

    total = S + F
    rms = np.sqrt(np.mean(F**2, axis=0))
    s_bar = 0.5 * (S[1] + S[2])
    diff_dyn = F[:, 1] - F[:, 2]
    diff_tot = total[:, 1] - total[:, 2]
    duration = float(t[-1] - t[0])
    intervals = [_nonpositive_intervals(t, total[:, i]) for i in range(3)]
    fraction = np.array([sum(b - a for a, b in iv) / duration for iv in intervals])
    any_fraction = _merged_length([iv for ivs in intervals for iv in ivs]) / duration

    lifted = [i + 1 for i in range(3) if intervals[i]]
    if lifted:
        first = min(iv[0][0] for iv in intervals if iv)
        axles = ", ".join(str(a) for a in lifted)
        message = f"Tire lift-off on axle{'s' if len(lifted) > 1 else ''} {axles} (first at t = {first:.3f} s, {100 * any_fraction:.2g} % of the time)"
        if lift_off_modelled:
            message += ": modelled, the tire carries no load while it is off the road."
        else:
            message += (
                ": the linear model has left its range of validity, because it lets a tire pull on the road. "
                "Results after that instant are indicative only; the nonlinear model lets the tire leave the road."
            )
    else:
        margin = float(np.min(total / S))
        message = f"All tires stay on the ground (lowest total load {100 * margin:.0f} % of static)."
    return TireLoadReport(
        static=S,
        dynamic_min=F.min(axis=0),
        dynamic_max=F.max(axis=0),
        dynamic_rms=rms,
        dlc=rms / S,
        total_min=total.min(axis=0),
        total_max=total.max(axis=0),
        imbalance_static=float((S[1] - S[2]) / s_bar),
        imbalance_dynamic_rms=float(math.sqrt(np.mean(diff_dyn**2)) / s_bar),
        imbalance_rms=float(math.sqrt(np.mean(diff_tot**2)) / s_bar),
        imbalance_peak=float(np.max(np.abs(diff_tot)) / s_bar),
        liftoff_fraction=fraction,
        any_liftoff_fraction=float(any_fraction),
        liftoff_intervals=tuple(tuple(iv) for iv in intervals),
        valid=lift_off_modelled or not lifted,
        message=message,
    )


def tire_load_report(result, static=None) -> TireLoadReport:
    """Tire-load statistics of a simulation.

    Parameters
    ----------
    result : SimulationResult or NonlinearResult
        From :func:`model.simulate` or :func:`model.simulate_nonlinear`; its
        ``F_t1..F_t3`` are the dynamic loads.
    static : StaticLoads or array_like (3,), optional
        Static loads, N.  Default: :func:`static_axle_loads` of the result's
        model.

    Returns
    -------
    TireLoadReport
        Per-axle min/max/r.m.s. dynamic load, DLC, total load, the axle 2/3
        load-sharing imbalance and the lift-off instants (see its docstring).
    """
    if static is None:
        static = static_axle_loads(result.model)
    modelled = bool(getattr(result, "flags", {}).get("lift_off", False))
    return tire_loads_from_signals(result.t, result.outputs(list(_TIRE_OUTPUTS)), static, lift_off_modelled=modelled)
