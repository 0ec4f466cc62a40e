"""The static side view of one variant: vertices, their kinematic rows and the shapes.

The drawing is generated from a variant's element list, never hand-coded per
variant: every translational mass on a DOF becomes a body shape, every
spring-damper a zig-zag spring and/or a damper symbol between its two points,
every tire a short spring from the wheel centre to the road, and beam ends
(if the variant has ``th_b``) a walking beam.  A new variant draws itself.

Kinematics.  Every drawn vertex has a base position (x0, y0) in plot metres
and a row J over the *frame vector*

    f = [q (the variant's DOFs), u1, u2, u3, road samples r_0 .. r_{m-1}],

built with the same ``row(values, index)`` kinematics as the assembler, so its
displayed height is ``y0 + magnification · (J · f)``.  Horizontal positions are
fixed (small angles).  The plot's x is −s (the front axle at 0, the truck
drives to the right).

Pure: numpy, the model and the colour table (``..palette``); nothing here makes a panel or
bokeh object, and the tests call it without a server.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from model import (
    BODIES, VARIANTS, BeamEnd, BodyPoint, BumpStop, Dof, Ground, Mass, SpringDamper, Tire, Variant, axle_positions,
    position,
)

from ..palette import PART_COLORS

__all__ = [
    "Part",
    "Drawing",
    "drawing",
    "GROUPS",
    "GROUND_DEPTH",
    "TOP",
    "ROLES",
    "STATE_COLORS",
]

# -- layout (plot metres) ------------------------------------------------------
ROAD_Y = 0.0
WHEEL_Y = 0.55
WHEEL_R = 0.55
HUB_R = 0.09
BEAM_Y = 0.95
CHASSIS_SPAN = (1.25, 1.55)
CABIN_SPAN = (1.9, 3.3)
SEAT_SPAN = (2.3, 2.5)
PIVOT_BODY_SPAN = (0.95, 1.08)
GROUND_DEPTH = -0.35
TOP = 3.6
SPRING_WIDTH = 0.08
DAMPER_WIDTH = 0.06
SIDE_OFFSET = 0.11  # spring and damper of one element side by side, ± this (m)
STOP_OFFSET = 0.3  # bump-stop block beside the suspension, this far from the axle, away from the beam (m)
STOP_WIDTH = 0.1
STOP_DEPTH = 0.1  # hangs this far below the chassis floor
#: Fewest road samples: two ends plus one under each of the three axles.
MIN_ROAD_SAMPLES = 5

#: Glyph groups in drawing order: (group, glyph kind, bokeh style as plain keywords).
GROUPS: tuple[tuple[str, str, dict], ...] = (
    ("ground", "patches", dict(fill_color=PART_COLORS["ground"], line_color=None)),
    ("road", "multi_line", dict(line_color=PART_COLORS["road"], line_width=2.5)),
    ("wheels", "circle", dict(fill_color=PART_COLORS["wheel"], fill_alpha="alpha", line_color="line", line_width=3)),
    ("bodies", "patches", dict(fill_color="color", fill_alpha=0.85, line_color="#333333", line_width=1.2)),
    ("beam", "multi_line", dict(line_color=PART_COLORS["beam"], line_width=7, line_cap="round")),
    ("pivots", "patches", dict(fill_color="color", line_color="#222222", line_width=1)),
    ("tires", "multi_line", dict(line_color="color", line_alpha="alpha", line_width=1.5)),
    ("springs", "multi_line", dict(line_color=PART_COLORS["spring"], line_width=2)),
    ("dampers", "multi_line", dict(line_color="color", line_alpha="alpha", line_width=2)),
    ("stops", "patches", dict(fill_color="color", line_color="#333333", line_width=1)),
)
#: Parts whose look follows the per-frame flags (Part.role): code in the glyph data's ``ro``.
#: wheel: outline in ``flight`` colour while its tire is off the road (``pull`` where a linear tire pulls);
#: tire: hidden in flight (``pull`` colour where it pulls); stop: ``compression`` / ``rebound`` while engaged.
ROLES = {"": 0, "wheel": 1, "tire": 2, "stop": 3}
STATE_COLORS = {
    "flight": "#ff6a00",  # orange: a wheel off the road
    "pull": "#c51b7d",  # magenta: a linear tire pulling on the road
    "compression": "#d7191c",  # red: compression stop engaged
    "rebound": "#7b3294",  # purple: rebound stop engaged
    "stop": "#7a7a7a",  # grey: a stop not engaged
}

#: What a translational mass on a DOF is drawn as: (part name, colour, vertical span).
#: Rigid bodies of model.elements.BODIES are drawn as pitching boxes (see _RIGID).
_POINT_BODIES = {
    "z_s": ("seat", PART_COLORS["seat"], SEAT_SPAN),
    "z_b": ("pivot body", PART_COLORS["pivot"], PIVOT_BODY_SPAN),
}
#: Rigid bodies: (part name, colour, vertical span, longitudinal extent from the parameters).
_RIGID: dict[str, tuple[str, str, tuple[float, float], Callable[[Mapping[str, float]], tuple[float, float]]]] = {
    "ch": ("chassis", PART_COLORS["chassis"], CHASSIS_SPAN, lambda v: (-1.3, v["s_3"] + 1.3)),
    "c": ("cabin", PART_COLORS["cabin"], CABIN_SPAN, lambda v: (v["s_cm1"] - 0.4, v["s_cm2"] + 0.4)),
}
#: Longitudinal position parameter of DOFs that are points (wheels, seat, pivot body).
_DOF_POSITION = {"z_w1": "s_1", "z_w2": "s_2", "z_w3": "s_3", "z_s": "s_seat", "z_b": "s_p", "z_ch": "s_ch", "z_c": "s_c"}
_ROAD_COLUMNS = ("u1", "u2", "u3")
_DEFAULT_SPAN = (1.0, 1.1)  # any other body: a thin box at this height


def _is_angle(name: str) -> bool:
    return name.startswith("th_") or any(name == th for _, th, _ in BODIES.values())


def _body_of_dof(name: str) -> str | None:
    for body, (z, _, _) in BODIES.items():
        if z == name:
            return body
    return None


# -- the drawing -----------------------------------------------------------------
@dataclass(frozen=True)
class Part:
    """One drawn shape: a polygon, a polyline or a circle (then one vertex: its centre)."""

    group: str
    name: str
    index: np.ndarray  # vertex indices into Drawing.x / y0 / J
    color: str = ""
    radius: float = 0.0
    alpha: float = 1.0
    role: str = ""  # a key of ROLES: how the per-frame flags restyle it
    axle: int = 0  # 1..3 for a role, the axle whose flags it follows


@dataclass(frozen=True)
class Drawing:
    """The static side view of one variant: vertices, their kinematic rows and the shapes.

    ``J`` has one row per vertex over :attr:`columns` (the frame vector):
    the variant's DOFs, then u1..u3, then the road samples at :attr:`road_s`
    (empty when the road is drawn as straight segments through u1..u3).
    """

    variant: str
    dofs: tuple[str, ...]
    columns: tuple[str, ...]
    x: np.ndarray
    y0: np.ndarray
    J: np.ndarray
    parts: tuple[Part, ...]
    road_s: np.ndarray
    extent: tuple[float, float, float, float]  # x_min, x_max, y_min, y_max
    #: Per road sample: the axle (0, 1, 2) it lies under, or -1.
    road_axle: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))

    @property
    def n_cols(self) -> int:
        """Length of the frame vector."""
        return len(self.columns)

    @property
    def n_dof(self) -> int:
        """Number of the variant's DOFs (the first columns)."""
        return len(self.dofs)

    def names(self, group: str | None = None) -> list[str]:
        """Names of the parts, of one group or all."""
        return [p.name for p in self.parts if group is None or p.group == group]

    def part(self, name: str) -> Part:
        """The part called ``name`` (KeyError listing the parts if there is none)."""
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"no part {name!r}; parts: {', '.join(self.names())}")

    def has(self, name: str) -> bool:
        """Whether a part called ``name`` is drawn."""
        return any(p.name == name for p in self.parts)

    def frame_vector(self, **entries: float) -> np.ndarray:
        """A frame vector with the named columns set (e.g. ``z_ch=0.1``), all others 0."""
        f = np.zeros(self.n_cols)
        for name, value in entries.items():
            f[self.columns.index(name)] = value
        return f

    def heights(self, frame: np.ndarray | None = None, magnification: float = 1.0) -> np.ndarray:
        """Displayed height of every vertex: y0 + magnification · J · frame."""
        if frame is None:
            return self.y0.copy()
        return self.y0 + magnification * (self.J @ np.asarray(frame, dtype=float))

    def points(self, name: str, frame: np.ndarray | None = None, magnification: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of one part's vertices, at rest or for a frame vector."""
        idx = self.part(name).index
        return self.x[idx].copy(), self.heights(frame, magnification)[idx]


#: One vertex to add: (s, base height y, row over the frame vector, horizontal offset dx).
Vertex = tuple[float, float, np.ndarray, float]


class _Builder:
    """Collects vertices, their rows and the parts while :func:`drawing` walks the elements."""

    def __init__(self, variant: Variant, values: Mapping[str, float], road_samples: int):
        self.variant = variant
        self.values = values
        self.dofs = tuple(variant.dofs)
        self.index = {name: i for i, name in enumerate(self.dofs)}
        self.n = len(self.dofs)
        self.road_samples = int(road_samples)
        self.columns = self.dofs + _ROAD_COLUMNS + tuple(f"road{j}" for j in range(self.road_samples))
        self.xs: list[float] = []
        self.ys: list[float] = []
        self.rows: list[np.ndarray] = []
        self.parts: list[Part] = []

    # rows over the frame vector
    def zero(self) -> np.ndarray:
        return np.zeros(len(self.columns))

    def unit(self, column: int) -> np.ndarray:
        out = self.zero()
        out[column] = 1.0
        return out

    def point_row(self, point) -> np.ndarray:
        """The row of a kinematic point: the assembler's row, padded with zero road columns."""
        out = self.zero()
        out[: self.n] = point.row(self.values, self.index)
        return out

    def body_row(self, body: str, s: float) -> np.ndarray:
        """The row of the point at ``s`` on a pitching rigid body (small angles)."""
        z, th, cg = BODIES[body]
        row = self.zero()
        row[self.index[z]] = 1.0
        row[self.index[th]] = float(self.values[cg]) - s
        return row

    def add(self, group: str, name: str, vertices: list[Vertex], **style) -> None:
        """Add one part made of ``vertices``."""
        first = len(self.xs)
        for s, y, row, dx in vertices:
            self.xs.append(-s + dx)
            self.ys.append(y)
            self.rows.append(row)
        self.parts.append(Part(group, name, np.arange(first, len(self.xs), dtype=np.int32), **style))

    # positions and vertical spans of kinematic points
    def s_of(self, point) -> float | None:
        if isinstance(point, BodyPoint):
            return position(point.at, self.values)
        if isinstance(point, BeamEnd):
            s_p = position("s_p", self.values)
            return s_p - point.sign * 0.5 * (self.values["s_3"] - self.values["s_2"])
        if isinstance(point, Dof) and point.name in _DOF_POSITION:
            return position(_DOF_POSITION[point.name], self.values)
        return None

    def span_of(self, point) -> tuple[float, float] | None:
        if isinstance(point, BodyPoint):
            return _RIGID[point.body][2] if point.body in _RIGID else _DEFAULT_SPAN
        if isinstance(point, BeamEnd):
            return (BEAM_Y, BEAM_Y)
        if isinstance(point, Dof) and not _is_angle(point.name):
            if point.name.startswith("z_w"):
                return (WHEEL_Y, WHEEL_Y)
            body = _body_of_dof(point.name)
            if body is not None:
                return _RIGID[body][2] if body in _RIGID else _DEFAULT_SPAN
            return _POINT_BODIES.get(point.name, (None, None, _DEFAULT_SPAN))[2]
        return None  # Ground, angles


def _attach(span_a, span_b) -> tuple[float, float]:
    """Attachment heights of a spring between two bodies: facing edges, or both floors if nested."""
    (alo, ahi), (blo, bhi) = span_a, span_b
    if alo >= bhi:  # a above b
        return alo, bhi
    if blo >= ahi:  # b above a
        return ahi, blo
    return alo, blo  # overlapping (the seat inside the cabin): both from their floors


def _lerp(a: np.ndarray, b: np.ndarray, f: float) -> np.ndarray:
    return (1.0 - f) * a + f * b


def _zigzag(s, y_lo, row_lo, y_hi, row_hi, dx, turns=6, width=SPRING_WIDTH) -> list[Vertex]:
    """Vertices of a zig-zag spring from (y_lo, row_lo) to (y_hi, row_hi); it stretches uniformly."""
    fractions = [0.0, 0.2] + list(np.linspace(0.2, 0.8, 2 * turns + 1)[1:-1]) + [0.8, 1.0]
    out = []
    for i, f in enumerate(fractions):
        offset = 0.0 if i in (0, 1, len(fractions) - 2, len(fractions) - 1) else (width if i % 2 else -width)
        out.append((s, y_lo + f * (y_hi - y_lo), _lerp(row_lo, row_hi, f), dx + offset))
    return out


def _damper(s, y_lo, row_lo, y_hi, row_hi, dx, width=DAMPER_WIDTH) -> list[list[Vertex]]:
    """Four polylines: cylinder and stub (move with the lower point), rod and piston (with the upper)."""
    L = y_hi - y_lo
    bottom, top, piston = y_lo + 0.15 * L, y_lo + 0.65 * L, y_lo + 0.45 * L
    return [
        [(s, top, row_lo, dx - width), (s, bottom, row_lo, dx - width), (s, bottom, row_lo, dx + width), (s, top, row_lo, dx + width)],
        [(s, y_lo, row_lo, dx), (s, bottom, row_lo, dx)],
        [(s, y_hi, row_hi, dx), (s, piston, row_hi, dx)],
        [(s, piston, row_hi, dx - 0.75 * width), (s, piston, row_hi, dx + 0.75 * width)],
    ]


def _has(values: Mapping[str, float], name: str | None) -> bool:
    return name is not None and float(values.get(name, 0.0)) > 0.0


def _spring_damper(b: _Builder, name: str, k: str | None, c: str | None, s: float, lo, hi, spring_group: str, **style) -> None:
    """A spring (if k > 0) and a damper (if c > 0) side by side between lo = (y, row) and hi."""
    (y_lo, row_lo), (y_hi, row_hi) = sorted((lo, hi), key=lambda p: p[0])
    spring, damper = _has(b.values, k), _has(b.values, c)
    both = spring and damper
    if spring:
        b.add(spring_group, f"{name}: {k}", _zigzag(s, y_lo, row_lo, y_hi, row_hi, -SIDE_OFFSET if both else 0.0),
              color=PART_COLORS["spring"], **style)
    if damper:
        for suffix, line in zip(("", " (stub)", " (rod)", " (piston)"), _damper(s, y_lo, row_lo, y_hi, row_hi, SIDE_OFFSET if both else 0.0)):
            b.add("dampers", f"{name}: {c}{suffix}", line, color=PART_COLORS["damper"], **style)


# -- the parts, one function per kind of element ----------------------------------------
def _road_s(values: Mapping[str, float], s_lo: float, s_hi: float, samples: int) -> np.ndarray:
    """Road sample positions: evenly spaced over [s_lo, s_hi], plus one under each axle.

    The axle samples make the drawn road pass exactly through every tire's
    contact point (a sample between two axles would cut the corner of a bump).
    """
    even = np.linspace(s_lo, s_hi, samples - 3)
    return np.sort(np.concatenate([even, axle_positions(values)]))


def _add_road(b: _Builder, s_lo: float, s_hi: float) -> np.ndarray:
    """The road and the ground under it; returns the road sample positions (empty: straight segments)."""
    n = b.n
    if b.road_samples > 0:
        road_s = _road_s(b.values, s_lo, s_hi, b.road_samples)
        road = [(s, ROAD_Y, b.unit(n + 3 + j), 0.0) for j, s in enumerate(road_s)]
    else:
        road_s = np.zeros(0)
        axles = sorted((s, n + i) for i, s in enumerate(axle_positions(b.values)))
        road = [(s_lo, ROAD_Y, b.unit(axles[0][1]), 0.0)]
        road += [(s, ROAD_Y, b.unit(col), 0.0) for s, col in axles]
        road += [(s_hi, ROAD_Y, b.unit(axles[-1][1]), 0.0)]
    ground = road + [(road[-1][0], GROUND_DEPTH, b.zero(), 0.0), (road[0][0], GROUND_DEPTH, b.zero(), 0.0)]
    b.add("ground", "ground", ground)
    b.add("road", "road", road)
    return road_s


def _add_bodies(b: _Builder) -> None:
    """Every translational mass on a DOF: wheels, pitching rigid bodies and point bodies."""
    for element in b.variant.elements:
        if not (isinstance(element, Mass) and element.translational and isinstance(element.at, Dof)):
            continue
        dof = element.at.name
        body = _body_of_dof(dof)
        if dof.startswith("z_w"):
            s = b.s_of(element.at)
            if s is None:
                continue
            row = b.point_row(element.at)
            b.add("wheels", f"wheel {dof[3:]}", [(s, WHEEL_Y, row, 0.0)], radius=WHEEL_R, alpha=0.22, color=PART_COLORS["wheel"],
                  role="wheel", axle=int(dof[3:]))
            b.add("wheels", f"hub {dof[3:]}", [(s, WHEEL_Y, row, 0.0)], radius=HUB_R, alpha=1.0, color=PART_COLORS["wheel"])
        elif body is not None:
            name, color, (lo, hi), extent = _RIGID.get(body, (body, PART_COLORS["body"], _DEFAULT_SPAN, lambda v: (-0.3, 0.3)))
            a, z = extent(b.values)
            verts = [(a, lo, b.body_row(body, a), 0.0), (z, lo, b.body_row(body, z), 0.0),
                     (z, hi, b.body_row(body, z), 0.0), (a, hi, b.body_row(body, a), 0.0)]
            b.add("bodies", name, verts, color=color)
        else:
            name, color, (lo, hi) = _POINT_BODIES.get(dof, (dof, PART_COLORS["body"], _DEFAULT_SPAN))
            s = b.s_of(element.at)
            s = b.values["s_ch"] if s is None else s
            half = 0.25 if dof == "z_s" else 0.2
            row = b.point_row(element.at)
            verts = [(s - half, lo, row, 0.0), (s + half, lo, row, 0.0), (s + half, hi, row, 0.0), (s - half, hi, row, 0.0)]
            b.add("bodies", name, verts, color=color)


def _add_beam(b: _Builder) -> None:
    """The walking beam between the beam ends of the spring-dampers, and its pivot."""
    ends = {}
    for element in b.variant.elements:
        if isinstance(element, SpringDamper):
            for point in (element.a, element.b):
                if isinstance(point, BeamEnd):
                    ends[point.sign] = point
    if "th_b" not in b.index or not {+1, -1} <= set(ends):
        return
    front, rear = ends[+1], ends[-1]
    b.add("beam", "beam", [(b.s_of(front), BEAM_Y, b.point_row(front), 0.0), (b.s_of(rear), BEAM_Y, b.point_row(rear), 0.0)])
    pivot = front.pivot
    s_p = position("s_p", b.values)
    prow = b.point_row(pivot)
    if isinstance(pivot, BodyPoint):  # bracket hanging from the body
        lo = _RIGID[pivot.body][2][0] if pivot.body in _RIGID else _DEFAULT_SPAN[0]
        color = _RIGID[pivot.body][1] if pivot.body in _RIGID else PART_COLORS["body"]
        b.add("pivots", "pivot bracket", [(s_p - 0.18, lo, b.body_row(pivot.body, s_p - 0.18), 0.0),
                                          (s_p + 0.18, lo, b.body_row(pivot.body, s_p + 0.18), 0.0),
                                          (s_p, BEAM_Y, prow, 0.0)], color=color)
    elif isinstance(pivot, Ground):  # the paper's pivot, held fixed
        b.add("pivots", "fixed pivot", [(s_p, BEAM_Y, prow, 0.0), (s_p - 0.15, BEAM_Y - 0.2, prow, 0.0),
                                        (s_p + 0.15, BEAM_Y - 0.2, prow, 0.0)], color=PART_COLORS["fixed"])
    d = 0.07
    b.add("pivots", "beam pivot", [(s_p, BEAM_Y + d, prow, 0.0), (s_p - d, BEAM_Y, prow, 0.0),
                                   (s_p, BEAM_Y - d, prow, 0.0), (s_p + d, BEAM_Y, prow, 0.0)], color=PART_COLORS["pivot"])


def _add_suspension(b: _Builder) -> None:
    """Spring-dampers between two translational points (rotational ones have nothing to draw)."""
    for element in b.variant.elements:
        if not isinstance(element, SpringDamper):
            continue
        span_a, span_b = b.span_of(element.a), b.span_of(element.b)
        if span_a is None or span_b is None:
            continue
        s_a, s_b = b.s_of(element.a), b.s_of(element.b)
        # drawn where the non-DOF end sits (a body point or beam end), else at either end
        preferred = [s for p, s in ((element.a, s_a), (element.b, s_b)) if not isinstance(p, Dof) and s is not None]
        s = preferred[0] if preferred else (s_a if s_a is not None else s_b)
        if s is None:
            continue
        y_a, y_b = _attach(span_a, span_b)
        name = element.label or (element.k or element.c or "spring")
        _spring_damper(b, name, element.k, element.c, s, (y_a, b.point_row(element.a)), (y_b, b.point_row(element.b)), "springs")


def _add_tires(b: _Builder) -> None:
    """Tires: wheel centre to the road contact, which moves with u_i."""
    for element in b.variant.elements:
        if not isinstance(element, Tire):
            continue
        s = b.s_of(element.wheel)
        s = position(f"s_{element.road + 1}", b.values) if s is None else s
        contact = (ROAD_Y, b.unit(b.n + element.road))
        _spring_damper(b, f"tire {element.road + 1}", element.k, element.c, s, contact, (WHEEL_Y, b.point_row(element.wheel)), "tires",
                       role="tire", axle=element.road + 1)


def _add_stops(b: _Builder) -> None:
    """A bump-stop block on the chassis above each axle (the BumpStop elements), lit by the flags.

    Drawn beside the suspension, on the side away from the walking beam.  Its
    drawn gap to the wheel is not gap_c (the drawing magnifies the travel): the
    colour, from the simulated stop force, says when it is engaged.
    """
    for element in b.variant.elements:
        if not isinstance(element, BumpStop):
            continue
        s = b.s_of(element.chassis)
        span = b.span_of(element.chassis)
        if s is None or span is None:
            continue
        dx = -STOP_OFFSET if element.axle == 3 else STOP_OFFSET  # the rear one behind the axle, clear of the beam
        row = b.point_row(element.chassis)
        top, bottom, h = span[0], span[0] - STOP_DEPTH, 0.5 * STOP_WIDTH
        verts = [(s, top, row, dx - h), (s, top, row, dx + h), (s, bottom, row, dx + 0.6 * h), (s, bottom, row, dx - 0.6 * h)]
        b.add("stops", f"bump stop {element.axle}", verts, color=STATE_COLORS["stop"], role="stop", axle=element.axle)


def drawing(values, variant, road_samples: int = 0) -> Drawing:
    """The static side view of ``variant`` for the parameter ``values``.

    Parameters
    ----------
    values : mapping or TruckParameters
        Parameter values by name (SI); geometry s_2, s_3, s_ch, s_c, s_cm1, s_cm2, s_seat.
    variant : str or model.variants.Variant
        The variant whose elements are drawn.
    road_samples : int
        0: the road is straight segments through u1..u3 under the axles.
        m >= 5: m road samples, each its own frame column (``road0`` ...):
        m − 3 evenly spaced over the drawn s range plus one under each axle,
        in increasing s (:attr:`Drawing.road_s`), for a road profile moving
        under the truck.

    Returns
    -------
    Drawing
    """
    if hasattr(values, "values") and callable(values.values) and not isinstance(values, Mapping):
        values = values.values()  # a TruckParameters
    values = {k: float(v) for k, v in dict(values).items()}
    road_samples = int(road_samples)
    if 0 < road_samples < MIN_ROAD_SAMPLES:
        raise ValueError(f"road_samples must be 0 or at least {MIN_ROAD_SAMPLES}; got {road_samples}")
    spec = VARIANTS[variant] if isinstance(variant, str) else variant
    b = _Builder(spec, values, road_samples)
    s_lo = min(-1.3, values["s_cm1"] - 0.4) - 0.7
    s_hi = values["s_3"] + 2.0

    road_s = _add_road(b, s_lo, s_hi)  # drawn first: everything else is in front of it
    _add_bodies(b)
    _add_beam(b)
    _add_suspension(b)
    _add_tires(b)
    _add_stops(b)

    J = np.array(b.rows) if b.rows else np.zeros((0, len(b.columns)))
    return Drawing(
        variant=spec.name,
        dofs=b.dofs,
        columns=b.columns,
        x=np.array(b.xs),
        y0=np.array(b.ys),
        J=J,
        parts=tuple(b.parts),
        road_s=road_s,
        extent=(-s_hi, -s_lo, GROUND_DEPTH, TOP),
        road_axle=np.array([next((i for i, a in enumerate(axle_positions(values)) if a == s_j), -1) for s_j in road_s], np.int32),
    )
