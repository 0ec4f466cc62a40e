"""Random-road r.m.s. of many designs at once, on the grids and quadrature of :mod:`model.spectral`.

:func:`batch_road_sigma` gives, for every design of a :class:`~model.batch.DesignBatch`
and every speed, the band r.m.s. of the channels that :func:`model.random_road_response`
integrates (the seat acceleration weighted by Wk and Wf, the tire forces,
F_t2 − F_t3, any other output, and differences of outputs such as the wheel's
travel towards the chassis).  Each design gets exactly the integration grid a
single model would get (:func:`model.spectral.pole_grid`), and the compiled
kernel repeats the trapezoid in ln f point for point, so the two agree to
rounding; the batch only removes the per-design Python work.

Designs the kernel does not cover are marked, never guessed: a defective
eigenvector matrix (evaluate that design with :func:`model.random_road_response`),
a band reaching above the grid's cap (its analytic tail), and an undamped mode
inside the band (infinite variance, as :func:`model.modal.check_random_road_damping`
says): their r.m.s. is NaN and ``reason`` says why.

Pure numerics: numpy and numba.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ._batch_kernel import band_variances
from ._blas import single_blas_thread
from .batch import DesignBatch
from .modal import UNDAMPED_ZETA
from .roughness import ISO8608_GD_N0, N0, WAVINESS
from .roughness import road_class as canonical_class
from .spectral import CORE_OUTPUTS, pole_grid, tire_corners
from .weighting import _analog_sections

__all__ = ["BatchSpectra", "batch_road_sigma"]


@dataclass(frozen=True, eq=False)
class BatchSpectra:
    """Band r.m.s. of N designs at S speeds.

    Attributes
    ----------
    channels : tuple of str
        The outputs asked for, the differences, then "Wk·a_z_s", "Wf·a_z_s" and "F_t2−F_t3".
    sigma : ndarray (N, S, n_ch)
        NaN for a design listed in ``reason``.
    speeds : ndarray (S,)
    reason : dict of int → str
        Designs not evaluated, and why.
    """

    channels: tuple[str, ...]
    sigma: np.ndarray
    speeds: np.ndarray
    reason: dict

    def rms(self, name: str) -> np.ndarray:
        """r.m.s. of one channel, (N, S)."""
        return self.sigma[:, :, self.channels.index(name)]


def _sections(name: str) -> tuple[np.ndarray, np.ndarray]:
    sections = _analog_sections(name)
    width = max(max(b.size, a.size) for b, a in sections)
    coefficients = np.zeros((len(sections), 2, width))
    orders = np.zeros((len(sections), 2), dtype=np.int64)
    for m, (b, a) in enumerate(sections):
        coefficients[m, 0, : b.size], coefficients[m, 1, : a.size] = b, a
        orders[m] = b.size, a.size
    return coefficients, orders


_WK, _WF = _sections("Wk"), _sections("Wf")


@single_blas_thread
def batch_road_sigma(
    batch: DesignBatch,
    road_class: str,
    speeds: Sequence[float],
    n_min: float,
    n_max: float,
    n_points: int = 2000,
    outputs: Sequence[str] = (),
    differences: Mapping[str, tuple[str, str]] | None = None,
) -> BatchSpectra:
    """Band r.m.s. on a random ISO 8608 road for every design and speed.

    Parameters
    ----------
    batch : DesignBatch
    road_class : str
        ``"A"`` .. ``"H"``.
    speeds : sequence of float
        Strictly increasing, m/s (one grid covers the band of all of them, as
        :func:`model.speed_sweep`; one speed gives the grid of
        :func:`model.random_road_response`).
    n_min, n_max : float
        Spatial band, cycles/m (finite).
    n_points : int
        Log-grid points, as ``random_road_response``.
    outputs : sequence of str
        Model outputs besides :data:`model.spectral.CORE_OUTPUTS` (always included).
    differences : mapping name → (output a, output b), optional
        Channels a − b, formed before the modal sum (e.g. the wheel's rise towards
        the chassis above it, z_w2 − z_ch_a2).

    Returns
    -------
    BatchSpectra
    """
    cls = canonical_class(road_class)
    v = np.asarray(speeds, dtype=float)
    differences = dict(differences or {})
    base = list(dict.fromkeys([*CORE_OUTPUTS, *outputs]))
    rows = batch.outputs
    idx = rows.index(base)
    C, D, E = rows.C[:, idx], rows.D[:, idx], rows.E[:, idx]
    if differences:
        pairs = [(rows.index([a])[0], rows.index([b])[0]) for a, b in differences.values()]
        C = np.concatenate([C, np.stack([rows.C[:, a] - rows.C[:, b] for a, b in pairs], axis=1)], axis=1)
        D = np.concatenate([D, np.stack([rows.D[:, a] - rows.D[:, b] for a, b in pairs], axis=1)], axis=1)
        E = np.concatenate([E, np.stack([rows.E[:, a] - rows.E[:, b] for a, b in pairs], axis=1)], axis=1)
    names = base + list(differences)
    eig = batch.eigen
    f_lo, f_hi = v[0] * n_min, v[-1] * n_max
    corners = tire_corners(batch.matrices)
    lam = eig.values
    f_osc = np.where(lam.imag > 1e-9, lam.imag / (2 * np.pi), np.nan)
    undamped = (-lam.real < UNDAMPED_ZETA * np.abs(lam)) & (f_osc >= f_lo) & (f_osc <= f_hi)
    reason: dict[int, str] = {}
    for d in np.flatnonzero(eig.defective):
        reason[int(d)] = "defective eigenvectors: evaluate this design with random_road_response"
    for d in np.flatnonzero(undamped.any(axis=1) & ~eig.defective):
        reason[int(d)] = f"undamped mode at {f_osc[d][undamped[d]][0]:.3g} Hz inside the road band: infinite variance"
    grids = [pole_grid(lam[d], float(corners[d]), f_lo, f_hi, n_points) for d in range(batch.size)]
    for d, grid in enumerate(grids):
        if d not in reason and grid[-1] < f_hi * (1 - 1e-12):
            reason[d] = "the road band reaches above the grid cap (analytic tail): evaluate with random_road_response"
    lengths = np.array([g.size for g in grids], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    for d in reason:
        lengths[d] = 0  # not integrated
    f = np.concatenate(grids)
    CV = np.einsum("don,dnk->dok", C.astype(complex), eig.vectors)
    psd_scale = ISO8608_GD_N0[cls] * N0**WAVINESS * v
    diff = np.array([[base.index("F_t2"), base.index("F_t3")]], dtype=np.int64)
    var = np.zeros((batch.size, v.size, len(names) + 3))
    band_variances(f, np.log(f), starts, lengths, eig.values, CV, eig.modal_inputs, D, E, batch.positions(), v, v * n_min,
                   np.minimum(v * n_max, f_hi), psd_scale, base.index("a_z_s"), *_WK, *_WF, diff, var)
    sigma = np.sqrt(np.maximum(var, 0.0))
    for d in reason:
        sigma[d] = np.nan
    channels = (*names, "Wk·a_z_s", "Wf·a_z_s", "F_t2−F_t3")
    return BatchSpectra(channels, sigma, v, reason)
