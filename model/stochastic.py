"""Stationary ride on a random ISO 8608 road at one speed, through the frequency domain.

σ² = ∫ |H_comb(f)|² G_u(f) df over the road's temporal band, with H_comb the
single-profile response (axle delays s_i/v) and G_u(f) = Gd(f/v)/v; the
integration itself is :mod:`model.spectral`.  From the r.m.s. values follow the
ISO 2631-1 seat metrics (a_w, a_wf and, for a Gaussian stationary response,
VDV and MSDV over a duration) and the tire-load metrics (DLC, rear imbalance).

Pure numerics: numpy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import _checks
from .closure import EquivalentFriction, friction_road_spectra
from .comfort import comfort_class
from .loads import StaticLoads, static_axle_loads
from .modal import LIGHT_SHARE
from .road import RandomRoad, axle_positions
from .spectral import (
    CORE_OUTPUTS,
    combined_response,
    random_road_band,
    random_road_spectra,
    response_channels,
    temporal_psd,
)

__all__ = [
    "DEFAULT_OUTPUTS",
    "LIGHT_METRICS",
    "StochasticResponse",
    "random_road_response",
    "stationary_msdv",
    "stationary_vdv",
]

#: The derived metrics of :attr:`StochasticResponse.light_modes` and the channels they come from.
LIGHT_METRICS: dict[str, str] = {"a_w": "Wk·a_z_s", "dlc1": "F_t1", "dlc2": "F_t2", "dlc3": "F_t3"}

#: Outputs reported by :func:`random_road_response` unless asked otherwise.
DEFAULT_OUTPUTS: tuple[str, ...] = ("z_ch", "th_ch", "a_z_ch", "a_z_s", "F_t1", "F_t2", "F_t3")

#: Allowed integration grid sizes (log-grid points over the band).
N_POINTS_RANGE = (200, 200_000)


def stationary_vdv(a_w, duration):
    """VDV of a Gaussian stationary signal of r.m.s. ``a_w`` over ``duration``: a_w·(3T)^¼ (E[a⁴] = 3σ⁴)."""
    return a_w * (3.0 * duration) ** 0.25


def stationary_msdv(a_wf, duration):
    """MSDV of a stationary signal of r.m.s. ``a_wf`` over ``duration``: a_wf·√T."""
    return a_wf * np.sqrt(duration)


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
    light_modes : dict
        Each reported output, and the metrics "a_w" (Wk-weighted seat) and
        "dlc1".."dlc3" (tire forces) → tuple of (mode label, f_hz, zeta,
        share) for every lightly damped mode (ζ < 0.02) whose band
        f_d·(1 ± 3ζ) carries at least 10 % of that quantity's variance
        (f_hz is the damped frequency f_d); ``()`` when none.  With friction
        they are the equivalent model's modes, named after the nearest linear mode.  For a single
        resonance that band holds (2/π)·atan(3) ≈ 80 % of the peak's
        variance, so a large share means the r.m.s. scales with the small,
        uncertain damping (≈ 1/√ζ).  See :meth:`warnings`.
    friction : EquivalentFriction or None
        With ``friction=True``: the converged equivalent linearization of each
        friction element (c_e, k_e, the iteration count); else None.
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
    light_modes: dict = field(default_factory=dict)
    friction: EquivalentFriction | None = None

    def warnings(self) -> list[str]:
        """One sentence per (quantity, lightly damped mode) of :attr:`light_modes`, largest share first.

        E.g. ``"a_w: 35 % of the variance is in the lightly damped mode 'beam walk (wheels 2, 3 in
        anti-phase)' (6.97 Hz, ζ = 0.00065); the r.m.s. depends on that small damping"``.
        """
        items = [(share, name, label, f, z) for name, found in self.light_modes.items() for label, f, z, share in found]
        return [
            f"{name}: {100 * share:.0f} % of the variance is in the lightly damped mode '{label}' "
            f"({f:.3g} Hz, ζ = {z:.2g}); the r.m.s. depends on that small damping"
            for share, name, label, f, z in sorted(items, key=lambda item: -item[0])
        ]

    def psd_of(self, output: str) -> np.ndarray:
        """PSD of one output on ``f_hz``."""
        if output not in self.outputs:
            raise ValueError(f"output {output!r} not computed; available: {', '.join(self.outputs)}")
        return self.psd[:, self.outputs.index(output)]

    def vdv(self, duration: float) -> float:
        """VDV over ``duration`` (s) of driving, a_w·(3T)^¼ (Gaussian stationary: E[a⁴] = 3σ⁴), m/s^1.75."""
        return float(stationary_vdv(self.a_w, _checks.positive(duration, "duration", "s", 1e6)))

    def msdv(self, duration: float) -> float:
        """MSDV over ``duration`` (s) of driving, a_wf·√T, m/s^1.5."""
        return float(stationary_msdv(self.a_wf, _checks.positive(duration, "duration", "s", 1e6)))


def random_road_response(
    model,
    road_class: str | RandomRoad,
    speed: float,
    outputs: Sequence[str] | None = None,
    f_hz=None,
    *,
    n_min: float | None = None,
    n_max: float | None = None,
    n_points: int = 2000,
    friction: bool = False,
) -> StochasticResponse:
    """r.m.s. response to a random ISO 8608 road, from the frequency response.

    With ``friction=True`` the leaf-spring and pivot friction of
    :func:`model.simulate_nonlinear` (Dahl's law) is included by Gaussian
    closure (:mod:`model.closure`): each element becomes a Maxwell element
    whose rates follow from the response statistics on this road at this
    speed, iterated to a fixed point; bump stops and lift-off are not
    included (the Gaussian response has neither).

    σ² = ∫ ``|H_comb(f)|²`` Gd(f/v)/v df over the road's temporal band
    v·n_min .. v·n_max, with H_comb the single-profile response (axle delays
    s_i/v).  Default band: ISO 8608's 0.011..2.83 cycles/m, the band of
    :class:`model.road.RandomRoad`, so simulations of such roads converge to
    these values.

    Integration grid: ``n_points`` log-spaced points over the band (2000
    points on the 2.4 decades of the ISO band: a spacing of 0.28 %, so a
    resonance with ζ = 0.05 spans 35 points across its half-power band and the
    wheelbase ripple of ``|H_comb|²``, period v/s_3 Hz, ≥ 25 points per period at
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
    road_class : str or RandomRoad
        ISO 8608 class ``"A"`` .. ``"H"``, or a :class:`~model.road.RandomRoad`
        (its class and band; then ``n_min``/``n_max`` are not given).
    speed : float
        m/s, in (0, 100].
    outputs : sequence of str, optional
        Outputs to report (default :data:`DEFAULT_OUTPUTS`); the seat
        acceleration and tire forces are always computed for a_w and DLC.
    f_hz : array_like, optional
        Frequencies (Hz, > 0) at which to return the PSDs for plotting.
        Default: the integration grid.  The r.m.s. values always come from
        the integration grid.
    n_min, n_max : float, optional
        Class letter: spatial band, cycles/m (default ISO 8608's 0.011..2.83;
        n_max may be ``math.inf``).  A RandomRoad carries its own band.
    n_points : int
        Log-grid points over the band, in [200, 200000].
    friction : bool
        Linearize the friction elements (F_f at the rear springs, T_piv at the
        pivot) by Gaussian closure; the result's ``friction`` reports c_e, k_e
        and the iterations.

    Returns
    -------
    StochasticResponse
        Its ``light_modes`` / ``warnings()`` name the lightly damped modes
        (ζ < 0.02) that carry at least 10 % of a variance.

    Raises
    ------
    ValueError
        For a bad argument; and when an undamped mode (ζ < 1e-6,
        :data:`model.modal.UNDAMPED_ZETA`) lies inside the road's temporal
        band: its random-road variance is infinite.  The message names the
        variant, the mode, its frequency and ζ, and the damping parameters,
        now zero, that would damp it.
    FrictionClosureError
        (a ValueError) With ``friction=True``, when the closure's iteration does not converge.
    """
    cls, lo, hi = random_road_band(road_class, n_min, n_max)
    v = _checks.speed(speed)
    n_points = _checks.integer(n_points, "n_points", *N_POINTS_RANGE)
    names = tuple(DEFAULT_OUTPUTS if outputs is None else outputs)
    if not names:
        raise ValueError("outputs must name at least one output (see model.outputs.names)")
    model.outputs.index(names)  # ValueError for unknown names
    all_names = list(dict.fromkeys(names + CORE_OUTPUTS))
    speeds = np.array([v])
    equivalent = None
    if friction:
        spectra, equivalent, transfer_at = friction_road_spectra(model, cls, v, lo, hi, n_points, all_names)
    else:
        spectra = random_road_spectra(model, cls, speeds, lo, hi, n_points, all_names)
        transfer_at = lambda f: response_channels(model, f, all_names)
    sigma = dict(zip(spectra.channels, spectra.sigma[0]))

    # the PSDs for plotting, on the integration grid or the caller's
    if f_hz is None:
        f_out, Hc_out, Gu_out = spectra.f_hz, spectra.combined[0], spectra.road_psd[0]
    else:
        f_out = _checks.frequencies(f_hz)
        H_out, _ = transfer_at(f_out)
        Hc_out = combined_response(H_out, f_out, axle_positions(model.values), speeds)[0]
        Gu_out = temporal_psd(cls, f_out, speeds)[0]
    in_band = (f_out >= v * lo * (1 - 1e-12)) & (f_out <= v * hi * (1 + 1e-12))
    Gu_out = np.where(in_band, Gu_out, 0.0)
    S_out = np.abs(Hc_out) ** 2 * Gu_out[:, None]
    column = {name: j for j, name in enumerate(spectra.channels)}

    static = static_axle_loads(model)
    S = static.forces
    tire_rms = np.array([sigma[n] for n in ("F_t1", "F_t2", "F_t3")])
    dlc = tire_rms / S
    imb_static = float((S[1] - S[2]) / static.mean_rear)
    imb_dyn = float(sigma["F_t2−F_t3"] / static.mean_rear)
    a_w = float(sigma["Wk·a_z_s"])
    # variance share of each lightly damped mode's band, per reported quantity
    shares = spectra.mode_shares()[:, 0, :]  # (n_modes, n_ch)
    keys = {**{n: n for n in names}, **LIGHT_METRICS}
    light = {
        key: tuple(
            (label, f, z, float(shares[k, column[channel]]))
            for k, (label, f, z) in enumerate(spectra.light_modes)
            if shares[k, column[channel]] >= LIGHT_SHARE
        )
        for key, channel in keys.items()
    }
    return StochasticResponse(
        variant=model.variant,
        road_class=cls,
        speed=v,
        n_band=(lo, hi),
        f_band=(v * lo, v * hi),
        outputs=names,
        rms={n: float(sigma[n]) for n in names},
        a_w=a_w,
        a_wf=float(sigma["Wf·a_z_s"]),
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
        psd=S_out[:, [column[n] for n in names]],
        seat_psd_wk=S_out[:, column["Wk·a_z_s"]],
        road_psd=Gu_out,
        units={n: model.outputs.units[n] for n in names},
        light_modes=light,
        friction=equivalent,
    )
