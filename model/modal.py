"""Natural frequencies, damping ratios and mode shapes.

Damped modes come from the eigenvalues λ of the state matrix A (the model's
cached :attr:`~model.system.TruckModel.eigen`; frequency
|λ|/2π and damping ratio −Re λ/|λ|, as MATLAB's ``damp``); undamped modes
from the generalized eigenproblem K φ = ω² M φ.  Zero-frequency (rigid-body)
modes, such as the free chassis pitch of ``9dof-paper``, are detected from
the null space of K and reported as such.

Light damping.  A mode with ζ < :data:`LIGHT_DAMPING` is *lightly damped*: its
resonance peak, of half-width γ = ζ·f_n, holds a share of a broadband
response's variance that scales like 1/ζ, so the r.m.s. hinges on a damping
that is rarely known well.  A mode with ζ < :data:`UNDAMPED_ZETA` is
*undamped*: on a random road whose band contains it the variance is infinite
(|H|² ~ 1/(f − f_d)² is not integrable), and :func:`check_random_road_damping`
says so, and which zero damping parameters would damp it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np
import scipy.linalg

from ._blas import single_blas_thread
from .elements import SpringDamper, Tire
from .parameters import SPECS_BY_NAME
from .variants import COMMON_DOFS, VARIANTS

__all__ = [
    "ModalAnalysis",
    "modes",
    "MacMatrix",
    "MacPair",
    "mac_matrix",
    "MAC_TIE",
    "DOF_LABELS",
    "dominant_dof",
    "UNDAMPED_ZETA",
    "LIGHT_DAMPING",
    "LIGHT_SHARE",
    "LIGHT_BAND_WIDTH",
    "light_modes",
    "light_band",
    "damping_remedy",
    "check_random_road_damping",
]

#: Below this damping ratio a mode counts as undamped: its random-road variance is infinite.
UNDAMPED_ZETA = 1e-6
#: Below this damping ratio an oscillatory mode counts as lightly damped.
LIGHT_DAMPING = 0.02
#: A lightly damped mode is reported when its band holds at least this share of a variance.
LIGHT_SHARE = 0.10
#: Half-width of a mode's band in units of ζ·f_d: f_d·(1 ± 3ζ) holds (2/π)·atan(3) ≈ 80 %
#: of a single resonance peak's variance (|H|² ∝ 1/((f − f_d)² + γ²), γ ≈ ζ·f_d).
LIGHT_BAND_WIDTH = 3.0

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
    dofs : tuple of str
        The model's DOFs: the rows of every shape.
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
    mass : ndarray (n_dof, n_dof), optional
        The model's mass matrix M, which weighs shapes against each other (:func:`mac_matrix`).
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
    mass: np.ndarray | None = None

    def __len__(self) -> int:
        return self.frequency_hz.size

    @property
    def lightly_damped(self) -> np.ndarray:
        """Boolean (n_modes,): oscillatory modes with ζ < :data:`LIGHT_DAMPING`."""
        return self.damping_ratio < LIGHT_DAMPING

    @property
    def damped_frequency_hz(self) -> np.ndarray:
        """Im λ/2π of each oscillatory mode, Hz (the resonance peak; ``frequency_hz`` is |λ|/2π)."""
        return self.eigenvalues.imag / (2 * np.pi)

    def table(self) -> list[dict]:
        """Rows for display: kind, label, frequency (Hz), damping ratio, lightly_damped.

        ``lightly_damped`` is True for oscillatory modes with ζ < :data:`LIGHT_DAMPING`
        (False for rigid-body and overdamped ones).
        """
        rows = [
            {"kind": "rigid body", "label": lab, "frequency_hz": 0.0, "damping_ratio": 0.0, "lightly_damped": False}
            for lab in self.rigid_body_labels
        ]
        rows += [
            {"kind": "oscillatory", "label": lab, "frequency_hz": float(f), "damping_ratio": float(z),
             "lightly_damped": bool(light)}
            for lab, f, z, light in zip(self.labels, self.frequency_hz, self.damping_ratio, self.lightly_damped)
        ]
        rows += [
            {"kind": "overdamped", "label": lab, "frequency_hz": float(abs(lam) / (2 * np.pi)), "damping_ratio": 1.0,
             "lightly_damped": False}
            for lab, lam in zip(self.real_labels, self.real_eigenvalues)
        ]
        return rows


def _normalize(shape: np.ndarray) -> np.ndarray:
    k = np.argmax(np.abs(shape))
    return shape / shape[k]


@single_blas_thread
def modes(model) -> ModalAnalysis:
    """Modal analysis of a :class:`~model.system.TruckModel`.

    Parameters
    ----------
    model : TruckModel
        Any variant.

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
        mass=M,
    )


# ---------------------------------------------------------------------------
# modal assurance criterion between two models
# ---------------------------------------------------------------------------


#: MAC values this close to a row's best count as a tie in :meth:`MacMatrix.pairs`.
MAC_TIE = 0.01


class MacPair(NamedTuple):
    """A mode of model a and its best match in model b."""

    index_a: int
    label_a: str
    frequency_a_hz: float
    index_b: int
    label_b: str
    frequency_b_hz: float
    mac: float


@dataclass(frozen=True)
class MacMatrix:
    """Mass-weighted MAC between the undamped, non-rigid modes of two analyses.

    Attributes
    ----------
    labels_a, labels_b : tuple of str
        The modes' labels (``undamped_labels``), ascending in frequency.
    frequency_a_hz, frequency_b_hz : ndarray
        Their undamped natural frequencies, Hz.
    matrix : ndarray (n_a, n_b)
        MAC_ij in [0, 1]: 1 for the same shape, 0 for M-orthogonal shapes.
    dofs : tuple of str
        The DOFs the shapes were compared on.
    """

    labels_a: tuple[str, ...]
    labels_b: tuple[str, ...]
    frequency_a_hz: np.ndarray
    frequency_b_hz: np.ndarray
    matrix: np.ndarray
    dofs: tuple[str, ...]

    def pairs(self) -> tuple[MacPair, ...]:
        """For each mode of a, the mode of b with the largest MAC (empty when b has no modes).

        MAC values within :data:`MAC_TIE` of the best are a tie, won by the
        nearest frequency: two modes of b that differ only on DOFs left out
        of the comparison look alike on the rest (the 9dof beam walk and beam
        pitch both move wheels 2 and 3 against each other; only th_b differs).
        """
        pairs = []
        for i, row in enumerate(self.matrix):
            if row.size == 0:
                return ()
            tied = np.flatnonzero(row >= row.max() - MAC_TIE)
            j = int(tied[np.argmin(np.abs(np.log(self.frequency_b_hz[tied] / self.frequency_a_hz[i])))])
            pairs.append(MacPair(i, self.labels_a[i], float(self.frequency_a_hz[i]), j, self.labels_b[j],
                                 float(self.frequency_b_hz[j]), float(row[j])))
        return tuple(pairs)


# a restricted shape whose modal mass on the compared DOFs is below this share of the largest one has no
# motion there to compare: its MAC row or column is 0, not 0/0
_MAC_EMPTY = 1e-12


def mac_matrix(a: ModalAnalysis, b: ModalAnalysis, dofs: Sequence[str] = COMMON_DOFS) -> MacMatrix:
    """Modal assurance criterion between the undamped mode shapes of two models.

    MAC_ij = (φ_iᵀ M_c ψ_j)² / ((φ_iᵀ M_c φ_i)(ψ_jᵀ M_c ψ_j)), with φ_i the
    undamped, non-rigid shapes of ``a`` and ψ_j those of ``b``, both restricted
    to ``dofs``.  The dot products are weighted by M_c, model a's mass matrix
    on those DOFs.  The DOFs mix metres and radians: unweighted, a pitch angle
    (a few mrad where a wheel moves centimetres) would count as nothing, and
    the result would change with the units.  Weighted, φᵀM_cφ is twice the
    kinetic energy at unit modal velocity, in the same unit (J) for every
    DOF.  The undamped shapes are M-orthogonal, so a model compared with
    itself on all its DOFs gives the identity.  MAC(a, b) is MAC(b, a)ᵀ
    wherever the two mass matrices agree on ``dofs`` (9dof with m_Ls > 0
    adds the beam's mass to the chassis).  Restricted to fewer DOFs than a
    model has, two of its modes that differ only on the DOFs left out look
    alike (9dof on the common DOFs: the beam walk and beam pitch).

    Parameters
    ----------
    a, b : ModalAnalysis
        ``modes(model)`` of two models, e.g. 8dof and 9dof from the same
        parameters.  ``a`` must come from :func:`modes`, which records the
        model's mass matrix (``mass``).
    dofs : sequence of str
        DOFs both models have; by default the eight every variant shares.

    Returns
    -------
    MacMatrix

    Raises
    ------
    ValueError
        When a DOF of ``dofs`` is missing from either analysis.
    """
    dofs = tuple(dofs)
    for name, md in (("a", a), ("b", b)):
        missing = [d for d in dofs if d not in md.dofs]
        if missing:
            raise ValueError(f"mac_matrix: DOF(s) {missing} not in analysis {name} (its DOFs: {', '.join(md.dofs)})")
    if not dofs:
        raise ValueError("mac_matrix: dofs must name at least one DOF")
    if a.mass is None:
        raise ValueError("mac_matrix: analysis a has no mass matrix; make it with modes(model)")
    ia = [a.dofs.index(d) for d in dofs]
    ib = [b.dofs.index(d) for d in dofs]
    M_c = a.mass[np.ix_(ia, ia)]
    keep_a, keep_b = a.undamped_frequency_hz > 0, b.undamped_frequency_hz > 0  # rigid modes sit at exactly 0 Hz
    phi = np.real(a.undamped_shapes[np.ix_(ia, np.flatnonzero(keep_a))])
    psi = np.real(b.undamped_shapes[np.ix_(ib, np.flatnonzero(keep_b))])
    cross = phi.T @ M_c @ psi
    mass_a = np.einsum("ni,nm,mi->i", phi, M_c, phi)
    mass_b = np.einsum("nj,nm,mj->j", psi, M_c, psi)
    # a shape's scale cancels; one with (almost) no motion on these DOFs matches nothing
    scale = max(float(np.max(mass_a, initial=0.0)), float(np.max(mass_b, initial=0.0)), 1e-300)
    ok_a, ok_b = mass_a > _MAC_EMPTY * scale, mass_b > _MAC_EMPTY * scale
    denom = np.outer(np.where(ok_a, mass_a, 1.0), np.where(ok_b, mass_b, 1.0))
    mac = np.where(np.outer(ok_a, ok_b), cross**2 / denom, 0.0)
    labels_a = tuple(lab for lab, k in zip(a.undamped_labels, keep_a) if k)
    labels_b = tuple(lab for lab, k in zip(b.undamped_labels, keep_b) if k)
    return MacMatrix(labels_a, labels_b, a.undamped_frequency_hz[keep_a].copy(), b.undamped_frequency_hz[keep_b].copy(),
                     np.clip(mac, 0.0, 1.0), dofs)  # Cauchy-Schwarz bounds it; clip the rounding


# ---------------------------------------------------------------------------
# lightly damped and undamped modes
# ---------------------------------------------------------------------------


def _oscillatory_poles(model) -> np.ndarray:
    lam = model.eigen.values
    return lam[lam.imag > 0]


def light_modes(model, analysis: ModalAnalysis | None = None) -> tuple[tuple[str, float, float], ...]:
    """The lightly damped oscillatory modes (ζ < :data:`LIGHT_DAMPING`), ascending.

    Parameters
    ----------
    model : TruckModel
    analysis : ModalAnalysis, optional
        ``modes(model)`` if already computed.

    Returns
    -------
    tuple of (label, f_d, zeta)
        Label, damped frequency Im λ/2π (Hz) and damping ratio of each.
    """
    poles = _oscillatory_poles(model)
    # cheap exit from the cached eigenvalues: no modal analysis when every pole is well damped
    if analysis is None and not np.any(-poles.real < LIGHT_DAMPING * np.abs(poles)):
        return ()
    ma = modes(model) if analysis is None else analysis
    return tuple(
        (lab, float(f), float(z))
        for lab, f, z, light in zip(ma.labels, ma.damped_frequency_hz, ma.damping_ratio, ma.lightly_damped)
        if light
    )


def light_band(f_d: float, zeta: float) -> tuple[float, float]:
    """The band f_d·(1 ± 3ζ) of a mode, Hz.

    For a single resonance, |H|² ∝ 1/((f − f_d)² + γ²) with γ ≈ ζ·f_d, it
    holds (2/π)·atan(3) ≈ 80 % of the peak's variance.
    """
    half = LIGHT_BAND_WIDTH * max(zeta, 0.0) * f_d
    return f_d - half, f_d + half


# the smallest damping ratio a damper must be able to add, at the top of its slider range, to be named
_REMEDY_MIN_ZETA = 1e-3
_REACH_TOL = 1e-8  # cosine below which a mode counts as unobservable or uncontrollable


def _damper_rows(model):
    """(damping parameter name, kinematic row J) of every damper and tire damper of the model's variant."""
    index = {name: i for i, name in enumerate(model.dofs)}
    for element in VARIANTS[model.variant].elements:
        if isinstance(element, SpringDamper) and element.c:
            yield element.c, element.a.row(model.values, index) - element.b.row(model.values, index)
        elif isinstance(element, Tire) and element.c:
            yield element.c, element.wheel.row(model.values, index)


def damping_remedy(model, shape: np.ndarray, omega: float) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Which damping parameters would damp a mode, most effective first.

    To first order a damper c on the row J adds ζ ≈ c·|Jφ|²/(2ω·φᴴMφ) to the
    mode φ.  A parameter counts when its slider's top value (its soft upper
    bound) would add at least 0.001.

    Parameters
    ----------
    model : TruckModel
    shape : ndarray (n_dof,), complex
        Displacement mode shape φ.
    omega : float
        |λ| of the mode, rad/s.

    Returns
    -------
    (zero, acting) : tuple of str, tuple of str
        The acting parameters whose value is 0 now, and all acting parameters.
    """
    phi = np.asarray(shape, dtype=complex)
    modal_mass = float(np.real(np.conj(phi) @ model.M @ phi))
    per_unit: dict[str, float] = {}
    for name, J in _damper_rows(model):
        per_unit[name] = per_unit.get(name, 0.0) + abs(J @ phi) ** 2 / (2.0 * omega * modal_mass)
    reach = {}
    for name, dz in per_unit.items():
        spec = SPECS_BY_NAME[name]
        top = (spec.softbounds or spec.bounds)[1]
        if dz * top >= _REMEDY_MIN_ZETA:
            reach[name] = dz * top
    # stable sort on a rounded key: equal dampers (c_t2, c_t3) keep the variant's order
    acting = tuple(sorted(reach, key=lambda n: -float(f"{reach[n]:.6g}")))
    return tuple(n for n in acting if model.values[n] == 0.0), acting


def _reaches(model, lam: complex, outputs) -> bool:
    """Does the pole ``lam`` appear in the road-to-``outputs`` transfer (controllable and observable)?"""
    A = model.A
    eig = model.eigen
    v = eig.vectors[:, int(np.argmin(np.abs(eig.values - lam)))]
    # left eigenvector: the null vector of (A − λI)ᴴ (SVD: robust even where V is ill-conditioned)
    w_h = np.linalg.svd(A - lam * np.eye(A.shape[0]))[0][:, -1].conj()
    B, C = model.B, model.outputs.C[model.outputs.index(outputs)]
    controllable = np.linalg.norm(w_h @ B) > _REACH_TOL * np.linalg.norm(B)
    observable = np.abs(C @ v) > _REACH_TOL * np.linalg.norm(C, axis=1) * np.linalg.norm(v)
    return bool(controllable and np.any(observable))


def _range_text(values: np.ndarray, unit: str) -> str:
    lo, hi = float(values.min()), float(values.max())
    return f"{lo:.3g} {unit}" if lo == hi else f"{lo:.3g}–{hi:.3g} {unit}"


@single_blas_thread
def check_random_road_damping(model, speeds, n_min: float, n_max: float, outputs,
                              analysis: ModalAnalysis | None = None) -> None:
    """Raise ValueError when an undamped mode makes a random-road variance infinite.

    A mode with ζ < :data:`UNDAMPED_ZETA` whose damped frequency lies in the
    temporal band v·n_min .. v·n_max of any speed, and which the road excites
    and ``outputs`` see, has |H|² ~ 1/(f − f_d)² there: not integrable.

    Parameters
    ----------
    model : TruckModel
    speeds : array_like (n_s,)
        m/s.
    n_min, n_max : float
        Spatial band of the road, cycles/m (``n_max`` may be ``math.inf``).
    outputs : sequence of str
        The outputs whose variance is asked for.
    analysis : ModalAnalysis, optional
        ``modes(model)`` if already computed.

    Raises
    ------
    ValueError
        Naming the variant, each such mode (label, f [Hz], ζ), that its
        random-road variance is infinite, and the damping parameters now zero
        that would damp it.
    """
    poles = _oscillatory_poles(model)
    if analysis is None and not np.any(-poles.real < UNDAMPED_ZETA * np.abs(poles)):
        return  # the usual case, decided from the cached eigenvalues alone
    ma = modes(model) if analysis is None else analysis
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    f_d = ma.damped_frequency_hz
    found = []
    for k in np.flatnonzero(ma.damping_ratio < UNDAMPED_ZETA):
        in_band = (v * n_min <= f_d[k]) & (f_d[k] <= v * n_max)
        if np.any(in_band) and _reaches(model, ma.eigenvalues[k], outputs):
            found.append((k, v[in_band]))
    if not found:
        return
    texts = []
    for k, at in found:
        zero, acting = damping_remedy(model, ma.shapes[:, k], float(np.abs(ma.eigenvalues[k])))
        if zero:
            remedy = f"would be damped by {', '.join(zero)} (zero now; most effective first)"
        elif acting:
            remedy = f"would be damped by raising {', '.join(acting)}"
        else:
            remedy = f"no damper of {model.variant} acts on it"
        where = "" if v.size == 1 else f", in the band at {_range_text(at, 'm/s')}"
        zeta = float(ma.damping_ratio[k])
        zeta_text = "0" if abs(zeta) < 1e-12 else f"{zeta:.2g}"  # rounding noise of an exactly undamped mode
        texts.append(f"'{ma.labels[k]}' at {f_d[k]:.3g} Hz, ζ = {zeta_text}{where}, {remedy}")
    band = f"{v.min() * n_min:.3g}..{v.max() * n_max:.3g} Hz"
    at_speed = f"at {v[0]:g} m/s" if v.size == 1 else f"over {v.min():g}–{v.max():g} m/s"
    plural = "s" if len(found) > 1 else ""
    raise ValueError(
        f"{model.variant}: undamped mode{plural} (ζ < {UNDAMPED_ZETA:g}) inside the random road's temporal band "
        f"({band} {at_speed}), so the random-road variance is infinite and no r.m.s., a_w or DLC exists: "
        + "; ".join(texts) + "."
    )
