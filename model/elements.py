"""Element types of the half-truck models.

Every element is data: it names parameters and describes how its end points
move with the generalized coordinates q.  The assembler (assembly.py) turns a
list of them into M, C, K and the road-input matrices from the energies

    T = ½·m·(J q̇)²,   V = ½·k·((J_a − J_b) q)²,   D = ½·c·((J_a − J_b) q̇)²,

so every matrix is symmetric by construction.  A row J broadcasts: with
arrays of values (a batch of designs, :mod:`model.batch`) it has shape (..., n).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Union

import numpy as np

__all__ = [
    "Dof",
    "BodyPoint",
    "BeamEnd",
    "Ground",
    "Kinematic",
    "Mass",
    "SpringDamper",
    "RotationalDamper",
    "Tire",
    "Friction",
    "BumpStop",
    "Element",
    "BODIES",
    "position",
]

#: Rigid bodies that carry points: (vertical DOF, pitch DOF, CG parameter).
BODIES: dict[str, tuple[str, str, str]] = {
    "ch": ("z_ch", "th_ch", "s_ch"),
    "c": ("z_c", "th_c", "s_c"),
}


def position(at: str, values: Mapping[str, float]) -> float:
    """A longitudinal position: a parameter name, 's_1' (the front axle) or 's_p' (the bogie pivot).

    A float for one design; an array when ``values`` holds arrays (a batch of designs).

    Parameters
    ----------
    at : str
        A position parameter (e.g. ``"s_2"``, ``"s_cm1"``), ``"s_1"`` or ``"s_p"``.
    values : mapping of str to float or ndarray
        Parameter values by name (SI units), e.g. ``TruckModel.values``.
    """
    if at == "s_1":
        return 0.0
    if at == "s_p":
        return 0.5 * (values["s_2"] + values["s_3"])
    value = np.asarray(values[at], dtype=float)
    return float(value) if value.ndim == 0 else value




@dataclass(frozen=True)
class Ground:
    """A point that never moves (the paper's fixed beam pivot)."""

    def row(self, values: Mapping[str, float], index: Mapping[str, int]) -> np.ndarray:
        return np.zeros(len(index))


@dataclass(frozen=True)
class Dof:
    """One generalized coordinate itself (a wheel height, a beam angle...).

    Parameters
    ----------
    name : str
        The DOF, one of the variant's ``dofs`` (e.g. ``"z_w1"``, m; ``"th_b"``, rad).
    """

    name: str

    def row(self, values: Mapping[str, float], index: Mapping[str, int]) -> np.ndarray:
        out = np.zeros(len(index))
        out[index[self.name]] = 1.0
        return out


@dataclass(frozen=True)
class BodyPoint:
    """Vertical motion z + (s_g − s)·th of the point at ``at`` on a rigid body.

    Parameters
    ----------
    body : {"ch", "c"}
        The body, a key of :data:`BODIES`: the chassis or the cabin.
    at : str
        Where the point is: a position parameter, or ``"s_1"`` / ``"s_p"`` (see :func:`position`).
    """

    body: str  # key of BODIES
    at: str  # position parameter, or 's_1' / 's_p'

    def row(self, values: Mapping[str, float], index: Mapping[str, int]) -> np.ndarray:
        z, th, cg = BODIES[self.body]
        lever = values[cg] - position(self.at, values)
        out = np.zeros(np.shape(lever) + (len(index),))
        out[..., index[z]] = 1.0
        out[..., index[th]] = lever
        return out


@dataclass(frozen=True)
class BeamEnd:
    """End of the walking beam: pivot motion ± l_Ls·th_b.

    ``sign=+1`` is the front end (wheel 2): it lies l_Ls ahead of the pivot,
    so a nose-up th_b lifts it.

    Parameters
    ----------
    sign : {+1, -1}
        +1 for the front end (wheel 2), −1 for the rear end (wheel 3).
    pivot : Kinematic
        The motion of the beam pivot (e.g. ``Ground()``, ``BodyPoint("ch", "s_p")``, ``Dof("z_b")``).
    """

    sign: int
    pivot: "Kinematic"

    def row(self, values: Mapping[str, float], index: Mapping[str, int]) -> np.ndarray:
        l_Ls = 0.5 * (values["s_3"] - values["s_2"])
        pivot = self.pivot.row(values, index)
        out = np.broadcast_to(pivot, np.broadcast_shapes(np.shape(l_Ls), pivot.shape[:-1]) + pivot.shape[-1:]).copy()
        out[..., index["th_b"]] += self.sign * l_Ls
        return out


#: Where an element's end is: the ground, a DOF, a point of a body or a beam end.
Kinematic = Union[Ground, Dof, BodyPoint, BeamEnd]


@dataclass(frozen=True)
class Mass:
    """Kinetic energy ½·value·(J q̇)²: a mass on a point or an inertia on an angle.

    ``translational`` masses feel gravity; inertias do not.

    Parameters
    ----------
    value : str
        Name of the mass parameter (kg) or the inertia parameter (kg·m²).
    at : Kinematic
        The point or angle the mass moves with.
    translational : bool, default True
        True for a mass (it feels gravity), False for a pitch inertia.
    """

    value: str  # parameter name
    at: Kinematic
    translational: bool = True


@dataclass(frozen=True)
class SpringDamper:
    """Linear spring ``k`` and damper ``c`` acting on the elongation J_a q − J_b q.

    By convention ``a`` is the upper end, so J_a q − J_b q is the extension
    (+ = rebound).  ``label`` names the deflection output (e.g. 'suspension 2').

    Parameters
    ----------
    k : str or None
        Name of the stiffness parameter (N/m; N·m/rad between angles); None for no spring.
    c : str or None
        Name of the damping parameter (N·s/m; N·m·s/rad between angles); None for no damper.
    a, b : Kinematic
        The upper and the lower end.
    label : str, default ""
        Name of its deflection (extension, m); "" for none.
    """

    k: str | None
    c: str | None
    a: Kinematic
    b: Kinematic
    label: str = ""


def RotationalDamper(c: str, a: Kinematic, b: Kinematic, label: str = "") -> SpringDamper:
    """A pure rotational damper between two angles (a spring-damper with no spring).

    Parameters
    ----------
    c : str
        Name of the rotational damping parameter, N·m·s/rad (e.g. ``"c_piv"``).
    a, b : Kinematic
        The two angles (e.g. ``Dof("th_b")`` and ``Dof("th_ch")``, or ``Ground()``).
    label : str, default ""
        Name of its relative rotation, as :class:`SpringDamper` ``label``.

    Returns
    -------
    SpringDamper
        With ``k=None``.
    """
    return SpringDamper(k=None, c=c, a=a, b=b, label=label)


@dataclass(frozen=True)
class Tire:
    """Tire between a wheel and road input ``road`` (0, 1, 2 for axles 1..3).

    V = ½·k·(z_w − u)², D = ½·c·(ż_w − u̇)².

    Parameters
    ----------
    k : str
        Name of the tire's radial stiffness parameter, N/m (e.g. ``"k_t1"``).
    c : str
        Name of the tire's damping parameter, N·s/m (e.g. ``"c_t1"``).
    wheel : Kinematic
        The wheel's motion (e.g. ``Dof("z_w1")``).
    road : int
        Road input index: 0, 1, 2 for axles 1, 2, 3.
    """

    k: str
    c: str
    wheel: Kinematic
    road: int


@dataclass(frozen=True)
class Friction:
    """Dahl (Fancher) friction in parallel with a spring-damper, on the same row J_a − J_b.

    Its force G follows dG/dδ = (F·sgn(δ̇) − G)/β with δ = (J_a − J_b) q:
    ``force`` names F (half the hysteresis band), ``transition`` names β.
    Nonlinear: only :func:`model.nonlinear.simulate_nonlinear` uses it.

    Parameters
    ----------
    force : str
        Name of the friction force parameter F, N (N·m on an angle), e.g. ``"F_f"``.
    transition : str
        Name of the transition parameter β, m (rad on an angle), e.g. ``"beta_f"``.
    a, b : Kinematic
        The two ends, as for the spring-damper on the same row.
    output : str
        Name of its force output, e.g. ``"G_f2"`` or ``"T_piv"``.
    """

    force: str
    transition: str
    a: Kinematic
    b: Kinematic
    output: str  # name of its force output, e.g. 'G_f2'


@dataclass(frozen=True)
class BumpStop:
    """Compression and rebound stops between ``wheel`` and the ``chassis`` point above it.

    d = (J_wheel − J_chassis) q is the wheel's rise towards the chassis; the
    stop pushes them apart beyond d = gap_c and pulls them together below
    d = −gap_r, with stiffness k_bs.  Nonlinear, like :class:`Friction`.

    Parameters
    ----------
    wheel : Kinematic
        The wheel's motion (e.g. ``Dof("z_w2")``).
    chassis : Kinematic
        The chassis point above the wheel (e.g. ``BodyPoint("ch", "s_2")``).
    axle : int
        Axle number 1..3; the force output is ``F_bs<axle>``.
    k : str, default "k_bs"
        Name of the stops' stiffness parameter, N/m.
    gap_c, gap_r : str, default "gap_c", "gap_r"
        Names of the free compression and rebound travel parameters, m.
    """

    wheel: Kinematic
    chassis: Kinematic
    axle: int  # 1..3
    k: str = "k_bs"
    gap_c: str = "gap_c"
    gap_r: str = "gap_r"


#: One entry of a variant's element list: what the assembler turns into rows of M, C and K.
Element = Union[Mass, SpringDamper, Tire, Friction, BumpStop]
