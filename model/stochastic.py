"""Ride on random ISO 8608 roads and speed sweeps, through the frequency domain.

Random road.  A truck at speed v on one road profile z(s) feeds axle i the
height z(v·t − s_i): the same signal delayed by τ_i = s_i/v.  With H_i(f) the
response of an output to road input i, the response to the profile is

    H_comb(f) = Σ_i H_i(f) · exp(−j2πf τ_i),

and for a road of one-sided height PSD G_u(f) = Gd(f/v)/v (ISO 8608, spatial
band n_min..n_max, i.e. temporal band v·n_min..v·n_max) the output variance is

    σ² = ∫ |H_comb(f)|² G_u(f) df.

H_i does not depend on speed, so a speed sweep computes it once per variant;
only the delays and the road PSD change with speed.

Bump.  The same separation holds for a single obstacle: the bump signal under
axle 1 is transformed by an FFT at every speed, multiplied by H_comb and
brought back to time by an inverse FFT, all speeds at once (see
:func:`speed_sweep`).

Pure numerics: numpy and scipy.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.fft

from ._checks import in_range
from .comfort import COMFORT_BANDS, comfort_class, weighting_gain, weighting_response
from .frequency import frequency_response
from .loads import StaticLoads, static_axle_loads
from .road import Bump, axle_positions
from .roughness import ISO8608_N_MAX, ISO8608_N_MIN, road_psd

__all__ = [
    "DEFAULT_OUTPUTS",
    "StochasticResponse",
    "random_road_response",
    "SpeedLimit",
    "max_safe_speed",
    "VariantSweep",
    "SpeedSweep",
    "speed_sweep",
]

#: Outputs reported by :func:`random_road_response` unless asked otherwise.
DEFAULT_OUTPUTS: tuple[str, ...] = ("z_ch", "th_ch", "a_z_ch", "a_z_s", "F_t1", "F_t2", "F_t3")
_CORE = ("a_z_s", "F_t1", "F_t2", "F_t3")
#: Default "a little uncomfortable" upper bound of ISO 2631-1 Annex C (m/s²).
DEFAULT_COMFORT_THRESHOLD = COMFORT_BANDS[1].upper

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

# Bump sweep: an exponential window e^{−σt} (σ from e^{−σT} = 1e-6 over the FFT
# period T) keeps the periodic FFT from wrapping lightly damped ringing back onto
# the start; the padding lets the slow Wf weighting (0.08 Hz high pass, decay
# rate 0.36 1/s) die out within the period.
_WRAP_ATTENUATION = 1e-6
_WEIGHTING_PAD_S = 20.0


# ---------------------------------------------------------------------------
# validation helpers
# ---------------------------------------------------------------------------


def _speed(value, name: str = "speed") -> float:
    return in_range(value, name, "m/s", 100.0)


def _speeds(values) -> np.ndarray:
    v = np.atleast_1d(np.asarray(values, dtype=float))
    if v.ndim != 1 or v.size == 0:
        raise ValueError("speeds must be a non-empty 1-D array of speeds in (0, 100] m/s")
    if not np.all(np.isfinite(v)) or np.any(v <= 0) or np.any(v > 100):
        raise ValueError("speeds must be finite and in (0, 100] m/s")
    if np.any(np.diff(v) <= 0):
        raise ValueError("speeds must be strictly increasing (m/s)")
    return v


def _band(n_min, n_max) -> tuple[float, float]:
    try:
        lo, hi = float(n_min), float(n_max)
    except (TypeError, ValueError):
        raise ValueError("n_min and n_max must be numbers (cycles/m)") from None
    if not (math.isfinite(lo) and lo > 0):
        raise ValueError(f"n_min must be finite and > 0 cycles/m; got {n_min!r}")
    if math.isnan(hi) or hi <= lo:
        raise ValueError(f"n_max must be > n_min = {lo:g} cycles/m (math.inf allowed); got {n_max!r}")
    return lo, hi


def _n_points(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 200 <= value <= 200_000:
        raise ValueError(f"n_points must be an integer in [200, 200000]; got {value!r}")
    return int(value)


def _positive(value, name: str, unit: str, hi: float) -> float:
    return in_range(value, name, unit, hi)


def _nonnegative(value, name: str, unit: str, hi: float) -> float:
    return in_range(value, name, unit, hi, allow_zero=True)


# ---------------------------------------------------------------------------
# frequency-domain core (shared by random_road_response and speed_sweep)
# ---------------------------------------------------------------------------


def _poles(model) -> np.ndarray:
    lam = np.linalg.eigvals(model.A)
    return lam[lam.imag > 1e-9]


def _integration_grid(model, f_lo: float, f_hi: float, n_points: int) -> np.ndarray:
    """Log grid over [f_lo, f_top] refined around every lightly damped pole.

    f_top is f_hi, or the cap (250 Hz, or 5x the highest mode or tire corner) when the band
    reaches further; a point at 0.8·f_top is included for the tail fit.
    """
    poles = _poles(model)
    f_modes = poles.imag / (2 * np.pi)
    # tire damping adds the corner k_t/(2π c_t) above which F_t ~ c_t·jω·u
    corners = [k / (2 * np.pi * c) for _, k, c in model.matrices.tires if c > 0]
    cap = max(_F_CAP_HZ, _CAP_OVER_TOP_MODE * max([*f_modes, *corners], default=0.0))
    f_top = f_hi if f_hi <= cap else max(cap, 4.0 * f_lo)
    parts = [np.geomspace(f_lo, f_top, n_points), [_TAIL_FIT_RATIO * f_top]]
    rel_step = math.log(f_top / f_lo) / (n_points - 1)  # log-grid spacing, relative
    for fd, gamma in zip(f_modes, np.abs(poles.real) / (2 * np.pi)):
        if gamma < _POLE_MAX_RELATIVE_WIDTH * fd:
            # flanks reach where the cluster spacing (step × distance) matches the log grid
            reach = max(2.0, rel_step * fd / (_POLE_STEP * gamma))
            u_max = math.asinh(reach)
            u = np.linspace(-u_max, u_max, 2 * int(math.ceil(u_max / _POLE_STEP)) + 1)
            parts.append(fd + gamma * np.sinh(u))
    f = np.concatenate([np.asarray(p, dtype=float) for p in parts])
    f = np.unique(f[(f >= f_lo) & (f <= f_top)])
    # drop points closer than a relative 1e-10 (duplicates from overlapping clusters)
    keep = np.r_[np.diff(np.log(f)) > 1e-10, True]  # keeps f_top itself
    return f[keep]


def _trapezoid_weights(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Weights w (n_s, n_x) with Σ_k w[s,k]·g(x_k) = ∫_{a_s}^{b_s} of the linear interpolant of g.

    The band edges fall anywhere inside a cell: each cell is clipped to the
    band exactly, so a speed-dependent band needs no speed-dependent grid.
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


def _temporal_psd(road_class: str, f: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """G_u(f) = Gd(f/v)/v for every speed: (n_s, n_f), m²/Hz."""
    return road_psd(road_class, f[None, :] / speeds[:, None]) / speeds[:, None]


def _combined(H: np.ndarray, f: np.ndarray, positions: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """H_comb (n_s, n_f, n_ch) from H (n_f, n_ch, 3) with the axle delays s_i/v."""
    delays = positions[None, :] / speeds[:, None]  # (n_s, 3)
    phase = np.exp(-2j * np.pi * f[None, :, None] * delays[:, None, :])
    return np.einsum("kcr,skr->skc", H, phase, optimize=True)


def _band_variance(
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
    """
    x = np.log(f)
    a = np.log(speeds * n_lo)
    b_full = speeds * n_hi
    b = np.log(np.minimum(b_full, f[-1]))
    weights = _trapezoid_weights(x, a, b)
    Gu = _temporal_psd(road_class, f, speeds)
    Hc = _combined(H, f, positions, speeds)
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


def _channels(model, f: np.ndarray, names: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """H (n_f, n_ch, 3) for ``names`` plus the derived channels Wk·a_z_s, Wf·a_z_s and F_t2 − F_t3."""
    fr = frequency_response(model, f, outputs=tuple(names))
    H = fr.H
    j_seat, j2, j3 = (list(names).index(n) for n in ("a_z_s", "F_t2", "F_t3"))
    extra = np.stack(
        [
            H[:, j_seat] * weighting_gain("Wk", f)[:, None],
            H[:, j_seat] * weighting_gain("Wf", f)[:, None],
            H[:, j2] - H[:, j3],
        ],
        axis=1,
    )
    all_names = list(names) + ["Wk·a_z_s", "Wf·a_z_s", "F_t2−F_t3"]
    return np.concatenate([H, extra], axis=1), all_names


# ---------------------------------------------------------------------------
# random road response at one speed
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StochasticResponse:
    """Stationary response to a random ISO 8608 road at one speed.

    Attributes
    ----------
    variant, road_class : str
    speed : float
        m/s.
    n_band : (float, float)
        Spatial band of the road, cycles/m.
    f_band : (float, float)
        The same band in time, v·n_min .. v·n_max, Hz.
    outputs : tuple of str
    rms : dict
        r.m.s. of each output (its unit, see ``units``).
    a_w : float
        Wk-weighted r.m.s. of the seat acceleration a_z_s, m/s² (ISO 2631-1).
    a_wf : float
        Wf-weighted (motion sickness) r.m.s. of a_z_s, m/s².
    comfort : str
        ISO 2631-1 Annex C class of ``a_w``.
    static : StaticLoads
    tire_rms : ndarray (3,)
        r.m.s. dynamic tire loads σ_i, N.
    dlc : ndarray (3,)
        Dynamic load coefficients σ_i / S_i.
    worst_dlc : float
    tires_on_ground : bool
        Every tire keeps S_i − 3σ_i > 0 (DLC < 1/3): for a Gaussian load
        the tire is then off the ground less than 0.13 % of the time.
    imbalance_static : float
        (S_2 − S_3)/S̄, S̄ = (S_2 + S_3)/2.
    imbalance_dynamic_rms : float
        σ(F_2 − F_3)/S̄.
    imbalance_rms : float
        r.m.s. of the total difference, sqrt(imbalance_static² + imbalance_dynamic_rms²).
    f_hz : ndarray (n_f,)
        Frequencies of the PSDs.
    psd : ndarray (n_f, n_out)
        One-sided output PSDs (unit²/Hz), zero outside the road band.
    seat_psd_wk : ndarray (n_f,)
        Wk-weighted seat acceleration PSD, (m/s²)²/Hz.
    road_psd : ndarray (n_f,)
        Road height PSD seen by axle 1, m²/Hz (zero outside the band).
    units : dict
    """

    variant: str
    road_class: str
    speed: float
    n_band: tuple[float, float]
    f_band: tuple[float, float]
    outputs: tuple[str, ...]
    rms: dict
    a_w: float
    a_wf: float
    comfort: str
    static: StaticLoads
    tire_rms: np.ndarray
    dlc: np.ndarray
    worst_dlc: float
    tires_on_ground: bool
    imbalance_static: float
    imbalance_dynamic_rms: float
    imbalance_rms: float
    f_hz: np.ndarray
    psd: np.ndarray
    seat_psd_wk: np.ndarray
    road_psd: np.ndarray
    units: dict = field(default_factory=dict)

    def psd_of(self, output: str) -> np.ndarray:
        """PSD of one output on ``f_hz``."""
        if output not in self.outputs:
            raise ValueError(f"output {output!r} not computed; available: {', '.join(self.outputs)}")
        return self.psd[:, self.outputs.index(output)]

    def vdv(self, duration_s: float) -> float:
        """VDV over ``duration_s`` of driving, a_w·(3T)^¼ (Gaussian stationary: E[a⁴] = 3σ⁴), m/s^1.75."""
        T = _positive(duration_s, "duration_s", "s", 1e6)
        return float(self.a_w * (3.0 * T) ** 0.25)

    def msdv(self, duration_s: float) -> float:
        """MSDV over ``duration_s`` of driving, a_wf·√T, m/s^1.5."""
        T = _positive(duration_s, "duration_s", "s", 1e6)
        return float(self.a_wf * math.sqrt(T))


def random_road_response(
    model,
    road_class: str,
    speed: float,
    outputs: Sequence[str] | None = None,
    f_hz=None,
    *,
    n_min: float = ISO8608_N_MIN,
    n_max: float = ISO8608_N_MAX,
    n_points: int = 2000,
) -> StochasticResponse:
    """r.m.s. response to a random ISO 8608 road, from the frequency response.

    σ² = ∫ |H_comb(f)|² Gd(f/v)/v df over the road's temporal band
    v·n_min .. v·n_max, with H_comb the single-profile response (axle delays
    s_i/v).  Default band: ISO 8608's 0.011..2.83 cycles/m, the band
    :func:`model.road.random_road_inputs` generates, so simulations of such
    roads converge to these values.

    Integration grid: ``n_points`` log-spaced points over the band (2000
    points on the 2.4 decades of the ISO band: a spacing of 0.28 %, so a
    resonance with ζ = 0.05 spans 35 points across its half-power band and the
    wheelbase ripple of |H_comb|², period v/s_3 Hz, ≥ 25 points per period at
    the top of the band), plus a cluster f_d + γ·sinh(u) on each lightly damped
    pole (spacing 0.025 half-widths on the peak, 2.5 % of the distance on its
    flanks; the 9dof tramp mode has ζ ≈ 0.0007).  Checked against a 400,000
    point uniform grid to 2e-4.  The band
    edges are integrated exactly.  Above max(250 Hz, 5× the highest mode
    or tire-damping corner k_t/(2π c_t)),
    where every output follows a power law, the rest of the band (e.g.
    ``n_max=math.inf``) is an analytic tail; a tail that does not converge
    (e.g. tire force with tire damping) raises ValueError.

    Parameters
    ----------
    model : TruckModel
    road_class : str
        ISO 8608 class ``"A"`` .. ``"H"``.
    speed : float
        m/s, in (0, 100].
    outputs : sequence of str, optional
        Outputs to report (default :data:`DEFAULT_OUTPUTS`); the seat
        acceleration and tire forces are always computed for a_w and DLC.
    f_hz : array_like, optional
        Frequencies (Hz, > 0) at which to return the PSDs for plotting.
        Default: the integration grid.  The r.m.s. values always come from
        the integration grid.
    n_min, n_max : float
        Spatial band, cycles/m (n_max may be ``math.inf``).
    n_points : int
        Log-grid points over the band, in [200, 200000].

    Returns
    -------
    StochasticResponse
    """
    v = _speed(speed)
    lo, hi = _band(n_min, n_max)
    n_points = _n_points(n_points)
    names = tuple(DEFAULT_OUTPUTS if outputs is None else outputs)
    if not names:
        raise ValueError("outputs must name at least one output (see model.outputs.names)")
    model.outputs.index(names)  # ValueError for unknown names
    all_names = list(dict.fromkeys(names + _CORE))
    f = _integration_grid(model, v * lo, v * hi, n_points)
    H, channels = _channels(model, f, all_names)
    positions = axle_positions(model.values)
    speeds = np.array([v])
    var, Hc, Gu = _band_variance(f, H, positions, speeds, road_class, lo, hi, channels)
    sigma = np.sqrt(var[0])
    ch = {name: i for i, name in enumerate(channels)}

    if f_hz is None:
        f_out, Hc_out, Gu_out = f, Hc[0], Gu[0]
    else:
        f_out = np.atleast_1d(np.asarray(f_hz, dtype=float))
        if f_out.ndim != 1 or not np.all(np.isfinite(f_out)) or np.any(f_out <= 0):
            raise ValueError("f_hz must be a 1-D array of finite frequencies > 0 Hz")
        H_out, _ = _channels(model, f_out, all_names)
        Hc_out = _combined(H_out, f_out, positions, speeds)[0]
        Gu_out = _temporal_psd(road_class, f_out, speeds)[0]
    in_band = (f_out >= v * lo * (1 - 1e-12)) & (f_out <= v * hi * (1 + 1e-12))
    Gu_out = np.where(in_band, Gu_out, 0.0)
    S_out = np.abs(Hc_out) ** 2 * Gu_out[:, None]

    static = static_axle_loads(model)
    S = static.forces
    tire_rms = np.array([sigma[ch[n]] for n in ("F_t1", "F_t2", "F_t3")])
    dlc = tire_rms / S
    s_bar = static.mean_rear
    imb_static = float((S[1] - S[2]) / s_bar)
    imb_dyn = float(sigma[ch["F_t2−F_t3"]] / s_bar)
    a_w = float(sigma[ch["Wk·a_z_s"]])
    return StochasticResponse(
        variant=model.variant,
        road_class=str(road_class).strip().upper(),
        speed=v,
        n_band=(lo, hi),
        f_band=(v * lo, v * hi),
        outputs=names,
        rms={n: float(sigma[ch[n]]) for n in names},
        a_w=a_w,
        a_wf=float(sigma[ch["Wf·a_z_s"]]),
        comfort=comfort_class(a_w),
        static=static,
        tire_rms=tire_rms,
        dlc=dlc,
        worst_dlc=float(dlc.max()),
        tires_on_ground=bool(np.all(dlc < 1.0 / 3.0)),
        imbalance_static=imb_static,
        imbalance_dynamic_rms=imb_dyn,
        imbalance_rms=float(math.hypot(imb_static, imb_dyn)),
        f_hz=f_out,
        psd=S_out[:, [ch[n] for n in names]],
        seat_psd_wk=S_out[:, ch["Wk·a_z_s"]],
        road_psd=Gu_out,
        units={n: model.outputs.units[n] for n in names},
    )


# ---------------------------------------------------------------------------
# highest safe speed
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SpeedLimit:
    """Highest speed of a sweep that is both comfortable and keeps the tires down.

    Attributes
    ----------
    speed : float or None
        The limit, m/s: the top of the run of acceptable speeds that starts at
        the lowest swept speed, refined by linear interpolation of the
        violated margin(s) to their zero between the last acceptable and the
        first unacceptable grid speed.  The top swept speed if every speed is
        acceptable; None if even the lowest one is not.
    grid_speed : float or None
        The last acceptable grid speed of that run (no interpolation).
    limited_by : str
        "comfort", "tire lift-off", "comfort and tire lift-off", or
        "none within the sweep".
    message : str
    """

    speed: float | None
    grid_speed: float | None
    limited_by: str
    message: str


def max_safe_speed(speeds, a_w, tire_margin, comfort_threshold: float = DEFAULT_COMFORT_THRESHOLD) -> SpeedLimit:
    """Highest speed with a_w < threshold and every tire on the ground.

    A speed is acceptable when ``a_w < comfort_threshold`` and
    ``tire_margin > 0`` (the tire-load criterion expressed as a margin, e.g.
    1 − 3·DLC for a random road, the lowest total tire load over the static
    load for a bump).  Speeds above the first unacceptable one are not
    considered, even if acceptable again (a resonance crossed on the way).

    Parameters
    ----------
    speeds : array_like (n,)
        Strictly increasing, m/s.
    a_w : array_like (n,)
        Weighted r.m.s. seat acceleration at each speed, m/s², >= 0.
    tire_margin : array_like (n,)
        > 0 where every tire stays on the ground.
    comfort_threshold : float
        m/s², > 0 (default 0.63, top of "a little uncomfortable").

    Returns
    -------
    SpeedLimit
    """
    v = _speeds(speeds)
    aw = np.asarray(a_w, dtype=float)
    tm = np.asarray(tire_margin, dtype=float)
    if aw.shape != v.shape or not np.all(np.isfinite(aw)) or np.any(aw < 0):
        raise ValueError(f"a_w must be {v.size} finite values >= 0 m/s², one per speed")
    if tm.shape != v.shape or not np.all(np.isfinite(tm)):
        raise ValueError(f"tire_margin must be {v.size} finite values, one per speed")
    thr = _positive(comfort_threshold, "comfort_threshold", "m/s²", 100.0)
    margins = {"comfort": thr - aw, "tire lift-off": tm}
    ok = (margins["comfort"] > 0) & (margins["tire lift-off"] > 0)
    if not ok[0]:
        failed = " and ".join(k for k, m in margins.items() if m[0] <= 0)
        return SpeedLimit(None, None, failed, f"Not acceptable even at the lowest swept speed {v[0]:g} m/s ({failed}).")
    if np.all(ok):
        return SpeedLimit(
            float(v[-1]), float(v[-1]), "none within the sweep",
            f"Acceptable up to the highest swept speed, {v[-1]:g} m/s (the limit lies above).",
        )
    k = int(np.argmin(ok)) - 1  # last acceptable index of the first run
    limits = {}
    for name, m in margins.items():
        if m[k + 1] <= 0:
            limits[name] = v[k] + (v[k + 1] - v[k]) * m[k] / (m[k] - m[k + 1])
    speed = min(limits.values())
    binding = [name for name, s in limits.items() if s <= speed * (1 + 1e-12)]
    limited_by = " and ".join(binding)
    return SpeedLimit(
        float(speed), float(v[k]), limited_by,
        f"Highest acceptable speed about {speed:.3g} m/s ({3.6 * speed:.3g} km/h), limited by {limited_by}.",
    )


# ---------------------------------------------------------------------------
# speed sweep
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class VariantSweep:
    """One variant across the speeds of a :class:`SpeedSweep`.

    Per-speed arrays have shape (n_speeds,), per-axle ones (n_speeds, 3).

    Attributes
    ----------
    variant : str
    speeds : ndarray
    a_w : ndarray
        Wk-weighted seat r.m.s., m/s² (random road: stationary σ_w; bump:
        sqrt(weighted energy of the event / record duration)).
    a_wf : ndarray
        Wf-weighted seat r.m.s., same convention, m/s².
    vdv : ndarray
        m/s^1.75 (random road: a_w·(3T)^¼ over T = route/v; bump: the event).
    msdv : ndarray
        m/s^1.5 (random road: a_wf·√T; bump: the event).
    comfort : tuple of str
        ISO 2631-1 Annex C class of a_w.
    dlc : ndarray (n, 3)
        Dynamic load coefficient σ_i/S_i (bump: r.m.s. over the record).
    worst_dlc : ndarray
        max over the axles.
    imbalance_dynamic_rms : ndarray
        r.m.s. of (F_2 − F_3) over the mean static rear load S̄.
    imbalance_static : float
        (S_2 − S_3)/S̄.
    min_total_load : ndarray (n, 3)
        Random road: S_i − 3σ_i (the 3-sigma low load); bump: minimum of
        S_i + F_i(t) over the record, N.
    tires_on_ground : ndarray of bool
        min_total_load > 0 on every axle.
    comfort_ok : ndarray of bool
        a_w < the comfort threshold.
    tire_margin : ndarray
        min over the axles of min_total_load/S_i (> 0: on the ground).
    static : StaticLoads
    limit : SpeedLimit
        Highest acceptable speed (see :func:`max_safe_speed`).
    record_s : ndarray or None
        Bump only: record duration at each speed, s.
    """

    variant: str
    speeds: np.ndarray
    a_w: np.ndarray
    a_wf: np.ndarray
    vdv: np.ndarray
    msdv: np.ndarray
    comfort: tuple[str, ...]
    dlc: np.ndarray
    worst_dlc: np.ndarray
    imbalance_dynamic_rms: np.ndarray
    imbalance_static: float
    min_total_load: np.ndarray
    tires_on_ground: np.ndarray
    comfort_ok: np.ndarray
    tire_margin: np.ndarray
    static: StaticLoads
    limit: SpeedLimit
    record_s: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class SpeedSweep:
    """Ride metrics of several variants over a range of speeds.

    Attributes
    ----------
    speeds : ndarray
        m/s.
    road : str or Bump
        ISO 8608 class letter or the bump crossed.
    kind : str
        "random road" or "bump".
    comfort_threshold : float
        m/s².
    route_length_m : float or None
        Random road: the distance driven for VDV and MSDV.
    results : dict
        Variant name → :class:`VariantSweep`.
    assumptions : str
        How the metrics were obtained.
    elapsed_s : float
        Compute time of the sweep, s.
    """

    speeds: np.ndarray
    road: object
    kind: str
    comfort_threshold: float
    route_length_m: float | None
    results: dict
    assumptions: str
    elapsed_s: float

    def __getitem__(self, variant: str) -> VariantSweep:
        if variant not in self.results:
            raise ValueError(f"variant {variant!r} not in this sweep; swept: {', '.join(self.results)}")
        return self.results[variant]

    @property
    def variants(self) -> tuple[str, ...]:
        return tuple(self.results)


def _variant_result(variant, speeds, a_w, a_wf, vdv, msdv, dlc, imb_dyn, min_total, static, threshold, record_s=None):
    S = static.forces
    margin = np.min(min_total / S[None, :], axis=1)
    on_ground = np.all(min_total > 0, axis=1)
    comfort_ok = a_w < threshold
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
        tires_on_ground=on_ground,
        comfort_ok=comfort_ok,
        tire_margin=margin,
        static=static,
        limit=max_safe_speed(speeds, a_w, margin, threshold),
        record_s=record_s,
    )


def _random_sweep_variant(model, speeds, road_class, lo, hi, n_points, route_length, threshold) -> VariantSweep:
    f = _integration_grid(model, speeds[0] * lo, speeds[-1] * hi, n_points)
    H, channels = _channels(model, f, _CORE)
    var, _, _ = _band_variance(f, H, axle_positions(model.values), speeds, road_class, lo, hi, channels)
    sigma = np.sqrt(var)
    ch = {name: i for i, name in enumerate(channels)}
    static = static_axle_loads(model)
    S = static.forces
    tire = sigma[:, [ch["F_t1"], ch["F_t2"], ch["F_t3"]]]
    a_w, a_wf = sigma[:, ch["Wk·a_z_s"]], sigma[:, ch["Wf·a_z_s"]]
    T = route_length / speeds
    return _variant_result(
        model.variant, speeds, a_w, a_wf,
        a_w * (3.0 * T) ** 0.25, a_wf * np.sqrt(T),
        tire / S[None, :], sigma[:, ch["F_t2−F_t3"]] / static.mean_rear,
        S[None, :] - 3.0 * tire, static, threshold,
    )


def _transfer(model, s: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """H(s) (n_s, n_out, 3) at complex s = σ + jω: C_y (sI − A)⁻¹ B + D_y + s E_y."""
    out = model.outputs
    idx = out.index(names)
    Cy, Dy, Ey = out.C[idx], out.D[idx], out.E[idx]
    lam, V = np.linalg.eig(model.A)
    if np.linalg.cond(V) < 1e8:
        H = np.einsum("on,fn,nr->for", Cy @ V, 1.0 / (s[:, None] - lam[None, :]), np.linalg.solve(V, model.B), optimize=True)
    else:  # defective A (the rigid pitch mode of 9dof-paper)
        n = model.n_states
        X = np.linalg.solve(s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (s.size, n, 3)))
        H = np.einsum("on,fnr->for", Cy, X)
    return H + Dy[None] + s[:, None, None] * Ey[None]


def _bump_sweep_variant(model, bump, speeds, dt, lead_s, settle_s, phase, threshold) -> VariantSweep:
    positions = axle_positions(model.values)
    record = lead_s + (bump.length + positions[-1]) / speeds + settle_s
    n = scipy.fft.next_fast_len(int(math.ceil((record.max() + _WEIGHTING_PAD_S) / dt)), real=True)
    t = np.arange(n) * dt
    sigma = -math.log(_WRAP_ATTENUATION) / (n * dt)
    window = np.exp(-sigma * t)
    f = scipy.fft.rfftfreq(n, dt)
    s = sigma + 2j * np.pi * f

    # axle-1 bump at every speed, in the exponentially damped domain
    U1 = scipy.fft.rfft(bump.height_at(speeds[:, None] * (t[None, :] - lead_s)) * window, axis=1)
    H = _transfer(model, s, _CORE)  # speed independent
    delay = np.exp(-s[None, :, None] * positions[None, None, :] / speeds[:, None, None])
    Y = np.einsum("kor,skr->sok", H, delay, optimize=True) * U1[:, None, :]
    y = scipy.fft.irfft(Y, n=n, axis=-1) / window  # undo the window: true response from rest

    # ISO weightings of the seat acceleration in the frequency domain
    A = scipy.fft.rfft(y[:, 0], axis=1)
    if phase == "zero":
        Wk, Wf = weighting_gain("Wk", f), weighting_gain("Wf", f)
    else:
        Wk, Wf = weighting_response("Wk", f), weighting_response("Wf", f)
    awk = scipy.fft.irfft(A * Wk, n=n, axis=1)
    awf = scipy.fft.irfft(A * Wf, n=n, axis=1)
    a_w = np.sqrt(np.sum(awk**2, axis=1) * dt / record)
    a_wf = np.sqrt(np.sum(awf**2, axis=1) * dt / record)
    vdv = (np.sum(awk**4, axis=1) * dt) ** 0.25
    msdv = np.sqrt(np.sum(awf**2, axis=1) * dt)

    static = static_axle_loads(model)
    S = static.forces
    in_record = t[None, :] <= record[:, None] + 1e-9  # the samples of time_grid(record, dt)
    F = y[:, 1:4]  # (n_s, 3, n)
    count = in_record.sum(axis=1)
    rms = np.sqrt(np.sum(np.where(in_record[:, None], F**2, 0.0), axis=2) / count[:, None])
    min_total = S[None, :] + np.min(np.where(in_record[:, None], F, np.inf), axis=2)
    diff = np.where(in_record, F[:, 1] - F[:, 2], 0.0)
    imb = np.sqrt(np.sum(diff**2, axis=1) / count) / static.mean_rear
    return _variant_result(model.variant, speeds, a_w, a_wf, vdv, msdv, rms / S[None, :], imb, min_total, static, threshold, record)


def speed_sweep(
    parameters=None,
    variants: Sequence[str] = ("8dof", "9dof"),
    speeds=None,
    road="C",
    comfort_threshold: float = DEFAULT_COMFORT_THRESHOLD,
    route_length_m: float = 10_000.0,
    *,
    n_min: float = ISO8608_N_MIN,
    n_max: float = ISO8608_N_MAX,
    n_points: int = 2000,
    dt: float = 0.004,
    lead_s: float = 1.0,
    settle_s: float = 5.0,
    weighting_phase: str = "zero",
) -> SpeedSweep:
    """Seat comfort, motion sickness and tire loads of several variants over a range of speeds.

    Everything goes through the frequency domain: H_i(f) is computed once per
    variant; each speed changes only the axle delays s_i/v and the road
    spectrum.

    Random road (``road`` a class letter).  Stationary Gaussian response on
    the ISO 8608 band n_min..n_max (see :func:`random_road_response`):
    a_w = σ of the Wk-weighted seat acceleration, a_wf of the Wf-weighted
    one; over the travel time T = route_length_m / v, VDV = a_w·(3T)^¼
    (Gaussian: E[a⁴] = 3σ⁴) and MSDV = a_wf·√T.  A tire counts as "on the
    ground" when S_i − 3σ_i > 0, i.e. DLC < 1/3 (a Gaussian load then drops
    below zero less than 0.13 % of the time).

    Bump (``road`` a :class:`~model.road.Bump`).  Axle 1 reaches the bump
    ``lead_s`` after the start; the record runs until ``settle_s`` after
    axle 3 has left it, T_rec = lead_s + (bump length + s_3)/v + settle_s.
    The bump under axle 1 is sampled at ``dt`` for every speed and
    transformed by one FFT; the responses H_comb·U return to time by an
    inverse FFT, all speeds at once.  An exponential window e^{−σt} (wrap-
    around attenuated 1e-6) stops lightly damped ringing from wrapping onto
    the start of the periodic FFT record, which is padded 20 s beyond the
    longest record.  The ISO weightings are applied in the frequency domain:
    ``weighting_phase="zero"`` (default) multiplies by |W(f)|, a zero-phase,
    non-causal filter; ``"causal"`` by the complex analog W(j2πf), as an
    instrument would.  The weighted energy, and so a_w and MSDV, is the same
    for both (Parseval); VDV (fourth power) depends on the phase.  VDV and
    MSDV are doses of the whole event; a_w = sqrt(weighted energy / T_rec).
    DLC, the imbalance and the minimum total tire load (lift-off when
    <= 0) are taken over the record.

    Parameters
    ----------
    parameters : TruckParameters, optional
        Default: the T810 estimate.
    variants : sequence of str
        Any of "8dof", "9dof-paper", "9dof", "10dof".
    speeds : array_like, optional
        Strictly increasing, m/s, in (0, 100]; default 50 speeds 2..30 m/s.
    road : str or Bump
        ISO 8608 class "A".."H" (default "C") or a bump.
    comfort_threshold : float
        a_w limit, m/s² (default 0.63, top of "a little uncomfortable").
    route_length_m : float
        Random road: distance driven for VDV/MSDV, m, in (0, 1e7].
    n_min, n_max : float
        Random road: spatial band, cycles/m.
    n_points : int
        Random road: log-grid points over the swept band.
    dt : float
        Bump: sampling step, s, in (0, 0.02].
    lead_s, settle_s : float
        Bump: time before axle 1 meets the bump and after axle 3 leaves it, s.
    weighting_phase : {"zero", "causal"}
        Bump: how the weightings are applied (see above).

    Returns
    -------
    SpeedSweep
        ``sweep["9dof"].a_w``, ``.worst_dlc``, ``.limit.speed``, ...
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
    v = _speeds(np.linspace(2.0, 30.0, 50) if speeds is None else speeds)
    threshold = _positive(comfort_threshold, "comfort_threshold", "m/s²", 100.0)
    models = {name: build_model(parameters, name) for name in variants}

    if isinstance(road, Bump):
        dt = _positive(dt, "dt", "s", 0.02)
        lead_s = _nonnegative(lead_s, "lead_s", "s", 600.0)
        settle_s = _nonnegative(settle_s, "settle_s", "s", 600.0)
        if weighting_phase not in ("zero", "causal"):
            raise ValueError(f"weighting_phase must be 'zero' or 'causal'; got {weighting_phase!r}")
        results = {
            name: _bump_sweep_variant(m, road, v, dt, lead_s, settle_s, weighting_phase, threshold)
            for name, m in models.items()
        }
        phase_text = "zero-phase |W(f)|" if weighting_phase == "zero" else "causal analog W(j2πf)"
        assumptions = (
            f"Bump crossed at constant speed; linear model from rest; FFT at dt = {dt:g} s with an exponential "
            f"window against wrap-around; ISO 2631-1 weightings applied in the frequency domain ({phase_text}). "
            f"VDV and MSDV are doses of the whole event; a_w = sqrt(weighted energy / record), record = "
            f"{lead_s:g} s + crossing + {settle_s:g} s. Lift-off: minimum total tire load <= 0."
        )
        route = None
    elif isinstance(road, str):
        lo, hi = _band(n_min, n_max)
        n_points = _n_points(n_points)
        route = _positive(route_length_m, "route_length_m", "m", 1e7)
        road_psd(road, 1.0)  # ValueError for an unknown class
        results = {
            name: _random_sweep_variant(m, v, road, lo, hi, n_points, route, threshold)
            for name, m in models.items()
        }
        assumptions = (
            f"Stationary Gaussian response to an ISO 8608 class {road.strip().upper()} road, band "
            f"{lo:g}..{hi:g} cycles/m; VDV = a_w (3T)^1/4 and MSDV = a_wf T^1/2 over T = {route:g} m / v; "
            "a tire is on the ground while S - 3 sigma > 0 (DLC < 1/3)."
        )
    else:
        raise ValueError(f"road must be an ISO 8608 class letter 'A'..'H' or a Bump; got {road!r}")
    return SpeedSweep(
        speeds=v,
        road=road,
        kind="bump" if isinstance(road, Bump) else "random road",
        comfort_threshold=threshold,
        route_length_m=route,
        results=results,
        assumptions=assumptions,
        elapsed_s=time.perf_counter() - start,
    )
