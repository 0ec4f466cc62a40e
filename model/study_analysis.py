"""Analyses of a study's table: elasticities, Sobol indices, Monte Carlo comparison of two variants.

Each takes the DataFrame of :func:`model.study.evaluate_designs` (one row per
design and variant) and the checked :class:`~model.study.Study`, and returns a
tidy DataFrame.

Pure numerics: numpy, pandas, SALib.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .metrics import METRICS

__all__ = ["elasticities", "sobol_indices", "monte_carlo_summary"]


def elasticities(results: pd.DataFrame, study) -> pd.DataFrame:
    """∂ln metric/∂ln p at the base design by central differences (rows: variant, parameter, metric).

    ``elasticity`` = (m₊ − m₋)/(2h·m₀) with p₊,₋ = p₀(1 ± h).  A parameter whose
    base value is 0 (e.g. c_piv) has no elasticity; its row gives instead the
    one-sided change per step of h times its study range, as ``per_range``
    (the change of ln m over the whole range, linearized), and ``kind`` says which.
    A metric that is 0 at the base design (e.g. ``road_friendly``) has neither: NaN.

    Parameters
    ----------
    results : DataFrame
        The table of :func:`evaluate_designs` for the designs of ``study`` (method ``"local"``).
    study : Study
        The study that made the designs.
    """
    names = [p.name for p in study.parameters]
    h = study.rel_step
    rows = []
    for variant, group in results.groupby("variant", sort=False):
        group = group.sort_values("design")
        base = group.iloc[0]
        for j, name in enumerate(names):
            plus, minus = group.iloc[1 + 2 * j], group.iloc[2 + 2 * j]
            zero = base[name] == 0.0
            for metric in study.metrics:
                m0, mp, mm = (np.float64(row[metric]) for row in (base, plus, minus))
                with np.errstate(divide="ignore", invalid="ignore"):
                    if zero:
                        value = (mp - m0) / (h * m0)  # d ln m per unit fraction of the range
                    else:
                        value = (mp - mm) / (2.0 * h * m0)
                value = float(value) if np.isfinite(value) else np.nan  # a metric that is 0 at the base has no elasticity
                rows.append({"variant": variant, "parameter": name, "metric": metric, "base_value": float(base[name]),
                             "metric_value": float(m0), "elasticity": np.nan if zero else value,
                             "per_range": value if zero else np.nan, "kind": "per range" if zero else "elasticity"})
    return pd.DataFrame(rows)


def sobol_indices(results: pd.DataFrame, study) -> pd.DataFrame:
    """Sobol S1 and ST with 95 % confidence intervals per variant and metric (SALib, Saltelli's estimators).

    Designs that could not be evaluated (NaN) make the indices of that metric NaN.

    Parameters
    ----------
    results : DataFrame
        The table of :func:`evaluate_designs` for the designs of ``study`` (method ``"sobol"``).
    study : Study
        The study that made the designs.
    """
    from SALib.analyze import sobol

    names = [p.name for p in study.parameters]
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    rows = []
    for variant, group in results.groupby("variant", sort=False):
        group = group.sort_values("design")
        for metric in study.metrics:
            y = group[metric].to_numpy(dtype=float)
            if not np.all(np.isfinite(y)) or np.ptp(y) == 0.0:
                si = {k: np.full(len(names), np.nan) for k in ("S1", "S1_conf", "ST", "ST_conf")}
            else:
                si = sobol.analyze(problem, y, calc_second_order=False, conf_level=0.95, seed=study.seed)
            for j, name in enumerate(names):
                rows.append({"variant": variant, "metric": metric, "parameter": name,
                             **{k: float(si[k][j]) for k in ("S1", "S1_conf", "ST", "ST_conf")}})
    return pd.DataFrame(rows)


def monte_carlo_summary(results: pd.DataFrame, study) -> pd.DataFrame:
    """Distribution of each metric for A and B (the study's two variants, on the same designs) and of B − A.

    ``p_b_better`` is the share of designs where B is better (the metric's sense,
    :attr:`model.metrics.Metric.sense`), with its binomial standard error
    ``p_b_better_se``; NaN designs are left out and counted in ``n_failed``.

    Parameters
    ----------
    results : DataFrame
        The table of :func:`evaluate_designs` for the designs of ``study`` (two variants, the same designs).
    study : Study
        The study that made the designs; its two ``variants`` are A and B.
    """
    a_name, b_name = study.variants
    a = results[results["variant"] == a_name].set_index("design").sort_index()
    b = results[results["variant"] == b_name].set_index("design").sort_index()
    rows = []
    for metric in study.metrics:
        ma, mb = a[metric].to_numpy(float), b[metric].to_numpy(float)
        ok = np.isfinite(ma) & np.isfinite(mb)
        diff = mb[ok] - ma[ok]
        better = METRICS[metric].better(ma[ok], mb[ok])
        n = int(ok.sum())
        p = float(better.mean()) if n and METRICS[metric].sense else np.nan
        row = {"metric": metric, "A": a_name, "B": b_name, "n": n, "n_failed": int((~ok).sum())}
        for label, values in (("A", ma[ok]), ("B", mb[ok]), ("B-A", diff)):
            q = np.percentile(values, [5, 50, 95]) if n else [np.nan] * 3
            row.update({f"{label} mean": float(values.mean()) if n else np.nan, f"{label} std": float(values.std(ddof=1)) if n > 1 else np.nan,
                        f"{label} p5": q[0], f"{label} median": q[1], f"{label} p95": q[2]})
        row["p_b_better"] = p
        row["p_b_better_se"] = float(np.sqrt(p * (1 - p) / n)) if n and np.isfinite(p) else np.nan
        rows.append(row)
    return pd.DataFrame(rows)
