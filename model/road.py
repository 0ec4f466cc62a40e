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
from collections.abc import Mapping
from typing import Sequence

import numpy as np

from ._checks import in_range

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
    """Axle positions s_1 = 0, s_2, s_3 (m behind the front axle).

    ``parameters`` is a TruckParameters or a mapping of values (``model.values``).
    """
    if isinstance(parameters, Mapping):
        return np.array([0.0, float(parameters["s_2"]), float(parameters["s_3"])])
    return np.array([0.0, float(parameters.s_2), float(parameters.s_3)])


def _positive(name: str, value: float, hi: float, unit: str, allow_zero: bool = False) -> float:
    return in_range(value, name, unit, hi, allow_zero)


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
        if not rows and n_cols is None and not any(_is_number(c) for c in cells):
            n_cols = len(cells)  # a header row has no number in it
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


# ---------------------------------------------------------------------------
# Random ISO 8608 road under the three axles (appended: stochastic analyses)
# ---------------------------------------------------------------------------


def random_road_inputs(
    t,
    road_class: str,
    speed: float,
    positions: Sequence[float],
    seed=None,
    dx_m: float = 0.05,
    n_min: float | None = None,
    n_max: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Road heights under the axles for a random ISO 8608 road.

    One profile is generated by :func:`model.roughness.iso8608_profile`, long
    enough for the rearmost axle to stay on it for the whole run, and fed to
    :func:`profile_inputs` with ``lead_in = max(positions)``: at t = 0 the
    rearmost axle is at the start of the profile and axle i sees the same
    heights as axle 1, delayed by s_i/v.

    Spatial band: harmonics n_min <= n <= n_max cycles/m, by default ISO
    8608's 0.011..2.83 cycles/m (wavelengths about 91 m down to 0.35 m).
    At speed v this is the temporal band v·n_min..v·n_max Hz, the band that
    :func:`model.stochastic.random_road_response` integrates over, so the time
    and frequency domains see the same road.  The profile is a sum of
    harmonics of 1/length, so its lowest harmonic is at least 1/length.

    The run starts at static equilibrium on a road that is not flat: the
    first seconds contain a start-up transient (discard them, e.g. with
    ``ride_comfort(..., settle_s=...)``).

    Parameters
    ----------
    t : array_like (N,)
        Time grid, s (increasing, starting at or after 0).
    road_class : str
        ISO 8608 class ``"A"`` .. ``"H"``.
    speed : float
        Vehicle speed, m/s, in (0, 100].
    positions : sequence of float
        Axle positions s_i (m behind the front axle), e.g. :func:`axle_positions`.
    seed : int, numpy.random.Generator or None
        Random phases; the same int gives the same road.
    dx_m : float
        Profile step, m, in (0, 1/(2·n_max)) so the band lies below the
        profile's Nyquist frequency (default 0.05 m: 7 points per shortest
        wavelength).
    n_min, n_max : float, optional
        Spatial band edges, cycles/m (defaults 0.011 and 2.83).

    Returns
    -------
    u : ndarray (N, 3)
        Road heights under axles 1..3, m.
    s, z : ndarray
        The profile: distance (m) from its start and height (m).
    """
    from .roughness import ISO8608_N_MAX, ISO8608_N_MIN, iso8608_profile

    speed = _positive("speed", speed, 100.0, "m/s")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise ValueError("t must be a finite 1-D array of at least 2 samples")
    if t[0] < 0 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be increasing and start at or after 0 s")
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (3,) or not np.all(np.isfinite(positions)) or np.any(positions < 0):
        raise ValueError("positions must be 3 finite axle positions >= 0 m (s_1 = 0, s_2, s_3)")
    lo = ISO8608_N_MIN if n_min is None else float(n_min)
    hi = ISO8608_N_MAX if n_max is None else float(n_max)
    if not (math.isfinite(lo) and lo > 0):
        raise ValueError(f"n_min must be finite and > 0 cycles/m; got {n_min}")
    if not (math.isfinite(hi) and hi > lo):
        raise ValueError(f"n_max must be finite and > n_min = {lo:g} cycles/m; got {n_max}")
    dx = float(dx_m)
    if not (math.isfinite(dx) and 0 < dx < 0.5 / hi):
        raise ValueError(
            f"dx_m must be in (0, {0.5 / hi:g}) m so that n_max = {hi:g} cycles/m lies below the "
            f"profile's Nyquist frequency 1/(2·dx_m); got {dx_m}"
        )
    lead = float(positions.max())
    # a few steps of margin so interpolation never reaches the flat extension
    length = lead + speed * float(t[-1]) + 4.0 * dx
    s, z = iso8608_profile(road_class, length, dx, seed=seed, n_min=lo, n_max=hi)
    return profile_inputs(t, s, z, speed, positions, lead_in=lead), s, z


__all__ += ["random_road_inputs"]
