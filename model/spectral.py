"""The frequency-domain engine behind the random-road response and speed sweeps.

A truck at speed v on one road profile z(x) feeds axle i the height
z(v·t − s_i): the same signal delayed by τ_i = s_i/v.  With H_i(f) the response
of an output to road input i, the response to the profile is

    H_comb(f) = Σ_i H_i(f) · exp(−j2πf τ_i),

and for a road of one-sided height PSD G_u(f) = Gd(f/v)/v (ISO 8608, spatial
band n_min..n_max, i.e. temporal band v·n_min..v·n_max) the output variance is

    σ² = ∫ |H_comb(f)|² G_u(f) df.

H_i does not depend on speed, so it is computed once per model on one grid
that covers the band of every speed; only the delays and the road PSD change
with speed.  This module builds that grid (refined at the lightly damped
poles), integrates the band exactly at its edges, finishes a band that reaches
beyond the grid with an analytic power-law tail, and adds the derived channels
the ride metrics need: Wk·a_z_s, Wf·a_z_s and F_t2 − F_t3.

Pure numerics: numpy.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ._kernels import pole_clusters
from .frequency import delayed_sum, transfer
from . import _checks
from .modal import LIGHT_DAMPING, UNDAMPED_ZETA, check_random_road_damping, light_band, light_modes, modes
from .road import RandomRoad, axle_positions
from .roughness import ISO8608_N_MAX, ISO8608_N_MIN, road_psd
from .roughness import road_class as canonical_class
from .weighting import weighting_gain

__all__ = [
    "CORE_OUTPUTS",
    "DERIVED_CHANNELS",
    "RoadSpectra",
    "random_road_band",
    "random_road_spectra",
    "integration_grid",
    "pole_grid",
    "tire_corners",
    "trapezoid_weights",
    "temporal_psd",
    "combined_response",
    "band_variance",
    "response_channels",
    "with_derived_channels",
    "merge_intervals",
    "sub_band_variance",
]

#: Outputs every ride metric needs: the seat acceleration and the three tire forces.
CORE_OUTPUTS: tuple[str, ...] = ("a_z_s", "F_t1", "F_t2", "F_t3")
#: Channels derived from the core outputs, appended after the requested ones.
DERIVED_CHANNELS: tuple[str, ...] = ("Wk·a_z_s", "Wf·a_z_s", "F_t2−F_t3")

# Integration grid.  Above max(250 Hz, 5x the highest mode or tire-damping
# corner k_t/(2π c_t)) every output is in its asymptotic power-law regime (all
# modes of the default trucks are below 25 Hz), so a band reaching further is
# finished by an analytic tail instead of more grid points.
_F_CAP_HZ = 250.0
_CAP_OVER_TOP_MODE = 5.0
_TAIL_FIT_RATIO = 0.8
# Each lightly damped pole (half-width γ = |Re λ|/2π below 30 % of its
# frequency f_d) gets a cluster f_d + γ·sinh(u), u uniform with step 0.025: the
# spacing is 0.025·γ on the peak and 2.5 % of the distance from it on the flanks,
# out to where the log grid is as fine, so even the 9dof tramp mode (ζ ≈ 0.0007,
# a half-power band of 0.01 Hz) is integrated to about 1e-4 in variance.
_POLE_STEP = 0.025
_POLE_MAX_RELATIVE_WIDTH = 0.3


def integration_grid(model, f_lo: float, f_hi: float, n_points: int) -> np.ndarray:
    """Log grid over [f_lo, f_top] refined around every lightly damped pole.

    Parameters
    ----------
    model : TruckModel
    f_lo, f_hi : float
        Band to integrate, Hz (``f_hi`` may be ``math.inf``).
    n_points : int
        Points of the log grid before refinement.

    Returns
    -------
    ndarray
        Strictly increasing frequencies, Hz.  The top f_top is ``f_hi``, or the
        cap (250 Hz, or 5x the highest mode or tire corner) when the band
        reaches further; a point at 0.8·f_top is included for the tail fit.
    """
    return pole_grid(model.eigen.values, float(tire_corners(model.matrices)), f_lo, f_hi, n_points)


def tire_corners(matrices) -> np.ndarray | float:
    """Highest tire-damping corner k_t/(2π c_t), Hz (0 without tire damping): of one model, or (N,) of a batch."""
    return np.max([np.asarray(k, float) / (2 * np.pi * np.where(np.asarray(c, float) > 0, c, np.inf)) for _, k, c in matrices.tires], axis=0)


@functools.lru_cache(maxsize=64)
def _log_grid(f_lo: float, f_top: float, n_points: int) -> np.ndarray:
    grid = np.geomspace(f_lo, f_top, n_points)
    grid.flags.writeable = False  # shared by every caller
    return grid


def pole_grid(eigenvalues: np.ndarray, top_corner_hz: float, f_lo: float, f_hi: float, n_points: int) -> np.ndarray:
    """The grid of :func:`integration_grid` from a model's eigenvalues and its highest tire-damping corner (Hz, 0 for none).

    Shared with the batched designs of :mod:`model.batch_spectral`, so both
    integrate on the same points.
    """
    lam = np.asarray(eigenvalues)
    poles = lam[lam.imag > 1e-9]  # one of each oscillatory pair
    f_modes = poles.imag / (2 * np.pi)
    # tire damping adds the corner k_t/(2π c_t) above which F_t ~ c_t·jω·u
    cap = max(_F_CAP_HZ, _CAP_OVER_TOP_MODE * max(float(np.max(f_modes, initial=0.0)), top_corner_hz))
    f_top = f_hi if f_hi <= cap else max(cap, 4.0 * f_lo)
    rel_step = math.log(f_top / f_lo) / (n_points - 1)  # log-grid spacing, relative
    # an undamped pole (γ ≈ 0, e.g. exactly 0.0) needs no cluster: inside the band it has
    # been rejected (infinite variance), outside it the cluster would be dropped anyway;
    # the flanks reach where the cluster spacing (step × distance) matches the log grid
    return pole_clusters(_log_grid(f_lo, f_top, n_points), np.array([_TAIL_FIT_RATIO * f_top]), f_modes,
                         np.abs(poles.real) / (2 * np.pi), UNDAMPED_ZETA, _POLE_MAX_RELATIVE_WIDTH, _POLE_STEP, rel_step)


def trapezoid_weights(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Weights w (n_s, n_x) with Σ_k w[s,k]·g(x_k) = ∫_{a_s}^{b_s} of the linear interpolant of g.

    The band edges fall anywhere inside a cell: each cell is clipped to the
    band exactly, so a speed-dependent band needs no speed-dependent grid.

    Parameters
    ----------
    x : ndarray (n_x,)
        Increasing abscissae.
    a, b : ndarray (n_s,)
        Lower and upper integration limits, one pair per row.
    """
    xl, xr = x[:-1][None, :], x[1:][None, :]
    h = xr - xl
    p = np.clip(a[:, None], xl, xr)
    q = np.clip(b[:, None], xl, xr)
    left = ((xr - p) ** 2 - (xr - q) ** 2) / (2 * h)
    right = ((q - xl) ** 2 - (p - xl) ** 2) / (2 * h)
    w = np.zeros((a.size, x.size))
    w[:, :-1] += left
    w[:, 1:] += right
    return w


def temporal_psd(road_class: str, f: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """G_u(f) = Gd(f/v)/v for every speed: (n_s, n_f), m²/Hz."""
    return road_psd(road_class, f[None, :] / speeds[:, None]) / speeds[:, None]


def combined_response(H: np.ndarray, f: np.ndarray, positions: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """H_comb (n_s, n_f, n_ch) from H (n_f, n_ch, 3) with the axle delays s_i/v of every speed."""
    return delayed_sum(H, 2j * np.pi * f, positions[None, :] / speeds[:, None])


def band_variance(
    f: np.ndarray,
    H: np.ndarray,
    positions: np.ndarray,
    speeds: np.ndarray,
    road_class: str,
    n_lo: float,
    n_hi: float,
    names: Sequence[str],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """σ² (n_s, n_ch) = ∫_{v n_lo}^{v n_hi} |H_comb|² G_u df, plus H_comb and G_u on the grid.

    The integral runs in x = ln f (trapezoid on f·S(f), exact for the band
    edges).  The part of the band above the grid top is an analytic power-law
    tail fitted to the incoherent sum Σ_i |H_i|² G_u (the delay ripple averages
    out over a tail that spans many ripple periods).

    Parameters
    ----------
    f : ndarray (n_f,)
        Integration grid, Hz (:func:`integration_grid`).
    H : ndarray (n_f, n_ch, 3)
        Response of each channel to each road input.
    positions : ndarray (3,)
        Axle positions s_i, m.
    speeds : ndarray (n_s,)
        m/s.
    road_class : str
    n_lo, n_hi : float
        Spatial band, cycles/m (``n_hi`` may be ``math.inf``).
    names : sequence of str
        Channel names, for the error message of a divergent tail.

    Raises
    ------
    ValueError
        When the band has no upper limit and a channel's PSD falls off too
        slowly for a finite variance.
    """
    x = np.log(f)
    a = np.log(speeds * n_lo)
    b_full = speeds * n_hi
    b = np.log(np.minimum(b_full, f[-1]))
    weights = trapezoid_weights(x, a, b)
    Gu = temporal_psd(road_class, f, speeds)
    Hc = combined_response(H, f, positions, speeds)
    S = np.abs(Hc) ** 2 * Gu[:, :, None]
    var = np.einsum("sk,skc->sc", weights * f[None, :], S)

    beyond = b_full > f[-1] * (1 + 1e-12)
    if np.any(beyond):
        k_fit = int(np.argmin(np.abs(f - _TAIL_FIT_RATIO * f[-1])))
        inc = np.sum(np.abs(H) ** 2, axis=2)  # (n_f, n_ch), incoherent over the axles
        f_top, f_fit = f[-1], f[k_fit]
        for c, name in enumerate(names):
            top, fit = inc[-1, c], inc[k_fit, c]
            if top <= 0 or fit <= 0:
                continue  # no response up there: no tail
            # S_inc ∝ f^-p; the road PSD contributes exactly f^-2
            p = math.log(fit / top) / math.log(f_top / f_fit) + 2.0
            for s in np.flatnonzero(beyond):
                s_top = top * Gu[s, -1]
                ratio = b_full[s] / f_top
                if math.isinf(ratio):
                    if p <= 1.0 + 1e-9:
                        raise ValueError(
                            f"the variance of {name} diverges on a road band without an upper limit "
                            f"(its PSD falls off only as f^-{p:.2g}); give a finite n_max (cycles/m)"
                        )
                    tail = s_top * f_top / (p - 1.0)
                elif abs(p - 1.0) < 1e-9:
                    tail = s_top * f_top * math.log(ratio)
                else:
                    tail = s_top * f_top * (1.0 - ratio ** (1.0 - p)) / (p - 1.0)
                var[s, c] += tail
    return np.maximum(var, 0.0), Hc, Gu


def response_channels(model, f: np.ndarray, names: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """H (n_f, n_ch, 3) for ``names`` plus the derived channels Wk·a_z_s, Wf·a_z_s and F_t2 − F_t3.

    ``names`` must contain the :data:`CORE_OUTPUTS`.
    """
    return with_derived_channels(transfer(model, 2j * np.pi * f, tuple(names)), f, names)


def with_derived_channels(H: np.ndarray, f: np.ndarray, names: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """H (n_f, n_out, 3) of ``names`` (which contain the :data:`CORE_OUTPUTS`) and the :data:`DERIVED_CHANNELS` after them."""
    j_seat, j2, j3 = (list(names).index(n) for n in ("a_z_s", "F_t2", "F_t3"))
    extra = np.stack(
        [
            H[:, j_seat] * weighting_gain("Wk", f)[:, None],
            H[:, j_seat] * weighting_gain("Wf", f)[:, None],
            H[:, j2] - H[:, j3],
        ],
        axis=1,
    )
    return np.concatenate([H, extra], axis=1), list(names) + list(DERIVED_CHANNELS)


def merge_intervals(intervals) -> list[tuple[float, float]]:
    """The union of closed intervals (lo, hi) as sorted, disjoint intervals."""
    merged: list[list[float]] = []
    for lo, hi in sorted(intervals):
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return [(lo, hi) for lo, hi in merged]


def sub_band_variance(
    f: np.ndarray,
    Hc: np.ndarray,
    Gu: np.ndarray,
    speeds: np.ndarray,
    n_lo: float,
    n_hi: float,
    intervals,
) -> np.ndarray:
    """Variance (n_s, n_ch) inside the union of ``intervals`` (Hz), clipped to each speed's band.

    The same quadrature as :func:`band_variance` (trapezoid in ln f, exact at
    the edges), on the grid cells the intervals cover only: a few percent of
    the grid for lightly damped bands, so it costs little.

    Parameters
    ----------
    f : ndarray (n_f,)
        Integration grid, Hz.
    Hc : ndarray (n_s, n_f, n_ch)
        Single-profile response on the grid.
    Gu : ndarray (n_s, n_f)
        Temporal road PSD on the grid.
    speeds : ndarray (n_s,)
    n_lo, n_hi : float
        Spatial band, cycles/m.
    intervals : iterable of (lo, hi)
        Frequency bands, Hz (overlaps are counted once).
    """
    out = np.zeros((speeds.size, Hc.shape[2]))
    lo_s, hi_s = speeds * n_lo, np.minimum(speeds * n_hi, f[-1])
    for lo, hi in merge_intervals(intervals):
        a, b = np.maximum(lo, lo_s), np.minimum(hi, hi_s)
        ok = b > a
        if not np.any(ok):
            continue
        k0 = max(int(np.searchsorted(f, a[ok].min())) - 1, 0)
        k1 = min(int(np.searchsorted(f, b[ok].max())) + 1, f.size)
        fs = f[k0:k1]
        xa = np.log(np.where(ok, a, fs[0]))
        xb = np.where(ok, np.log(np.where(ok, b, fs[0])), xa)  # empty band: a = b, zero weight
        w = trapezoid_weights(np.log(fs), xa, xb) * fs[None, :]
        S = np.abs(Hc[:, k0:k1]) ** 2 * Gu[:, k0:k1, None]
        out += np.einsum("sk,skc->sc", w, S)
    return np.maximum(out, 0.0)


@dataclass(frozen=True, eq=False)
class RoadSpectra:
    """Band r.m.s. and spectra of several channels at several speeds on one random road.

    Attributes
    ----------
    f_hz : ndarray (n_f,)
        The integration grid, Hz.
    channels : tuple of str
        The outputs asked for, then :data:`DERIVED_CHANNELS`.
    sigma : ndarray (n_s, n_ch)
        Band r.m.s. of each channel at each speed.
    combined : ndarray (n_s, n_f, n_ch), complex
        Single-profile response H_comb on the grid.
    road_psd : ndarray (n_s, n_f)
        Temporal road PSD G_u on the grid (also outside the band), m²/Hz.
    speeds : ndarray (n_s,) or None
        m/s.
    n_band : (float, float) or None
        Spatial band, cycles/m.
    light_modes : tuple of (label, f_d, zeta)
        The model's lightly damped modes (ζ < :data:`model.modal.LIGHT_DAMPING`).
    """

    f_hz: np.ndarray
    channels: tuple[str, ...]
    sigma: np.ndarray
    combined: np.ndarray
    road_psd: np.ndarray
    speeds: np.ndarray | None = None
    n_band: tuple[float, float] | None = None
    light_modes: tuple[tuple[str, float, float], ...] = ()

    def rms(self, name: str) -> np.ndarray:
        """r.m.s. of one channel at every speed, (n_s,)."""
        return self.sigma[:, self.channels.index(name)]

    def band_share(self, intervals) -> np.ndarray:
        """Share (n_s, n_ch) of each channel's variance inside the union of ``intervals`` (Hz); 0 where σ = 0."""
        part = sub_band_variance(self.f_hz, self.combined, self.road_psd, self.speeds, *self.n_band, intervals)
        var = self.sigma**2
        return np.divide(part, var, out=np.zeros_like(part), where=var > 0)

    def mode_shares(self) -> np.ndarray:
        """Share (n_modes, n_s, n_ch) of the variance in each lightly damped mode's band f_d·(1 ± 3ζ)."""
        return np.array([self.band_share([light_band(f, z)]) for _, f, z in self.light_modes]).reshape(
            len(self.light_modes), *self.sigma.shape
        )

    def light_share(self) -> np.ndarray:
        """Share (n_s, n_ch) of the variance in the union of the lightly damped modes' bands."""
        return self.band_share([light_band(f, z) for _, f, z in self.light_modes])


def random_road_band(road, n_min: float | None = None, n_max: float | None = None) -> tuple[str, float, float]:
    """(class letter, n_min, n_max) of a random road given as a class letter or a RandomRoad.

    A class letter takes the band given (default ISO 8608's 0.011..2.83
    cycles/m); a :class:`~model.road.RandomRoad` carries its own band, so
    giving ``n_min``/``n_max`` with it is an error.
    """
    if isinstance(road, RandomRoad):
        if n_min is not None or n_max is not None:
            raise ValueError("n_min and n_max must not be given with a RandomRoad: it carries its own band")
        return road.road_class, road.n_min, road.n_max
    lo, hi = _checks.band(ISO8608_N_MIN if n_min is None else n_min, ISO8608_N_MAX if n_max is None else n_max)
    return canonical_class(road), lo, hi


def random_road_spectra(
    model,
    road_class: str,
    speeds: np.ndarray,
    n_min: float,
    n_max: float,
    n_points: int,
    outputs: Sequence[str],
) -> RoadSpectra:
    """Integrate |H_comb|² G_u over the band of every speed on one grid.

    Arguments are expected validated (see :mod:`model._checks`).

    Parameters
    ----------
    model : TruckModel
    road_class : str
    speeds : ndarray (n_s,)
        Strictly increasing, m/s.
    n_min, n_max : float
        Spatial band, cycles/m.
    n_points : int
        Log-grid points over the swept temporal band speeds[0]·n_min .. speeds[-1]·n_max.
    outputs : sequence of str
        Output names; must contain :data:`CORE_OUTPUTS`.

    Returns
    -------
    RoadSpectra

    Raises
    ------
    ValueError
        When an undamped mode (ζ < :data:`model.modal.UNDAMPED_ZETA`) lies in
        the band of a speed: its variance is infinite (see
        :func:`model.modal.check_random_road_damping`).
    """
    poles = model.eigen.values
    poles = poles[poles.imag > 0]
    # one modal analysis, only when a lightly damped pole exists (the cached eigenvalues tell)
    analysis = modes(model) if np.any(-poles.real < LIGHT_DAMPING * np.abs(poles)) else None
    if analysis is not None:
        check_random_road_damping(model, speeds, n_min, n_max, outputs, analysis)
    f = integration_grid(model, speeds[0] * n_min, speeds[-1] * n_max, n_points)
    H, channels = response_channels(model, f, outputs)
    var, Hc, Gu = band_variance(f, H, axle_positions(model.values), speeds, road_class, n_min, n_max, channels)
    light = light_modes(model, analysis) if analysis is not None else ()
    # only the modes whose band reaches into the swept band matter
    f_lo, f_hi = speeds[0] * n_min, speeds[-1] * n_max
    light = tuple(m for m in light if light_band(m[1], m[2])[1] >= f_lo and light_band(m[1], m[2])[0] <= f_hi)
    return RoadSpectra(f, tuple(channels), np.sqrt(var), Hc, Gu, speeds, (n_min, n_max), light)
