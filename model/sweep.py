"""Ride metrics of several variants over a range of speeds, and the highest safe speed.

Everything goes through the frequency domain: the transfer matrix H_i of each
variant does not depend on speed, so it is computed once; each speed changes
only the axle delays s_i/v and the road.

* A random road (an ISO 8608 class letter or a :class:`~model.road.RandomRoad`)
  gives the stationary Gaussian metrics of :mod:`model.spectral` at every
  speed from one integration grid.
* A road defined in distance (:class:`~model.road.Bump`,
  :class:`~model.road.ProfileRoad`) is crossed once at every speed: the
  feature under axle 1 is transformed by one FFT per speed, multiplied by the
  delayed sum Σ_i H_i e^{−sτ_i} and brought back to time by an inverse FFT,
  all speeds at once (:mod:`model._sweep_profile`).

:func:`max_safe_speed` turns the per-speed metrics into the highest speed that
is both comfortable and keeps every tire on the ground.

Pure numerics: numpy and scipy.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Sequence

import numpy as np

from . import _checks
from ._sweep_profile import MAX_RECORD_TIME, profile_crossings
from .comfort import COMFORT_BANDS, comfort_class
from .loads import StaticLoads, static_axle_loads
from .modal import LIGHT_SHARE
from .road import DistanceRoad, RandomRoad, TimeRoad
from .spectral import CORE_OUTPUTS, random_road_band, random_road_spectra
from .stochastic import N_POINTS_RANGE, stationary_msdv, stationary_vdv

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "DEFAULT_COMFORT_THRESHOLD",
    "SpeedLimit",
    "max_safe_speed",
    "VariantSweep",
    "SpeedSweep",
    "speed_sweep",
]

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


def _variant_result(variant, speeds, a_w, a_wf, vdv, msdv, dlc, imb_dyn, min_total, static, threshold, record=None,
                    light_share=None, light=()):
    S = static.forces
    if light_share is None:
        light_share = {"a_w": np.zeros(speeds.size), "dlc": np.zeros(speeds.size)}
    margin = np.min(min_total / S[None, :], axis=1)
    return VariantSweep(
        variant=variant,
        speeds=speeds,
        a_w=a_w,
        a_wf=a_wf,
        vdv=vdv,
        msdv=msdv,
        comfort=tuple(comfort_class(x) for x in a_w),
        dlc=dlc,
        worst_dlc=dlc.max(axis=1),
        imbalance_dynamic_rms=imb_dyn,
        imbalance_static=float((S[1] - S[2]) / static.mean_rear),
        min_total_load=min_total,
        tires_on_ground=np.all(min_total > 0, axis=1),
        comfort_ok=a_w < threshold,
        tire_margin=margin,
        static=static,
        limit=max_safe_speed(speeds, a_w, margin, threshold),
        record_duration=record,
        light_share=light_share,
        light_modes=tuple(light),
    )


def _random_sweep_variant(model, speeds, road_class, lo, hi, n_points, route_length, threshold) -> VariantSweep:
    spectra = random_road_spectra(model, road_class, speeds, lo, hi, n_points, CORE_OUTPUTS)
    static = static_axle_loads(model)
    S = static.forces
    tire = np.column_stack([spectra.rms(n) for n in ("F_t1", "F_t2", "F_t3")])
    a_w, a_wf = spectra.rms("Wk·a_z_s"), spectra.rms("Wf·a_z_s")
    T = route_length / speeds
    share = spectra.light_share()  # (n_s, n_ch); only the few grid cells of the light bands
    channel = {name: j for j, name in enumerate(spectra.channels)}
    light_share = {
        "a_w": share[:, channel["Wk·a_z_s"]],
        "dlc": share[:, [channel[n] for n in ("F_t1", "F_t2", "F_t3")]].max(axis=1),
    }
    return _variant_result(
        model.variant, speeds, a_w, a_wf,
        stationary_vdv(a_w, T), stationary_msdv(a_wf, T),
        tire / S[None, :], spectra.rms("F_t2−F_t3") / static.mean_rear,
        S[None, :] - 3.0 * tire, static, threshold, None, light_share, spectra.light_modes,
    )


def _random_sweep_on(model, road_class, speeds, lo, hi, n_points, route_length, threshold) -> VariantSweep:
    """:func:`_random_sweep_variant` with the road second, as :func:`_once` calls it."""
    return _random_sweep_variant(model, speeds, road_class, lo, hi, n_points, route_length, threshold)


def _profile_sweep_variant(model, road, speeds, dt, lead_time, settle_time, phase, threshold,
                           record_time=None) -> VariantSweep:
    """One crossing of a distance road at every speed, by FFT, from rest (:mod:`model._sweep_profile`)."""
    c = profile_crossings(model, road, speeds, dt, lead_time, settle_time, phase, record_time)
    return _variant_result(model.variant, speeds, c.a_w, c.a_wf, c.vdv, c.msdv, c.dlc, c.imbalance, c.min_total_load,
                           c.static, threshold, c.record, c.light_share, c.light_modes)


#: Sweeps of a variant already computed, newest last: (settings key, model, road, result).  The road is kept so
#: that an id in a key cannot be reused by another object.  A few dozen designs (a class on one server).
_SWEEPS: list[tuple] = []
_SWEEPS_KEPT = 32
_SWEEPS_LOCK = threading.Lock()


def _road_key(road):
    """A road by value when it is a value (a Bump, a seeded RandomRoad, a class letter), else by identity."""
    if isinstance(road, RandomRoad) and road.seed is None:
        return ("id", id(road))  # fresh entropy: equal fields, different roads
    try:
        hash(road)
    except TypeError:  # a ProfileRoad holds arrays
        return ("id", id(road))
    return ("value", road)


def _once(sweep, model, road, speeds, *args) -> VariantSweep:
    """``sweep(model, road, speeds, *args)``, computed once per model (by what it computes), road and settings.

    Every session showing a design on a road shares its sweep, and a parameter
    a variant does not read (k_Ls in 8dof) leaves that variant's sweep as it was
    (:meth:`~model.system.TruckModel.equivalent`).
    """
    key = (sweep.__name__, _road_key(road), tuple(np.asarray(speeds, float).tolist()), args)

    def found(entry) -> bool:
        k, m, r, _ = entry
        return k == key and (key[1][0] == "value" or r is road) and (m is model or m.equivalent(model))

    with _SWEEPS_LOCK:
        hit = next((i for i, entry in enumerate(_SWEEPS) if found(entry)), None)
        if hit is not None:
            entry = _SWEEPS.pop(hit)
            _SWEEPS.append(entry)
            return entry[3]
    result = sweep(model, road, speeds, *args)
    with _SWEEPS_LOCK:
        _SWEEPS.append((key, model, road, result))
        del _SWEEPS[:-_SWEEPS_KEPT]
    return result


def speed_sweep(
    parameters=None,
    variants: Sequence[str] = ("8dof", "9dof"),
    speeds=None,
    road="C",
    comfort_threshold: float = DEFAULT_COMFORT_THRESHOLD,
    route_length: float = 10_000.0,
    *,
    n_min: float | None = None,
    n_max: float | None = None,
    n_points: int = 2000,
    dt: float = 0.004,
    lead_time: float = 1.0,
    settle_time: float = 5.0,
    weighting_phase: str | None = None,
    record_time: float | None = None,
) -> SpeedSweep:
    """Seat comfort, motion sickness and tire loads of several variants over a range of speeds.

    Everything goes through the frequency domain: H_i(f) is computed once per
    variant; each speed changes only the axle delays s_i/v and the road
    spectrum.

    Random road (``road`` a class letter or a :class:`~model.road.RandomRoad`,
    of which only the class and band matter).  Stationary Gaussian response
    on the ISO 8608 band n_min..n_max (see
    :func:`~model.stochastic.random_road_response`): a_w = σ of the
    Wk-weighted seat acceleration, a_wf of the Wf-weighted one; over the
    travel time T = route_length / v, VDV = a_w·(3T)^¼ (Gaussian: E[a⁴] = 3σ⁴)
    and MSDV = a_wf·√T.  A tire counts as "on the ground" when S_i − 3σ_i > 0,
    i.e. DLC < 1/3 (a Gaussian load then drops below zero less than 0.13 % of
    the time).

    Road defined in distance (``road`` a :class:`~model.road.Bump` or
    :class:`~model.road.ProfileRoad`: anything with ``height_at`` and
    ``extent``).  The truck starts at rest on level road at the height where
    the feature starts, x_start = ``road.extent[0]``; axle 1 reaches x_start
    ``lead_time`` after the start at every speed (so a bump's own ``start``
    does not matter), and the record runs until ``settle_time`` after axle 3
    has left the feature, T_rec = lead_time + (feature length + s_3)/v +
    settle_time.  The road under axle 1 is sampled at ``dt`` for every speed
    and transformed by one FFT; the responses return to time by an inverse
    FFT, all speeds at once.  An exponential window e^{−σt} (wrap-around
    attenuated 1e-6) stops lightly damped ringing from wrapping onto the start
    of the periodic FFT record, which is padded 20 s beyond the longest
    record.  The ISO weightings are applied in the frequency domain:
    ``weighting_phase="zero"`` (default without ``record_time``) multiplies
    by ``|W(f)|``, a zero-phase, non-causal filter; ``"causal"`` (default with
    ``record_time``) by the complex analog W(j2πf), as an instrument would.
    The weighted energy, and so a_w and MSDV, is the same for both
    (Parseval); VDV (fourth power) depends on the phase.  VDV and
    MSDV are doses of the whole crossing; a_w = sqrt(weighted energy / T_rec).
    DLC, the imbalance and the minimum total tire load (lift-off when
    <= 0) are taken over the record.

    One record for sweep and run: with ``record_time`` every speed's record
    is exactly [0, record_time] (axle 1 still meets the feature at
    ``lead_time``; ``settle_time`` is not used), and every metric is taken
    over that record's samples t_k = k·dt <= record_time, as for a time
    simulation of that duration: a_w = sqrt(mean of the Wk-weighted seat
    acceleration²), a_wf likewise, VDV and MSDV sums over the record, DLC
    the record r.m.s. over S_i.  The weightings are then causal unless
    ``weighting_phase`` says otherwise: a record cut off at a fixed time
    keeps only what a causal filter has put into it (the zero-phase Wf
    differs by about 0.5 % over 25 s, VDV by 2 %).  So
    ``speed_sweep(p, ..., road=bump, record_time=duration,
    lead_time=start_time, dt=run_dt)`` gives, at the run's speed, the a_w,
    a_wf, VDV and MSDV of ``model.comfort.ride_comfort`` and the DLC of
    ``model.loads.tire_load_report`` of ``simulate`` on
    ``time_grid(duration, run_dt)`` (to a few 1e-4: the run's weightings are
    digital filters).  A record shorter than the crossing cuts it off, as
    the run would.  Without ``record_time`` (the default) the record ends
    ``settle_time`` after axle 3 leaves the feature and a_w is the weighted
    energy of the whole crossing over that duration.

    Light damping.  Each :class:`VariantSweep` carries ``light_share``, the
    share of the variance (random road) or energy (profile) of a_w and of
    the tire loads (the worst tire) in the bands f_d·(1 ± 3ζ) of its lightly
    damped modes (ζ < 0.02), and ``light_flags``, that share >= 0.10.

    Parameters
    ----------
    parameters : TruckParameters, optional
        Default: the T810 estimate.
    variants : sequence of str
        Any of "8dof", "9dof-paper", "9dof", "10dof".
    speeds : array_like, optional
        Strictly increasing, m/s, in (0, 100]; default 50 speeds 2..30 m/s.
    road : str, RandomRoad, Bump or ProfileRoad
        ISO 8608 class "A".."H" (default "C"), a random road, or a road
        defined in distance.  A :class:`~model.road.TimeRoad` is the same at
        every speed and cannot be swept.
    comfort_threshold : float
        a_w limit, m/s² (default 0.63, top of "a little uncomfortable").
    route_length : float
        Random road: distance driven for VDV/MSDV, m, in (0, 1e7].
    n_min, n_max : float, optional
        Class letter: spatial band, cycles/m (default ISO 8608's
        0.011..2.83).  A RandomRoad carries its own band: do not give them.
    n_points : int
        Random road: log-grid points over the swept band, in [200, 200000].
    dt : float
        Profile: sampling step, s, in (0, 0.02].
    lead_time, settle_time : float
        Profile: time before axle 1 meets the feature and after axle 3
        leaves it, s, in [0, 600].
    weighting_phase : {"zero", "causal"}, optional
        Profile: how the weightings are applied (see above); default "zero",
        or "causal" with ``record_time``.
    record_time : float, optional
        Profile: the record length of every speed, s, in [dt, 3600]
        (default: lead_time + crossing + settle_time).  Not for a random road.

    Returns
    -------
    SpeedSweep
        ``sweep["9dof"].a_w``, ``.worst_dlc``, ``.limit.speed``, ...

    Raises
    ------
    ValueError
        For a bad argument (the message names it), an unknown variant, a
        road that cannot be swept in speed, or, on a random road, an undamped
        mode (ζ < 1e-6) inside the road's band, whose variance is infinite
        (see :func:`model.modal.check_random_road_damping`).
    """
    from .parameters import TruckParameters
    from .system import build_model

    start = time.perf_counter()
    parameters = TruckParameters() if parameters is None else parameters
    if isinstance(variants, str):
        variants = (variants,)
    variants = tuple(dict.fromkeys(variants))
    if not variants:
        raise ValueError("variants must name at least one variant")
    v = _checks.speeds(np.linspace(2.0, 30.0, 50) if speeds is None else speeds)
    threshold = _checks.positive(comfort_threshold, "comfort_threshold", "m/s²", 100.0)
    models = {name: build_model(parameters, name) for name in variants}

    if isinstance(road, (str, RandomRoad)):
        if record_time is not None:
            raise ValueError("record_time applies to a road defined in distance (Bump, ProfileRoad); "
                             "a random-road sweep is stationary (its VDV/MSDV use route_length)")
        cls, lo, hi = random_road_band(road, n_min, n_max)
        road = road if isinstance(road, RandomRoad) else cls
        n_points = _checks.integer(n_points, "n_points", *N_POINTS_RANGE)
        route = _checks.positive(route_length, "route_length", "m", 1e7)
        kind = "random road"
        results = {
            name: _once(_random_sweep_on, m, cls, v, lo, hi, n_points, route, threshold) for name, m in models.items()
        }
    elif isinstance(road, DistanceRoad):
        dt = _checks.positive(dt, "dt", "s", 0.02)
        lead_time = _checks.nonnegative(lead_time, "lead_time", "s", 600.0)
        settle_time = _checks.nonnegative(settle_time, "settle_time", "s", 600.0)
        if weighting_phase is None:
            weighting_phase = "zero" if record_time is None else "causal"
        _checks.choice(weighting_phase, "weighting_phase", ("zero", "causal"))
        if record_time is not None:
            record_time = _checks.number(record_time, "record_time", "s", low=dt, high=MAX_RECORD_TIME)
        route, kind = None, "profile"
        results = {
            name: _once(_profile_sweep_variant, m, road, v, dt, lead_time, settle_time, weighting_phase, threshold, record_time)
            for name, m in models.items()
        }
    elif isinstance(road, TimeRoad):
        raise ValueError("road: a time-history road (TimeRoad) is the same at every speed and cannot be swept in speed")
    else:
        raise ValueError(
            f"road must be an ISO 8608 class letter 'A'..'H', a RandomRoad, or a road defined in distance "
            f"(Bump, ProfileRoad); got {road!r}"
        )
    return SpeedSweep(
        speeds=v,
        road=road,
        kind=kind,
        comfort_threshold=threshold,
        route_length=route,
        results=results,
        elapsed=time.perf_counter() - start,
    )
