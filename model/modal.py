"""Natural frequencies, damping ratios and mode shapes.

Damped modes come from the eigenvalues λ of the state matrix A (the model's
cached :attr:`~model.system.TruckModel.eigen`; frequency
|λ|/2π and damping ratio −Re λ/|λ|, as MATLAB's ``damp``); undamped modes
from the generalized eigenproblem K φ = ω² M φ.  Zero-frequency (rigid-body)
modes, such as the free chassis pitch of ``9dof-paper``, are detected from
the null space of K and reported as such.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ._blas import single_blas_thread

__all__ = ["ModalAnalysis", "modes", "DOF_LABELS", "dominant_dof"]

#: How a mode dominated by one DOF is called.
DOF_LABELS = {
    "z_ch": "chassis bounce",
    "th_ch": "chassis pitch",
    "z_c": "cabin bounce",
    "th_c": "cabin pitch",
    "z_s": "seat bounce",
    "z_w1": "wheel 1 hop",
    "z_w2": "wheel 2 hop",
    "z_w3": "wheel 3 hop",
    "th_b": "beam pitch",
    "z_b": "pivot bounce",
}

_RIGID_TOL = 1e-9  # ω² below this fraction of the largest counts as zero


def dominant_dof(shape: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Kinetic-energy share of each DOF in a (complex) mode shape, summing to 1."""
    shape = np.asarray(shape)
    energy = np.abs(np.conj(shape) * (M @ shape))
    return energy / energy.sum()


def _label(shape, M, dofs) -> str:
    share = dominant_dof(shape, M)
    order = np.argsort(share)[::-1]
    top = {dofs[order[0]], dofs[order[1]]}
    if top == {"z_w2", "z_w3"} and share[order[1]] > 0.2:
        # the tandem's two wheels together: in phase (hop) or against each other (walk)
        ratio = shape[dofs.index("z_w2")] / shape[dofs.index("z_w3")]
        if "th_b" in dofs:
            return "tandem hop (wheels 2, 3 in phase)" if ratio.real > 0 else "beam walk (wheels 2, 3 in anti-phase)"
        return "rear axles hop in phase (wheels 2, 3)" if ratio.real > 0 else "rear axles tramp in anti-phase (wheels 2, 3)"
    first = DOF_LABELS.get(dofs[order[0]], dofs[order[0]])
    # name a strongly coupled second DOF too (e.g. "chassis bounce + chassis pitch")
    if share[order[1]] > 0.35:
        return f"{first} + {DOF_LABELS.get(dofs[order[1]], dofs[order[1]])}"
    return first


def _rigid_label(shape, dofs, s_ch: float) -> str:
    """Name a zero-frequency mode by the chassis point that stays still: z + (s_ch − s)·th = 0."""
    z, th = shape[dofs.index("z_ch")], shape[dofs.index("th_ch")]
    if abs(th) > 1e-9 * max(abs(z), 1e-30):
        return f"chassis pitch about s = {round(s_ch + z / th, 2) + 0.0:.2f} m (rigid, 0 Hz)"
    return "chassis bounce (rigid, 0 Hz)"


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of one model.

    Attributes
    ----------
    frequency_hz, damping_ratio, eigenvalues, labels :
        Oscillatory modes (one per complex pair), ascending in frequency.
    shapes : ndarray (n_dof, n_modes), complex
        Displacement mode shapes, scaled so the largest entry is 1 (real).
    real_eigenvalues, real_labels :
        Non-oscillatory (overdamped) eigenvalues, 1/s.
    rigid_body_labels, rigid_body_shapes :
        Zero-frequency modes (frequency 0 Hz, not NaN).
    undamped_frequency_hz, undamped_shapes, undamped_labels :
        From K φ = ω² M φ (mass-normalized shapes), including rigid modes at 0 Hz.
    """

    dofs: tuple[str, ...]
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    eigenvalues: np.ndarray
    shapes: np.ndarray
    labels: tuple[str, ...]
    real_eigenvalues: np.ndarray
    real_labels: tuple[str, ...]
    rigid_body_labels: tuple[str, ...]
    rigid_body_shapes: np.ndarray
    undamped_frequency_hz: np.ndarray
    undamped_shapes: np.ndarray
    undamped_labels: tuple[str, ...]

    def __len__(self) -> int:
        return self.frequency_hz.size

    def table(self) -> list[dict]:
        """Rows for display: kind, label, frequency (Hz), damping ratio, undamped frequency."""
        rows = [
            {"kind": "rigid body", "label": lab, "frequency_hz": 0.0, "damping_ratio": 0.0}
            for lab in self.rigid_body_labels
        ]
        rows += [
            {"kind": "oscillatory", "label": lab, "frequency_hz": float(f), "damping_ratio": float(z)}
            for lab, f, z in zip(self.labels, self.frequency_hz, self.damping_ratio)
        ]
        rows += [
            {"kind": "overdamped", "label": lab, "frequency_hz": float(abs(lam) / (2 * np.pi)), "damping_ratio": 1.0}
            for lab, lam in zip(self.real_labels, self.real_eigenvalues)
        ]
        return rows


def _normalize(shape: np.ndarray) -> np.ndarray:
    k = np.argmax(np.abs(shape))
    return shape / shape[k]


@single_blas_thread
def modes(model) -> ModalAnalysis:
    """Modal analysis of a :class:`~model.system.TruckModel`.

    Returns
    -------
    ModalAnalysis
    """
    M, K, dofs, n = model.M, model.K, model.dofs, model.n_dof

    # undamped: symmetric-definite problem, ascending ω²
    w2, phi = scipy.linalg.eigh(K, M)
    rigid = w2 < _RIGID_TOL * max(w2.max(), 1.0)
    w2 = np.where(rigid, 0.0, w2)
    undamped_labels = tuple(_rigid_label(phi[:, i], dofs, model.values["s_ch"]) if rigid[i] else _label(phi[:, i], M, dofs) for i in range(n))

    eig = model.eigen  # the model's one cached decomposition of A (read-only: indexed, never sorted in place)
    # the 2·n_rigid eigenvalues closest to 0 belong to the rigid modes (a Jordan pair each)
    n_rigid = int(rigid.sum())
    order = np.argsort(np.abs(eig.values))
    flexible = np.sort(order[2 * n_rigid :])
    lam, V = eig.values[flexible], eig.vectors[:n, flexible]

    osc = lam.imag > 1e-9 * np.abs(lam).max()
    real = np.abs(lam.imag) <= 1e-9 * np.abs(lam).max()
    lam_osc, V_osc = lam[osc], V[:, osc]
    asc = np.argsort(np.abs(lam_osc))
    lam_osc, V_osc = lam_osc[asc], V_osc[:, asc]
    shapes = np.column_stack([_normalize(V_osc[:, i]) for i in range(V_osc.shape[1])]) if V_osc.size else np.zeros((n, 0), complex)

    lam_real, V_real = lam[real].real, V[:, real].real
    asc = np.argsort(np.abs(lam_real))
    lam_real, V_real = lam_real[asc], V_real[:, asc]

    return ModalAnalysis(
        dofs=tuple(dofs),
        frequency_hz=np.abs(lam_osc) / (2 * np.pi),
        damping_ratio=-lam_osc.real / np.abs(lam_osc),
        eigenvalues=lam_osc,
        shapes=shapes,
        labels=tuple(_label(shapes[:, i], M, dofs) for i in range(shapes.shape[1])),
        real_eigenvalues=lam_real,
        real_labels=tuple(_label(V_real[:, i], M, dofs) for i in range(V_real.shape[1])),
        rigid_body_labels=tuple(_rigid_label(phi[:, i], dofs, model.values["s_ch"]) for i in np.flatnonzero(rigid)),
        rigid_body_shapes=phi[:, rigid],
        undamped_frequency_hz=np.sqrt(w2) / (2 * np.pi),
        undamped_shapes=phi,
        undamped_labels=undamped_labels,
    )
