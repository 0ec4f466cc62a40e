"""Animation frames of the side view, and the glyph data they move.

A frame is one frame vector of a :class:`~.geometry.Drawing` (the variant's
DOFs, u1..u3 and the road samples).  Time frames sample the simulation; mode
frames are one cycle of a mode shape on a flat road.

The road under the truck.  When the result was driven on a road defined in
distance (:class:`model.road.DistanceRoad`), the road samples of a frame at
time t are ``model.road.heights_behind(road, t, v, s)`` for the drawing's
sample positions s: model.road's one rule (axle 1 at x = v·t), the same
function that gives the axle inputs, so the drawn road is the road the model
was driven with.  Any other road (a time history) is drawn as straight
segments through u1..u3.

Pure numerics like :mod:`.geometry`: no panel or bokeh object is made here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from model.road import DistanceRoad, heights_behind

from ..palette import PART_COLORS
from .geometry import GROUPS, Drawing, drawing

__all__ = [
    "Frames",
    "frame_times",
    "result_drawing",
    "time_frames",
    "mode_frames",
    "schematic_frames",
    "glyph_data",
    "frame_label",
    "FPS",
    "MAX_FRAMES",
    "N_ROAD_SAMPLES",
    "MODE_PHASES",
    "MODE_AMPLITUDE",
]

FPS = 30  # frames per simulated second
MAX_FRAMES = 900  # longer runs are strided
N_ROAD_SAMPLES = 32  # road points per frame, 3 of them under the axles (~0.3 m apart; keeps an update < 300 KB)
MODE_PHASES = 48  # frames per mode cycle
MODE_AMPLITUDE = 0.15  # m: largest drawn displacement of a mode at magnification 1

_KIND = {name: kind for name, kind, _ in GROUPS}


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
        """Number of frames."""
        return int(self.values.shape[0])

    @property
    def nbytes(self) -> int:
        """Bytes of the frame values (what travels to the browser)."""
        return int(self.values.nbytes)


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


def result_drawing(result, variant: str, road: bool = True) -> Drawing:
    """The drawing of ``variant`` for a result: with road samples when its road is a profile in distance.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``parameters`` and ``road``.
    variant : str
        The variant to draw.
    road : bool
        False: no road samples even for a distance road (mode frames: the road is flat).
    """
    samples = N_ROAD_SAMPLES if road and _distance_road(result) is not None else 0
    return drawing(result.parameters, variant, road_samples=samples)


def time_frames(result, variant: str, draw: Drawing | None = None, fps: float = FPS, max_frames: int = MAX_FRAMES) -> Frames:
    """Frames of the time response of ``variant``: its DOFs and u1..u3 interpolated, and the road samples.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``t``, ``u``, ``variants``, ``speed``, ``road`` and ``road_label``.
    variant : str
        A variant of ``result.variants``.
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
    t = np.asarray(sim.t, dtype=float)
    q = sim.outputs(list(draw.dofs))
    values = np.zeros((times.size, draw.n_cols))
    for j in range(draw.n_dof):
        values[:, j] = np.interp(times, t, q[:, j])
    u = np.asarray(result.u, dtype=float)
    for i in range(3):
        values[:, draw.n_dof + i] = np.interp(times, np.asarray(result.t, dtype=float), u[:, i])
    if draw.road_s.size:
        road = _distance_road(result)
        if road is None:
            raise ValueError(f"the drawing has road samples but the road {result.road!r} has no profile in distance")
        values[:, draw.n_dof + 3 :] = heights_behind(road, times, result.speed, draw.road_s)
    dt = float(times[1] - times[0]) if times.size > 1 else 1.0 / fps
    title = f"{variant}: {result.road_label}, {result.speed:g} m/s"
    return Frames(_clean(values), times, float(times[0]) if times.size else 0.0, dt, False, title)


def mode_frames(result, variant: str, index: int, draw: Drawing | None = None, phases: int = MODE_PHASES,
                amplitude: float = MODE_AMPLITUDE) -> Frames:
    """One cycle of oscillatory mode ``index`` of ``variant``: q(φ) = Re(shape·e^{iφ}), road flat.

    Scaled so the largest displacement of any drawn vertex is ``amplitude`` (m) at magnification 1.

    Parameters
    ----------
    result : dashboard.state.Result
        Uses ``variants[variant].modes``.
    variant : str
        A variant of ``result.variants``.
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
    title = f"{variant}: mode {index + 1}, {modes.labels[index]} ({f:.2f} Hz, ζ = {zeta:.3f})"
    return Frames(_clean(values), phi, 0.0, 2 * np.pi / phases, True, title)


def mode_index(result, mode) -> tuple[str, int] | None:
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
    """The drawing and frames the view shows: a mode cycle if ``mode`` is valid, else the time response.

    Parameters
    ----------
    result : dashboard.state.Result
    variant : str
        The variant of the time response.
    mode : (variant, index), optional
        A selected mode; ignored unless it exists in ``result``.
    """
    selected = mode_index(result, mode)
    if selected is not None:
        name, index = selected
        draw = result_drawing(result, name, road=False)
        return draw, mode_frames(result, name, index, draw)
    draw = result_drawing(result, variant)
    return draw, time_frames(result, variant, draw)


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
    if kind == "circle":
        return {"x": np.zeros(0, np.float32), "y": np.zeros(0, np.float32), "r": np.zeros(0, np.float32),
                "alpha": np.zeros(0, np.float32), "vi": np.zeros(0, np.int32), "name": []}
    return {"xs": [], "ys": [], "vi": [], "name": [], "color": []}


def glyph_data(draw: Drawing | None, frame: np.ndarray | None = None, magnification: float = 1.0) -> dict[str, dict]:
    """ColumnDataSource data per glyph group, with heights for one frame vector.

    Each source carries ``vi``: the vertex indices of its glyph coordinates,
    which the browser uses to place the recomputed heights.

    Parameters
    ----------
    draw : Drawing or None
        None: empty data for every group.
    frame : array_like, optional
        A frame vector (default: the drawing at rest).
    magnification : float
        Factor on every displacement.
    """
    out = {group: _empty(kind) for group, kind, _ in GROUPS}
    if draw is None:
        return out
    y = draw.heights(frame, magnification)
    y = np.where(np.isfinite(y), y, draw.y0).astype(np.float32)
    x = draw.x.astype(np.float32)
    circles: dict[str, list] = {group: [] for group, kind, _ in GROUPS if kind == "circle"}
    for p in draw.parts:
        if _KIND[p.group] == "circle":
            circles[p.group].append(p)
            continue
        d = out[p.group]
        d["xs"].append(x[p.index])
        d["ys"].append(y[p.index])
        d["vi"].append(p.index.astype(np.int32))
        d["name"].append(p.name)
        d["color"].append(p.color or PART_COLORS["body"])
    for group, parts in circles.items():
        centre = np.array([int(p.index[0]) for p in parts], dtype=np.int32)
        out[group] = {"x": x[centre], "y": y[centre], "r": np.array([p.radius for p in parts], np.float32),
                      "alpha": np.array([p.alpha for p in parts], np.float32), "vi": centre,
                      "name": [p.name for p in parts]}
    return out
