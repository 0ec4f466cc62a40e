"""Road inputs: the paper's smooth bump, road profiles in distance, and CSV files.

Every builder returns u of shape (N, 3): the road height under axles 1, 2, 3
(m, up positive) on a time grid t.  Axle i meets a feature at distance x
from axle 1's start at t = x/v + s_i/v.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = [
    "Bump",
    "bump_profile",
    "bump_inputs",
    "profile_inputs",
    "axle_positions",
    "RoadCSV",
    "load_road_csv",
    "time_grid",
]


def axle_positions(parameters) -> np.ndarray:
    """Axle positions s_1 = 0, s_2, s_3 (m behind the front axle)."""
    return np.array([0.0, float(parameters.s_2), float(parameters.s_3)])


def _positive(name: str, value: float, hi: float, unit: str, allow_zero: bool = False) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0) and value <= hi
    if not ok:
        left = "[0" if allow_zero else "(0"
        raise ValueError(f"{name} must be in {left}, {hi:g}] {unit}; got {value}")
    return value


def time_grid(duration: float, dt: float) -> np.ndarray:
    """Uniform grid 0..duration with step dt (the last sample at or just below duration)."""
    duration = _positive("duration", duration, 3600.0, "s")
    dt = _positive("dt", dt, 0.1, "s")
    n = int(math.floor(duration / dt + 1e-9)) + 1
    if n < 2:
        raise ValueError(f"duration ({duration} s) must be at least one time step dt ({dt} s)")
    if n > 5_000_001:
        raise ValueError(f"duration/dt gives {n} samples; at most 5,000,001 allowed (raise dt or shorten the run)")
    return np.arange(n) * dt


@dataclass(frozen=True)
class Bump:
    """The paper's Fig 2 excitation: a smooth trapezoidal bump in distance.

    The ramps are half-cosines, so height and slope are continuous
    (no slope jump at any of the four corners).

    Parameters
    ----------
    height : float
        Plateau height, m (negative for a pothole).
    ramp_length : float
        Length of each ramp, m.
    plateau_length : float
        Length of the flat top, m (0 for a cosine hump).
    """

    height: float = 0.1
    ramp_length: float = 1.0
    plateau_length: float = 1.0

    def __post_init__(self):
        if not math.isfinite(self.height) or abs(self.height) > 1.0:
            raise ValueError(f"bump height must be in [-1, 1] m; got {self.height}")
        _positive("ramp_length", self.ramp_length, 100.0, "m")
        _positive("plateau_length", self.plateau_length, 1000.0, "m", allow_zero=True)

    @property
    def length(self) -> float:
        return 2 * self.ramp_length + self.plateau_length

    def height_at(self, x) -> np.ndarray:
        """Bump height at distance x (m) from its start."""
        x = np.asarray(x, dtype=float)
        L, P = self.ramp_length, self.plateau_length
        up = 0.5 * (1 - np.cos(np.pi * np.clip(x, 0, L) / L))
        down = 0.5 * (1 - np.cos(np.pi * np.clip(self.length - x, 0, L) / L))
        return self.height * np.where(x < L + 0.5 * P, up, down)


def bump_profile(bump: Bump, x) -> np.ndarray:
    """Height of ``bump`` at distance(s) x from its start (m)."""
    return bump.height_at(x)


def bump_inputs(t, bump: Bump, speed: float, positions: Sequence[float], start_time: float = 1.0) -> np.ndarray:
    """Road heights under the three axles for a truck crossing ``bump``.

    Axle 1 reaches the bump at ``start_time``; axle i at start_time + s_i/speed.

    Returns
    -------
    ndarray (N, 3)
    """
    speed = _positive("speed", speed, 100.0, "m/s")
    if not math.isfinite(start_time) or start_time < 0:
        raise ValueError(f"start_time must be >= 0 s; got {start_time}")
    t = np.asarray(t, dtype=float)
    x1 = speed * (t - start_time)  # distance travelled past the bump start by axle 1
    return np.column_stack([bump.height_at(x1 - s) for s in positions])


def profile_inputs(t, s_profile, z_profile, speed: float, positions: Sequence[float], lead_in: float = 0.0) -> np.ndarray:
    """Road heights under the axles for a profile z(s) in distance.

    Axle 1 is at profile distance ``lead_in + speed·t``; axle i trails it by
    s_i, so it sees the same profile delayed by s_i/v.  Outside the profile
    the road is flat at its end heights.

    Returns
    -------
    ndarray (N, 3)
    """
    speed = _positive("speed", speed, 100.0, "m/s")
    s_profile = np.asarray(s_profile, dtype=float)
    z_profile = np.asarray(z_profile, dtype=float)
    if s_profile.ndim != 1 or s_profile.shape != z_profile.shape or s_profile.size < 2:
        raise ValueError("the road profile needs matching 1-D distance and height arrays of at least 2 points")
    if np.any(np.diff(s_profile) <= 0):
        raise ValueError("the road profile distance must be strictly increasing")
    if not (np.all(np.isfinite(s_profile)) and np.all(np.isfinite(z_profile))):
        raise ValueError("the road profile must be finite (no NaN)")
    x1 = lead_in + speed * np.asarray(t, dtype=float)
    return np.column_stack([np.interp(x1 - s, s_profile, z_profile) for s in positions])


@dataclass(frozen=True)
class RoadCSV:
    """A road file: either time + three heights, or distance + one height."""

    kind: str  # "time" or "distance"
    x: np.ndarray  # time (s) or distance (m)
    heights: np.ndarray  # (N, 3) for time files, (N,) for distance files

    def inputs(self, t, speed: float | None = None, positions: Sequence[float] | None = None) -> np.ndarray:
        """Road heights (N, 3) on grid t: interpolated (time files) or delayed per axle (distance files)."""
        t = np.asarray(t, dtype=float)
        if self.kind == "time":
            return np.column_stack([np.interp(t, self.x, self.heights[:, i]) for i in range(3)])
        if speed is None or positions is None:
            raise ValueError("a distance-profile road needs the speed and axle positions")
        return profile_inputs(t, self.x, self.heights, speed, positions)

    @property
    def duration(self) -> float:
        return float(self.x[-1] - self.x[0])


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def load_road_csv(source) -> RoadCSV:
    """Read a road CSV (the paper's spreadsheet input).

    Accepted layouts, with an optional header row:

    * 4 columns ``time_s, u1_m, u2_m, u3_m``: road height under each axle;
    * 2 columns ``distance_m, height_m``: one profile, delayed per axle.

    Parameters
    ----------
    source : str, path, bytes or text file object

    Raises
    ------
    ValueError
        With the line number, for missing columns, non-numeric or non-finite
        values, or a time/distance column that does not increase.
    """
    if isinstance(source, bytes):
        text = source.decode("utf-8-sig")
    elif isinstance(source, (str, os.PathLike)) and os.path.exists(source):
        with open(source, encoding="utf-8-sig") as fh:
            text = fh.read()
    elif hasattr(source, "read"):
        text = source.read()
        text = text.decode("utf-8-sig") if isinstance(text, bytes) else text
    else:
        raise ValueError(f"road CSV not found: {source!r}")

    rows: list[tuple[int, list[float]]] = []
    n_cols = None
    for line_no, raw in enumerate(csv.reader(io.StringIO(text)), start=1):
        cells = [c.strip() for c in raw]
        if not cells or all(c == "" for c in cells) or cells[0].startswith("#"):
            continue
        if not rows and n_cols is None and not all(_is_number(c) for c in cells):
            n_cols = len(cells)  # header row
            continue
        if n_cols is None:
            n_cols = len(cells)
        if n_cols not in (2, 4):
            raise ValueError(
                f"line {line_no}: expected 4 columns (time, u1, u2, u3) or 2 columns (distance, height); found {n_cols}"
            )
        if len(cells) != n_cols:
            raise ValueError(f"line {line_no}: expected {n_cols} columns, found {len(cells)}")
        values = []
        for col, cell in enumerate(cells, start=1):
            try:
                v = float(cell)
            except ValueError:
                raise ValueError(f"line {line_no}, column {col}: {cell!r} is not a number") from None
            if not math.isfinite(v):
                raise ValueError(f"line {line_no}, column {col}: value {cell!r} is not finite")
            values.append(v)
        if rows and values[0] <= rows[-1][1][0]:
            what = "time" if n_cols == 4 else "distance"
            raise ValueError(f"line {line_no}: {what} {values[0]:g} does not increase (previous {rows[-1][1][0]:g})")
        rows.append((line_no, values))
    if len(rows) < 2:
        raise ValueError("the road CSV needs at least 2 data rows")
    data = np.array([v for _, v in rows])
    if data.shape[1] == 4:
        return RoadCSV("time", data[:, 0], data[:, 1:4])
    return RoadCSV("distance", data[:, 0], data[:, 1])
