"""Animation frames of the side view, and the glyph data they move.

A frame is one frame vector of a :class:`~.geometry.Drawing` (the variant's
DOFs, u1..u3 and the road samples).  Time frames sample the simulation; mode
frames are one cycle of a mode shape on a flat road.

The road under the truck.  When the result was driven on a road defined in
distance (:class:`model.road.DistanceRoad`), the road samples of a frame at
time t are the road at x = v·t − s for the drawing's sample positions s
(model.road's one rule, axle 1 at x = v·t, as ``heights_behind``), read from
one profile of the road (:func:`road_profile`, 2 cm spacing) by linear
interpolation.  The profile travels to the browser once and the browser reads
it per frame the same way, so a frame carries only the DOFs and u1..u3.  Any
other road (a time history) is drawn as straight segments through u1..u3.

Flags.  Every frame also carries :data:`FLAG_COLUMNS`, the state of each
axle at the frame time (the simulation sample nearest to it): ``contact_i``
(1 while tire i is on the road, 0 in flight; a linear run is always in
contact), ``pull_i`` (1 where a tire that cannot leave the road, the linear
one, would pull on it: F_static + F_t ≤ 0) and ``stop_i`` (sign of the
bump-stop force F_bs_i: +1 compression, −1 rebound, 0 free).  They come
from the simulation, never from the magnified drawing.

Result keys.  ``result.variants`` is keyed by the compared side (its label,
e.g. "9dof nonlinear"); the drawing is of that side's ``variant`` (or of the
key itself, when it is a variant name).

Pure numerics like :mod:`.geometry`: no panel or bokeh object is made here.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from model import PARAMETER_SPECS, VARIANTS, DistanceRoad, NonlinearResult, read_only_arrays, static_axle_loads

from ..palette import PART_COLORS
from .geometry import GROUPS, ROLES, STATE_COLORS, Drawing, drawing

__all__ = [
    "Frames",
    "frame_times",
    "result_drawing",
    "time_frames",
    "mode_frames",
    "schematic_frames",
    "glyph_data",
    "frame_label",
    "frame_flags",
    "variant_of",
    "label_of",
    "FLAG_COLUMNS",
    "FPS",
    "MAX_FRAMES",
    "N_ROAD_SAMPLES",
    "MODE_PHASES",
    "MODE_AMPLITUDE",
]

FPS = 30  # frames per simulated second
MAX_FRAMES = 900  # longer runs are strided
N_ROAD_SAMPLES = 32  # road points of the drawing, 3 of them under the axles (~0.3 m apart)
PROFILE_DX = 0.05  # m: spacing of the road profile sent to the browser (off a 1 m bump ramp by < 0.2 mm)
MAX_PROFILE = 4000  # profile points at most (a long fast run is sampled more coarsely)
MODE_PHASES = 48  # frames per mode cycle
MODE_AMPLITUDE = 0.15  # m: largest drawn displacement of a mode at magnification 1

#: Per-frame flag columns (see the module docstring); animate.js reads them in this order.
FLAG_COLUMNS = tuple(f"{kind}{i}" for kind in ("contact", "pull", "stop") for i in (1, 2, 3))

_KIND = {name: kind for name, kind, _ in GROUPS}


@dataclass(frozen=True)
class Frames:
    """Animation frames: one frame vector per row (float32, no NaN).

    ``times`` are the simulated times (s), or the phases (rad) of a mode cycle;
    ``flags`` the :data:`FLAG_COLUMNS` of every frame.
    """

    values: np.ndarray  # (n_frames, n_cols) float32
    times: np.ndarray  # (n_frames,)
    t0: float
    dt: float
    mode: bool
    title: str
    flags: np.ndarray  # (n_frames, len(FLAG_COLUMNS)) float32
    nonlinear: bool = False  # the flags come from a nonlinear run (stops, lift-off)
    #: The road profile the road columns are read from, sent once instead of per frame: heights (float32) at
    #: x0 + i·dx (m, distance of axle 1), and the speed; a frame's road sample at s is the profile at v·t − s.
    profile: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    profile_x0: float = 0.0
    profile_dx: float = 1.0
    speed: float = 0.0

    @property
    def n(self) -> int:
        """Number of frames."""
        return int(self.values.shape[0])

    @property
    def nbytes(self) -> int:
        """Bytes of the frame values and flags (what travels to the browser)."""
        return int(self.values.nbytes + self.flags.nbytes)


def _clean(values: np.ndarray) -> np.ndarray:
    # the browser gets float32 and no NaN: a NaN would blank the whole glyph
    return np.nan_to_num(np.asarray(values, dtype=float), nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)


def frame_times(t: np.ndarray, fps: float = FPS, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Frame times: ``fps`` frames per simulated second, strided to at most ``max_frames``.

    Parameters
    ----------
    t : array_like
        The simulation's time grid, s.
    fps : float
        Frames per simulated second.
    max_frames : int
        Most frames; a longer run is spread evenly over its span instead.
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0)
    span = float(t[-1] - t[0])
    n = int(math.floor(span * fps + 1e-9)) + 1
    if n <= max_frames:
        return t[0] + np.arange(n) / fps
    return np.linspace(t[0], t[-1], max_frames)


def _distance_road(result) -> DistanceRoad | None:
    road = getattr(result, "road", None)
    return road if isinstance(road, DistanceRoad) else None


def variant_of(result, key: str) -> str:
    """The model variant of side ``key`` of ``result.variants`` (``key`` itself if it has none)."""
    vr = getattr(result, "variants", {}).get(key)
    return getattr(vr, "variant", None) or key


def label_of(result, key: str) -> str:
    """What the toggle and the title call side ``key``: its label, else the key."""
    vr = getattr(result, "variants", {}).get(key)
    return getattr(vr, "label", None) or key


def result_drawing(result, variant: str, road: bool = True) -> Drawing:
    """The drawing of a side of a result: with road samples when its road is a profile in distance.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``parameters``, ``road`` and ``variants``.
    variant : str
        A key of ``result.variants`` (its side's variant is drawn) or a variant name.
    road : bool
        False: no road samples even for a distance road (mode frames: the road is flat).
    """
    samples = N_ROAD_SAMPLES if road and _distance_road(result) is not None else 0
    return _shared_drawing(tuple(sorted(dict(result.parameters).items())), variant_of(result, variant), samples)


@functools.lru_cache(maxsize=32)
def _shared_drawing(values: tuple, variant: str, road_samples: int) -> Drawing:
    # a drawing depends on the design alone: a speed or road change (every session's most frequent) redraws
    # with the same one (~3 ms to build); shared, so its arrays are read-only
    return read_only_arrays(drawing(dict(values), variant, road_samples=road_samples))


def _nearest(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Index of the sample of ``t`` nearest to each of ``times`` (a flag is a state, not interpolated)."""
    if t.size < 2:
        return np.zeros(times.size, dtype=int)
    i = np.clip(np.searchsorted(t, times), 1, t.size - 1)
    return np.where(times - t[i - 1] <= t[i] - times, i - 1, i)


def frame_flags(sim, times) -> tuple[np.ndarray, bool]:
    """The :data:`FLAG_COLUMNS` of a simulation at ``times`` (the nearest sample), and whether it is nonlinear.

    Parameters
    ----------
    sim : model.SimulationResult or model.NonlinearResult
        A linear run is always in contact, its stops never engage; where its
        tire force would pull (F_static + F_t ≤ 0) ``pull`` is 1.  A nonlinear
        run gives ``contact`` and ``stop`` from its contact1..3 and F_bs1..3
        (with lift-off off, ``pull`` as for a linear run).
    times : array_like
        Frame times, s.

    Returns
    -------
    flags : ndarray (len(times), 9) float32
    nonlinear : bool
        Whether ``sim`` is a NonlinearResult (its stops and, with lift-off, its contact are real).
    """
    times = np.asarray(times, dtype=float)
    out = np.zeros((times.size, len(FLAG_COLUMNS)))
    out[:, :3] = 1.0
    nonlinear = isinstance(sim, NonlinearResult)
    if times.size == 0:
        return out.astype(np.float32), nonlinear
    k = _nearest(np.asarray(sim.t, dtype=float), times)
    lift_off = nonlinear and bool(sim.flags.get("lift_off"))
    if lift_off:
        out[:, :3] = sim.outputs(["contact1", "contact2", "contact3"])[k] > 0.5
    elif nonlinear or getattr(sim, "model", None) is not None:  # (a stand-in without a model: no pull marks)
        static = sim.static if nonlinear else static_axle_loads(sim.model).forces
        out[:, 3:6] = static[None, :] + sim.outputs(["F_t1", "F_t2", "F_t3"])[k] <= 0.0
    if nonlinear:
        out[:, 6:9] = np.sign(sim.outputs(["F_bs1", "F_bs2", "F_bs3"])[k])
    return _clean(out), nonlinear


def road_profile(road: DistanceRoad, times: np.ndarray, speed: float, road_s: np.ndarray) -> tuple[np.ndarray, float, float]:
    """The stretch of ``road`` the drawing's samples pass over: (heights float32, x0, dx).

    Covers x = v·t − s for every frame time and drawing sample, at
    :data:`PROFILE_DX` (coarser for a long fast run, at most :data:`MAX_PROFILE` points).
    """
    lo = speed * float(np.min(times)) - float(np.max(road_s))
    hi = speed * float(np.max(times)) - float(np.min(road_s))
    dx = max(PROFILE_DX, (hi - lo) / (MAX_PROFILE - 1))
    n = int(math.ceil((hi - lo) / dx - 1e-9)) + 1
    return np.asarray(road.height_at(lo + dx * np.arange(n)), dtype=np.float32), lo, dx


def profile_heights(profile: np.ndarray, x0: float, dx: float, x: np.ndarray) -> np.ndarray:
    """Heights at ``x`` read from a profile by linear interpolation (as animate.js reads it)."""
    grid = x0 + dx * np.arange(profile.size)
    return np.interp(x, grid, np.asarray(profile, dtype=float))


def time_frames(result, variant: str, draw: Drawing | None = None, fps: float = FPS, max_frames: int = MAX_FRAMES) -> Frames:
    """Frames of the time response of ``variant``: its DOFs and u1..u3 interpolated, and the road samples.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``t``, ``u``, ``variants``, ``speed``, ``road`` and ``road_label``.
    variant : str
        A key of ``result.variants`` (a side).
    draw : Drawing, optional
        The drawing the frames are for (default: :func:`result_drawing`).
    fps, max_frames
        See :func:`frame_times`.

    Raises
    ------
    ValueError
        If ``draw`` has road samples but the result's road has no profile in distance.
    """
    draw = result_drawing(result, variant) if draw is None else draw
    sim = result.variants[variant].simulation
    times = frame_times(sim.t, fps, max_frames)
    flags, nonlinear = frame_flags(sim, times)
    t = np.asarray(sim.t, dtype=float)
    q = sim.outputs(list(draw.dofs))
    values = np.zeros((times.size, draw.n_cols))
    for j in range(draw.n_dof):
        values[:, j] = np.interp(times, t, q[:, j])
    u = np.asarray(result.u, dtype=float)
    for i in range(3):
        values[:, draw.n_dof + i] = np.interp(times, np.asarray(result.t, dtype=float), u[:, i])
    profile, x0, dx = np.zeros(0, np.float32), 0.0, 1.0
    if draw.road_s.size:
        road = _distance_road(result)
        if road is None:
            raise ValueError(f"the drawing has road samples but the road {result.road!r} has no profile in distance")
        # the road under the truck is read from one profile (the browser does the same per frame)
        profile, x0, dx = road_profile(road, times, result.speed, draw.road_s)
        x = result.speed * times[:, None] - draw.road_s[None, :]
        values[:, draw.n_dof + 3 :] = profile_heights(profile, x0, dx, x)
        for j, i in enumerate(draw.road_axle):  # under an axle: exactly the input the model was driven with
            if i >= 0:
                values[:, draw.n_dof + 3 + j] = values[:, draw.n_dof + i]
    dt = float(times[1] - times[0]) if times.size > 1 else 1.0 / fps
    title = f"{label_of(result, variant)}: {result.road_label}, {result.speed:g} m/s"
    return Frames(_clean(values), times, float(times[0]) if times.size else 0.0, dt, False, title, flags, nonlinear,
                  profile, float(x0), float(dx), float(result.speed))


def mode_frames(result, variant: str, index: int, draw: Drawing | None = None, phases: int = MODE_PHASES,
                amplitude: float = MODE_AMPLITUDE) -> Frames:
    """One cycle of oscillatory mode ``index`` of ``variant``: q(φ) = Re(shape·e^{iφ}), road flat.

    Scaled so the largest displacement of any drawn vertex is ``amplitude`` (m) at magnification 1.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``variants[variant].modes``.
    variant : str
        A key of ``result.variants`` (a side).
    index : int
        Column of the mode in ``modes.shapes``.
    draw : Drawing, optional
        Default: the result's drawing without road samples.
    phases : int
        Frames per cycle.
    amplitude : float
        Largest drawn displacement, m.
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
    title = f"{label_of(result, variant)}: mode {index + 1}, {modes.labels[index]} ({f:.2f} Hz, ζ = {zeta:.3f})"
    flags = np.zeros((phases, len(FLAG_COLUMNS)), np.float32)
    flags[:, :3] = 1.0  # a linear mode: always on the road, stops free
    return Frames(_clean(values), phi, 0.0, 2 * np.pi / phases, True, title, flags)


def mode_index(result, mode, prefer: str | None = None) -> tuple[str, int] | None:
    """(side key, index) of a selected mode that exists in ``result``, else None.

    ``mode`` names a side key or a variant; a variant name resolves to the
    side ``prefer`` if that side is of it, else to the first side that is
    (both sides of one variant share its linear modes).
    """
    if mode is None or result is None:
        return None
    try:
        name, index = mode
        index = int(index)
    except (TypeError, ValueError):
        return None
    if name not in result.variants:
        keys = [k for k in result.variants if variant_of(result, k) == name]
        if not keys:
            return None
        name = prefer if prefer in keys else keys[0]
    if not 0 <= index < np.asarray(result.variants[name].modes.shapes).shape[1]:
        return None
    return name, index


def schematic_frames(result, variant: str, mode: tuple[str, int] | None = None) -> tuple[Drawing, Frames]:
    """The drawing and frames the view shows: a mode cycle if ``mode`` is valid, else the time response.

    Parameters
    ----------
    result : dashboard.state.Result
    variant : str
        The side (key of ``result.variants``) of the time response.
    mode : (side or variant, index), optional
        A selected mode; ignored unless it exists in ``result``.

    Kept in ``result.extras``: a result is shared by the sessions that solved the same
    settings, and so are its frames (none of them changes them).
    """
    selected = mode_index(result, mode, prefer=variant)
    key = ("schematic_frames", variant if selected is None else None, selected)
    if key not in result.extras:
        if selected is not None:
            name, index = selected
            draw = result_drawing(result, name, road=False)
            result.extras[key] = (draw, mode_frames(result, name, index, draw))
        else:
            draw = result_drawing(result, variant)
            result.extras[key] = (draw, time_frames(result, variant, draw))
    return result.extras[key]


def frame_label(frames: Frames | None, k: int) -> str:
    """The text under the animation for frame ``k`` (the browser callback writes the same)."""
    if frames is None or frames.n == 0:
        return "no result"
    k = max(0, min(frames.n - 1, int(k)))
    if frames.mode:
        return f"phase {round(360 * k / frames.n)}°"
    return f"t = {frames.t0 + k * frames.dt:.2f} s"


# -- glyph data --------------------------------------------------------------------
def _empty(kind: str) -> dict:
    styled = {"base": [], "ro": np.zeros(0, np.int32), "ax": np.zeros(0, np.int32)}
    if kind == "circle":
        return {"x": np.zeros(0, np.float32), "y": np.zeros(0, np.float32), "r": np.zeros(0, np.float32),
                "alpha": np.zeros(0, np.float32), "vi": np.zeros(0, np.int32), "name": [], "line": [], **styled}
    return {"xs": [], "ys": [], "vi": [], "name": [], "color": [], "alpha": np.zeros(0, np.float32), **styled}


def _pad_entry(kind: str) -> dict:
    """One invisible, inert glyph: no vertices (circles: radius 0 at NaN), role 0 so no flag restyles it."""
    if kind == "circle":
        return {"x": np.nan, "y": np.nan, "r": 0.0, "alpha": 0.0, "vi": 0, "name": "", "line": PART_COLORS["body"],
                "base": PART_COLORS["body"], "ro": 0, "ax": 0}
    empty = np.zeros(0, np.float32)
    return {"xs": empty, "ys": empty, "vi": np.zeros(0, np.int32), "name": "", "color": PART_COLORS["body"],
            "alpha": 0.0, "base": PART_COLORS["body"], "ro": 0, "ax": 0}


def pad_glyph_data(data: dict[str, dict], capacity: Mapping[str, int]) -> dict[str, dict]:
    """Glyph data with every group padded to ``capacity[group]`` glyphs by invisible ones.

    A glyph source whose length changes between pushes can crash BokehJS
    (``Out of bounds: 0 <= 0 < 0``: a repaint during the asynchronous data
    update indexes the new, shorter coordinate arrays with the old indices).
    Padded to a fixed length, switching to a variant with fewer parts (8dof:
    no beam) never shortens a source.
    """
    kinds = {group: kind for group, kind, _ in GROUPS}
    out = {}
    for group, d in data.items():
        n = len(d["vi"])
        missing = max(0, int(capacity.get(group, 0)) - n)
        if not missing:
            out[group] = d
            continue
        pad = _pad_entry(kinds[group])
        padded = {}
        for key, column in d.items():
            if isinstance(column, np.ndarray):
                padded[key] = np.concatenate([column, np.full(missing, pad[key], dtype=column.dtype)])
            else:
                padded[key] = list(column) + [pad[key]] * missing
        out[group] = padded
    return out


@functools.cache
def glyph_capacity() -> dict[str, int]:
    """Glyphs per group of the largest drawing of any variant (the default parameters, every part drawn)."""
    values = {spec.name: spec.default for spec in PARAMETER_SPECS}
    counts: dict[str, int] = {group: 0 for group, _, _ in GROUPS}
    for name in VARIANTS:
        draw = drawing(values, name)
        for group in counts:
            counts[group] = max(counts[group], sum(p.group == group for p in draw.parts))
    return counts


def restyle(data: dict[str, dict], flags) -> None:
    """Set the flag-driven colours and alphas of glyph data in place, as animate.js does per frame.

    Parameters
    ----------
    data : dict
        :func:`glyph_data` output.
    flags : array_like or None
        One frame's :data:`FLAG_COLUMNS`; None: in contact, stops free.
    """
    f = np.zeros(len(FLAG_COLUMNS)) if flags is None else np.asarray(flags, dtype=float)
    if flags is None:
        f[:3] = 1.0
    for d in data.values():
        colors = d["line"] if "line" in d else d["color"]
        for p, (role, axle) in enumerate(zip(d["ro"], d["ax"])):
            if role == 0 or not 1 <= axle <= 3:
                continue
            contact, pull, stop = f[axle - 1] > 0.5, f[axle + 2] > 0.5, f[axle + 5]
            if role == ROLES["wheel"]:
                colors[p] = STATE_COLORS["pull"] if contact and pull else d["base"][p] if contact else STATE_COLORS["flight"]
            elif role == ROLES["tire"]:
                d["alpha"][p] = 1.0 if contact else 0.0  # in flight the tire is not drawn: nothing joins wheel and road
                colors[p] = STATE_COLORS["pull"] if pull else d["base"][p]
            elif role == ROLES["stop"]:
                colors[p] = STATE_COLORS["compression"] if stop > 0 else STATE_COLORS["rebound"] if stop < 0 else d["base"][p]


def glyph_data(draw: Drawing | None, frame: np.ndarray | None = None, magnification: float = 1.0, flags=None) -> dict[str, dict]:
    """ColumnDataSource data per glyph group, with heights and looks for one frame.

    Each source carries ``vi``: the vertex indices of its glyph coordinates,
    which the browser uses to place the recomputed heights; and ``ro``, ``ax``,
    ``base`` (role, axle and colour at rest, see :data:`~.geometry.ROLES`),
    from which it restyles ``color`` (circles: ``line``) and ``alpha``.

    Parameters
    ----------
    draw : Drawing or None
        None: empty data for every group.
    frame : array_like, optional
        A frame vector (default: the drawing at rest).
    magnification : float
        Factor on every displacement.
    flags : array_like, optional
        The frame's :data:`FLAG_COLUMNS` (default: in contact, stops free).
    """
    out = {group: _empty(kind) for group, kind, _ in GROUPS}
    if draw is None:
        return out
    y = draw.heights(frame, magnification)
    y = np.where(np.isfinite(y), y, draw.y0).astype(np.float32)
    x = draw.x.astype(np.float32)
    parts: dict[str, list] = {group: [] for group, _, _ in GROUPS}
    for p in draw.parts:
        parts[p.group].append(p)
    for group, kind, _ in GROUPS:
        ps = parts[group]
        styled = {"base": [p.color or PART_COLORS["body"] for p in ps],
                  "ro": np.array([ROLES[p.role] for p in ps], np.int32), "ax": np.array([p.axle for p in ps], np.int32)}
        if kind == "circle":
            centre = np.array([int(p.index[0]) for p in ps], dtype=np.int32)
            out[group] = {"x": x[centre], "y": y[centre], "r": np.array([p.radius for p in ps], np.float32),
                          "alpha": np.array([p.alpha for p in ps], np.float32), "vi": centre,
                          "name": [p.name for p in ps], "line": list(styled["base"]), **styled}
        else:
            out[group] = {"xs": [x[p.index] for p in ps], "ys": [y[p.index] for p in ps],
                          "vi": [p.index.astype(np.int32) for p in ps], "name": [p.name for p in ps],
                          "color": list(styled["base"]), "alpha": np.array([p.alpha for p in ps], np.float32), **styled}
    restyle(out, flags)
    return out
