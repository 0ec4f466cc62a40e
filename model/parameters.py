"""Truck parameters: one table of names, units, bounds, paper symbols and the
Tatra T810 defaults, turned into a ``param.Parameterized`` class.

The table is the single source of truth: the model validates against it, the
dashboard generates its sliders and tooltips from it, and the parameter table
of docs/model.md is printed from it (:func:`readme_table`).

Each parameter also has a *plausible* range (:data:`PLAUSIBLE`): what a real
T810-class truck, loaded, could have.  It is what a design study samples,
and is much narrower than the ``bounds`` the model accepts.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Iterable

import numpy as np
import param

from . import _checks

__all__ = [
    "ParameterSpec",
    "PARAMETER_SPECS",
    "GROUPS",
    "PRESETS",
    "TruckParameters",
    "ReadOnlyTruckParameters",
    "NONLINEAR_PARAMETERS",
    "PLAUSIBLE",
    "plausible_ranges",
    "readme_table",
]


@dataclass(frozen=True)
class ParameterSpec:
    """Metadata of one truck parameter.

    ``lower_open`` marks a strictly positive quantity (a mass, an inertia or a
    stiffness), whose lower bound itself is not allowed.  ``plausible`` is the
    range a real T810-class truck could have (inside ``bounds``, around the
    default) and ``plausible_why`` the one-sentence reason for it.

    Attributes
    ----------
    name : str
        The parameter's name, a keyword of :class:`TruckParameters`.
    default : float
        The T810 loaded estimate, in ``unit``.
    unit : str
        SI unit, e.g. ``"N/m"``.
    symbol : str
        The paper's symbol, LaTeX-free (``"-"`` when the paper has none).
    doc : str
        One-line meaning.
    group : str
        Control group, one of :data:`GROUPS`.
    bounds : (float, float)
        Allowed range (low, high), in ``unit``.
    lower_open : bool
        The lower bound itself is not allowed.
    softbounds : (float, float) or None
        The dashboard slider's range, in ``unit``.
    plausible : (float, float) or None
        Plausible range (lo, hi), in ``unit``.
    plausible_why : str
        The reason for the plausible range.
    """

    name: str
    default: float
    unit: str
    symbol: str  # the paper's symbol, LaTeX-free
    doc: str
    group: str
    bounds: tuple[float, float]
    lower_open: bool = False
    softbounds: tuple[float, float] | None = None
    plausible: tuple[float, float] | None = None
    plausible_why: str = ""

    def __post_init__(self) -> None:
        # a bad row fails at import, naming itself, rather than in a later study
        if self.plausible is None:
            return
        lo, hi = self.plausible
        low, high = self.bounds
        above = lo > low if self.lower_open else lo >= low
        if not (lo < hi and lo <= self.default <= hi and above and hi <= high):
            raise ValueError(
                f"{self.name}: plausible range {lo:g} .. {hi:g} {self.unit} must satisfy lo < hi, contain the default "
                f"{self.default:g} and lie in the allowed {self.range_text()}"
            )

    def range_text(self) -> str:
        """The allowed range as text, e.g. '(0, 1e+08] N/m'."""
        lo, hi = self.bounds
        return _checks.interval(lo, hi, self.lower_open, False, self.unit)

    def plausible_text(self) -> str:
        """The plausible range as text, e.g. '250000 .. 650000 N/m' ('' when there is none)."""
        if self.plausible is None:
            return ""
        lo, hi = self.plausible
        return f"{lo:g} .. {hi:g} {self.unit}".rstrip()


_P = ParameterSpec
_POS = dict(lower_open=True)

# the table without its plausible ranges; PARAMETER_SPECS below merges PLAUSIBLE into it
_TABLE: tuple[ParameterSpec, ...] = (
    # masses and inertias
    _P("m_ch", 5550.0, "kg", "m_ch", "chassis (sprung) mass, one side", "Masses and inertias", (0, 1e5), **_POS, softbounds=(500, 15000)),
    _P("I_ch", 19000.0, "kg·m²", "I_ch", "chassis pitch moment of inertia, one side", "Masses and inertias", (0, 1e6), **_POS, softbounds=(1000, 60000)),
    _P("m_c", 500.0, "kg", "m_c", "cabin mass", "Cabin and seat", (0, 1e4), **_POS, softbounds=(100, 1500)),
    _P("I_c", 320.0, "kg·m²", "I_c", "cabin pitch moment of inertia", "Cabin and seat", (0, 1e5), **_POS, softbounds=(50, 1500)),
    _P("m_s", 100.0, "kg", "m_s", "driver and seat mass", "Cabin and seat", (0, 1e3), **_POS, softbounds=(40, 200)),
    _P("m_w1", 550.0, "kg", "m_w1", "unsprung mass of axle 1 (front), one side", "Masses and inertias", (0, 1e4), **_POS, softbounds=(100, 1500)),
    _P("m_w2", 550.0, "kg", "m_w2", "unsprung mass of axle 2, one side", "Masses and inertias", (0, 1e4), **_POS, softbounds=(100, 1500)),
    _P("m_w3", 550.0, "kg", "m_w3", "unsprung mass of axle 3, one side", "Masses and inertias", (0, 1e4), **_POS, softbounds=(100, 1500)),
    _P("m_Ls", 0.0, "kg", "m_Ls", "walking-beam (leaf spring) mass; moves with the pivot (must be > 0 for 10dof)", "Tandem / walking beam", (0, 1e4), softbounds=(0, 400)),
    _P("I_Ls", 15.0, "kg·m²", "I_Ls", "walking-beam pitch moment of inertia about the pivot", "Tandem / walking beam", (0, 1e4), **_POS, softbounds=(1, 200)),
    # front suspension
    _P("k_s1", 200e3, "N/m", "k_s1", "front (axle 1) suspension stiffness", "Front suspension", (0, 1e8), **_POS, softbounds=(5e4, 1e6)),
    _P("c_s1", 10e3, "N·s/m", "c_s1", "front (axle 1) suspension damping", "Front suspension", (0, 1e6), softbounds=(0, 5e4)),
    # rear independent suspension
    _P("k_s2", 400e3, "N/m", "k_s2", "axle 2 suspension stiffness (8dof only)", "Rear suspension (independent)", (0, 1e8), **_POS, softbounds=(5e4, 2e6)),
    _P("k_s3", 400e3, "N/m", "k_s3", "axle 3 suspension stiffness (8dof only)", "Rear suspension (independent)", (0, 1e8), **_POS, softbounds=(5e4, 2e6)),
    _P("c_s2", 8e3, "N·s/m", "c_s2", "axle 2 suspension damping (8dof only)", "Rear suspension (independent)", (0, 1e6), softbounds=(0, 5e4)),
    _P("c_s3", 8e3, "N·s/m", "c_s3", "axle 3 suspension damping (8dof only)", "Rear suspension (independent)", (0, 1e6), softbounds=(0, 5e4)),
    # tandem
    _P("k_Ls", 400e3, "N/m", "k_Ls", "leaf-spring stiffness at each beam end", "Tandem / walking beam", (0, 1e8), **_POS, softbounds=(5e4, 2e6)),
    _P("c_Ls", 3e3, "N·s/m", "c_Ls", "linearized leaf-spring damping at each beam end", "Tandem / walking beam", (0, 1e6), softbounds=(0, 5e4)),
    _P("c_piv", 0.0, "N·m·s/rad", "c_piv", "rotational damping (friction) of the beam pivot", "Tandem / walking beam", (0, 1e7), softbounds=(0, 1e5)),
    _P("k_p", 5e7, "N/m", "k_p", "pivot link stiffness, chassis to pivot body (10dof)", "Tandem / walking beam", (0, 1e12), **_POS, softbounds=(1e6, 1e9)),
    _P("c_p", 1e4, "N·s/m", "c_p", "pivot link damping (10dof)", "Tandem / walking beam", (0, 1e8), softbounds=(0, 1e5)),
    # tires
    _P("k_t1", 1.1e6, "N/m", "k_t1", "tire radial stiffness, axle 1", "Tires", (0, 1e9), **_POS, softbounds=(2e5, 4e6)),
    _P("k_t2", 1.1e6, "N/m", "k_t2", "tire radial stiffness, axle 2", "Tires", (0, 1e9), **_POS, softbounds=(2e5, 4e6)),
    _P("k_t3", 1.1e6, "N/m", "k_t3", "tire radial stiffness, axle 3", "Tires", (0, 1e9), **_POS, softbounds=(2e5, 4e6)),
    _P("c_t1", 2500.0, "N·s/m", "c_t1", "tire damping, axle 1 (about 5 % of critical for the wheel on its tire)", "Tires", (0, 1e6), softbounds=(0, 1e4)),
    _P("c_t2", 2500.0, "N·s/m", "c_t2", "tire damping, axle 2 (about 5 % of critical for the wheel on its tire)", "Tires", (0, 1e6), softbounds=(0, 1e4)),
    _P("c_t3", 2500.0, "N·s/m", "c_t3", "tire damping, axle 3 (about 5 % of critical for the wheel on its tire)", "Tires", (0, 1e6), softbounds=(0, 1e4)),
    # cabin and seat
    _P("k_c1", 80e3, "N/m", "k_C1", "front cabin mount stiffness", "Cabin and seat", (0, 1e8), **_POS, softbounds=(1e4, 5e5)),
    _P("k_c2", 80e3, "N/m", "k_C2", "rear cabin mount stiffness", "Cabin and seat", (0, 1e8), **_POS, softbounds=(1e4, 5e5)),
    _P("c_c1", 4e3, "N·s/m", "c_C1", "front cabin mount damping", "Cabin and seat", (0, 1e6), softbounds=(0, 2e4)),
    _P("c_c2", 4e3, "N·s/m", "c_C2", "rear cabin mount damping", "Cabin and seat", (0, 1e6), softbounds=(0, 2e4)),
    _P("k_seat", 12e3, "N/m", "k_s", "driver seat stiffness", "Cabin and seat", (0, 1e7), **_POS, softbounds=(2e3, 1e5)),
    _P("c_seat", 0.8e3, "N·s/m", "c_s", "driver seat damping", "Cabin and seat", (0, 1e5), softbounds=(0, 5e3)),
    # geometry (s measured rearward from the front axle)
    _P("s_ch", 2.6, "m", "l1", "chassis centre of gravity behind the front axle", "Geometry", (-5, 15), softbounds=(0.5, 4.5)),
    _P("s_2", 3.54, "m", "l1+l2", "axle 2 position behind the front axle", "Geometry", (0.1, 15), softbounds=(2.0, 6.0)),
    _P("s_3", 4.74, "m", "l1+l3", "axle 3 position behind the front axle", "Geometry", (0.1, 15), softbounds=(2.5, 7.0)),
    _P("s_c", 0.1, "m", "-", "cabin centre of gravity behind the front axle", "Geometry", (-5, 15), softbounds=(-1.5, 1.5)),
    _P("s_cm1", -0.6, "m", "-", "front cabin mount behind the front axle", "Geometry", (-5, 15), softbounds=(-1.5, 1.5)),
    _P("s_cm2", 0.9, "m", "-", "rear cabin mount behind the front axle", "Geometry", (-5, 15), softbounds=(-1.0, 2.0)),
    _P("s_seat", 0.3, "m", "-", "driver seat behind the front axle", "Geometry", (-5, 15), softbounds=(-1.5, 1.5)),
    # nonlinear elements (simulate_nonlinear only; docs/nonlinear.md)
    _P("F_f", 2000.0, "N", "-", "leaf-spring friction, half the hysteresis band, at each rear spring (Fancher et al. 1980)", "Nonlinear", (0, 1e5), softbounds=(0, 8000)),
    _P("beta_f", 0.003, "m", "-", "leaf-spring friction transition deflection (Fancher's beta)", "Nonlinear", (0, 0.1), **_POS, softbounds=(0.0005, 0.02)),
    _P("T_piv", 200.0, "N·m", "-", "beam pivot Coulomb friction torque (about 0.1 on a 45 mm trunnion under 45 kN)", "Nonlinear", (0, 1e5), softbounds=(0, 2000)),
    _P("th_piv", 0.001, "rad", "-", "beam pivot friction transition angle", "Nonlinear", (0, 0.1), **_POS, softbounds=(0.0001, 0.01)),
    _P("gap_c", 0.08, "m", "-", "free compression travel before the bump stop, each axle", "Nonlinear", (0, 1), **_POS, softbounds=(0.02, 0.2)),
    _P("gap_r", 0.10, "m", "-", "free rebound travel before the rebound stop, each axle", "Nonlinear", (0, 1), **_POS, softbounds=(0.02, 0.25)),
    _P("k_bs", 2e6, "N/m", "-", "bump-stop and rebound-stop stiffness", "Nonlinear", (0, 1e9), **_POS, softbounds=(2e5, 1e7)),
)

_WHEEL = "half a portal rigid axle (hub reductions, brakes) with its 14.00R20 wheel and tyre, ±20 %."
_LEAF = ("rates of 16-leaf heavy-truck tandem springs, 0.25–0.65 MN/m: rear ride frequencies of about 1.7–2.4 Hz "
         "on the about 1.8 t a rear spring carries loaded.")
_TYRE_K = "radial stiffness of 14.00R20 / 1100R20 off-road tyres at their loaded inflation, about 0.8–1.6 MN/m."
_TYRE_C = "2–10 % of critical for the wheel on its tyre, 2ζ·sqrt(k_t·m_w) ≈ 1.0–4.9 kN·s/m at the defaults."
_MOUNT_K = ("heavy-truck cab suspensions, coil-over-damper to stiff rubber mounts: cab bounce about 2.6–4.5 Hz in "
            "this model.")
_MOUNT_C = "cab shock absorbers, about 15–55 % of critical per mount (half the 500 kg cab on 80 kN/m)."
_STOP = "free travel of an off-road truck axle before its stop: the estimate ± 2–3 cm."

#: Plausible range (lo, hi) and its reason, per parameter: what a real T810-class truck, loaded, could have.
PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "m_ch": (4440.0, 6660.0, "±20 % for the load state of a 15.5 t gross T810 (one side ≈ 7.75 t, 5.55 t of it sprung)."),
    "I_ch": (12000.0, 28000.0, "m_ch·k² with the mass ±20 % and the radius of gyration k = 1.85 m ±10 % (payload spread)."),
    "m_c": (400.0, 650.0, "half of a 0.8–1.3 t Renault D-range class cab with its equipment."),
    "I_c": (200.0, 500.0, "m_c·k² with k ≈ 0.7–0.9 m for a cab about 1.6–2 m long."),
    "m_s": (75.0, 130.0, "a 55–105 kg driver (5th to 95th percentile) plus the seat's sprung part of about 20–25 kg."),
    "m_w1": (440.0, 660.0, _WHEEL),
    "m_w2": (440.0, 660.0, _WHEEL),
    "m_w3": (440.0, 660.0, _WHEEL),
    "m_Ls": (0.0, 300.0, "0 is the paper's massless beam; a 16-leaf tandem spring with its trunnion seat weighs up to about 300 kg a side."),
    "I_Ls": (4.0, 50.0, "m·L²/12 of a 50–250 kg spring pack 1.0–1.6 m long (l_Ls = 0.45–0.8 m)."),
    "k_s1": (140e3, 300e3, "front coil-spring rates giving a 1.1–1.5 Hz front ride frequency on the ≈ 2.5 t a side of loaded front sprung load."),
    "c_s1": (6e3, 18e3, "telescopic truck dampers, about 13–40 % of critical for the front sprung mass on its spring."),
    "k_s2": (250e3, 650e3, _LEAF),
    "k_s3": (250e3, 650e3, _LEAF),
    "c_s2": (4e3, 15e3, "about 8–30 % of critical per rear axle: interleaf friction does part of the work, so rear dampers are lighter."),
    "c_s3": (4e3, 15e3, "about 8–30 % of critical per rear axle: interleaf friction does part of the work, so rear dampers are lighter."),
    "k_Ls": (250e3, 650e3, _LEAF),
    "c_Ls": (1e3, 8e3, "equivalent viscous damping of the leaves' interleaf friction, about 2–15 % of critical at each beam end."),
    "c_piv": (0.0, 2e4, "from a free, greased pin (0) to a dry, tight trunnion bushing (20 kN·m·s/rad, linearized friction)."),
    "k_p": (2e7, 2e8, "trunnion bracket and frame: tens to hundreds of times the spring rates, so the pivot bounce stays far above the ride band."),
    "c_p": (1e3, 3e4, "structural and bushing damping of the link, about 1–20 % of critical for a 100 kg pivot body."),
    "k_t1": (0.8e6, 1.6e6, _TYRE_K),
    "k_t2": (0.8e6, 1.6e6, _TYRE_K),
    "k_t3": (0.8e6, 1.6e6, _TYRE_K),
    "c_t1": (1e3, 5e3, _TYRE_C),
    "c_t2": (1e3, 5e3, _TYRE_C),
    "c_t3": (1e3, 5e3, _TYRE_C),
    "k_c1": (40e3, 150e3, _MOUNT_K),
    "k_c2": (40e3, 150e3, _MOUNT_K),
    "c_c1": (1.3e3, 5e3, _MOUNT_C),
    "c_c2": (1.3e3, 5e3, _MOUNT_C),
    "k_seat": (6e3, 15e3, "seat suspensions are tuned to 1.2–2 Hz: k = m_s·(2πf)² with m_s = 100 kg."),
    "c_seat": (450.0, 1200.0, "seat dampers, about 20–55 % of critical for 100 kg at 1.7 Hz."),
    "s_ch": (2.3, 2.9, "the loaded centre of gravity moves ±0.3 m with where the payload sits on the bed."),
    "s_2": (3.34, 3.69, "the 3,540 + 1,200 mm wheelbase fixes the bogie centre s_p = 4.14 m; s_2 = s_p − l_Ls for a beam half-length l_Ls of 0.45–0.8 m."),
    "s_3": (4.59, 4.94, "s_3 = s_p + l_Ls about the fixed bogie centre s_p = 4.14 m, l_Ls = 0.45–0.8 m (always behind s_2's range)."),
    "s_c": (-0.05, 0.25, "the forward-control cab sits over the front axle; its centre of gravity ±15 cm with sleeper and equipment."),
    "s_cm1": (-0.75, -0.45, "front cab mounts under the front of the cab, ±15 cm about the estimate."),
    "s_cm2": (0.75, 1.05, "rear cab mounts under the back wall of the cab, ±15 cm about the estimate."),
    "s_seat": (0.15, 0.45, "the seat's fore-aft slide travel plus the uncertainty of its position in the cab, ±15 cm."),
    "F_f": (1e3, 3.5e3, "interleaf friction of multi-leaf springs, about 5–15 % of the static load on the spring (Fancher et al. 1980)."),
    "beta_f": (0.0015, 0.006, "a few millimetres of deflection over which the friction force builds up: half to twice the estimate."),
    "T_piv": (100.0, 400.0, "T = μ·N·r with μ = 0.05–0.2 (greased to dry bushing) on a 45 mm trunnion radius under 45 kN."),
    "th_piv": (0.0003, 0.003, "bushing compliance before the pivot slips: a fraction of a milliradian to a few milliradians."),
    "gap_c": (0.06, 0.11, _STOP),
    "gap_r": (0.07, 0.13, _STOP),
    "k_bs": (1e6, 4e6, "rubber bump and rebound stops, linearized: 2.5–10 times the suspension spring rates."),
}

if set(PLAUSIBLE) != {spec.name for spec in _TABLE}:
    raise ValueError(f"PLAUSIBLE and the parameter table differ in {sorted(set(PLAUSIBLE) ^ {spec.name for spec in _TABLE})}")
#: Every parameter of the model (docs/model.md, "Parameters"), in the groups an engineer thinks in.
PARAMETER_SPECS: tuple[ParameterSpec, ...] = tuple(
    replace(spec, plausible=PLAUSIBLE[spec.name][:2], plausible_why=PLAUSIBLE[spec.name][2]) for spec in _TABLE
)

#: Parameters only the nonlinear elements use (the linear matrices never read them).
NONLINEAR_PARAMETERS: tuple[str, ...] = ("F_f", "beta_f", "T_piv", "th_piv", "gap_c", "gap_r", "k_bs")

#: :data:`PARAMETER_SPECS` by parameter name.
SPECS_BY_NAME: dict[str, ParameterSpec] = {spec.name: spec for spec in PARAMETER_SPECS}

#: Control groups in the order the dashboard shows them.
GROUPS: tuple[str, ...] = tuple(dict.fromkeys(spec.group for spec in PARAMETER_SPECS))


def plausible_ranges(names: Iterable[str] | None = None) -> dict[str, tuple[float, float]]:
    """The plausible range (lo, hi) of each parameter, in table order.

    Parameters
    ----------
    names : iterable of str, optional
        Parameters to return (all by default), in the order given.

    Returns
    -------
    dict of str to (float, float)

    Raises
    ------
    ValueError
        For an unknown name.
    """
    if names is None:
        names = SPECS_BY_NAME
    names = list(names)
    unknown = [n for n in names if n not in SPECS_BY_NAME]
    if unknown:
        raise ValueError(f"unknown truck parameter(s) {unknown}; known: {', '.join(SPECS_BY_NAME)}")
    return {n: tuple(SPECS_BY_NAME[n].plausible) for n in names}


def readme_table() -> str:
    """The parameter table of docs/model.md (Markdown), one row per spec: the page is checked against it."""
    lines = ["| name | value | unit | paper | meaning | allowed | plausible | why plausible |", "|---|---|---|---|---|---|---|---|"]
    for spec in PARAMETER_SPECS:
        cells = (f"`{spec.name}`", f"{spec.default:g}", spec.unit, spec.symbol, spec.doc, spec.range_text(),
                 spec.plausible_text(), spec.plausible_why)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _check_value(spec: ParameterSpec, value: Any) -> float:
    """Return ``value`` as float or raise ``ValueError`` naming the parameter and its range."""
    lo, hi = spec.bounds
    try:
        return _checks.number(value, spec.name, spec.unit, low=lo, high=hi, low_open=spec.lower_open)
    except ValueError as err:
        raise ValueError(f"{err} ({spec.doc})") from None


# Combinations the models cannot represent: (condition that must hold, message).  The
# conditions are numpy expressions, so one table checks one design or a whole batch.
_CROSS_CHECKS = (
    (lambda v, variant: v["s_3"] > v["s_2"],
     lambda v: f"s_3 must be greater than s_2 (axle 3 behind axle 2); got s_2 = {v['s_2']:g} m, s_3 = {v['s_3']:g} m"),
    (lambda v, variant: v["s_2"] > 0,
     lambda v: f"s_2 must be > 0 m (behind the front axle); got {v['s_2']:g} m"),
    (lambda v, variant: np.abs(v["s_cm2"] - v["s_cm1"]) >= 1e-3,
     lambda v: f"the cabin mounts s_cm1 and s_cm2 must be at least 1 mm apart; got s_cm1 = {v['s_cm1']:g} m, s_cm2 = {v['s_cm2']:g} m"),
    (lambda v, variant: (variant != "10dof") | (v["m_Ls"] > 0),
     lambda v: f"m_Ls must be > 0 kg for 10dof (the pivot body needs mass; allowed (0, 10000] kg); got {v['m_Ls']:g} kg"),
)


def check_values(values: dict[str, float], variant: str | None = None) -> None:
    """Validate a full ``{name: value}`` set, alone and in combination; ``ValueError`` names the culprit."""
    for spec in PARAMETER_SPECS:
        _check_value(spec, values[spec.name])
    for holds, message in _CROSS_CHECKS:
        if not holds(values, variant):
            raise ValueError(message(values))


def check_design_values(values: dict[str, np.ndarray], variant: str | None = None) -> None:
    """:func:`check_values` for N designs at once (arrays (N,)); the message starts with the first bad design's index."""
    bad = np.zeros(np.shape(values[PARAMETER_SPECS[0].name]), dtype=bool)
    for spec in PARAMETER_SPECS:
        lo, hi = spec.bounds
        v = np.asarray(values[spec.name], dtype=float)
        bad |= ~(((v > lo) if spec.lower_open else (v >= lo)) & (v <= hi))  # NaN is bad
    for holds, _ in _CROSS_CHECKS:
        bad |= ~np.asarray(holds(values, variant), dtype=bool)
    if np.any(bad):
        first = int(np.flatnonzero(bad)[0])
        try:
            check_values({name: float(np.asarray(col)[first]) for name, col in values.items()}, variant)
        except ValueError as err:
            raise ValueError(f"design {first}: {err}") from None


class _SpecNumber(param.Number):
    """A ``param.Number`` whose validation gives the project's ValueError text."""

    __slots__ = ["spec"]

    def __init__(self, spec: ParameterSpec, **kwargs):
        self.spec = spec
        super().__init__(
            default=spec.default,
            bounds=None,  # checked by _validate_value with a clearer message
            softbounds=spec.softbounds,
            doc=f"{spec.doc} [{spec.unit}] (paper: {spec.symbol}; allowed {spec.range_text()})",
            label=f"{spec.name} [{spec.unit}]",
            **kwargs,
        )

    def _validate_value(self, val, allow_None):
        super()._validate_value(val, allow_None)
        # the class attribute is created before .spec is set: skip that first call
        if getattr(self, "spec", None) is not None:
            _check_value(self.spec, val)


class TruckParameters(param.Parameterized):
    """All parameters of the half-truck models (SI units), T810 loaded defaults.

    Unknown keyword names raise ``ValueError``; every value is validated
    against its allowed range on assignment.  The paper's derived distances
    (``l1`` .. ``l5``, ``y1``, ``y2``, ``r``, ``l_Ls``) are read-only properties.

    Parameters
    ----------
    **params : float
        Values by name, SI units: any parameter of :data:`PARAMETER_SPECS` (the
        parameter table of docs/model.md); the others keep their defaults.

    Examples
    --------
    >>> p = TruckParameters(k_Ls=5e5)
    >>> p.l_Ls
    0.6
    """

    def __init__(self, **params: Any) -> None:
        unknown = sorted(set(params) - set(SPECS_BY_NAME) - {"name"})
        if unknown:
            raise ValueError(f"unknown truck parameter(s) {unknown}; known: {', '.join(SPECS_BY_NAME)}")
        super().__init__(**params)

    # -- conversions ---------------------------------------------------------
    def values(self) -> dict[str, float]:
        """All parameter values as a plain ``{name: float}`` dict (table order)."""
        return {spec.name: float(getattr(self, spec.name)) for spec in PARAMETER_SPECS}

    def updated(self, **changes: float) -> "TruckParameters":
        """A copy with some values changed (the original is left alone)."""
        return TruckParameters(**{**self.values(), **changes})

    @classmethod
    def preset(cls, name: str) -> "TruckParameters":
        """Parameters of a named preset in :data:`PRESETS`."""
        if name not in PRESETS:
            raise ValueError(f"unknown preset {name!r}; known: {list(PRESETS)}")
        return cls(**PRESETS[name]["values"])

    # -- cross-parameter checks ---------------------------------------------
    def check(self, variant: str | None = None) -> None:
        """Raise ``ValueError`` for combinations the models cannot represent."""
        check_values(self.values(), variant)

    # -- the paper's derived distances (read-only, for teaching) -------------
    @property
    def s_p(self) -> float:
        """Bogie pivot position s_p = (s_2 + s_3)/2, m behind the front axle."""
        return 0.5 * (self.s_2 + self.s_3)

    @property
    def l_Ls(self) -> float:
        """Beam half-length l_Ls = (s_3 − s_2)/2, m."""
        return 0.5 * (self.s_3 - self.s_2)

    @property
    def l1(self) -> float:
        """Chassis CG to front axle, m (paper l1)."""
        return self.s_ch

    @property
    def l2(self) -> float:
        """Chassis CG to axle 2, m (paper l2)."""
        return self.s_2 - self.s_ch

    @property
    def l3(self) -> float:
        """Chassis CG to axle 3, m (paper l3)."""
        return self.s_3 - self.s_ch

    @property
    def l4(self) -> float:
        """Cabin CG to the front cabin mount, m (paper l4)."""
        return self.s_c - self.s_cm1

    @property
    def l5(self) -> float:
        """Cabin CG to the rear cabin mount, m (paper l5)."""
        return self.s_cm2 - self.s_c

    @property
    def y1(self) -> float:
        """Chassis CG to the front cabin mount, m (paper y1)."""
        return self.s_ch - self.s_cm1

    @property
    def y2(self) -> float:
        """Chassis CG to the rear cabin mount, m (paper y2; positive when the mount is ahead of the CG)."""
        return self.s_ch - self.s_cm2

    @property
    def r(self) -> float:
        """Cabin CG to the seat, m (paper r; positive when the seat is behind the cabin CG)."""
        return self.s_seat - self.s_c

    def derived_distances(self) -> dict[str, float]:
        """The paper's distances l1..l5, y1, y2, r, l_Ls and the pivot s_p."""
        return {k: getattr(self, k) for k in ("l1", "l2", "l3", "l4", "l5", "y1", "y2", "r", "l_Ls", "s_p")}


for _spec in PARAMETER_SPECS:
    TruckParameters.param.add_parameter(_spec.name, _SpecNumber(_spec))
del _spec


class ReadOnlyTruckParameters(TruckParameters):
    """TruckParameters whose values are set once, by the constructor, and cannot change after.

    One instance can be shared safely (a server's sessions showing the same design
    share one): setting a value raises ``TypeError``, and
    :meth:`TruckParameters.updated` gives a changed copy.  The values are constant
    at class level: marking an instance's parameters constant would copy all of
    them into the instance (~2 ms, three times a cold construction).

    Parameters
    ----------
    **params : float
        As for :class:`TruckParameters`: any parameter of :data:`PARAMETER_SPECS` by name.
    """


for _spec in PARAMETER_SPECS:
    ReadOnlyTruckParameters.param.add_parameter(_spec.name, _SpecNumber(_spec, constant=True))
del _spec


_DEFAULTS = {spec.name: spec.default for spec in PARAMETER_SPECS}

#: Named parameter sets.  All are estimates: the paper publishes no values.
PRESETS: dict[str, dict[str, Any]] = {
    "T810 loaded (estimate)": {
        "values": dict(_DEFAULTS),
        "source": (
            "Estimate for one side of a loaded Tatra T810 6x6 (about 15.5 t gross): wheelbase 3,540 + 1,200 mm, "
            "portal rigid axles, front coil springs, rear tandem on 16-leaf springs, Renault D-range cab. "
            "Masses split from the gross weight; stiffnesses chosen for 1.3-8.4 Hz 8-DOF modes. Tire damping "
            "c_t = 2.5 kN·s/m, 2ζ·sqrt(k_t·m_w) with ζ = 0.05, a commonly assumed tire damping ratio (heavy off-road tyre "
            "damping is measured in Lehtonen et al., FISITA 2006, F2006V127; their figures were not at hand); the paper "
            "itself uses none. Nonlinear "
            "elements: leaf friction after Fancher et al. 1980 (SAE 800905), F_f about 9 % of the static rear load. "
            "Not measured data."
        ),
    },
    "Paper: undamped tires and pivot (linear, estimate)": {
        "values": {**_DEFAULTS, "c_t1": 0.0, "c_t2": 0.0, "c_t3": 0.0, "c_piv": 0.0},
        "source": (
            "The source paper's linear case: no tire damping and no pivot damping. The walking beam's walk mode is then "
            "practically undamped (ζ ≈ 0.1 %) and rings for the whole run, as the paper saw. Use simulate_nonlinear "
            "(leaf and pivot friction) or the T810 loaded set for a physical answer."
        ),
    },
    "T810 loaded, pivot friction (estimate)": {
        "values": {**_DEFAULTS, "c_piv": 4e3},
        "source": (
            "As T810 loaded, with 4 kN·m·s/rad of rotational damping at the bogie pivot (bushing and leaf friction, "
            "linearized). Without it the walking beam's walk mode (wheels 2 and 3 in anti-phase, about 7 Hz) is damped "
            "by the tires alone (ζ ≈ 5 %; 0.07 % without tire damping), since the leaf-spring dampers hardly work in "
            "that mode; with it ζ ≈ 14 %. Not measured data."
        ),
    },
    "T810 empty (estimate)": {
        "values": {
            **_DEFAULTS,
            # ~7 t empty: 3.5 t per side minus unsprung, cabin and seat
            "m_ch": 1300.0,
            "I_ch": 4500.0,
            "s_ch": 1.9,
            "k_s2": 250e3,
            "k_s3": 250e3,
            "k_Ls": 250e3,
        },
        "source": (
            "Estimate for one side of an empty T810 (about 7 t): chassis mass and inertia scaled down, "
            "centre of gravity moved towards the engine, softer rear rates for the lightly loaded leaves. Not measured data."
        ),
    },
}
