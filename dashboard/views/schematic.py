"""Animated side view of the half truck, drawn to scale from the geometry.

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

Animation runs in the browser: the frames (one f per frame, float32) are
pushed once per result change; a ``pn.widgets.Player`` and the magnification
slider trigger one JS callback that recomputes every glyph's y from them.

The pure functions :func:`drawing`, :func:`result_drawing`,
:func:`schematic_frames`, :func:`time_frames`, :func:`mode_frames` and
:func:`glyph_data` need no panel and no browser (the tests use them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, DataRange1d, Label
from bokeh.plotting import figure

from model.elements import BODIES, BeamEnd, BodyPoint, Dof, Ground, Mass, SpringDamper, Tire, position
from model.road import axle_positions
from model.variants import VARIANTS, Variant

__all__ = [
    "SchematicView",
    "Drawing",
    "Part",
    "Frames",
    "drawing",
    "result_drawing",
    "road_profile",
    "schematic_frames",
    "frame_times",
    "time_frames",
    "mode_frames",
    "glyph_data",
    "GROUPS",
    "FPS",
    "MAX_FRAMES",
    "N_ROAD_SAMPLES",
    "MODE_PHASES",
    "MODE_AMPLITUDE",
    "PLAYER_INTERVAL_MS",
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

# -- animation -----------------------------------------------------------------
FPS = 30  # frames per simulated second
MAX_FRAMES = 900  # longer runs are strided
PLAYER_INTERVAL_MS = 33  # ≥ 30 frames/s on screen
N_ROAD_SAMPLES = 32  # road points per frame over the drawn s range (~0.27 m apart; keeps an update < 300 KB)
MODE_PHASES = 48  # frames per mode cycle
MODE_AMPLITUDE = 0.15  # m: largest drawn displacement of a mode at magnification 1

COLORS = {
    "seat": "#f28e2b",  # orange
    "cabin": "#4e9a3a",  # green
    "chassis": "#e8a800",  # yellow / amber
    "wheel": "#000000",
    "spring": "#1f5fbf",  # blue
    "damper": "#d62728",  # red
    "beam": "#00d000",  # bright green
    "road": "#404040",
    "ground": "#dcd6c8",
    "pivot": "#1b5e20",
    "fixed": "#8a8a8a",
    "body": "#9e9e9e",
}

#: Glyph groups in drawing order: (group, glyph kind, bokeh style).
GROUPS: tuple[tuple[str, str, dict], ...] = (
    ("ground", "patches", dict(fill_color=COLORS["ground"], line_color=None)),
    ("road", "multi_line", dict(line_color=COLORS["road"], line_width=2.5)),
    ("wheels", "circle", dict(fill_color=COLORS["wheel"], fill_alpha="alpha", line_color=COLORS["wheel"], line_width=3)),
    ("bodies", "patches", dict(fill_color="color", fill_alpha=0.85, line_color="#333333", line_width=1.2)),
    ("beam", "multi_line", dict(line_color=COLORS["beam"], line_width=7, line_cap="round")),
    ("pivots", "patches", dict(fill_color="color", line_color="#222222", line_width=1)),
    ("tires", "multi_line", dict(line_color=COLORS["spring"], line_width=1.5)),
    ("springs", "multi_line", dict(line_color=COLORS["spring"], line_width=2)),
    ("dampers", "multi_line", dict(line_color=COLORS["damper"], line_width=2)),
)
_KIND = {name: kind for name, kind, _ in GROUPS}

#: What a translational mass on a DOF is drawn as: (part name, colour, vertical span).
#: Rigid bodies of model.elements.BODIES are drawn as pitching boxes (see _RIGID).
_POINT_BODIES = {
    "z_s": ("seat", COLORS["seat"], SEAT_SPAN),
    "z_b": ("pivot body", COLORS["pivot"], PIVOT_BODY_SPAN),
}
#: Rigid bodies: (part name, colour, vertical span, longitudinal extent from the parameters).
_RIGID = {
    "ch": ("chassis", COLORS["chassis"], CHASSIS_SPAN, lambda v: (-1.3, v["s_3"] + 1.3)),
    "c": ("cabin", COLORS["cabin"], CABIN_SPAN, lambda v: (v["s_cm1"] - 0.4, v["s_cm2"] + 0.4)),
}
#: Longitudinal position parameter of DOFs that are points (wheels, seat, pivot body).
_DOF_POSITION = {"z_w1": "s_1", "z_w2": "s_2", "z_w3": "s_3", "z_s": "s_seat", "z_b": "s_p", "z_ch": "s_ch", "z_c": "s_c"}
_ROAD_COLUMNS = ("u1", "u2", "u3")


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

    @property
    def n_cols(self) -> int:
        return len(self.columns)

    @property
    def n_dof(self) -> int:
        return len(self.dofs)

    def names(self, group: str | None = None) -> list[str]:
        return [p.name for p in self.parts if group is None or p.group == group]

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"no part {name!r}; parts: {', '.join(self.names())}")

    def has(self, name: str) -> bool:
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


class _Builder:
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
    def pad(self, row: np.ndarray) -> np.ndarray:
        out = np.zeros(len(self.columns))
        out[: self.n] = row
        return out

    def unit(self, column: int) -> np.ndarray:
        out = np.zeros(len(self.columns))
        out[column] = 1.0
        return out

    def zero(self) -> np.ndarray:
        return np.zeros(len(self.columns))

    def point_row(self, point) -> np.ndarray:
        return self.pad(point.row(self.values, self.index))

    def body_row(self, body: str, s: float) -> np.ndarray:
        z, th, cg = BODIES[body]
        row = self.zero()
        row[self.index[z]] = 1.0
        row[self.index[th]] = float(self.values[cg]) - s
        return row

    def vertex(self, s: float, y: float, row: np.ndarray, dx: float = 0.0) -> int:
        self.xs.append(-s + dx)
        self.ys.append(y)
        self.rows.append(row)
        return len(self.xs) - 1

    def add(self, group: str, name: str, vertices, **style) -> None:
        """vertices: iterable of (s, y, row, dx)."""
        idx = np.array([self.vertex(*v) for v in vertices], dtype=np.int32)
        self.parts.append(Part(group, name, idx, **style))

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
            return _RIGID[point.body][2] if point.body in _RIGID else (1.0, 1.1)
        if isinstance(point, BeamEnd):
            return (BEAM_Y, BEAM_Y)
        if isinstance(point, Dof) and not _is_angle(point.name):
            if point.name.startswith("z_w"):
                return (WHEEL_Y, WHEEL_Y)
            body = _body_of_dof(point.name)
            if body is not None:
                return _RIGID[body][2] if body in _RIGID else (1.0, 1.1)
            return _POINT_BODIES.get(point.name, (None, None, (1.0, 1.1)))[2]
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


def _zigzag(s, y_lo, row_lo, y_hi, row_hi, dx, turns=6, width=SPRING_WIDTH):
    """Vertices of a zig-zag spring from (y_lo, row_lo) to (y_hi, row_hi); it stretches uniformly."""
    fractions = [0.0, 0.2] + list(np.linspace(0.2, 0.8, 2 * turns + 1)[1:-1]) + [0.8, 1.0]
    out = []
    for i, f in enumerate(fractions):
        offset = 0.0 if i in (0, 1, len(fractions) - 2, len(fractions) - 1) else (width if i % 2 else -width)
        out.append((s, y_lo + f * (y_hi - y_lo), _lerp(row_lo, row_hi, f), dx + offset))
    return out


def _damper(s, y_lo, row_lo, y_hi, row_hi, dx, width=DAMPER_WIDTH):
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


def _spring_damper(b: _Builder, name: str, k: str | None, c: str | None, s: float, lo, hi, spring_group: str) -> None:
    """A spring (if k > 0) and a damper (if c > 0) side by side between lo = (y, row) and hi."""
    (y_lo, row_lo), (y_hi, row_hi) = sorted((lo, hi), key=lambda p: p[0])
    spring, damper = _has(b.values, k), _has(b.values, c)
    both = spring and damper
    if spring:
        b.add(spring_group, f"{name}: {k}", _zigzag(s, y_lo, row_lo, y_hi, row_hi, -SIDE_OFFSET if both else 0.0))
    if damper:
        for suffix, line in zip(("", " (stub)", " (rod)", " (piston)"), _damper(s, y_lo, row_lo, y_hi, row_hi, SIDE_OFFSET if both else 0.0)):
            b.add("dampers", f"{name}: {c}{suffix}", line)


def drawing(values, variant, road_samples: int = 0) -> Drawing:
    """The static side view of ``variant`` for the parameter ``values``.

    Parameters
    ----------
    values : mapping or TruckParameters
        Parameter values by name (SI); geometry s_2, s_3, s_ch, s_c, s_cm1, s_cm2, s_seat.
    variant : str or model.variants.Variant
    road_samples : int
        0: the road is straight segments through u1..u3 under the axles.
        m > 0: m road samples, evenly spaced over the drawn s range, each its
        own frame column (``road0`` ...), for a road profile moving under the truck.
    """
    if hasattr(values, "values") and callable(values.values) and not isinstance(values, Mapping):
        values = values.values()
    values = {k: float(v) for k, v in dict(values).items()}
    spec = VARIANTS[variant] if isinstance(variant, str) else variant
    b = _Builder(spec, values, road_samples)
    s_lo = min(-1.3, values["s_cm1"] - 0.4) - 0.7
    s_hi = values["s_3"] + 2.0

    # road and ground (drawn first)
    n = b.n
    if b.road_samples > 0:
        road_s = np.linspace(s_lo, s_hi, b.road_samples)
        road = [(s, ROAD_Y, b.unit(n + 3 + j), 0.0) for j, s in enumerate(road_s)]
    else:
        road_s = np.zeros(0)
        axles = sorted((position(f"s_{i + 1}", values), n + i) for i in range(3))
        road = [(s_lo, ROAD_Y, b.unit(axles[0][1]), 0.0)]
        road += [(s, ROAD_Y, b.unit(col), 0.0) for s, col in axles]
        road += [(s_hi, ROAD_Y, b.unit(axles[-1][1]), 0.0)]
    b.add("ground", "ground", road + [(road[-1][0], GROUND_DEPTH, b.zero(), 0.0), (road[0][0], GROUND_DEPTH, b.zero(), 0.0)])
    b.add("road", "road", road)

    # bodies: every translational mass on a DOF
    for element in spec.elements:
        if not (isinstance(element, Mass) and element.translational and isinstance(element.at, Dof)):
            continue
        dof = element.at.name
        body = _body_of_dof(dof)
        if dof.startswith("z_w"):
            s = b.s_of(element.at)
            if s is None:
                continue
            row = b.point_row(element.at)
            label = f"wheel {dof[3:]}"
            b.add("wheels", label, [(s, WHEEL_Y, row, 0.0)], radius=WHEEL_R, alpha=0.22, color=COLORS["wheel"])
            b.add("wheels", f"hub {dof[3:]}", [(s, WHEEL_Y, row, 0.0)], radius=HUB_R, alpha=1.0, color=COLORS["wheel"])
        elif body is not None:
            name, color, (lo, hi), extent = _RIGID.get(body, (body, COLORS["body"], (1.0, 1.1), lambda v: (-0.3, 0.3)))
            a, z = extent(values)
            verts = [(a, lo, b.body_row(body, a), 0.0), (z, lo, b.body_row(body, z), 0.0),
                     (z, hi, b.body_row(body, z), 0.0), (a, hi, b.body_row(body, a), 0.0)]
            b.add("bodies", name, verts, color=color)
        else:
            name, color, (lo, hi) = _POINT_BODIES.get(dof, (dof, COLORS["body"], (1.0, 1.1)))
            s = b.s_of(element.at)
            s = values["s_ch"] if s is None else s
            half = 0.25 if dof == "z_s" else 0.2
            row = b.point_row(element.at)
            verts = [(s - half, lo, row, 0.0), (s + half, lo, row, 0.0), (s + half, hi, row, 0.0), (s - half, hi, row, 0.0)]
            b.add("bodies", name, verts, color=color)

    # walking beam: the beam ends of the spring-dampers
    ends = {}
    for element in spec.elements:
        if isinstance(element, SpringDamper):
            for point in (element.a, element.b):
                if isinstance(point, BeamEnd):
                    ends[point.sign] = point
    if "th_b" in b.index and {+1, -1} <= set(ends):
        front, rear = ends[+1], ends[-1]
        b.add("beam", "beam", [(b.s_of(front), BEAM_Y, b.point_row(front), 0.0), (b.s_of(rear), BEAM_Y, b.point_row(rear), 0.0)])
        pivot = front.pivot
        s_p = position("s_p", values)
        prow = b.point_row(pivot)
        if isinstance(pivot, BodyPoint):  # bracket hanging from the body
            lo = _RIGID[pivot.body][2][0] if pivot.body in _RIGID else 1.0
            color = _RIGID[pivot.body][1] if pivot.body in _RIGID else COLORS["body"]
            b.add("pivots", "pivot bracket", [(s_p - 0.18, lo, b.body_row(pivot.body, s_p - 0.18), 0.0),
                                              (s_p + 0.18, lo, b.body_row(pivot.body, s_p + 0.18), 0.0),
                                              (s_p, BEAM_Y, prow, 0.0)], color=color)
        elif isinstance(pivot, Ground):  # the paper's pivot, held fixed
            b.add("pivots", "fixed pivot", [(s_p, BEAM_Y, prow, 0.0), (s_p - 0.15, BEAM_Y - 0.2, prow, 0.0),
                                            (s_p + 0.15, BEAM_Y - 0.2, prow, 0.0)], color=COLORS["fixed"])
        d = 0.07
        b.add("pivots", "beam pivot", [(s_p, BEAM_Y + d, prow, 0.0), (s_p - d, BEAM_Y, prow, 0.0),
                                       (s_p, BEAM_Y - d, prow, 0.0), (s_p + d, BEAM_Y, prow, 0.0)], color=COLORS["pivot"])

    # spring-dampers between two translational points
    for element in spec.elements:
        if not isinstance(element, SpringDamper):
            continue
        span_a, span_b = b.span_of(element.a), b.span_of(element.b)
        if span_a is None or span_b is None:
            continue  # rotational (beam pivot) or grounded: nothing to draw between two points
        s_a, s_b = b.s_of(element.a), b.s_of(element.b)
        preferred = [s for p, s in ((element.a, s_a), (element.b, s_b)) if not isinstance(p, Dof) and s is not None]
        s = preferred[0] if preferred else (s_a if s_a is not None else s_b)
        if s is None:
            continue
        y_a, y_b = _attach(span_a, span_b)
        name = element.label or (element.k or element.c or "spring")
        _spring_damper(b, name, element.k, element.c, s, (y_a, b.point_row(element.a)), (y_b, b.point_row(element.b)), "springs")

    # tires: wheel centre to road contact
    for element in spec.elements:
        if not isinstance(element, Tire):
            continue
        s = b.s_of(element.wheel)
        s = position(f"s_{element.road + 1}", values) if s is None else s
        contact = (ROAD_Y, b.unit(n + element.road))
        _spring_damper(b, f"tire {element.road + 1}", element.k, element.c, s, contact, (WHEEL_Y, b.point_row(element.wheel)), "tires")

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
    )


# -- the road under the truck ----------------------------------------------------
def road_profile(result) -> tuple[np.ndarray, np.ndarray] | None:
    """The result's road profile (s, z) if it is consistent with its axle inputs, else None.

    Convention (profile_inputs): axle 1 is at profile distance speed·t, axle i
    at speed·t − s_i.  A profile that does not reproduce ``result.u`` under the
    three axles is not drawn (the road then goes straight through u1..u3), so the
    drawn road never contradicts what the model was driven with.
    """
    profile = getattr(result, "road_profile", None)
    if profile is None:
        return None
    try:
        s, z = (np.asarray(a, dtype=float).ravel() for a in profile)
    except (TypeError, ValueError):
        return None
    if s.size < 2 or s.shape != z.shape or not (np.all(np.isfinite(s)) and np.all(np.isfinite(z))) or np.any(np.diff(s) <= 0):
        return None
    t, u = np.asarray(result.t, dtype=float), np.asarray(result.u, dtype=float)
    pick = np.unique(np.linspace(0, t.size - 1, min(t.size, 2000)).astype(int))
    positions = axle_positions(result.parameters)
    predicted = np.column_stack([np.interp(result.speed * t[pick] - p, s, z) for p in positions])
    scale = max(float(np.ptp(u)) if u.size else 0.0, float(np.ptp(z)))
    if not np.all(np.isfinite(u[pick])) or np.max(np.abs(predicted - u[pick])) > 1e-4 + 0.02 * scale:
        return None
    return s, z


def result_drawing(result, variant: str, road: bool = True) -> Drawing:
    """The drawing of ``variant`` for a result: with road samples when its profile is usable."""
    samples = N_ROAD_SAMPLES if road and road_profile(result) is not None else 0
    return drawing(result.parameters, variant, road_samples=samples)


# -- frames ------------------------------------------------------------------------
@dataclass(frozen=True)
class Frames:
    """Animation frames: one frame vector per row (float32, no NaN).

    ``times`` are the simulated times (s), or the phases (rad) of a mode cycle.
    """

    values: np.ndarray  # (n_frames, n_cols) float32
    times: np.ndarray  # (n_frames,)
    t0: float
    dt: float
    mode: bool
    title: str

    @property
    def n(self) -> int:
        return int(self.values.shape[0])

    @property
    def nbytes(self) -> int:
        return int(self.values.nbytes)


def _clean(values: np.ndarray) -> np.ndarray:
    return np.nan_to_num(np.asarray(values, dtype=float), nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)


def frame_times(t: np.ndarray, fps: float = FPS, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Frame times: ``fps`` frames per simulated second, strided to at most ``max_frames``."""
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0)
    span = float(t[-1] - t[0])
    n = int(math.floor(span * fps + 1e-9)) + 1
    if n <= max_frames:
        return t[0] + np.arange(n) / fps
    return np.linspace(t[0], t[-1], max_frames)


def time_frames(result, variant: str, draw: Drawing | None = None, fps: float = FPS, max_frames: int = MAX_FRAMES) -> Frames:
    """Frames of the time response of ``variant``: its DOFs, u1..u3 and the road samples, interpolated."""
    draw = result_drawing(result, variant) if draw is None else draw
    vr = result.variants[variant]
    sim = vr.simulation
    times = frame_times(sim.t, fps, max_frames)
    t = np.asarray(sim.t, dtype=float)
    q = sim.outputs(list(draw.dofs))
    values = np.zeros((times.size, draw.n_cols))
    for j in range(draw.n_dof):
        values[:, j] = np.interp(times, t, q[:, j])
    u = np.asarray(result.u, dtype=float)
    for i in range(3):
        values[:, draw.n_dof + i] = np.interp(times, np.asarray(result.t, dtype=float), u[:, i])
    if draw.road_s.size:
        profile = road_profile(result)
        if profile is not None:
            s, z = profile
            x1 = result.speed * times
            values[:, draw.n_dof + 3 :] = np.interp(x1[:, None] - draw.road_s[None, :], s, z)
    dt = float(times[1] - times[0]) if times.size > 1 else 1.0 / fps
    title = f"{variant}: {getattr(result, 'road_label', 'road')}, {result.speed:g} m/s"
    return Frames(_clean(values), times, float(times[0]) if times.size else 0.0, dt, False, title)


def mode_frames(result, variant: str, index: int, draw: Drawing | None = None, phases: int = MODE_PHASES,
                amplitude: float = MODE_AMPLITUDE) -> Frames:
    """One cycle of oscillatory mode ``index`` of ``variant``: q(φ) = Re(shape·e^{iφ}), road flat.

    Scaled so the largest displacement of any drawn vertex is ``amplitude`` (m) at magnification 1.
    """
    draw = result_drawing(result, variant, road=False) if draw is None else draw
    modes = result.variants[variant].modes
    shape = np.asarray(modes.shapes[:, index], dtype=complex)
    phi = 2 * np.pi * np.arange(phases) / phases
    q = np.real(shape[None, :] * np.exp(1j * phi)[:, None])  # (phases, n_dof)
    moved = q @ draw.J[:, : draw.n_dof].T
    peak = float(np.max(np.abs(moved))) if moved.size else 0.0
    scale = amplitude / peak if peak > 0 and math.isfinite(peak) else 0.0
    values = np.zeros((phases, draw.n_cols))
    values[:, : draw.n_dof] = scale * q
    f, zeta = float(modes.frequency_hz[index]), float(modes.damping_ratio[index])
    title = f"{variant}: mode {index + 1}, {modes.labels[index]} ({f:.2f} Hz, ζ = {zeta:.3f})"
    return Frames(_clean(values), phi, 0.0, 2 * np.pi / phases, True, title)


def _mode_index(result, mode) -> tuple[str, int] | None:
    """(variant, index) of a selected mode that exists in ``result``, else None."""
    if mode is None or result is None:
        return None
    try:
        name, index = mode
        index = int(index)
    except (TypeError, ValueError):
        return None
    if name not in result.variants:
        return None
    if not 0 <= index < np.asarray(result.variants[name].modes.shapes).shape[1]:
        return None
    return name, index


def schematic_frames(result, variant: str, mode: tuple[str, int] | None = None) -> tuple[Drawing, Frames]:
    """The drawing and frames the view shows: a mode cycle if ``mode`` is valid, else the time response."""
    selected = _mode_index(result, mode)
    if selected is not None:
        name, index = selected
        draw = result_drawing(result, name, road=False)
        return draw, mode_frames(result, name, index, draw)
    draw = result_drawing(result, variant)
    return draw, time_frames(result, variant, draw)


# -- glyph data --------------------------------------------------------------------
def _empty(kind: str) -> dict:
    if kind == "circle":
        return {"x": np.zeros(0, np.float32), "y": np.zeros(0, np.float32), "r": np.zeros(0, np.float32),
                "alpha": np.zeros(0, np.float32), "vi": np.zeros(0, np.int32), "name": []}
    return {"xs": [], "ys": [], "vi": [], "name": [], "color": []}


def glyph_data(draw: Drawing | None, frame: np.ndarray | None = None, magnification: float = 1.0) -> dict[str, dict]:
    """ColumnDataSource data per glyph group, with heights for one frame vector.

    Each source carries ``vi``: the vertex indices of its glyph coordinates,
    which the browser uses to place the recomputed heights.
    """
    out = {group: _empty(kind) for group, kind, _ in GROUPS}
    if draw is None:
        return out
    y = draw.heights(frame, magnification)
    y = np.where(np.isfinite(y), y, draw.y0).astype(np.float32)
    x = draw.x.astype(np.float32)
    for p in draw.parts:
        d = out[p.group]
        if _KIND[p.group] == "circle":
            i = int(p.index[0])
            d["x"] = np.append(d["x"], x[i]).astype(np.float32)
            d["y"] = np.append(d["y"], y[i]).astype(np.float32)
            d["r"] = np.append(d["r"], p.radius).astype(np.float32)
            d["alpha"] = np.append(d["alpha"], p.alpha).astype(np.float32)
            d["vi"] = np.append(d["vi"], i).astype(np.int32)
            d["name"].append(p.name)
        else:
            d["xs"].append(x[p.index])
            d["ys"].append(y[p.index])
            d["vi"].append(p.index.astype(np.int32))
            d["name"].append(p.name)
            d["color"].append(p.color or COLORS["body"])
    return out


def _sparse(J: np.ndarray) -> dict:
    v, c = np.nonzero(J)
    return {"v": v.astype(np.int32), "c": c.astype(np.int32), "w": J[v, c].astype(np.float32)}


# -- the browser callback -------------------------------------------------------------
_JS = """
const m = meta.data;
const nf = m.nframe[0] | 0, nc = m.ncol[0] | 0;
const fr = frames.data.f;
if (nf < 1 || nc < 1 || fr.length < nf * nc) { return; }
const k = Math.max(0, Math.min(nf - 1, Math.round(player.value)));
const mag = slider.value;
const y0 = geom.data.y0;
const y = new Float64Array(y0.length);
for (let i = 0; i < y0.length; i++) { y[i] = y0[i]; }
const jv = jac.data.v, jc = jac.data.c, jw = jac.data.w, base = k * nc;
for (let i = 0; i < jv.length; i++) { y[jv[i]] += mag * jw[i] * fr[base + jc[i]]; }
for (const src of [MULTI]) {
  const vi = src.data.vi, ys = src.data.ys;
  for (let p = 0; p < vi.length; p++) {
    const idx = vi[p], row = ys[p];
    for (let q = 0; q < idx.length; q++) { row[q] = y[idx[q]]; }
  }
  src.change.emit();
}
for (const src of [FLAT]) {
  const vi = src.data.vi, ys = src.data.y;
  for (let p = 0; p < vi.length; p++) { ys[p] = y[vi[p]]; }
  src.change.emit();
}
label.text = m.mode[0] ? ("phase " + Math.round(360 * k / nf) + "\\u00b0")
                       : ("t = " + (m.t0[0] + k * m.dt[0]).toFixed(2) + " s");
"""


def _label_text(frames: Frames | None, k: int) -> str:
    if frames is None or frames.n == 0:
        return "no result"
    k = max(0, min(frames.n - 1, int(k)))
    if frames.mode:
        return f"phase {round(360 * k / frames.n)}°"
    return f"t = {frames.t0 + k * frames.dt:.2f} s"


class SchematicView(pn.viewable.Viewer):
    """Animated, to-scale side view of the variant chosen by ``state.schematic_variant``.

    Shows the time response of the last result, or one cycle of
    ``state.selected_mode`` when that is set and in the result.
    """

    def __init__(self, state, **params):
        super().__init__(**params)
        self.state = state
        self.drawing: Drawing | None = None
        self.frames: Frames | None = None
        self.variant: str | None = None

        self.sources = {group: ColumnDataSource(_empty(kind)) for group, kind, _ in GROUPS}
        self.frames_source = ColumnDataSource({"f": np.zeros(0, np.float32)})
        self.geometry_source = ColumnDataSource({"y0": np.zeros(0, np.float32)})
        self.jacobian_source = ColumnDataSource({"v": np.zeros(0, np.int32), "c": np.zeros(0, np.int32), "w": np.zeros(0, np.float32)})
        self.meta_source = ColumnDataSource({"ncol": [0], "nframe": [0], "t0": [0.0], "dt": [1.0 / FPS], "mode": [0]})
        self.box_source = ColumnDataSource({"x": [-6.7, 2.0], "y": [GROUND_DEPTH, TOP]})
        self.figure = self._make_figure()

        self.player = pn.widgets.Player(label="time", start=0, end=1, value=0, interval=PLAYER_INTERVAL_MS,
                                        loop_policy="loop", show_loop_controls=True, show_value=False,
                                        sizing_mode="stretch_width", height=100)
        self.magnification = pn.widgets.FloatSlider.from_param(
            state.param.magnification, label="Magnification (×)", start=0.5, end=50.0, step=0.5, sizing_mode="stretch_width")
        self.toggle = pn.widgets.RadioButtonGroup(label="Variant", options={"A": "A", "B": "B"},
                                                  value=state.schematic_variant)
        self.caption = pn.pane.Markdown("", sizing_mode="stretch_width", styles={"font-size": "0.85em"}, margin=(0, 10))

        args = {"player": self.player, "slider": self.magnification, "frames": self.frames_source,
                "geom": self.geometry_source, "jac": self.jacobian_source, "meta": self.meta_source, "label": self.time_label}
        args.update({f"src_{group}": self.sources[group] for group, _, _ in GROUPS})
        multi = ", ".join(f"src_{g}" for g, kind, _ in GROUPS if kind != "circle")
        flat = ", ".join(f"src_{g}" for g, kind, _ in GROUPS if kind == "circle")
        self.js_code = _JS.replace("[MULTI]", f"[{multi}]").replace("[FLAT]", f"[{flat}]")
        self.player.jscallback(args=args, value=self.js_code)
        self.magnification.jscallback(args=args, value=self.js_code)

        self.toggle.param.watch(self._on_toggle, "value")
        state.param.watch(self._on_state, ["result", "schematic_variant", "selected_mode"])
        self._layout = pn.Column(
            pn.pane.Bokeh(self.figure, sizing_mode="stretch_width", height=380),
            self.player,
            pn.Row(self.magnification, self.toggle, sizing_mode="stretch_width"),
            self.caption,
            sizing_mode="stretch_width",
        )
        self.refresh()

    # -- figure --------------------------------------------------------------
    def _make_figure(self):
        x_range, y_range = DataRange1d(range_padding=0.02), DataRange1d(range_padding=0.02)
        fig = figure(height=380, sizing_mode="stretch_width", match_aspect=True, aspect_scale=1,
                     x_range=x_range, y_range=y_range, tools="pan,wheel_zoom,reset", active_scroll=None,
                     toolbar_location="right", title="", x_axis_label="−s: distance ahead of the front axle (m) → driving direction",
                     y_axis_label="height (m)")
        fig.toolbar.logo = None
        fig.toolbar.autohide = True
        fig.grid.grid_line_alpha = 0.25
        box = fig.scatter("x", "y", source=self.box_source, alpha=0, size=0)
        x_range.renderers = [box]
        y_range.renderers = [box]
        self.renderers = {}
        for group, kind, style in GROUPS:
            src = self.sources[group]
            if kind == "patches":
                self.renderers[group] = fig.patches("xs", "ys", source=src, **style)
            elif kind == "multi_line":
                self.renderers[group] = fig.multi_line("xs", "ys", source=src, **style)
            else:
                self.renderers[group] = fig.circle("x", "y", radius="r", source=src, **style)
        self.time_label = Label(x=10, y=10, x_units="screen", y_units="screen", text="no result",
                                text_font_size="12pt", text_color="#333333")
        fig.add_layout(self.time_label)
        return fig

    # -- reactions -------------------------------------------------------------
    def _on_toggle(self, event) -> None:
        if self.state.schematic_variant != event.new:
            self.state.schematic_variant = event.new

    def _on_state(self, *events) -> None:
        """One handler for result, variant and mode changes (one call per batch of them)."""
        changed = {e.name for e in events}
        if self.toggle.value != self.state.schematic_variant:
            self.toggle.value = self.state.schematic_variant
        mode = _mode_index(self.state.result, self.state.selected_mode)
        if mode is not None and mode[0] != self._chosen_variant():
            if changed == {"schematic_variant"}:
                self.state.selected_mode = None  # the user picked the other variant: back to its time response
            else:
                # a mode of the other compared variant: the schematic draws that variant, and the toggle says so
                self.state.schematic_variant = "A" if mode[0] == self.state.result.order[0] else "B"
            return  # the nested change refreshes
        self.refresh()

    def _chosen_variant(self) -> str | None:
        result = self.state.result
        if result is None:
            return None
        order = tuple(result.order)
        return order[1] if self.state.schematic_variant == "B" and len(order) > 1 else order[0]

    # -- rebuild ---------------------------------------------------------------
    def refresh(self) -> None:
        """Rebuild the drawing and frames from the state and push them (one hold)."""
        result = self.state.result
        draw, frames = None, None
        if result is not None:
            order = tuple(result.order)
            self.toggle.options = {f"A: {order[0]}": "A", f"B: {order[-1]}": "B"}
            self.variant = self._chosen_variant()
            draw, frames = schematic_frames(result, self.variant, self.state.selected_mode)
        self.drawing, self.frames = draw, frames
        self._push()

    def _push(self) -> None:
        draw, frames = self.drawing, self.frames
        n = frames.n if frames is not None else 0
        k = self.player.value if 0 <= self.player.value < n else 0
        frame = frames.values[k].astype(float) if n else None
        data = glyph_data(draw, frame, float(self.state.magnification))
        with pn.io.hold():
            if self.player.value != k:
                self.player.value = k
            self.player.end = max(n - 1, 1)
            for group, _, _ in GROUPS:
                self.sources[group].data = data[group]
            if draw is not None:
                self.geometry_source.data = {"y0": draw.y0.astype(np.float32)}
                self.jacobian_source.data = _sparse(draw.J)
                x0, x1, y0, y1 = draw.extent
                self.box_source.data = {"x": [x0, x1], "y": [y0, y1]}
            else:
                self.geometry_source.data = {"y0": np.zeros(0, np.float32)}
                self.jacobian_source.data = _sparse(np.zeros((0, 0)))
            self.frames_source.data = {"f": frames.values.ravel() if n else np.zeros(0, np.float32)}
            self.meta_source.data = {
                "ncol": [draw.n_cols if draw is not None else 0],
                "nframe": [n],
                "t0": [frames.t0 if frames is not None else 0.0],
                "dt": [frames.dt if frames is not None else 1.0 / FPS],
                "mode": [1 if frames is not None and frames.mode else 0],
            }
            self.time_label.text = _label_text(frames, k)
            self.figure.title.text = frames.title if frames is not None else "Side view (no result yet)"
            self.caption.object = self._caption(draw, frames)

    def _caption(self, draw: Drawing | None, frames: Frames | None) -> str:
        if draw is None:
            return "No valid result yet: the side view appears once both variants are solved."
        road = ("the road profile moving under the truck" if draw.road_s.size
                else "straight segments through the road heights u1–u3 under the axles")
        kind = "one cycle of the selected mode (road flat)" if frames is not None and frames.mode else "the time response"
        return (f"**{draw.variant}** — {VARIANTS[draw.variant].description}. To scale, one side; front axle at 0, "
                f"driving to the right. Shows {kind}; road: {road}. Vertical displacements × magnification, "
                "horizontal positions fixed (small angles). Springs blue, dampers red, walking beam green.")

    @property
    def payload_bytes(self) -> int:
        """Bytes of the numeric arrays pushed per update (frames, geometry, glyphs)."""
        total = 0
        for src in [self.frames_source, self.geometry_source, self.jacobian_source, *self.sources.values()]:
            for value in src.data.values():
                if isinstance(value, np.ndarray):
                    total += value.nbytes
                elif isinstance(value, list):
                    total += sum(v.nbytes for v in value if isinstance(v, np.ndarray))
        return total

    def __panel__(self):
        return self._layout
