"""Exact time response on a uniform grid.

The first-order-hold recurrence x[k+1] = Φ x[k] + Γ0 u[k] + Γ1 u[k+1] is
exact for piecewise-linear road input.  Rather than stepping it in Python
(as scipy.signal.lsim does), Φ is brought once into real modal form
(2x2 rotation-scaling blocks) and the decoupled recursions run in a small
compiled kernel (_kernels.py).  A defective or badly conditioned Φ (e.g. the
rigid pitch mode of ``9dof-paper``) uses the compiled full-matrix recursion.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator

import numpy as np

from . import _checks
from ._blas import single_blas_thread
from ._kernels import matrix_recursion, modal_recursion
from .system import TruckModel

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["simulate", "SimulationResult", "check_road_input"]

_MAX_EIGVEC_COND = 1e5


def check_road_input(u, n_samples: int) -> np.ndarray:
    """Validate road heights u of shape (N, 3), finite, in m."""
    u = np.asarray(u, dtype=float)
    if u.shape != (n_samples, 3):
        raise ValueError(f"u must have shape (len(t), 3) = ({n_samples}, 3): road height under axles 1..3; got {u.shape}")
    return _checks.array(u, "u", "m", ndim=2)


class SimulationResult(Mapping):
    """Time response with named outputs, computed on first access.

    ``r["z_ch"]`` gives one output as an (N,) array; ``r.t`` the time grid,
    ``r.x`` the state trajectory, ``r.units[name]`` the unit.  Iterating gives
    every output name of the model.

    Parameters
    ----------
    model : TruckModel
        The model simulated.
    t : ndarray (N,)
        Time grid, s.
    u : ndarray (N, 3)
        Road height under axles 1, 2, 3, m.
    coordinates : ndarray (N, k)
        The trajectory in the coordinates it was computed in: real modal
        coordinates, or the state x itself when ``to_state_T`` is None.
    to_state_T : ndarray (k, 2n), optional
        Maps them to the state: x = coordinates @ to_state_T.
    """

    def __init__(self, model: TruckModel, t: np.ndarray, u: np.ndarray, coordinates: np.ndarray, to_state_T: np.ndarray | None = None):
        # the trajectory is kept in the coordinates it was computed in (modal or state):
        # outputs map from there directly, and the full state is formed only if asked for
        self.model, self.t, self.u = model, t, u
        self._coordinates, self._to_state_T = coordinates, to_state_T
        self._x: np.ndarray | None = None if to_state_T is not None else coordinates
        self.units = model.outputs.units
        self._cache: dict[str, np.ndarray] = {}
        self._u_rate: np.ndarray | None = None

    def _road_rate(self) -> np.ndarray:
        # only for the u̇ feedthrough of accelerations and tire forces with tire damping
        if self._u_rate is None:
            self._u_rate = np.gradient(self.u, self.t, axis=0)
        return self._u_rate

    @property
    @single_blas_thread
    def x(self) -> np.ndarray:
        """State trajectory (N, 2n): x = [q, q̇ − M⁻¹C_u u]."""
        if self._x is None:
            self._x = self._coordinates @ self._to_state_T
        return self._x

    @single_blas_thread
    def outputs(self, names) -> np.ndarray:
        """Several outputs at once as an (N, len(names)) array."""
        out = self.model.outputs
        idx = out.index(names)
        C = out.C[idx].T if self._to_state_T is None else self._to_state_T @ out.C[idx].T
        y = self._coordinates @ C + self.u @ out.D[idx].T
        E = out.E[idx]
        if np.any(E):
            y += self._road_rate() @ E.T
        return y

    def prefetch(self, names) -> None:
        """Compute several outputs in one matrix product and cache them."""
        missing = [n for n in dict.fromkeys(names) if n not in self._cache]
        if missing:
            y = self.outputs(missing)
            for j, n in enumerate(missing):
                self._cache[n] = y[:, j]

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._cache:
            self._cache[name] = self.outputs([name])[:, 0]
        return self._cache[name]

    def __contains__(self, name) -> bool:
        return isinstance(name, str) and name in self.units

    def __iter__(self) -> Iterator[str]:
        return iter(self.model.outputs.names)

    def __len__(self) -> int:
        return len(self.model.outputs.names)

    def __repr__(self) -> str:
        return f"SimulationResult({self.model.variant!r}, {self.t.size} samples, {len(self)} outputs)"

    def to_dataframe(self, outputs: str | Sequence[str] | None = None) -> pd.DataFrame:
        """The response as a tidy table: one row per time sample.

        Parameters
        ----------
        outputs : str or sequence of str, optional
            Output names, in the order wanted (``list(result)`` gives them all;
            a name given twice appears once); default every output of the
            result.  A :class:`~model.nonlinear.NonlinearResult` has its
            nonlinear outputs too (``contact1..3`` as the 0/1 floats it gives,
            ``F_bs1..3``, ``G_f2``, ``T_piv``, ``E_f``, ...).

        Returns
        -------
        pandas.DataFrame
            Columns ``t`` (s), the outputs, then ``variant`` (the model's variant
            name, the same on every row), so that the tables of several variants
            ``pd.concat`` into one long table to plot or group ``by="variant"``.
            The columns hold exactly ``result.t`` and ``result[name]``.
            ``df.attrs["units"]`` maps every column to its unit (``result.units``;
            "s" for ``t``, "" for ``variant``).  ``pd.concat`` keeps ``attrs``
            only when every table has the same ones, i.e. the same outputs.

        Raises
        ------
        ValueError
            For an output the result does not have (the message names it and
            lists the outputs there are).

        Examples
        --------
        Two variants in one table, a column per output::

            runs = [simulate(build_model(p, v), t, u) for v in ("8dof", "9dof")]
            df = pd.concat([r.to_dataframe(["z_ch", "F_t2"]) for r in runs], ignore_index=True)
            df.hvplot.line(x="t", y="z_ch", by="variant")   # after ``import hvplot.pandas``
            df.attrs["units"]["F_t2"]                        # 'N'
        """
        import pandas as pd

        known = list(self)
        if outputs is None:
            names = known
        else:
            names = list(dict.fromkeys([outputs] if isinstance(outputs, str) else outputs))
            unknown = [n for n in names if n not in self]
            if unknown:
                raise ValueError(f"{self.model.variant} result has no output(s) {', '.join(map(repr, unknown))}; "
                                 f"outputs: {', '.join(known)}")
        self.prefetch(names)
        frame = pd.DataFrame({"t": self.t, **{n: self[n] for n in names}})
        frame["variant"] = self.model.variant
        frame.attrs["units"] = {"t": "s", **{n: self.units[n] for n in names}, "variant": ""}
        return frame


@dataclass(frozen=True)
class _ModalPropagator:
    """Real modal form of Φ: x = T·[p, q], each (p_j, q_j) a 2x2 rotation-scaling block."""

    a: np.ndarray
    b: np.ndarray
    to_modal: np.ndarray  # (2m, n): [p; q] = to_modal @ x
    to_state_T: np.ndarray  # (2m, n): x = [p, q] @ to_state_T
    F: np.ndarray  # (4m, 3): modal forcing [from u[k]; from u[k+1]]


def _modal_form(Phi: np.ndarray, G0: np.ndarray, G1: np.ndarray) -> _ModalPropagator | None:
    """Diagonalize Φ; None when Φ is (nearly) defective.

    A rigid-body mode (``9dof-paper``) gives a Jordan pair at eigenvalue 1:
    the eigenvectors are then nearly parallel and the modal path would lose
    digits, so such Φ use the full-matrix recursion.
    """
    lam, V = np.linalg.eig(Phi)
    gaps = np.abs(lam[:, None] - lam[None, :]) + np.eye(lam.size)
    if gaps.min() < 1e-6 or np.linalg.cond(V) > _MAX_EIGVEC_COND:
        return None
    keep = lam.imag >= 0  # one of each conjugate pair; real eigenvalues have real vectors
    weight = np.where(lam[keep].imag > 0, 2.0, 1.0)
    W = np.linalg.inv(V)[keep]
    Vk = V[:, keep] * weight
    to_modal = np.vstack([W.real, W.imag])
    # x = Σ w·Re(v ξ) = Re(V)·p − Im(V)·q
    return _ModalPropagator(
        lam[keep].real.copy(),
        lam[keep].imag.copy(),
        to_modal,
        np.ascontiguousarray(np.hstack([Vk.real, -Vk.imag]).T),
        np.vstack([to_modal @ G0, to_modal @ G1]),
    )


def _propagator(model: TruckModel, dt: float):
    """Discrete matrices and the modal form for ``dt``, cached on the model."""
    key = ("modal", float(dt))
    cache = model._discrete_cache
    if key not in cache:
        cache[key] = _modal_form(*model.discretize(dt))
    return model.discretize(dt), cache[key]


@single_blas_thread
def simulate(model: TruckModel, t, u, x0=None) -> SimulationResult:
    """Time response of ``model`` to road heights ``u`` under axles 1..3.

    Exact for u linear between samples (first-order hold, block matrix
    exponential); tire damping is handled through the state choice, without
    differentiating the road.

    Parameters
    ----------
    model : TruckModel
    t : array_like (N,)
        Uniform, increasing time grid, s.
    u : array_like (N, 3)
        Road height under axles 1, 2, 3, m (up positive).
    x0 : array_like (2n,), optional
        Initial state [q, q̇ − M⁻¹C_u u(0)]; default rest at static equilibrium.

    Returns
    -------
    SimulationResult
        Mapping of output name → (N,) array, e.g. ``r["z_ch"]``, ``r["a_z_s"]``,
        ``r["F_t2"]``.
    """
    t, dt = _checks.time_grid(t)
    u = check_road_input(u, t.size)
    n = model.n_states
    x0 = np.zeros(n) if x0 is None else _checks.array(x0, "x0", shape=(n,))
    (Phi, G0, G1), modal = _propagator(model, dt)
    if modal is None:
        forcing = u[:-1] @ G0.T + u[1:] @ G1.T
        return SimulationResult(model, t, u, matrix_recursion(Phi, forcing, x0, np.empty((t.size, n))))
    pq0 = modal.to_modal @ x0
    m = modal.a.size
    pq = modal_recursion(modal.a, modal.b, u, modal.F, pq0[:m], pq0[m:], np.empty((t.size, 2 * m)))
    return SimulationResult(model, t, u, pq, modal.to_state_T)
