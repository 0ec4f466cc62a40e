"""The state-space half-truck model with named outputs.

States x = [q, q̇ − M⁻¹C_u u]: with that choice the road rate u̇ never drives
the states, so a first-order-hold discretization is exact for piecewise-linear
road input even with tire damping.

    ẋ = A x + B u,   y = C_y x + D_y u + E_y u̇

E_y is non-zero only with tire damping (c_t > 0), for accelerations and tire
forces; it is an output feedthrough, never integrated.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

import numpy as np
import scipy.linalg

from ._blas import single_blas_thread
from .assembly import Matrices, assemble
from .parameters import TruckParameters, check_values
from .variants import VARIANT_NAMES, VARIANTS, Variant

__all__ = ["TruckModel", "build_model", "same_content", "read_only_arrays", "build_outputs", "state_space", "first_order_hold", "static_deflection", "OutputSet", "StaticEquilibrium", "EigenDecomposition", "eigen_decomposition"]

_DOF_UNITS = {"th_ch": "rad", "th_c": "rad", "th_b": "rad"}

#: Eigenvector matrices at least this ill-conditioned count as defective.
MAX_EIGVEC_COND = 1e8


@dataclass(frozen=True)
class OutputSet:
    """Named linear outputs y = C x + D u + E u̇ (one row per name)."""

    names: tuple[str, ...]
    units: dict[str, str]
    descriptions: dict[str, str]
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray

    def index(self, names) -> np.ndarray:
        """Row indices of ``names``; ValueError lists the known names."""
        lookup = {n: i for i, n in enumerate(self.names)}
        try:
            return np.array([lookup[n] for n in names], dtype=int)
        except KeyError as err:
            raise ValueError(f"unknown output {err.args[0]!r}; known outputs: {', '.join(self.names)}") from None


@dataclass(frozen=True, eq=False)
class EigenDecomposition:
    """The eigen-decomposition A = V diag(λ) V⁻¹ of a model's state matrix.

    All arrays are read-only: one decomposition is shared by every analysis
    of the model (modes, frequency responses, integration grids).

    Attributes
    ----------
    values : ndarray (n_states,), complex
        Eigenvalues λ, in LAPACK's order (conjugate pairs adjacent), 1/s.
    vectors : ndarray (n_states, n_states), complex
        Right eigenvectors V (columns, unit norm).
    condition : float
        Condition number of V.
    defective : bool
        ``condition >= 1e8``: A is (nearly) defective, e.g. the Jordan pair of
        the rigid chassis pitch of ``9dof-paper``, and V cannot be inverted
        accurately.
    modal_inputs : ndarray (n_states, 3), complex, or None
        V⁻¹ B, the road inputs in modal coordinates; None when ``defective``
        (or when no B was given).
    """

    values: np.ndarray
    vectors: np.ndarray
    condition: float
    defective: bool
    modal_inputs: np.ndarray | None


@single_blas_thread
def eigen_decomposition(A: np.ndarray, B: np.ndarray | None = None) -> EigenDecomposition:
    """Eigenvalues and eigenvectors of a state matrix, and V⁻¹ B when V is well conditioned.

    Use a model's cached :attr:`TruckModel.eigen` rather than calling this again.

    Parameters
    ----------
    A : ndarray (n, n), or (N, n, n) for a batch of designs
        State matrix.
    B : ndarray (n, m) or (N, n, m), optional
        Input matrix; without it ``modal_inputs`` is None.

    Returns
    -------
    EigenDecomposition
        With read-only arrays.  For a batch, ``condition`` and ``defective``
        are arrays (N,) and ``modal_inputs`` holds V⁻¹B of every design (rows of
        defective designs are not meaningful).
    """
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    defective = ~(cond < MAX_EIGVEC_COND)
    if A.ndim == 2:
        cond, defective = float(cond), bool(defective)
        modal_inputs = None if defective or B is None else np.linalg.solve(V, B)
    else:  # a defective design gets V = I here, so the others still solve in one call
        V_safe = np.where(defective[:, None, None], np.eye(A.shape[-1]), V)
        modal_inputs = None if B is None else np.linalg.solve(V_safe, B.astype(complex))
    for a in (lam, V, modal_inputs):
        if a is not None:
            a.flags.writeable = False  # shared by every caller: nobody may sort it in place
    return EigenDecomposition(lam, V, cond, defective, modal_inputs)


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static deflection under gravity and the static tire loads (N, + = compression)."""

    q: np.ndarray
    tire_forces: np.ndarray  # (3,)
    total_weight: float


class TruckModel:
    """A built half-truck model (see :func:`build_model`).

    Parameters
    ----------
    values : dict of str to float
        Every parameter value by name (SI units), already checked.
    variant : Variant
        The variant the matrices were assembled from.
    matrices : Matrices
        Its assembled M, C, K and road-input matrices (:func:`assemble`).

    Attributes
    ----------
    variant : str
    values : mapping
        Read-only parameter values the model was built from (``parameters``
        gives them as a fresh TruckParameters).
    dofs : tuple of str
    M, C, K : ndarray (n, n)
    K_u, C_u : ndarray (n, 3)
        Road-height and road-rate input matrices.
    A, B : ndarray
        State matrices for x = [q, q̇ − M⁻¹C_u u].
    outputs : OutputSet
    """

    def __init__(self, values: dict[str, float], variant: Variant, matrices: Matrices):
        self.values = MappingProxyType(dict(values))
        self.variant = variant.name
        self.description = variant.description
        self.matrices = matrices
        self.dofs = matrices.dofs
        self.M, self.C, self.K = matrices.M, matrices.C, matrices.K
        self.K_u, self.C_u = matrices.K_u, matrices.C_u
        self.n_dof = len(self.dofs)
        self.A, self.B, self.Minv_C_u = state_space(matrices)
        self.outputs = self._build_outputs()
        self._discrete_cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._modes = None
        self._transfer_cache: dict[tuple[bytes, tuple[str, ...]], np.ndarray] = {}  # model.frequency's H(s) by grid and outputs

    def __repr__(self) -> str:
        return f"TruckModel({self.variant!r}, {self.n_dof} DOF, {len(self.outputs.names)} outputs)"

    @property
    def parameters(self) -> TruckParameters:
        """The model's parameters (a fresh copy: changing it does not change the model)."""
        return TruckParameters(**self.values)

    @property
    def n_states(self) -> int:
        return 2 * self.n_dof

    @property
    def has_tire_damping(self) -> bool:
        return bool(np.any(self.C_u))

    def equivalent(self, other: "TruckModel") -> bool:
        """Whether ``other`` responds exactly as this model: the same variant, matrices, outputs and nonlinear elements.

        Parameters the variant does not read may differ (the 8dof variant has no
        k_Ls): a caller can then reuse this model's responses for ``other``.
        """
        if other is self:
            return True
        return (isinstance(other, TruckModel) and other.variant == self.variant
                and same_content(self.matrices, other.matrices) and same_content(self.outputs, other.outputs))

    # -- outputs ---------------------------------------------------------------
    def _build_outputs(self) -> OutputSet:
        return build_outputs(self.dofs, self.matrices, self.values, self.A, self.B, self.Minv_C_u)

    # -- eigen-decomposition ---------------------------------------------------
    @cached_property
    def eigen(self) -> EigenDecomposition:
        """The eigen-decomposition of A, computed once per model (A never changes)."""
        return eigen_decomposition(self.A, self.B)

    # -- discretization --------------------------------------------------------
    @single_blas_thread
    def discretize(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact first-order-hold discretization for step ``dt``.

        Returns (Φ, Γ0, Γ1) with x[k+1] = Φ x[k] + Γ0 u[k] + Γ1 u[k+1], exact
        when u is linear between samples.  Cached per step.
        """
        key = float(dt)
        if key not in self._discrete_cache:
            self._discrete_cache[key] = first_order_hold(self.A, self.B, key)
        return self._discrete_cache[key]

    # -- statics ---------------------------------------------------------------
    @single_blas_thread
    def static_equilibrium(self) -> StaticEquilibrium:
        """Deflection under gravity, K q = f_g, and the static tire loads.

        Raises
        ------
        ValueError
            When K is singular (``9dof-paper``: its chassis rests on axle 1 alone
            and has no static equilibrium under its own weight).
        """
        K = self.K
        if np.linalg.cond(K) > 1e12:
            raise ValueError(
                f"{self.variant} has no static equilibrium: its stiffness matrix is singular "
                "(the chassis is not supported at the rear)"
            )
        q, forces = static_deflection(self.matrices)
        return StaticEquilibrium(q, forces, self.matrices.total_weight)

    # -- analyses (implemented in their own modules) -------------------------------
    def modes(self):
        """Modal analysis: see :func:`model.modal.modes`.

        Computed once per model (M, K and A never change) and shared by every caller, so its
        arrays are read-only.
        """
        if self._modes is None:
            from .modal import modes

            self._modes = read_only_arrays(modes(self), keep=(self.M,))  # its mass matrix is the model's own
        return self._modes

    def frequency_response(self, f_hz, outputs=None, speed=None):
        """Frequency response: see :func:`model.frequency.frequency_response`."""
        from .frequency import frequency_response

        return frequency_response(self, f_hz, outputs=outputs, speed=speed)


def read_only_arrays(obj, keep=()):
    """``obj`` (a dataclass) with its array fields made read-only, except those in ``keep``; for a shared result.

    Parameters
    ----------
    obj : dataclass instance
        Its arrays are changed in place; ``obj`` is returned.
    keep : sequence of ndarray, optional
        Arrays (by identity) left writeable.
    """
    for value in vars(obj).values():
        if isinstance(value, np.ndarray) and not any(value is kept for kept in keep):
            value.setflags(write=False)
    return obj


def same_content(a, b) -> bool:
    """Exact equality through dataclasses, mappings, sequences and arrays (shape, dtype and every value; NaN ≠ NaN).

    Whether two results, models or drawings hold the same numbers: ``==`` on objects
    holding arrays raises or compares identity.

    Parameters
    ----------
    a, b : object
        The two objects to compare (any nesting of the types above).
    """
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape and a.dtype == b.dtype
                and np.array_equal(a, b))
    if type(a) is not type(b):
        return False
    if hasattr(a, "__dataclass_fields__"):
        return all(same_content(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same_content(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same_content(x, y) for x, y in zip(a, b))
    return a == b


def state_space(m: Matrices) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, B and M⁻¹C_u for x = [q, q̇ − M⁻¹C_u u], of one model or a batch (matrices (..., n, n))."""
    n = m.M.shape[-1]
    Minv = np.linalg.inv(m.M)
    Minv_C_u = Minv @ m.C_u
    A = np.zeros(m.M.shape[:-2] + (2 * n, 2 * n))
    A[..., :n, n:] = np.eye(n)
    A[..., n:, :n] = -Minv @ m.K
    A[..., n:, n:] = -Minv @ m.C
    B = np.concatenate([Minv_C_u, Minv @ (m.K_u - m.C @ Minv_C_u)], axis=-2)
    return A, B, Minv_C_u


def first_order_hold(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, Γ0, Γ1) with x[k+1] = Φ x[k] + Γ0 u[k] + Γ1 u[k+1], exact for u linear between samples.

    One block matrix exponential (of one model, or of each of a batch: A (..., n, n)).
    """
    n, m = A.shape[-1], B.shape[-1]
    block = np.zeros(A.shape[:-2] + (n + 2 * m, n + 2 * m))
    block[..., :n, :n] = A * dt
    block[..., :n, n : n + m] = B * dt
    block[..., n : n + m, n + m :] = np.eye(m)
    E = scipy.linalg.expm(block)
    Phi, G_a, G_b = E[..., :n, :n], E[..., :n, n : n + m], E[..., :n, n + m :]
    return np.ascontiguousarray(Phi), np.ascontiguousarray(G_a - G_b), np.ascontiguousarray(G_b)


def static_deflection(m: Matrices) -> tuple[np.ndarray, np.ndarray]:
    """q with K q = f_g and the static tire loads F_i = −k_i J_i q (+ = compression), of one model or a batch."""
    q = np.linalg.solve(m.K, m.gravity_force[..., None])[..., 0]
    forces = np.stack([-np.asarray(k) * np.einsum("...n,...n->...", J, q) for J, k, _ in m.tires], axis=-1)
    return q, forces


def _batched(row: np.ndarray, batch: tuple[int, ...]) -> np.ndarray:
    """``row`` (..., k) given the batch shape in front; one design's rows stay as they are (broadcasting ~87 rows costs ~1 ms)."""
    return np.broadcast_to(row, batch + row.shape[-1:]) if batch else row


def build_outputs(dofs, matrices: Matrices, values, A: np.ndarray, B: np.ndarray, Minv_C_u: np.ndarray) -> OutputSet:
    """The named outputs y = C x + D u + E u̇ of a model, or of a batch of designs.

    With batched matrices (A of shape (..., 2n, 2n), values arrays of shape
    (...)), C, D and E get the batch shape in front: (..., n_out, 2n) and
    (..., n_out, 3); one definition of every output serves both.
    """
    n = len(dofs)
    batch = A.shape[:-2]
    A_low, B_low = A[..., n:, :], B[..., n:, :]
    zeros_u = np.zeros(3)
    rows: list[tuple[str, str, str, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(name, unit, doc, c, d=zeros_u, e=zeros_u):
        rows.append((name, unit, doc, *(_batched(np.asarray(x, float), batch) for x in (c, d, e))))

    eye = np.eye(n)
    zeros_n = np.zeros(batch + (n,))
    for i, dof in enumerate(dofs):
        unit = _DOF_UNITS.get(dof, "m")
        rate = "rad/s" if unit == "rad" else "m/s"
        acc = "rad/s²" if unit == "rad" else "m/s²"
        add(dof, unit, f"{dof} displacement from static equilibrium", np.concatenate([eye[i], np.zeros(n)]))
        add(f"v_{dof}", rate, f"{dof} velocity", np.concatenate([np.zeros(n), eye[i]]), Minv_C_u[..., i, :])
        add(f"a_{dof}", acc, f"{dof} acceleration", A_low[..., i, :], B_low[..., i, :], Minv_C_u[..., i, :])

    # chassis motion at the axles and cabin mounts (the paper's x_ch1..3, x_chC1,2)
    s_ch = np.asarray(values["s_ch"], float)
    for label, s in (("a1", 0.0), ("a2", values["s_2"]), ("a3", values["s_3"]), ("cm1", values["s_cm1"]), ("cm2", values["s_cm2"])):
        row = np.zeros(batch + (2 * n,))
        row[..., dofs.index("z_ch")], row[..., dofs.index("th_ch")] = 1.0, s_ch - s
        where = f"axle {label[1]}" if label.startswith("a") else f"cabin mount {label[2]}"
        add(f"z_ch_{label}", "m", f"chassis displacement at {where}", row)

    # element deflections (+ = extension: the upper point moves up relative to the lower)
    short = {"suspension": "d_s", "leaf spring": "d_Ls", "cabin mount": "d_cm"}
    for label, J in matrices.deflections.items():
        if label == "beam pivot":
            continue
        kind, _, number = label.rpartition(" ")
        name = f"{short[kind]}{number}" if kind in short else "d_" + label.replace(" ", "_")
        add(name, "m", f"{label} extension (+ = rebound)", np.concatenate([J + zeros_n, zeros_n], axis=-1))

    # beam-end displacements (the paper's x_LLs1, x_LLs2)
    if "th_b" in dofs:
        for wheel in (2, 3):
            J = matrices.deflections[f"leaf spring {wheel}"] + eye[dofs.index(f"z_w{wheel}")]
            add(f"z_Ls{wheel}", "m", f"beam end over wheel {wheel}, displacement", np.concatenate([J + zeros_n, zeros_n], axis=-1))

    # dynamic tire force, + = more compression: k(u − z_w) + c(u̇ − ż_w)
    for axle, (J, k, c) in enumerate(matrices.tires):
        e_u = np.eye(3)[axle]
        k, c = np.asarray(k, float)[..., None], np.asarray(c, float)[..., None]
        J = J + zeros_n
        add(
            f"F_t{axle + 1}",
            "N",
            f"dynamic tire force, axle {axle + 1} (+ = more compression)",
            np.concatenate([-k * J, -c * J], axis=-1),
            k * e_u - c * np.einsum("...n,...nr->...r", J, Minv_C_u),
            c * e_u,
        )
    for axle in range(3):
        add(f"u{axle + 1}", "m", f"road height under axle {axle + 1}", np.zeros(2 * n), np.eye(3)[axle])

    names = tuple(r[0] for r in rows)
    return OutputSet(
        names,
        {r[0]: r[1] for r in rows},
        {r[0]: r[2] for r in rows},
        *(np.stack([r[j] for r in rows], axis=-2) for j in (3, 4, 5)),
    )


def build_model(parameters: TruckParameters | None = None, variant: str = "9dof") -> TruckModel:
    """Build one of the half-truck variants.

    Parameters
    ----------
    parameters : TruckParameters, optional
        Defaults to the T810 loaded estimate.  Copied, so later changes to it
        do not alter the model.
    variant : {"8dof", "9dof-paper", "9dof", "10dof"}

    Returns
    -------
    TruckModel

    Raises
    ------
    ValueError
        For an unknown variant or a parameter combination the model cannot
        represent (the message names the parameter and its allowed range).
    """
    parameters = TruckParameters() if parameters is None else parameters
    return _model_of(parameters.values(), variant)


@single_blas_thread
def _model_of(values: dict[str, float], variant: str) -> TruckModel:
    """:func:`build_model` of a ``{name: value}`` set (checked here as the parameters' constructor checks it)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANT_NAMES)}")
    check_values(values, variant)
    spec = VARIANTS[variant]
    return TruckModel(values, spec, assemble(spec.elements, spec.dofs, values))
