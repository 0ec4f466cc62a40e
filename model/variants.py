"""The four half-truck variants as element lists (data, not code).

A new variant is one more entry in :data:`VARIANTS`; nothing else changes.
"""

from __future__ import annotations

from dataclasses import dataclass

from .elements import BeamEnd, BodyPoint, BumpStop, Dof, Element, Friction, Ground, Mass, RotationalDamper, SpringDamper, Tire

__all__ = ["Variant", "VARIANTS", "VARIANT_NAMES", "COMMON_DOFS"]

#: The DOFs every variant has, in this order; 9dof adds the beam pitch ``th_b``, 10dof the pivot height ``z_b``.
COMMON_DOFS = ("z_ch", "th_ch", "z_c", "th_c", "z_s", "z_w1", "z_w2", "z_w3")


@dataclass(frozen=True)
class Variant:
    """A named model: its DOFs (in order), its elements and a one-line description.

    Parameters
    ----------
    name : str
        The variant's name (e.g. ``"9dof"``), its key in :data:`VARIANTS`.
    dofs : tuple of str
        Generalized coordinates, in matrix order (:data:`COMMON_DOFS` first).
    elements : tuple of Element
        Masses, spring-dampers, tires, friction elements and bump stops.
    description : str
        One line for tables and the dashboard.
    """

    name: str
    dofs: tuple[str, ...]
    elements: tuple[Element, ...]
    description: str


_CHASSIS_PIVOT = BodyPoint("ch", "s_p")

_COMMON: tuple[Element, ...] = (
    Mass("m_ch", Dof("z_ch")),
    Mass("I_ch", Dof("th_ch"), translational=False),
    Mass("m_c", Dof("z_c")),
    Mass("I_c", Dof("th_c"), translational=False),
    Mass("m_s", Dof("z_s")),
    Mass("m_w1", Dof("z_w1")),
    Mass("m_w2", Dof("z_w2")),
    Mass("m_w3", Dof("z_w3")),
    SpringDamper("k_s1", "c_s1", BodyPoint("ch", "s_1"), Dof("z_w1"), "suspension 1"),
    SpringDamper("k_c1", "c_c1", BodyPoint("c", "s_cm1"), BodyPoint("ch", "s_cm1"), "cabin mount 1"),
    SpringDamper("k_c2", "c_c2", BodyPoint("c", "s_cm2"), BodyPoint("ch", "s_cm2"), "cabin mount 2"),
    SpringDamper("k_seat", "c_seat", Dof("z_s"), BodyPoint("c", "s_seat"), "seat"),
    Tire("k_t1", "c_t1", Dof("z_w1"), 0),
    Tire("k_t2", "c_t2", Dof("z_w2"), 1),
    Tire("k_t3", "c_t3", Dof("z_w3"), 2),
    BumpStop(Dof("z_w1"), BodyPoint("ch", "s_1"), 1),
    BumpStop(Dof("z_w2"), BodyPoint("ch", "s_2"), 2),
    BumpStop(Dof("z_w3"), BodyPoint("ch", "s_3"), 3),
)


def _walking_beam(pivot, pivot_angle) -> tuple[Element, ...]:
    """Beam inertia, its two leaf-spring ends and the pivot damper.

    ``pivot`` is the motion of the pivot point, ``pivot_angle`` the angle of
    the part the pin is fixed to (c_piv damps th_b relative to it).
    """
    front, rear = BeamEnd(+1, pivot), BeamEnd(-1, pivot)
    return (
        Mass("I_Ls", Dof("th_b"), translational=False),
        SpringDamper("k_Ls", "c_Ls", front, Dof("z_w2"), "leaf spring 2"),
        SpringDamper("k_Ls", "c_Ls", rear, Dof("z_w3"), "leaf spring 3"),
        RotationalDamper("c_piv", Dof("th_b"), pivot_angle, "beam pivot"),
        Friction("F_f", "beta_f", front, Dof("z_w2"), "G_f2"),
        Friction("F_f", "beta_f", rear, Dof("z_w3"), "G_f3"),
        Friction("T_piv", "th_piv", Dof("th_b"), pivot_angle, "T_piv"),
    )


#: The variants by name, each an element list the one assembler turns into M, C and K.
VARIANTS: dict[str, Variant] = {
    "8dof": Variant(
        "8dof",
        COMMON_DOFS,
        _COMMON
        + (
            SpringDamper("k_s2", "c_s2", BodyPoint("ch", "s_2"), Dof("z_w2"), "suspension 2"),
            SpringDamper("k_s3", "c_s3", BodyPoint("ch", "s_3"), Dof("z_w3"), "suspension 3"),
            # the same leaf springs as the beam's, so a comparison isolates the beam
            Friction("F_f", "beta_f", BodyPoint("ch", "s_2"), Dof("z_w2"), "G_f2"),
            Friction("F_f", "beta_f", BodyPoint("ch", "s_3"), Dof("z_w3"), "G_f3"),
        ),
        "independent rear axles (paper eqs 1-8, typos corrected)",
    ),
    "9dof-paper": Variant(
        "9dof-paper",
        COMMON_DOFS + ("th_b",),
        _COMMON + _walking_beam(Ground(), Ground()),
        "the paper's tandem: beam pivot held fixed, chassis carried by axle 1 alone (eqs 1c-9)",
    ),
    "9dof": Variant(
        "9dof",
        COMMON_DOFS + ("th_b",),
        _COMMON + (Mass("m_Ls", _CHASSIS_PIVOT),) + _walking_beam(_CHASSIS_PIVOT, Dof("th_ch")),
        "walking beam pivoted on the chassis at s_p: the coupled tandem",
    ),
    "10dof": Variant(
        "10dof",
        COMMON_DOFS + ("th_b", "z_b"),
        _COMMON
        + (
            Mass("m_Ls", Dof("z_b")),
            SpringDamper("k_p", "c_p", _CHASSIS_PIVOT, Dof("z_b"), "pivot link"),
        )
        + _walking_beam(Dof("z_b"), Dof("th_ch")),
        "as 9dof, with the pivot a body of its own on a stiff link k_p, c_p",
    ),
}

#: The variants' names: ``8dof``, ``9dof-paper``, ``9dof`` and ``10dof``.
VARIANT_NAMES: tuple[str, ...] = tuple(VARIANTS)
