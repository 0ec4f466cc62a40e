"""One assembler: element list → M, C, K and the road-input matrices.

    M q̈ + C q̇ + K q = K_u u + C_u u̇,

with u the road heights under axles 1..3.  Each element adds
value·JᵀJ (or the input coupling) to the matrices it feeds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .elements import BumpStop, Element, Friction, Mass, SpringDamper, Tire

__all__ = ["Matrices", "NonlinearRow", "assemble", "GRAVITY"]

GRAVITY = 9.81  # m/s²
N_ROAD = 3


@dataclass(frozen=True)
class NonlinearRow:
    """A nonlinear element on kinematic row J: its force F adds Q = −Jᵀ·F.

    ``kind`` is 'friction' (values: F, β), 'stop' (k_bs, gap_c, gap_r; J gives
    the wheel's rise d towards the chassis, F = F_bs) or 'contact' (k_t, c_t;
    J = −J_wheel, F = the lift-off correction; ``road`` is the axle index).
    """

    kind: str
    output: str
    row: np.ndarray
    values: tuple[float, ...]
    road: int = -1


@dataclass(frozen=True)
class Matrices:
    """Assembled second-order system (rows/cols in ``dofs`` order).

    ``deflections`` maps each spring-damper label to the row J_a − J_b whose
    product with q is its elongation; ``tires`` holds, per axle, the wheel row
    and the tire's (k, c).
    """

    dofs: tuple[str, ...]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_u: np.ndarray
    C_u: np.ndarray
    gravity_force: np.ndarray  # generalized force of the weights, up positive
    total_weight: float  # N, all translational masses
    deflections: dict[str, np.ndarray] = field(default_factory=dict)
    tires: tuple[tuple[np.ndarray, float, float], ...] = ()
    nonlinear: tuple[NonlinearRow, ...] = ()


def _value(values: Mapping[str, float], name: str | None):
    """A float for one design, an array (...,) for a batch."""
    if name is None:
        return 0.0
    value = np.asarray(values[name], dtype=float)
    return float(value) if value.ndim == 0 else value


def _outer(value, J: np.ndarray) -> np.ndarray:
    """value·JᵀJ, broadcast over a batch of designs."""
    return np.asarray(value)[..., None, None] * (J[..., :, None] * J[..., None, :])


def assemble(elements: Sequence[Element], dofs: Sequence[str], values: Mapping[str, float]) -> Matrices:
    """Assemble M, C, K, K_u, C_u from an element list.

    Parameters
    ----------
    elements : sequence of Mass, SpringDamper, Tire
        The model, as data (see variants.py).
    dofs : sequence of str
        Generalized coordinates, in matrix order.
    values : mapping
        Parameter values by name (SI units): floats, or arrays of one shape
        (a batch of designs); then every matrix gets that shape in front,
        e.g. M (N, n, n).

    Returns
    -------
    Matrices
    """
    index = {name: i for i, name in enumerate(dofs)}
    n = len(dofs)
    batch = np.broadcast_shapes(*(np.shape(v) for v in values.values()))
    M, C, K = (np.zeros(batch + (n, n)) for _ in range(3))
    K_u, C_u = np.zeros(batch + (n, N_ROAD)), np.zeros(batch + (n, N_ROAD))
    gravity = np.zeros(batch + (n,))
    weight = np.zeros(batch) if batch else 0.0
    deflections: dict[str, np.ndarray] = {}
    tires: list[tuple[np.ndarray, float, float] | None] = [None] * N_ROAD
    nonlinear: list[NonlinearRow] = []

    for element in elements:
        if isinstance(element, Mass):
            J = element.at.row(values, index)
            m = _value(values, element.value)
            M += _outer(m, J)
            if element.translational:
                gravity -= np.asarray(m)[..., None] * GRAVITY * J
                weight += m * GRAVITY
        elif isinstance(element, SpringDamper):
            J = element.a.row(values, index) - element.b.row(values, index)
            K += _outer(_value(values, element.k), J)
            C += _outer(_value(values, element.c), J)
            if element.label:
                deflections[element.label] = J
        elif isinstance(element, Tire):
            J = element.wheel.row(values, index)
            k, c = _value(values, element.k), _value(values, element.c)
            K += _outer(k, J)
            C += _outer(c, J)
            # V = ½k(Jq − u)²: the cross term −k·Jq·u gives the input force +k·Jᵀ·u
            K_u[..., element.road] += np.asarray(k)[..., None] * J
            C_u[..., element.road] += np.asarray(c)[..., None] * J
            tires[element.road] = (J, k, c)
            nonlinear.append(NonlinearRow("contact", f"contact{element.road + 1}", -J, (k, c), element.road))
        elif isinstance(element, Friction):
            J = element.a.row(values, index) - element.b.row(values, index)
            nonlinear.append(NonlinearRow("friction", element.output, J, (_value(values, element.force), _value(values, element.transition))))
        elif isinstance(element, BumpStop):
            J = element.wheel.row(values, index) - element.chassis.row(values, index)
            gaps = tuple(_value(values, name) for name in (element.k, element.gap_c, element.gap_r))
            nonlinear.append(NonlinearRow("stop", f"F_bs{element.axle}", J, gaps))
        else:  # pragma: no cover - a new element type must be taught here
            raise TypeError(f"unknown element {element!r}")

    if any(t is None for t in tires):
        raise ValueError("every variant needs a tire on each of the three road inputs")
    return Matrices(tuple(dofs), M, C, K, K_u, C_u, gravity, weight, deflections, tuple(tires), tuple(nonlinear))  # type: ignore[arg-type]
