"""What a speed sweep gives: each variant's ride and tire-load metrics over the speeds, and the highest safe speed.

:func:`model.speed_sweep` makes them (:mod:`model.sweep`); :func:`max_safe_speed`
turns per-speed metrics into the highest speed that is both comfortable and keeps
every tire on the ground.  ``to_dataframe()`` gives them as tidy tables.

Pure numerics: numpy (pandas for the tables).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from . import _checks
from .comfort import COMFORT_BANDS
from .loads import StaticLoads
from .modal import LIGHT_SHARE

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["DEFAULT_COMFORT_THRESHOLD", "SpeedLimit", "max_safe_speed", "VariantSweep", "SpeedSweep"]

#: Default "a little uncomfortable" upper bound of ISO 2631-1 Annex C (m/s²).
DEFAULT_COMFORT_THRESHOLD = COMFORT_BANDS[1].upper


# ---------------------------------------------------------------------------
# highest safe speed
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SpeedLimit:
    """Highest speed of a sweep that is both comfortable and keeps the tires down.

    Attributes
    ----------
    speed : float or None
        The limit, m/s: the top of the run of acceptable speeds that starts at
        the lowest swept speed, refined by linear interpolation of the
        violated margin(s) to their zero between the last acceptable and the
        first unacceptable grid speed.  The top swept speed if every speed is
        acceptable; None if even the lowest one is not.
    grid_speed : float or None
        The last acceptable grid speed of that run (no interpolation).
    limited_by : str
        "comfort", "tire lift-off", "comfort and tire lift-off", or
        "none within the sweep" (every swept speed is acceptable).
    """

    speed: float | None
    grid_speed: float | None
    limited_by: str


def max_safe_speed(speeds, a_w, tire_margin, comfort_threshold: float = DEFAULT_COMFORT_THRESHOLD) -> SpeedLimit:
    """Highest speed with a_w < threshold and every tire on the ground.

    A speed is acceptable when ``a_w < comfort_threshold`` and
    ``tire_margin > 0`` (the tire-load criterion expressed as a margin, e.g.
    1 − 3·DLC for a random road, the lowest total tire load over the static
    load for a bump).  Speeds above the first unacceptable one are not
    considered, even if acceptable again (a resonance crossed on the way).

    Parameters
    ----------
    speeds : array_like (n,)
        Strictly increasing, m/s.
    a_w : array_like (n,)
        Weighted r.m.s. seat acceleration at each speed, m/s², >= 0.
    tire_margin : array_like (n,)
        > 0 where every tire stays on the ground.
    comfort_threshold : float
        m/s², > 0 (default 0.63, top of "a little uncomfortable").

    Returns
    -------
    SpeedLimit
    """
    v = _checks.speeds(speeds)
    aw = _checks.array(a_w, "a_w", "m/s²", shape=v.shape, low=0.0)
    tm = _checks.array(tire_margin, "tire_margin", shape=v.shape)
    thr = _checks.positive(comfort_threshold, "comfort_threshold", "m/s²", 100.0)
    margins = {"comfort": thr - aw, "tire lift-off": tm}
    ok = (margins["comfort"] > 0) & (margins["tire lift-off"] > 0)
    if not ok[0]:
        return SpeedLimit(None, None, " and ".join(k for k, m in margins.items() if m[0] <= 0))
    if np.all(ok):
        return SpeedLimit(float(v[-1]), float(v[-1]), "none within the sweep")
    k = int(np.argmin(ok)) - 1  # last acceptable index of the first run
    limits = {}
    for name, m in margins.items():
        if m[k + 1] <= 0:
            limits[name] = v[k] + (v[k + 1] - v[k]) * m[k] / (m[k] - m[k + 1])
    speed = min(limits.values())
    binding = [name for name, s in limits.items() if s <= speed * (1 + 1e-12)]
    return SpeedLimit(float(speed), float(v[k]), " and ".join(binding))


# ---------------------------------------------------------------------------
# speed sweep
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class VariantSweep:
    """One variant across the speeds of a :class:`SpeedSweep`.

    Per-speed arrays have shape (n_speeds,), per-axle ones (n_speeds, 3).

    Attributes
    ----------
    variant : str
    speeds : ndarray
    a_w : ndarray
        Wk-weighted seat r.m.s., m/s² (random road: stationary σ_w; profile:
        sqrt(weighted energy of the crossing / record duration); with
        ``record_time``, the r.m.s. over the record, as ``ride_comfort``).
    a_wf : ndarray
        Wf-weighted seat r.m.s., same convention, m/s².
    vdv : ndarray
        m/s^1.75 (random road: a_w·(3T)^¼ over T = route/v; profile: the
        crossing, or the record with ``record_time``).
    msdv : ndarray
        m/s^1.5 (random road: a_wf·√T; profile: as vdv).
    comfort : tuple of str
        ISO 2631-1 Annex C class of a_w.
    dlc : ndarray (n, 3)
        Dynamic load coefficient σ_i/S_i (profile: r.m.s. over the record).
    worst_dlc : ndarray
        max over the axles.
    imbalance_dynamic_rms : ndarray
        r.m.s. of (F_2 − F_3) over the mean static rear load S̄.
    imbalance_static : float
        (S_2 − S_3)/S̄.
    min_total_load : ndarray (n, 3)
        Random road: S_i − 3σ_i (the 3-sigma low load); profile: minimum of
        S_i + F_i(t) over the record, N.
    tires_on_ground : ndarray of bool
        min_total_load > 0 on every axle.
    comfort_ok : ndarray of bool
        a_w < the comfort threshold.
    tire_margin : ndarray
        min over the axles of min_total_load/S_i (> 0: on the ground).
    static : StaticLoads
    limit : SpeedLimit
        Highest acceptable speed (see :func:`max_safe_speed`).
    record_duration : ndarray or None
        Profile only: record duration at each speed, s.
    light_share : dict
        ``"a_w"`` and ``"dlc"`` → (n_speeds,) share of the variance (random
        road) or energy (profile: the FFT energy spectrum of the Wk-weighted
        seat acceleration, and of each tire force over the record) inside the
        bands of the lightly damped modes (ζ < 0.02), f_d·(1 ± 3ζ) (profile:
        at least ±1/T_rec, the resolution of the record); ``"dlc"`` is the
        largest of the three tires.  Zeros when the variant has no lightly
        damped mode.
    light_modes : tuple of (label, f_d, zeta)
        The lightly damped modes whose bands ``light_share`` counts.
    """

    variant: str
    speeds: np.ndarray
    a_w: np.ndarray
    a_wf: np.ndarray
    vdv: np.ndarray
    msdv: np.ndarray
    comfort: tuple[str, ...]
    dlc: np.ndarray
    worst_dlc: np.ndarray
    imbalance_dynamic_rms: np.ndarray
    imbalance_static: float
    min_total_load: np.ndarray
    tires_on_ground: np.ndarray
    comfort_ok: np.ndarray
    tire_margin: np.ndarray
    static: StaticLoads
    limit: SpeedLimit
    record_duration: np.ndarray | None = None
    light_share: dict = field(default_factory=dict)
    light_modes: tuple[tuple[str, float, float], ...] = ()

    @property
    def light_flags(self) -> dict[str, np.ndarray]:
        """``"a_w"``/``"dlc"`` → (n_speeds,) bool: light_share >= 0.10, the r.m.s. there hinges on a small damping."""
        return {key: share >= LIGHT_SHARE for key, share in self.light_share.items()}

    def to_dataframe(self) -> pd.DataFrame:
        """The per-speed metrics as a tidy table: one row per speed.

        Returns
        -------
        pandas.DataFrame
            Columns ``variant``, ``speed`` (m/s), then every per-speed field in
            field order: ``a_w``, ``a_wf``, ``vdv``, ``msdv``, ``comfort`` (the
            ISO 2631-1 class), ``dlc1..3``, ``worst_dlc``,
            ``imbalance_dynamic_rms``, ``min_total_load1..3``,
            ``tires_on_ground``, ``comfort_ok``, ``tire_margin``,
            ``record_duration`` (profile sweeps only) and ``light_share_a_w``,
            ``light_share_dlc``.  A per-axle field (n_speeds, 3) becomes one
            column per axle.  The scalar fields (``imbalance_static``,
            ``static``, ``limit``) are not columns.  ``df.attrs["units"]`` maps
            every column to its unit ("-" dimensionless, "" for text and
            bool columns).

        Examples
        --------
        ::

            df = speed_sweep(p, ("9dof",), road="C")["9dof"].to_dataframe()
            df.set_index("speed")["worst_dlc"]
        """
        import pandas as pd

        # the per-speed fields and their units (a field not listed here is not per speed)
        units = {
            "a_w": "m/s²", "a_wf": "m/s²", "vdv": "m/s^1.75", "msdv": "m/s^1.5",
            "comfort": "", "dlc": "-", "worst_dlc": "-", "imbalance_dynamic_rms": "-", "min_total_load": "N",
            "tires_on_ground": "", "comfort_ok": "", "tire_margin": "-", "record_duration": "s", "light_share": "-",
        }
        n = self.speeds.size
        columns: dict[str, object] = {"variant": [self.variant] * n, "speed": np.array(self.speeds, copy=True)}
        column_units = {"variant": "", "speed": "m/s"}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name not in units or value is None:
                continue  # a key column, a scalar field, or record_duration of a random-road sweep
            if isinstance(value, dict):
                parts = {f"{f.name}_{key}": np.array(v) for key, v in value.items()}
            else:
                array = np.array(value)  # a copy: the frame does not share the sweep's arrays
                if array.ndim == 2:  # per axle
                    parts = {f"{f.name}{i + 1}": array[:, i] for i in range(array.shape[1])}
                else:
                    parts = {f.name: array}
            for name, column in parts.items():
                columns[name] = column
                column_units[name] = units[f.name]
        frame = pd.DataFrame(columns)
        frame.attrs["units"] = column_units
        return frame


@dataclass(frozen=True, eq=False)
class SpeedSweep:
    """Ride metrics of several variants over a range of speeds.

    Attributes
    ----------
    speeds : ndarray
        m/s.
    road : str, RandomRoad, Bump or ProfileRoad
        The road swept: an ISO 8608 class letter (canonical, e.g. "C") or the
        road object given.
    kind : str
        "random road" (stationary, frequency domain) or "profile" (one
        crossing of a road defined in distance).
    comfort_threshold : float
        m/s².
    route_length : float or None
        Random road: the distance driven for VDV and MSDV, m.
    results : dict
        Variant name → :class:`VariantSweep`.
    elapsed : float
        Compute time of the sweep, s.
    """

    speeds: np.ndarray
    road: object
    kind: str
    comfort_threshold: float
    route_length: float | None
    results: dict
    elapsed: float

    def __getitem__(self, variant: str) -> VariantSweep:
        if variant not in self.results:
            raise ValueError(f"variant {variant!r} not in this sweep; swept: {', '.join(self.results)}")
        return self.results[variant]

    @property
    def variants(self) -> tuple[str, ...]:
        return tuple(self.results)

    def to_dataframe(self) -> pd.DataFrame:
        """The sweep as one tidy table: one row per (variant, speed).

        Returns
        -------
        pandas.DataFrame
            The tables of :meth:`VariantSweep.to_dataframe` one under the other,
            in variant order, speeds increasing within each: columns
            ``variant``, ``speed`` (m/s), ``a_w``, ..., ``dlc1..3``, ...
            ``df.attrs["units"]`` maps every column to its unit; ``attrs`` also
            hold the sweep's ``kind`` ("random road" or "profile") and
            ``comfort_threshold`` (m/s²).

        Examples
        --------
        ::

            df = speed_sweep(p, ("8dof", "9dof"), road="C").to_dataframe()
            df.hvplot.line(x="speed", y="worst_dlc", by="variant")   # after ``import hvplot.pandas``
        """
        import pandas as pd

        frames = [self.results[v].to_dataframe() for v in self.results]
        frame = pd.concat(frames, ignore_index=True)
        frame.attrs = {"units": dict(frames[0].attrs["units"]), "kind": self.kind,
                       "comfort_threshold": float(self.comfort_threshold)}
        return frame
