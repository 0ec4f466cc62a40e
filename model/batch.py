"""Many designs of one variant at once: the batched counterpart of :func:`model.build_model`.

A design study evaluates thousands of parameter sets.  Building one
:class:`~model.system.TruckModel` each costs more than the analysis itself, so
:class:`DesignBatch` runs the same assembler (:func:`model.assembly.assemble`)
and the same output definitions (:func:`model.system.build_outputs`) on arrays
of values, and decomposes every state matrix in one batched LAPACK call.  Every
design is validated exactly as :func:`~model.system.build_model` validates it.

Pure numerics: numpy.
"""

from __future__ import annotations

from functools import cached_property
from typing import Mapping, Sequence

import numpy as np

from .assembly import Matrices, assemble
from .parameters import PARAMETER_SPECS, TruckParameters, check_design_values
from .system import EigenDecomposition, OutputSet, build_outputs, eigen_decomposition, state_space, static_deflection
from .variants import VARIANT_NAMES, VARIANTS

__all__ = ["DesignBatch", "design_values"]


def design_values(designs: Mapping[str, Sequence[float]], base: TruckParameters | Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
    """Full parameter arrays for N designs: the given columns, every other parameter from ``base``.

    Parameters
    ----------
    designs : mapping of name → array_like (N,)
        The parameters that vary (all of one length N).
    base : TruckParameters or mapping, optional
        The values of the others (default: the T810 loaded estimate).

    Returns
    -------
    dict of name → ndarray (N,), in table order.

    Raises
    ------
    ValueError
        For an unknown name or columns of different lengths.
    """
    base_values = (base.values() if isinstance(base, TruckParameters) else dict(base)) if base is not None else TruckParameters().values()
    known = {spec.name for spec in PARAMETER_SPECS}
    unknown = sorted(set(designs) - known)
    if unknown:
        raise ValueError(f"unknown truck parameter(s) {unknown}; known: {', '.join(known)}")
    columns = {name: np.atleast_1d(np.asarray(col, dtype=float)) for name, col in designs.items()}
    sizes = {col.shape for col in columns.values()}
    if len(sizes) > 1 or any(len(shape) != 1 for shape in sizes):
        raise ValueError(f"every design column must be one-dimensional and of one length; got shapes {sorted(sizes)}")
    n = next(iter(sizes))[0] if sizes else 1
    return {spec.name: columns[spec.name] if spec.name in columns else np.full(n, float(base_values[spec.name])) for spec in PARAMETER_SPECS}


class DesignBatch:
    """N designs of one variant: batched M, C, K, state matrices, outputs and statics.

    Parameters
    ----------
    values : mapping of name → ndarray (N,)
        Every parameter (see :func:`design_values`).
    variant : str
        ``"8dof"``, ``"9dof"`` or ``"10dof"``; ``"9dof-paper"`` has no static
        equilibrium and is not offered for studies.

    Raises
    ------
    ValueError
        Naming the first invalid design (its index) and the parameter at fault.

    Attributes
    ----------
    variant : str
    size : int
    values : dict of ndarray (N,)
    matrices : Matrices
        M, C, K (N, n, n), K_u, C_u (N, n, 3), ...
    A, B : ndarray (N, 2n, 2n), (N, 2n, 3)
    outputs : OutputSet
        C, D, E with a leading design axis.
    """

    def __init__(self, values: Mapping[str, np.ndarray], variant: str = "9dof"):
        if variant not in VARIANTS or variant == "9dof-paper":
            allowed = [v for v in VARIANT_NAMES if v != "9dof-paper"]
            raise ValueError(f"variant must be one of {', '.join(allowed)} for a batch of designs; got {variant!r}")
        self.variant = variant
        self.values = {name: np.asarray(col, dtype=float) for name, col in values.items()}
        self.size = int(next(iter(self.values.values())).size)
        self._validate()
        spec = VARIANTS[variant]
        self.dofs = spec.dofs
        self.matrices: Matrices = assemble(spec.elements, spec.dofs, self.values)
        self.A, self.B, self.Minv_C_u = state_space(self.matrices)

    def _validate(self) -> None:
        check_design_values(self.values, self.variant)

    @cached_property
    def outputs(self) -> OutputSet:
        return build_outputs(self.dofs, self.matrices, self.values, self.A, self.B, self.Minv_C_u)

    @cached_property
    def eigen(self) -> EigenDecomposition:
        """Eigenvalues, eigenvectors and V⁻¹B of every design (one batched LAPACK call)."""
        return eigen_decomposition(self.A, self.B)

    @cached_property
    def static_tire_loads(self) -> np.ndarray:
        """Static tire load per axle (N, 3), N: K q = f_g, F_i = −k_i J_i q (as :func:`model.static_axle_loads`)."""
        return static_deflection(self.matrices)[1]

    def positions(self) -> np.ndarray:
        """Axle positions s_1 = 0, s_2, s_3 of every design, (N, 3), m."""
        return np.column_stack([np.zeros(self.size), self.values["s_2"], self.values["s_3"]])
