"""Design studies: many designs, both variants, one table of metrics.

A :class:`Study` names the parameters that vary (with ranges, by default
their plausible range from the parameter table), the variants, the road and
speed, the metrics and the method:

* ``"grid"``: a full-factorial grid (1-D sweeps, 2-D maps, ...);
* ``"local"``: elasticities ∂ln metric/∂ln p at the base design;
* ``"sobol"``: Sobol first-order and total indices with confidence intervals (SALib);
* ``"monte_carlo"``: the distribution of each metric and of B − A over the
  ranges, and the probability that B beats A;
* ``"pareto"``: random designs and the non-dominated set of two metrics.

:func:`run_study` evaluates the designs in chunks (vectorized over the
designs of a chunk, :func:`model.metrics.design_metrics`): in this process by
default, or on a Dask cluster (``client=``, ``scheduler=`` or ``workers=``).
Each chunk is evaluated the same way wherever it runs, so the results are
identical.  The result is a pandas DataFrame, one row per design and variant,
with the study and the package version in ``DataFrame.attrs``.

Pure numerics: numpy, pandas, scipy, SALib; Dask only when asked for.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import asdict, dataclass, field, replace
from importlib import metadata
from typing import Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from . import _checks
from .metrics import METRICS, bump_road, design_metrics, metric_names
from .parameters import SPECS_BY_NAME, TruckParameters, check_values
from .roughness import ISO8608_N_MAX, ISO8608_N_MIN
from .spectral import random_road_band
from .variants import VARIANT_NAMES

__all__ = [
    "StudyParameter", "Study", "StudyResult", "STUDY_METHODS", "DERIVED_PARAMETERS", "MAX_DESIGNS",
    "run_study", "evaluate_designs", "evaluate_chunk", "pareto_front", "load_study", "write_results", "package_version",
]

#: The methods of a :class:`Study`: a full grid, local elasticities, Sobol indices, a Monte Carlo and a Pareto front.
STUDY_METHODS = ("grid", "local", "sobol", "monte_carlo", "pareto")
#: A study evaluates at most this many designs per variant (a session's bound in the dashboard is lower).
MAX_DESIGNS = 10_000_000
#: Study parameters that are not table rows: (unit, plausible range, meaning).
DERIVED_PARAMETERS = {
    "l_Ls": ("m", (0.45, 0.8), "walking-beam half-length (s_3 − s_2)/2, axles moved about the fixed pivot s_p"),
}


def package_version() -> str:
    """The installed tandem-ride version (the source tree's when not installed)."""
    try:
        return metadata.version("tandem-ride")
    except metadata.PackageNotFoundError:  # pragma: no cover - run from a bare checkout
        return "0.1.0+source"


@dataclass(frozen=True)
class StudyParameter:
    """A parameter that varies: its range, its grid size and its scale ("linear" or "log").

    Parameters
    ----------
    name : str
        A parameter of :data:`PARAMETER_SPECS` or of :data:`DERIVED_PARAMETERS` (``l_Ls``).
    low, high : float, optional
        The range, in the parameter's unit; default its plausible range.
    n : int, default 21
        Grid points of a ``"grid"`` study, 2..1000.
    scale : {"linear", "log"}, default "linear"
        Grid spacing and sampling: uniform, or log-uniform (needs low > 0).
    """

    name: str
    low: float | None = None
    high: float | None = None
    n: int = 21
    scale: str = "linear"

    def resolved(self) -> "StudyParameter":
        """With the range filled in from the parameter table's plausible range, and checked."""
        if self.name in DERIVED_PARAMETERS:
            unit, plausible, _ = DERIVED_PARAMETERS[self.name]
        elif self.name in SPECS_BY_NAME:
            spec = SPECS_BY_NAME[self.name]
            unit, plausible = spec.unit, spec.plausible
        else:
            known = sorted([*SPECS_BY_NAME, *DERIVED_PARAMETERS])
            raise ValueError(f"unknown study parameter {self.name!r}; known: {', '.join(known)}")
        low = plausible[0] if self.low is None else float(self.low)
        high = plausible[1] if self.high is None else float(self.high)
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"{self.name}: the range must be finite with low < high; got {low!r} .. {high!r} {unit}")
        if self.scale not in ("linear", "log"):
            raise ValueError(f"{self.name}: scale must be 'linear' or 'log'; got {self.scale!r}")
        if self.scale == "log" and not low > 0:
            raise ValueError(f"{self.name}: a log scale needs low > 0; got {low!r} {unit}")
        if not (isinstance(self.n, (int, np.integer)) and 2 <= self.n <= 1000):
            raise ValueError(f"{self.name}: n must be an integer in [2, 1000]; got {self.n!r}")
        return replace(self, low=low, high=high)

    def grid(self) -> np.ndarray:
        p = self.resolved()
        return np.geomspace(p.low, p.high, p.n) if p.scale == "log" else np.linspace(p.low, p.high, p.n)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map [0, 1] samples onto the range (uniform, or log-uniform on a log scale)."""
        p = self.resolved()
        if p.scale == "log":
            return np.exp(np.log(p.low) + u * (np.log(p.high) - np.log(p.low)))
        return p.low + u * (p.high - p.low)


@dataclass(frozen=True)
class Study:
    """What to evaluate: the designs, the variants, the road and the metrics.

    Parameters
    ----------
    parameters : sequence of StudyParameter (or mappings of its fields)
        The parameters that vary, each with its range (default: its plausible range).
    method : {"grid", "local", "sobol", "monte_carlo", "pareto"}
        How the designs are made and analysed (see :data:`STUDY_METHODS` and the module docstring).
    variants : sequence of str
        The variants each design is evaluated in (default ``("8dof", "9dof")``; side A first).
    metrics : sequence of str
        Names from :data:`METRICS`.
    road_class : str
        ISO 8608 class letter, A..H, of the random road.
    speed : float
        Driving speed on the random road, m/s.
    n_min, n_max : float
        The road's band of spatial frequencies, cycles/m.
    duration_h : float
        Exposure for VDV and MSDV, hours.
    limit_speeds : sequence of float, optional
        Strictly increasing speeds (m/s) over which the metric ``v_max`` is found.
    base : mapping, optional
        Values of the parameters that do not vary (default: the T810 estimates).
    bump : mapping, optional
        The bump metrics' bump: ``height``, ``ramp_length``, ``plateau_length`` (m)
        and ``speed`` (m/s); default :data:`model.metrics.DEFAULT_BUMP`.
    samples : int
        Random designs (monte_carlo, pareto), or the Sobol base sample N (N·(D + 2) designs).
    seed : int
        Seed of the random and Sobol designs.
    rel_step : float
        Relative step of the local central differences.

    :meth:`check` raises ``ValueError`` naming a bad field and its allowed values.
    """

    parameters: tuple[StudyParameter, ...]
    method: str = "grid"
    variants: tuple[str, ...] = ("8dof", "9dof")
    metrics: tuple[str, ...] = ("a_w", "road_stress", "dlc_max", "liftoff_margin")
    road_class: str = "C"
    speed: float = 15.0
    n_min: float = ISO8608_N_MIN
    n_max: float = ISO8608_N_MAX
    duration_h: float = 8.0
    limit_speeds: tuple[float, ...] | None = None
    base: Mapping[str, float] = field(default_factory=dict)
    bump: Mapping[str, float] = field(default_factory=dict)
    samples: int = 1000
    seed: int = 1
    rel_step: float = 1e-3

    def __post_init__(self):
        object.__setattr__(self, "parameters", tuple(StudyParameter(**p) if isinstance(p, Mapping) else p for p in self.parameters))
        object.__setattr__(self, "variants", tuple(self.variants))
        object.__setattr__(self, "metrics", tuple(self.metrics))
        object.__setattr__(self, "base", dict(self.base))
        object.__setattr__(self, "bump", dict(self.bump))
        if self.limit_speeds is not None:
            object.__setattr__(self, "limit_speeds", tuple(float(v) for v in self.limit_speeds))

    def check(self) -> "Study":
        """Raise ValueError for a study that cannot run; return the study with its ranges resolved."""
        if self.method not in STUDY_METHODS:
            raise ValueError(f"method must be one of {', '.join(STUDY_METHODS)}; got {self.method!r}")
        if not self.parameters:
            raise ValueError("a study needs at least one parameter to vary")
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise ValueError(f"each study parameter may appear once; got {names}")
        if "l_Ls" in names and ({"s_2", "s_3"} & set(names)):
            raise ValueError("l_Ls moves s_2 and s_3: vary either l_Ls or s_2/s_3, not both")
        if not self.variants:
            raise ValueError("a study needs at least one variant")
        if self.method in ("monte_carlo",) and len(self.variants) != 2:
            raise ValueError(f"monte_carlo compares two variants (A, B); got {list(self.variants)}")
        unknown = [m for m in self.metrics if m not in METRICS]
        if unknown or not self.metrics:
            raise ValueError(f"unknown or no metric(s) {unknown}; known: {', '.join(METRICS)}")
        if self.method == "pareto" and len(self.metrics) < 2:
            raise ValueError("a Pareto study needs two metrics (x and y)")
        if not (isinstance(self.samples, (int, np.integer)) and 2 <= self.samples <= MAX_DESIGNS):
            raise ValueError(f"samples must be an integer in [2, {MAX_DESIGNS}]; got {self.samples!r}")
        if not 1e-6 <= self.rel_step <= 0.1:
            raise ValueError(f"rel_step must be in [1e-6, 0.1]; got {self.rel_step!r}")
        unknown = [v for v in self.variants if v not in VARIANT_NAMES]
        if unknown:
            raise ValueError(f"unknown variant(s) {unknown}; choose from {', '.join(VARIANT_NAMES)}")
        # the road, the exposure and the bump as design_metrics reads them: refused here, never rows of NaN
        _checks.speed(self.speed)
        random_road_band(self.road_class, self.n_min, self.n_max)
        _checks.positive(self.duration_h, "duration_h", "h")
        if self.limit_speeds is not None:
            if len(_checks.speeds(self.limit_speeds, "limit_speeds")) < 2:
                raise ValueError(f"limit_speeds must be at least two speeds; got {list(self.limit_speeds)}")
        metric_names(self.metrics, self.limit_speeds)
        bump_road(self.bump)
        values = TruckParameters(**self.base).values()  # ValueError names a bad override
        resolved = tuple(p.resolved() for p in self.parameters)
        for p in resolved:
            _check_range(p, values, self.variants)
        return replace(self, parameters=resolved)

    def to_dict(self) -> dict:
        """A JSON-ready description (the provenance stored with the results)."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: Mapping) -> "Study":
        """From :meth:`to_dict`'s form or a TOML file's tables (``[parameters.NAME]``, ``[road]``, ``[base]``)."""
        data = dict(data)
        params = data.pop("parameters", {})
        if isinstance(params, Mapping):  # TOML: [parameters.k_Ls] low = ..
            params = [{"name": name, **dict(spec)} for name, spec in params.items()]
        road = data.pop("road", {})
        for key, target in (("class", "road_class"), ("speed", "speed"), ("n_min", "n_min"), ("n_max", "n_max")):
            if key in road:
                data[target] = road[key]
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown study field(s) {unknown}; known: {', '.join(sorted(known))}")
        return cls(parameters=tuple(params), **data)

    def designs(self) -> pd.DataFrame:
        """The designs of the method, one row each (columns: the study parameters)."""
        study = self.check()
        params = study.parameters
        rng = np.random.default_rng(study.seed)
        names = [p.name for p in params]
        if study.method == "grid":
            axes = np.meshgrid(*[p.grid() for p in params], indexing="ij")
            table = {n: a.ravel() for n, a in zip(names, axes)}
        elif study.method == "local":
            base = _base_values(study)
            rows = [base]
            for n in names:
                for sign in (+1, -1):
                    rows.append({**base, n: _stepped(base[n], sign, study.rel_step, n, study)})
            table = {n: np.array([r[n] for r in rows]) for n in names}
        elif study.method == "sobol":
            from SALib.sample import sobol as sobol_sample

            u = sobol_sample.sample(_salib_problem(names), study.samples, calc_second_order=False, seed=study.seed)
            table = {n: p.from_unit(u[:, j]) for j, (n, p) in enumerate(zip(names, params))}
        else:  # monte_carlo, pareto: independent uniform samples over the ranges
            u = rng.random((study.samples, len(params)))
            table = {n: p.from_unit(u[:, j]) for j, (n, p) in enumerate(zip(names, params))}
        frame = pd.DataFrame(table)
        if len(frame) > MAX_DESIGNS:
            raise ValueError(f"the study has {len(frame)} designs; at most {MAX_DESIGNS} are allowed")
        frame.index.name = "design"
        return frame


def _check_range(parameter: StudyParameter, values: Mapping[str, float], variants: Sequence[str]) -> None:
    """ValueError when an end of ``parameter``'s range (the others at ``values``) is a design no variant can build."""
    ends = pd.DataFrame({parameter.name: [parameter.low, parameter.high]})
    columns = _parameter_columns(ends, values)
    for i, end in enumerate((parameter.low, parameter.high)):
        design = {**values, **{name: float(column[i]) for name, column in columns.items()}}
        try:
            for variant in variants:
                check_values(design, variant)
        except ValueError as err:
            raise ValueError(f"{parameter.name}: the range {parameter.low:g} .. {parameter.high:g} reaches a design "
                             f"the model cannot build, at {end:g}: {err}") from None


def _base_values(study: Study) -> dict[str, float]:
    values = TruckParameters(**study.base).values()
    values["l_Ls"] = 0.5 * (values["s_3"] - values["s_2"])
    return values


def _stepped(value: float, sign: int, rel_step: float, name: str, study: Study) -> float:
    if value != 0.0:
        return value * (1.0 + sign * rel_step)
    # a zero default (e.g. c_piv): step by the same fraction of the study range
    p = next(p for p in study.parameters if p.name == name)
    return value + sign * rel_step * (p.high - p.low) if sign > 0 else value


def _salib_problem(names: Sequence[str]) -> dict:
    return {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}


def _parameter_columns(designs: pd.DataFrame, base: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The designs as TruckParameters columns (l_Ls becomes s_2, s_3 about the base pivot)."""
    columns = {n: designs[n].to_numpy(dtype=float) for n in designs.columns if n != "l_Ls"}
    if "l_Ls" in designs.columns:
        values = TruckParameters(**base).values()
        pivot = 0.5 * (values["s_2"] + values["s_3"])
        half = designs["l_Ls"].to_numpy(dtype=float)
        columns["s_2"], columns["s_3"] = pivot - half, pivot + half
    return columns


def evaluate_chunk(designs: pd.DataFrame, study: Study) -> pd.DataFrame:
    """Metrics of a chunk of designs for every variant of the study: the unit of work of :func:`run_study`."""
    columns = _parameter_columns(designs, study.base)
    frames = []
    for variant in study.variants:
        metrics = design_metrics(
            columns, variant, base=TruckParameters(**study.base), metrics=study.metrics, road_class=study.road_class,
            speed=study.speed, n_min=study.n_min, n_max=study.n_max, duration_h=study.duration_h,
            limit_speeds=study.limit_speeds, bump=study.bump,
        )
        frame = designs.copy()
        frame.insert(0, "variant", variant)
        for name, values in metrics.items():
            frame[name] = values
        frames.append(frame)
    return pd.concat(frames)


def evaluate_designs(
    designs: pd.DataFrame,
    study: Study,
    *,
    chunk_size: int = 2000,
    client=None,
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> pd.DataFrame:
    """Evaluate ``designs`` in chunks of ``chunk_size``, here or on a Dask ``client``.

    ``progress(done, total)`` is called after each chunk; when ``cancelled()``
    turns true, no further chunk starts (Dask: the pending ones are cancelled)
    and the rows done so far are returned (``attrs["cancelled"]`` is True).
    Rows are ordered by variant, then design, whichever way the study runs.

    Parameters
    ----------
    designs : DataFrame
        One row per design, a column per study parameter (:meth:`Study.designs`).
    study : Study
        The variants and metrics to evaluate (checked here).
    chunk_size : int, default 2000
        Designs per chunk, 1..1,000,000.
    client : distributed.Client, optional
        Evaluate the chunks on this Dask cluster; default in this process.
    progress : callable (done, total), optional
        Called with the chunks done and their total after each chunk.
    cancelled : callable () -> bool, optional
        Polled between chunks; True stops the evaluation.
    """
    study = study.check()
    if not 1 <= chunk_size <= 1_000_000:
        raise ValueError(f"chunk_size must be in [1, 1000000]; got {chunk_size!r}")
    chunks = [designs.iloc[i : i + chunk_size] for i in range(0, len(designs), chunk_size)]
    parts: list[pd.DataFrame] = []
    stopped = False
    if client is None:
        for done, chunk in enumerate(chunks, 1):
            if cancelled is not None and cancelled():
                stopped = True
                break
            parts.append(evaluate_chunk(chunk, study))
            if progress is not None:
                progress(done, len(chunks))
    else:
        from distributed import as_completed

        # the chunks and the study go to the workers as data, not inside the task graph
        study_on_workers = client.scatter(study, broadcast=True)
        futures = client.map(evaluate_chunk, client.scatter(chunks), study=study_on_workers, pure=False)
        order = {f.key: i for i, f in enumerate(futures)}
        got: dict[int, pd.DataFrame] = {}
        for done, future in enumerate(as_completed(futures), 1):
            got[order[future.key]] = future.result()
            if progress is not None:
                progress(done, len(chunks))
            if cancelled is not None and cancelled():
                client.cancel([f for f in futures if not f.done()])
                stopped = True
                break
        parts = [got[i] for i in sorted(got)]
    if parts:
        frame = pd.concat(parts).reset_index()
    else:  # cancelled before the first chunk
        frame = pd.DataFrame(columns=["design", "variant", *designs.columns, *study.metrics, "error"])
    frame = frame.sort_values(["variant", "design"], kind="stable", key=_variant_order(study)).reset_index(drop=True)
    frame.attrs.update(study=study.to_dict(), version=package_version(), cancelled=stopped)
    return frame


def _variant_order(study: Study):
    rank = {v: i for i, v in enumerate(study.variants)}
    return lambda col: col.map(rank) if col.name == "variant" else col


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A study's table and its analysis.

    Attributes
    ----------
    study : Study
    results : DataFrame
        One row per design and variant: ``variant``, ``design``, the parameters, the metrics, ``error``.
    summary : DataFrame or None
        local: elasticities (metric × parameter, per variant); sobol: S1, S1_conf,
        ST, ST_conf; monte_carlo: per metric the distributions of A, B and
        B − A and P(B better); pareto: None (see ``front``).
    front : DataFrame or None
        pareto: the non-dominated rows of each variant.
    """

    study: Study
    results: pd.DataFrame
    summary: pd.DataFrame | None = None
    front: pd.DataFrame | None = None

    def to_dataframe(self) -> pd.DataFrame:
        """The study's designs as a tidy table with units: one row per design and variant.

        Returns
        -------
        pandas.DataFrame
            A copy of ``results`` (``design``, ``variant``, the study
            parameters, the metrics, ``error``), rows by variant then design;
            for a pareto study also ``on_front`` (bool: the row is on its
            variant's front, ``front``).  ``df.attrs`` keep ``study``,
            ``version`` and ``cancelled`` and add ``units``: every column's
            unit, from the parameter table (``PARAMETER_SPECS``, or
            ``DERIVED_PARAMETERS`` for ``l_Ls``) and :data:`~model.metrics.METRICS`
            ("-" dimensionless; "" for ``design``, ``variant``, ``error`` and
            ``on_front``).

        Examples
        --------
        A map of a metric over two parameters, one panel per variant::

            done = run_study(Study([StudyParameter("l_Ls", n=9), StudyParameter("c_piv", n=9)]))
            df = done.to_dataframe()
            df.hvplot.heatmap(x="l_Ls", y="c_piv", C="a_w", by="variant", subplots=True)  # import hvplot.pandas
            df.attrs["units"]["c_piv"]                                                    # 'N·m·s/rad'
        """
        frame = self.results.copy()
        if self.front is not None:
            frame["on_front"] = frame.index.isin(self.front.index)
        units = {}
        for column in frame.columns:
            if column in METRICS:
                units[column] = METRICS[column].unit
            elif column in DERIVED_PARAMETERS:
                units[column] = DERIVED_PARAMETERS[column][0]
            elif column in SPECS_BY_NAME:
                units[column] = SPECS_BY_NAME[column].unit
            else:  # design, variant, error, on_front
                units[column] = ""
        frame.attrs["units"] = units  # copy() gave the frame its own copy of the attrs
        return frame


def run_study(study: Study, *, client=None, scheduler: str | None = None, workers: int | None = None,
              chunk_size: int = 2000, progress=None, cancelled=None) -> StudyResult:
    """Make the designs of ``study``, evaluate them (here, or on Dask), and analyse them.

    Parameters
    ----------
    study : Study
    client : distributed.Client, optional
        Run the chunks on this cluster.
    scheduler : str, optional
        Address of a Dask scheduler to connect to (e.g. ``"tcp://10.0.0.5:8786"``).
    workers : int, optional
        Start a ``LocalCluster`` of this many single-threaded workers for the run.
    chunk_size, progress, cancelled :
        See :func:`evaluate_designs`.
    """
    study = study.check()
    designs = study.designs()
    if client is None and (scheduler is not None or workers is not None):
        from distributed import Client, LocalCluster

        if scheduler is not None:
            with Client(scheduler) as own:
                return run_study(study, client=own, chunk_size=chunk_size, progress=progress, cancelled=cancelled)
        with LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as own:
            return run_study(study, client=own, chunk_size=chunk_size, progress=progress, cancelled=cancelled)
    results = evaluate_designs(designs, study, chunk_size=chunk_size, client=client, progress=progress, cancelled=cancelled)
    if results.attrs.get("cancelled"):
        return StudyResult(study, results)
    from . import study_analysis as analysis

    if study.method == "local":
        return StudyResult(study, results, analysis.elasticities(results, study))
    if study.method == "sobol":
        return StudyResult(study, results, analysis.sobol_indices(results, study))
    if study.method == "monte_carlo":
        return StudyResult(study, results, analysis.monte_carlo_summary(results, study))
    if study.method == "pareto":
        x, y = study.metrics[:2]
        fronts = [group[pareto_front(group[x], group[y], METRICS[x].sense, METRICS[y].sense)] for _, group in results.groupby("variant", sort=False)]
        return StudyResult(study, results, front=pd.concat(fronts))
    return StudyResult(study, results)


def pareto_front(x, y, sense_x: str = "min", sense_y: str = "min") -> np.ndarray:
    """Mask of the non-dominated points of (x, y); NaN points are never on the front.

    A point is dominated when another is at least as good in both and better
    in one.  O(n log n): sort by x (best first), keep the points whose y beats
    every y before them.

    Parameters
    ----------
    x, y : array_like (n,)
        The two metrics of each point.
    sense_x, sense_y : {"min", "max"}, default "min"
        Whether smaller or larger is better, for x and for y.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of one length; got {x.shape} and {y.shape}")
    signs = []
    for sense, name in ((sense_x, "sense_x"), (sense_y, "sense_y")):
        if sense not in ("min", "max"):
            raise ValueError(f"{name} must be 'min' or 'max'; got {sense!r}")
        signs.append(1.0 if sense == "min" else -1.0)
    sx, sy = signs[0] * x, signs[1] * y
    ok = np.isfinite(sx) & np.isfinite(sy)
    index = np.flatnonzero(ok)
    order = index[np.lexsort((sy[index], sx[index]))]  # by x, ties by y
    mask = np.zeros(x.size, dtype=bool)
    best_x, best_y = np.inf, np.inf
    for i in order:
        if sy[i] < best_y:
            mask[i], best_x, best_y = True, sx[i], sy[i]
        elif sy[i] == best_y and sx[i] == best_x:
            mask[i] = True  # an exact copy of a front point: neither dominates the other
    return mask


def write_results(result: StudyResult, path: str) -> None:
    """Write a study's table: Parquet (the study, version and analysis in its metadata) or CSV plus a JSON sidecar.

    The Parquet file reads back with ``pandas.read_parquet``; its
    ``DataFrame.attrs`` hold ``study`` (the spec), ``version`` and, for the
    analysing methods, ``summary`` (records).
    """
    frame = result.results.copy()
    frame.attrs = dict(result.results.attrs)
    if result.summary is not None:
        frame.attrs["summary"] = json.loads(result.summary.to_json(orient="records"))
    if result.front is not None:
        frame["on_front"] = frame.index.isin(result.front.index)
    if path.endswith(".parquet"):
        frame.to_parquet(path, index=False)
    elif path.endswith(".csv"):
        frame.to_csv(path, index=False)
        with open(path[:-4] + ".json", "w") as handle:
            json.dump(frame.attrs, handle, indent=2)
    else:
        raise ValueError(f"--out must end in .parquet or .csv; got {path!r}")


def load_study(path: str) -> Study:
    """A :class:`Study` from a TOML file (see ``examples/study_beam.toml``).

    Parameters
    ----------
    path : str
        The TOML file; a bad file or field raises ``ValueError``.
    """
    with open(path, "rb") as handle:
        try:
            data = tomllib.load(handle)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"{path}: not valid TOML ({err})") from None
    return Study.from_dict(data).check()
