"""Friction by Gaussian closure against the nonlinear time domain: the tables of docs/nonlinear.md.

Run: ``python examples/closure_validation.py [--designs 20] [--seeds 8] [--duration 300] [--out docs/closure_validation.csv]``
(about 20 minutes on 2 cores; prints Markdown, writes every case to the CSV).

The truth is :func:`model.simulate_nonlinear` with friction on and bump stops
and lift-off off (Gaussian closure represents neither), dt = 1 ms, on
``--seeds`` independent ISO 8608 roads of ``--duration`` s each after 5 s of
settling.  The sampling error of each r.m.s. is the seeds' standard error;
the tables give its largest value.  The prediction is
:func:`model.design_metrics` with ``model="friction"``, the batched path a
design study takes; the plain linear model is beside it.

Designs: a Latin hypercube (seed 2026) over every plausible range of the
parameter table, the same designs in 8dof and 9dof; roads ISO C and D at 5,
10 and 15 m/s.  Metrics: seat a_w (ISO 2631-1 Wk), DLC of each axle (the
r.m.s. dynamic tire load over the static load) and the largest r.m.s.
suspension travel (wheel towards the chassis above it).  A case whose linear
model has a tire off the road more than 1 % of the time (DLC > 0.43) is
flagged: the Gaussian answer is only indicative there.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import qmc

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model import (
    RandomRoad,
    TruckParameters,
    axle_positions,
    build_model,
    design_metrics,
    plausible_ranges,
    ride_comfort,
    simulate_nonlinear,
    static_axle_loads,
    time_grid,
)

VARIANTS = ("8dof", "9dof")
ROADS = ("C", "D")
SPEEDS = (5.0, 10.0, 15.0)
METRICS = ("a_w", "dlc1", "dlc2", "dlc3", "travel_rms")
SETTLE = 5.0
DT = 1e-3
LIFTOFF_DLC = 0.43  # P(F_static + F_t < 0) = Φ(−1/DLC) > 1 %


def draw_designs(n: int, seed: int = 2026) -> pd.DataFrame:
    """n designs valid in both variants, a Latin hypercube over the plausible ranges."""
    ranges = plausible_ranges()
    names = list(ranges)
    lo, hi = np.array([ranges[k][0] for k in names]), np.array([ranges[k][1] for k in names])
    rows, sampler = [], qmc.LatinHypercube(d=len(names), seed=seed)
    while len(rows) < n:
        for unit in sampler.random(n):
            values = dict(zip(names, lo + unit * (hi - lo)))
            try:
                for variant in VARIANTS:
                    build_model(TruckParameters(**values), variant)
            except ValueError:
                continue
            rows.append(values)
    return pd.DataFrame(rows[:n])


def time_domain(job) -> dict:
    """The nonlinear (friction only) r.m.s. metrics of one design, variant, road and speed: mean and standard error over the seeds."""
    values, variant, road_class, speed, seeds, duration = job
    model = build_model(TruckParameters(**values), variant)
    positions = axle_positions(model.values)
    static = static_axle_loads(model).forces
    t = time_grid(duration + SETTLE, DT)
    kept = t >= SETTLE
    per_seed = []
    for seed in range(1, seeds + 1):
        road = RandomRoad(road_class, seed, (duration + SETTLE) * speed + 100.0)
        r = simulate_nonlinear(model, t, road.inputs(t, speed, positions), friction=True, bump_stops=False, lift_off=False)
        y = r.outputs(["F_t1", "F_t2", "F_t3", "z_w1", "z_ch_a1", "z_w2", "z_ch_a2", "z_w3", "z_ch_a3"])[kept]
        dlc = np.sqrt(np.mean(y[:, :3] ** 2, axis=0)) / static
        travel = max(np.sqrt(np.mean((y[:, 3 + 2 * i] - y[:, 4 + 2 * i]) ** 2)) for i in range(3))
        per_seed.append([ride_comfort(t, r["a_z_s"], settle_time=SETTLE).a_w, *dlc, travel])
    per_seed = np.array(per_seed)
    mean = per_seed.mean(axis=0)
    error = per_seed.std(axis=0, ddof=1) / np.sqrt(seeds) / mean
    return {**{m: v for m, v in zip(METRICS, mean)}, **{f"{m}_sampling": e for m, e in zip(METRICS, error)}}


def main(argv=None) -> pd.DataFrame:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=20)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "closure_validation.csv"))
    args = parser.parse_args(argv)
    designs = draw_designs(args.designs)
    cases, jobs = [], []
    for variant in VARIANTS:
        for road_class in ROADS:
            for speed in SPEEDS:
                columns = {k: designs[k].to_numpy() for k in designs}
                friction = design_metrics(columns, variant, metrics=list(METRICS), road_class=road_class, speed=speed, model="friction")
                linear = design_metrics(columns, variant, metrics=list(METRICS), road_class=road_class, speed=speed)
                for d in range(len(designs)):
                    cases.append({"design": d, "variant": variant, "road": road_class, "speed": speed,
                                  **{f"{m}_closure": friction[m][d] for m in METRICS}, **{f"{m}_linear": linear[m][d] for m in METRICS},
                                  "error": friction["error"][d]})
                    jobs.append((designs.iloc[d].to_dict(), variant, road_class, speed, args.seeds, args.duration))
    with ProcessPoolExecutor(args.workers) as pool:
        truth = list(pool.map(time_domain, jobs, chunksize=4))
    table = pd.DataFrame([{**c, **{f"{k}_time" if not k.endswith("_sampling") else k: v for k, v in t.items()}} for c, t in zip(cases, truth)])
    for m in METRICS:
        table[f"{m}_closure_err"] = table[f"{m}_closure"] / table[f"{m}_time"] - 1
        table[f"{m}_linear_err"] = table[f"{m}_linear"] / table[f"{m}_time"] - 1
    table["liftoff_flag"] = table[["dlc1_linear", "dlc2_linear", "dlc3_linear"]].max(axis=1) > LIFTOFF_DLC
    table.to_csv(args.out, index=False, float_format="%.6g")
    report(table, args)
    return table


def report(table: pd.DataFrame, args) -> None:
    flagged = table["liftoff_flag"]
    ok = table[~flagged]
    print(f"{len(table)} cases ({args.designs} designs × {len(VARIANTS)} variants × {len(ROADS)} roads × {len(SPEEDS)} speeds), "
          f"{args.seeds} seeds × {args.duration:g} s each; {int(flagged.sum())} flagged (linear DLC > {LIFTOFF_DLC}).\n")
    print("| metric | closure: median abs error | closure: worst abs error | linear: median abs error | largest sampling error |")
    print("|---|---|---|---|---|")
    for m in METRICS:
        c, lin, s = ok[f"{m}_closure_err"].abs(), ok[f"{m}_linear_err"].abs(), table[f"{m}_sampling"]
        print(f"| {m} | {100 * c.median():.2f} % | {100 * c.max():.2f} % | {100 * lin.median():.2f} % | {100 * s.max():.2f} % |")
    print("\n| variant | road | v [m/s] | worst closure error (metric) | median over designs and metrics | flagged |")
    print("|---|---|---|---|---|---|")
    for (variant, road, speed), group in table.groupby(["variant", "road", "speed"]):
        good = group[~group["liftoff_flag"]]
        errs = good[[f"{m}_closure_err" for m in METRICS]].abs()
        worst = errs.max().idxmax() if len(good) else None
        print(f"| {variant} | {road} | {speed:g} | "
              + (f"{100 * errs.max().max():.2f} % ({worst.removesuffix('_closure_err')})" if worst else "–")
              + f" | {100 * np.nanmedian(errs.to_numpy()):.2f} % | {int(group['liftoff_flag'].sum())} |")
    long = ok.melt(id_vars=["design", "variant", "road", "speed"], value_vars=[f"{m}_closure_err" for m in METRICS], var_name="metric", value_name="err")
    long["abs"] = long["err"].abs()
    print("\nWorst five cases (not flagged):\n")
    print("| design | variant | road | v [m/s] | metric | closure error |")
    print("|---|---|---|---|---|---|")
    for _, row in long.nlargest(5, "abs").iterrows():
        print(f"| {row.design} | {row.variant} | {row.road} | {row.speed:g} | {row.metric.removesuffix('_closure_err')} | {100 * row.err:+.2f} % |")


if __name__ == "__main__":
    main()
