"""Friction on a random road without a time-domain run: Gaussian closure of the Dahl law.

Each friction element j (leaf springs 2 and 3, the pivot) acts on its
kinematic row r_j: deflection δ_j = r_jᵀq, force G_j entering as −r_j G_j, and
Dahl's law dG/dt = (F_f·δ̇ − G·|δ̇|)/β.  For jointly Gaussian, zero-mean
(δ̇, G) the law is replaced by its expected derivatives (Wen 1980; Roberts &
Spanos, *Random Vibration and Statistical Linearization*):

    dG/dt ≈ c_e·δ̇ + k_e·G,
    c_e = (F_f − √(2/π)·E[G·δ̇]/σ_δ̇)/β,     k_e = −√(2/π)·σ_δ̇/β.

In the frequency domain that is a Maxwell element, G = D·δ with
D = c_e·s/(s − k_e): a spring of rate c_e at high frequency (pre-sliding), a
damper of rate c_e/|k_e| at low frequency (sliding).

The fixed point.  From the linear model come the road's deflections δ₀(f)
(one profile, axle i delayed by s_i/v, summed in the frequency domain: no Padé)
and the deflections per unit friction force, P(f).  The equivalent model's
deflections then follow from a 2×2 or 3×3 solve per frequency,
(I − P·diag(D))·δ = δ₀, so each iteration is cheap.  It runs on the linear
model's integration grid (:func:`model.spectral.pole_grid`) with half-step
under-relaxation, from c_e = F_f/β and the linear model's k_e, to a relative
change of :data:`CLOSURE_TOLERANCE`.

The result is a linear model with one state more per friction element,
[x, G]: ẋ = A x + B u + B_f G, Ġ = c_e·r q̇ + k_e·G.  Its outputs are
integrated exactly as the linear model's, on the grid of its own poles
(refining there changes c_e and k_e by about 1e-6 if the iteration is redone).

Pure numerics: numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._blas import single_blas_thread
from ._closure_kernel import closure_statistics
from .frequency import state_transfer
from .spectral import pole_grid, tire_corners
from .system import OutputSet, eigen_decomposition

__all__ = [
    "CLOSURE_MAX_ITERATIONS",
    "CLOSURE_TOLERANCE",
    "EquivalentFriction",
    "EquivalentSystem",
    "FrictionClosure",
    "FrictionClosureError",
    "friction_road_spectra",
    "solve_closure",
]

#: The iteration stops when no c_e or k_e changes by more than this, relative.
CLOSURE_TOLERANCE = 1e-7
#: Iterations allowed before :class:`FrictionClosureError`.
CLOSURE_MAX_ITERATIONS = 300

_RELAXATION = 0.5  # half-step under-relaxation: the plain iteration overshoots on the pivot
_SQRT_2_PI = math.sqrt(2.0 / math.pi)
_HISTORY = 4  # Anderson mixing depth
_CHUNK = 32  # designs per pass: the modal arrays (designs × grid × modes) stay a few tens of MB


class FrictionClosureError(ValueError):
    """The Gaussian-closure iteration did not reach a fixed point (the message names the element and how far it was)."""


@dataclass(frozen=True, eq=False)
class FrictionClosure:
    """The converged equivalent linearization of the friction elements, of N designs.

    Attributes
    ----------
    elements : tuple of str
        The friction outputs, e.g. ``("G_f2", "G_f3", "T_piv")``.
    force : ndarray (N, n_fr)
        F_f (N) or T_piv (N·m) of each element.
    transition : ndarray (N, n_fr)
        beta_f (m) or th_piv (rad).
    c_e : ndarray (N, n_fr)
        Pre-sliding rate of the Maxwell element, N/m (N·m/rad for the pivot); 0 without friction.
    k_e : ndarray (N, n_fr)
        Its relaxation rate, 1/s (negative).
    rate_rms : ndarray (N, n_fr)
        σ of the element's deflection rate δ̇, m/s (rad/s).
    force_rms : ndarray (N, n_fr)
        σ of its friction force G, N (N·m).
    iterations : ndarray (N,) of int
        Fixed-point iterations; 0 where the design has no friction.
    failed : dict of int → str
        Designs that did not converge, and why (their coefficients are NaN).
    """

    elements: tuple[str, ...]
    force: np.ndarray
    transition: np.ndarray
    c_e: np.ndarray
    k_e: np.ndarray
    rate_rms: np.ndarray
    force_rms: np.ndarray
    iterations: np.ndarray
    failed: dict

    @property
    def damping(self) -> np.ndarray:
        """Low-frequency (sliding) damper rate c_e/|k_e| of each element, N·s/m (N·m·s/rad)."""
        return self.c_e / np.abs(self.k_e)

    def design(self, index: int) -> EquivalentFriction:
        """The closure of one design; FrictionClosureError if it did not converge."""
        if index in self.failed:
            raise FrictionClosureError(self.failed[index])
        return EquivalentFriction(self.elements, *(getattr(self, k)[index].copy() for k in ("c_e", "k_e", "rate_rms", "force_rms")),
                                  int(self.iterations[index]))


@dataclass(frozen=True, eq=False)
class EquivalentFriction:
    """One design's converged closure, as :func:`model.random_road_response` reports it (``friction=True``).

    Attributes
    ----------
    elements : tuple of str
        The friction outputs, e.g. ``("G_f2", "G_f3", "T_piv")``.
    c_e : ndarray (n_fr,)
        Pre-sliding rate of each Maxwell element, N/m (N·m/rad for the pivot).
    k_e : ndarray (n_fr,)
        Relaxation rate, 1/s (negative).
    rate_rms, force_rms : ndarray (n_fr,)
        σ of the deflection rate (m/s, rad/s) and of the friction force (N, N·m).
    iterations : int
    """

    elements: tuple[str, ...]
    c_e: np.ndarray
    k_e: np.ndarray
    rate_rms: np.ndarray
    force_rms: np.ndarray
    iterations: int

    @property
    def damping(self) -> np.ndarray:
        """Low-frequency (sliding) damper rate c_e/|k_e|, N·s/m (N·m·s/rad)."""
        return self.c_e / np.abs(self.k_e)


def friction_elements(matrices, n_designs: int):
    """(names, R (N, n_fr, n_dof), F (N, n_fr), β (N, n_fr)) of the friction elements, in element-list order."""
    rows = [e for e in matrices.nonlinear if e.kind == "friction"]
    n = matrices.M.shape[-1]
    R = np.stack([np.broadcast_to(e.row, (n_designs, n)) for e in rows], axis=1) if rows else np.zeros((n_designs, 0, n))
    force = np.stack([np.broadcast_to(np.asarray(e.values[0], float), (n_designs,)) for e in rows], axis=1) if rows else np.zeros((n_designs, 0))
    transition = np.stack([np.broadcast_to(np.asarray(e.values[1], float), (n_designs,)) for e in rows], axis=1) if rows else np.ones((n_designs, 0))
    return tuple(e.output for e in rows), R, force, transition


def _statistics(omega, weights, P, d0, c_e, k_e):
    """σ_δ̇, E[G·δ̇] and σ_G of each element (N, m) for the coefficients c_e, k_e (N, m); P, d0 padded to 3 elements."""
    n, m = c_e.shape
    pad = ((0, 0), (0, 3 - m))
    c3, k3 = np.pad(c_e, pad), np.pad(k_e, pad, constant_values=-1.0)
    rate_var, cross, force_var = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    closure_statistics(omega, weights, P, d0, c3, k3, rate_var, cross, force_var)
    return np.sqrt(rate_var[:, :m]), cross[:, :m], np.sqrt(force_var[:, :m])


def _closure_map(sigma, cross, force, transition, active):
    """The closure's (c_e, k_e) from the statistics (Price's theorem for the Gaussian E[G·sgn δ̇])."""
    with np.errstate(divide="ignore", invalid="ignore"):
        sliding = np.where(sigma > 0, _SQRT_2_PI * cross / sigma, 0.0)
    return np.where(active, (force - sliding) / transition, 0.0), -_SQRT_2_PI * sigma / transition


def _fixed_point(omega, weights, P, d0, force, transition, names):
    """(c_e, k_e) of a chunk of designs: the closure's fixed point, by Anderson-accelerated, half-relaxed iteration.

    The unknowns are scaled by their starting values (c_e = F/β, the linear
    model's k_e), so the residual is relative; a design stops when its largest
    residual is below :data:`CLOSURE_TOLERANCE`.  Anderson mixing over the last
    :data:`_HISTORY` steps (Walker & Ni 2011) takes 8–12 iterations where the
    plain half step takes 20–30; a step it would spoil (a non-positive rate) is
    replaced by the plain half step and the history restarts.
    """
    n_designs, m = force.shape
    active = force > 0
    sigma0 = np.sqrt(np.einsum("df,djf->dj", weights * omega**2, np.abs(d0[:, :m]) ** 2))
    scale = np.concatenate([np.where(active, force / transition, 1.0), np.where(sigma0 > 0, _SQRT_2_PI * sigma0 / transition, 1.0)], axis=1)
    mask = np.concatenate([active, active], axis=1)
    x = np.concatenate([np.where(active, 1.0, 0.0), -np.ones_like(sigma0)], axis=1)
    history_r: list[np.ndarray] = []
    history_g: list[np.ndarray] = []
    previous: tuple[np.ndarray, np.ndarray] | None = None
    iterations = np.zeros(n_designs, dtype=np.int64)
    rate_rms, force_rms = sigma0.copy(), np.zeros_like(sigma0)
    running = active.any(axis=1)
    residual = np.zeros(n_designs)
    for _ in range(CLOSURE_MAX_ITERATIONS):
        if not running.any():
            break
        c_e, k_e = (x * scale)[:, :m], (x * scale)[:, m:]
        sigma, cross, g_rms = _statistics(omega, weights, P, d0, c_e, k_e)
        c_map, k_map = _closure_map(sigma, cross, force, transition, active)
        g = np.concatenate([c_map, k_map], axis=1) / scale
        r = np.where(mask, g - x, 0.0)
        residual = np.where(running, np.abs(r).max(axis=1), residual)
        rate_rms[running], force_rms[running] = sigma[running], g_rms[running]
        iterations += running
        running &= ~(residual < CLOSURE_TOLERANCE)
        if previous is not None:
            history_r.append(r - previous[0])
            history_g.append(g - previous[1])
            del history_r[:-_HISTORY], history_g[:-_HISTORY]
        previous = (r, g)
        plain = x + _RELAXATION * r
        step = plain
        if history_r:
            dR, dG = np.stack(history_r, axis=2), np.stack(history_g, axis=2)  # (N, p, h)
            gram = np.einsum("dpi,dpj->dij", dR, dR) + 1e-14 * np.eye(dR.shape[2])
            gamma = np.linalg.solve(gram, np.einsum("dpi,dp->di", dR, r)[..., None])[..., 0]
            dX = dG - dR  # x_k − x_{k−1} = (g − r) differences
            step = plain - np.einsum("dpi,di->dp", dX + _RELAXATION * dR, gamma)
            bad = ~np.all(np.isfinite(step), axis=1) | np.any(mask[:, :m] & (step[:, :m] <= 0), axis=1) | np.any(step[:, m:] >= 0, axis=1)
            if bad.any():
                step[bad] = plain[bad]
                history_r.clear(), history_g.clear()
        x = np.where(running[:, None], step, x)
    failed: dict[int, str] = {}
    for d in np.flatnonzero(running | ~np.all(np.isfinite(x), axis=1)):
        worst = int(np.argmax(np.abs(np.nan_to_num(r[d], nan=np.inf)))) % m
        failed[int(d)] = (
            f"the Gaussian closure of the friction did not converge in {int(iterations[d])} iterations: {names[worst]} "
            f"still changes by {residual[d]:.2g} (relative) per step"
        )
    coefficients = x * scale
    c_e, k_e = coefficients[:, :m].copy(), coefficients[:, m:].copy()
    c_e[~active] = 0.0
    for d in failed:
        c_e[d] = k_e[d] = np.nan
    return c_e, k_e, rate_rms, force_rms, iterations, failed


def _friction_input(M, R):
    """B_f (N, 2n, n_fr): a friction force G enters as −r G, so ẋ gains [0; −M⁻¹rᵀ] G."""
    low = -np.linalg.solve(M, np.swapaxes(R, -1, -2))
    return np.concatenate([np.zeros_like(low), low], axis=-2)


def _pieces(eigen, A, B, B_f, R, grids, positions, speed):
    """Road → deflection δ₀ (N, 3, L) on the combined profile, and friction force → deflection P (N, 3, 3, L).

    The element axes are padded to 3 with zeros (the kernel's layout), the grid is the last axis.
    """
    n_designs, L = grids.shape
    m = R.shape[1]
    s = 2j * np.pi * grids
    C_d = np.concatenate([R, np.zeros_like(R)], axis=-1)  # δ = r q reads the position states
    phase = np.exp(-s[..., None] * (positions / speed)[:, None, :])  # (N, L, 3)
    d0 = np.zeros((n_designs, 3, L), complex)
    P = np.zeros((n_designs, 3, 3, L), complex)
    for d in range(n_designs):
        one = _Batched(eigen.values[d], eigen.vectors[d], None, bool(eigen.defective[d]))
        modal = None if one.defective else np.concatenate([eigen.modal_inputs[d], np.linalg.solve(one.vectors, B_f[d].astype(complex))], axis=1)
        T = state_transfer(one, A[d], np.concatenate([B[d], B_f[d]], axis=1), C_d[d], s[d], modal).transpose(1, 2, 0)
        d0[d, :m] = np.einsum("jrf,fr->jf", T[:, :3], phase[d])
        P[d, :m, :m] = T[:, 3:]
    return d0, P


def _grids_and_weights(eigen, corners, road_class, speed, n_lo, n_hi, n_points):
    """Each design's integration grid and its quadrature weights of ∫ · G_u df over the band (trapezoid in
    ln f, exact edges), padded to one length by repeating the grid's top with weight 0: (N, L) each."""
    from .spectral import temporal_psd, trapezoid_weights

    v = np.array([speed])
    grids, weights = [], []
    for d in range(eigen.values.shape[0]):
        f = pole_grid(eigen.values[d], float(corners[d]), speed * n_lo, speed * n_hi, n_points)
        w = trapezoid_weights(np.log(f), np.log(v * n_lo), np.log(np.minimum(v * n_hi, f[-1])))[0] * f
        grids.append(f)
        weights.append(w * temporal_psd(road_class, f, v)[0])
    L = max(f.size for f in grids)
    pad = [L - f.size for f in grids]
    return (np.array([np.concatenate([f, np.full(p, f[-1])]) for f, p in zip(grids, pad)]),
            np.array([np.concatenate([w, np.zeros(p)]) for w, p in zip(weights, pad)]))


@single_blas_thread
def solve_closure(system, road_class: str, speed: float, n_lo: float, n_hi: float, n_points: int) -> FrictionClosure:
    """The Gaussian closure of every friction element of every design, on one random road at one speed.

    Parameters
    ----------
    system : TruckModel or DesignBatch
        The linear model(s): ``matrices``, ``eigen``, ``A``, ``B``, ``values``
        (a single model is a batch of one).
    road_class : str
        ISO 8608 class letter (validated).
    speed : float
        m/s (validated).
    n_lo, n_hi : float
        Spatial band, cycles/m (finite).
    n_points : int
        Log-grid points of the integration grid, as :func:`model.random_road_response`.

    Returns
    -------
    FrictionClosure
        ``failed`` lists the designs whose iteration did not converge.
    """
    matrices, eigen = system.matrices, _batched_eigen(system.eigen)
    n_designs = eigen.values.shape[0]
    A, B = (np.broadcast_to(x, (n_designs,) + x.shape[-2:]) for x in (system.A, system.B))
    M = np.broadcast_to(matrices.M, (n_designs,) + matrices.M.shape[-2:])
    names, R, force, transition = friction_elements(matrices, n_designs)
    positions = np.column_stack([np.zeros(n_designs), *(np.broadcast_to(system.values[k], (n_designs,)) for k in ("s_2", "s_3"))])
    B_f = _friction_input(M, R)
    corners = np.broadcast_to(tire_corners(matrices), (n_designs,))
    parts = []
    for lo in range(0, n_designs, _CHUNK):
        sl = slice(lo, min(lo + _CHUNK, n_designs))
        sub = _Batched(eigen.values[sl], eigen.vectors[sl], None if eigen.modal_inputs is None else eigen.modal_inputs[sl],
                       eigen.defective[sl])
        grids, weights = _grids_and_weights(sub, corners[sl], road_class, speed, n_lo, n_hi, n_points)
        d0, P = _pieces(sub, A[sl], B[sl], B_f[sl], R[sl], grids, positions[sl], speed)
        parts.append(_fixed_point(2 * np.pi * grids, weights, P, d0, force[sl], transition[sl], names))
    c_e, k_e, rate_rms, force_rms, iterations = (np.concatenate([p[i] for p in parts]) for i in range(5))
    failed = {k * _CHUNK + d: why for k, part in enumerate(parts) for d, why in part[5].items()}
    return FrictionClosure(names, np.array(force), np.array(transition), c_e, k_e, rate_rms, force_rms, iterations, failed)


@dataclass(frozen=True)
class _Batched:
    """The arrays of an eigen-decomposition: of one design, or with a leading design axis."""

    values: np.ndarray
    vectors: np.ndarray
    modal_inputs: np.ndarray | None
    defective: np.ndarray


def _batched_eigen(eig):
    """A decomposition with a leading design axis (one model's gets an axis of one)."""
    if np.ndim(eig.values) == 2:
        return eig
    return _Batched(eig.values[None], eig.vectors[None], None if eig.modal_inputs is None else eig.modal_inputs[None],
                    np.array([bool(eig.defective)]))


class EquivalentSystem:
    """The equivalent linear model of N designs with friction: state [x, G], one state more per friction element.

    It offers what the linear designs offer to :func:`model.batch_spectral.batch_road_sigma`
    (``outputs``, ``eigen``, ``matrices``, ``positions``, ``size``,
    ``static_tire_loads``), so the equivalent model is integrated by the same
    code, point for point, as the linear one.

    Parameters
    ----------
    batch : DesignBatch
        The linear designs.
    closure : FrictionClosure
        Their converged coefficients (a failed design has NaN ones and is not evaluated).
    """

    def __init__(self, batch, closure: FrictionClosure):
        batch = batch if np.ndim(batch.A) == 3 else _OneDesign(batch)
        self.batch, self.closure = batch, closure
        self.size, self.values, self.matrices, self.variant = batch.size, batch.values, batch.matrices, batch.variant
        n_designs = batch.size
        _, R, _, _ = friction_elements(batch.matrices, n_designs)
        B_f = _friction_input(batch.matrices.M, R)
        c_e = np.nan_to_num(closure.c_e)
        k_e = np.where(np.isfinite(closure.k_e), closure.k_e, -1.0)
        rate_rows = np.concatenate([np.zeros_like(R), R], axis=-1)  # δ̇ = r q̇ = r (x_v + M⁻¹C_u u)
        top = np.concatenate([batch.A, B_f], axis=-1)
        bottom = np.concatenate([c_e[..., None] * rate_rows, k_e[..., None] * np.eye(R.shape[1])], axis=-1)
        self.A = np.concatenate([top, bottom], axis=-2)
        self.B = np.concatenate([batch.B, c_e[..., None] * np.einsum("djn,dnr->djr", R, batch.Minv_C_u)], axis=-2)
        self._B_f, self._n_dof = B_f, batch.matrices.M.shape[-1]

    @cached_property
    def outputs(self) -> OutputSet:
        """The linear outputs with a column per friction force: only an acceleration a_<dof> sees it at once (M⁻¹)."""
        out = self.batch.outputs
        D_f = np.zeros(out.C.shape[:-1] + (self._B_f.shape[-1],))
        dofs = list(self.batch.dofs)
        for o, name in enumerate(out.names):
            if name.startswith("a_") and name[2:] in dofs:
                D_f[..., o, :] = self._B_f[..., self._n_dof + dofs.index(name[2:]), :]
        return OutputSet(out.names, out.units, out.descriptions, np.concatenate([out.C, D_f], axis=-1), out.D, out.E)

    @cached_property
    def eigen(self):
        """Eigen-decomposition of the equivalent state matrix (one batched LAPACK call)."""
        return eigen_decomposition(self.A, self.B)

    @property
    def static_tire_loads(self) -> np.ndarray:
        """Unchanged by friction, which is at rest in the static equilibrium."""
        return self.batch.static_tire_loads

    def positions(self) -> np.ndarray:
        """Axle positions (N, 3), m."""
        return self.batch.positions()


class _OneDesign:
    """One TruckModel seen as a batch of one design (any variant, 9dof-paper included)."""

    def __init__(self, model):
        self.model, self.size, self.variant, self.dofs = model, 1, model.variant, model.dofs
        self.values = {k: np.array([v]) for k, v in model.values.items()}
        self.matrices = model.matrices
        self.A, self.B, self.Minv_C_u = model.A[None], model.B[None], model.Minv_C_u[None]

    @cached_property
    def outputs(self) -> OutputSet:
        out = self.model.outputs
        return OutputSet(out.names, out.units, out.descriptions, out.C[None], out.D[None], out.E[None])

    @property
    def eigen(self):
        return _batched_eigen(self.model.eigen)

    @property
    def static_tire_loads(self) -> np.ndarray:
        from .loads import static_axle_loads

        return static_axle_loads(self.model).forces[None]

    def positions(self) -> np.ndarray:
        return np.array([[0.0, self.model.values["s_2"], self.model.values["s_3"]]])


def friction_road_spectra(model, road_class: str, speed: float, n_lo: float, n_hi: float, n_points: int, names):
    """:func:`model.spectral.random_road_spectra` of one model with its friction linearized by the closure.

    Returns
    -------
    spectra : RoadSpectra
        Band r.m.s. and spectra of ``names`` and the derived channels at the one speed.
    friction : EquivalentFriction
    transfer_at : callable
        f (Hz) → (H with the derived channels (n_f, n_ch, 3), channel names) of the equivalent model.

    Raises
    ------
    FrictionClosureError
        When the iteration does not converge.
    ValueError
        When the equivalent model keeps an undamped mode inside the road band.
    """
    from .modal import LIGHT_DAMPING, UNDAMPED_ZETA, light_band, modes
    from .road import axle_positions
    from .spectral import RoadSpectra, band_variance, with_derived_channels

    closure = solve_closure(model, road_class, speed, n_lo, n_hi, n_points)
    friction = closure.design(0)
    system = EquivalentSystem(model, closure)
    eig = _Batched(*(x[0] for x in (system.eigen.values, system.eigen.vectors)),
                   None if system.eigen.modal_inputs is None else system.eigen.modal_inputs[0], bool(system.eigen.defective[0]))
    lam = eig.values
    f_lo, f_hi = speed * n_lo, speed * n_hi
    osc = lam[lam.imag > 1e-9]
    f_d, zeta = osc.imag / (2 * np.pi), -osc.real / np.abs(osc)
    undamped = (zeta < UNDAMPED_ZETA) & (f_d >= f_lo) & (f_d <= f_hi)
    if undamped.any():
        raise ValueError(
            f"{model.variant} with friction keeps an undamped mode at {f_d[undamped][0]:.3g} Hz inside the road band: "
            "its random-road variance is infinite; give it damping (c_piv, c_Ls or c_s > 0) or friction (F_f, T_piv > 0)"
        )
    out = system.outputs
    idx = out.index(tuple(names))
    C, D, E = out.C[0][idx], out.D[0][idx], out.E[0][idx]

    def transfer_at(f):
        s = 2j * np.pi * np.asarray(f, float)
        H = state_transfer(eig, system.A[0], system.B[0], C, s) + D[None] + s[:, None, None] * E[None]
        return with_derived_channels(H, f, names)

    f = pole_grid(lam, float(tire_corners(model.matrices)), f_lo, f_hi, n_points)
    H, channels = transfer_at(f)
    v = np.array([speed])
    var, Hc, Gu = band_variance(f, H, axle_positions(model.values), v, road_class, n_lo, n_hi, channels)
    # the equivalent model's lightly damped modes, named after the linear mode nearest in the complex plane
    light = []
    if np.any(zeta < LIGHT_DAMPING):
        analysis = modes(model)
        for lam_k, f_k, z_k in zip(osc, f_d, zeta):
            if z_k < LIGHT_DAMPING:
                label = analysis.labels[int(np.argmin(np.abs(analysis.eigenvalues - lam_k)))] if analysis.labels else "mode"
                if light_band(f_k, z_k)[1] >= f_lo and light_band(f_k, z_k)[0] <= f_hi:
                    light.append((f"{label} (with friction)", float(f_k), float(z_k)))
    spectra = RoadSpectra(f, tuple(channels), np.sqrt(var), Hc, Gu, v, (n_lo, n_hi), tuple(sorted(light, key=lambda m: m[1])))
    return spectra, friction, transfer_at
