"""Design-study speed: the batched metrics against the one-design loop, and Dask workers.

    .venv/bin/python benchmarks/bench_study.py                 # loop vs batch, then 1 vs 2 Dask workers on 100,000 designs
    .venv/bin/python benchmarks/bench_study.py --designs 20000 # a shorter Dask run
    .venv/bin/python benchmarks/bench_study.py --skip-dask

1. Per design and core: ``build_model`` + ``random_road_response`` (the loop a
   study would otherwise run) against :func:`model.metrics.design_metrics` on
   batches, in the same run, for the random-road metrics, with the largest
   relative difference of the shared metrics (a_w, a_wf, DLC, pitch r.m.s.).
2. Friction by Gaussian closure (``design_metrics(..., model="friction")``)
   against the linear batch, per design, alternated in one run (the study
   metrics a_w, DLC, road stress, travel), 8dof and 9dof.
3. A Monte Carlo over 16 plausible ranges, both variants (2 evaluations per
   design), on a LocalCluster of 1 and of 2 single-threaded worker processes:
   the speed-up, and the estimate for 10⁷ designs on 32 workers.
Prints measured numbers only; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402

from model import TruckParameters, build_model, random_road_response  # noqa: E402
from model.metrics import METRIC_GROUPS, design_metrics  # noqa: E402
from model import Study, StudyParameter, run_study  # noqa: E402

# what build_model + random_road_response also gives (the suspension travel would add three channels)
ROAD_METRICS = [m for m in (*METRIC_GROUPS["ride"], *METRIC_GROUPS["tire loads and road"]) if m not in ("v_max", "travel_rms", "stop_probability")]
MC_PARAMETERS = ("m_ch", "I_ch", "m_w2", "m_w3", "k_Ls", "c_Ls", "c_piv", "k_s2", "k_s3", "c_s2", "c_s3",
                 "k_t2", "k_t3", "c_t2", "c_t3", "l_Ls")


def loop_vs_batch(n_loop: int = 200, n_batch: int = 2000) -> None:
    rng = np.random.default_rng(0)
    print("1. random-road metrics per design, one core (class C, 15 m/s)")
    for variant in ("8dof", "9dof"):
        designs = {"k_Ls": rng.uniform(2.5e5, 6.5e5, n_batch), "c_piv": rng.uniform(0, 2e4, n_batch),
                   "m_ch": rng.uniform(4500, 6600, n_batch), "k_t2": rng.uniform(8e5, 1.6e6, n_batch)}
        design_metrics({k: v[:4] for k, v in designs.items()}, variant, metrics=ROAD_METRICS)  # compile / warm
        t0 = time.perf_counter()
        loop = []
        for d in range(n_loop):
            m = build_model(TruckParameters(**{k: v[d] for k, v in designs.items()}), variant)
            r = random_road_response(m, "C", 15.0)
            loop.append([r.a_w, r.a_wf, *r.dlc, r.rms["th_ch"]])
        t_loop = (time.perf_counter() - t0) / n_loop
        t0 = time.perf_counter()
        out = design_metrics(designs, variant, metrics=ROAD_METRICS)
        t_batch = (time.perf_counter() - t0) / n_batch
        batch = np.column_stack([out[k][:n_loop] for k in ("a_w", "a_wf", "dlc1", "dlc2", "dlc3", "pitch_rms")])
        worst = float(np.max(np.abs(batch / np.array(loop) - 1)))
        print(f"   {variant}: loop {t_loop * 1e3:.2f} ms/design ({1 / t_loop:,.0f}/s), batch {t_batch * 1e3:.3f} ms/design "
              f"({1 / t_batch:,.0f}/s): {t_loop / t_batch:.1f}x faster; largest relative difference {worst:.1e}")


def friction_vs_linear(n_designs: int = 400, rounds: int = 3) -> None:
    from model import plausible_ranges

    rng = np.random.default_rng(1)
    designs = {k: rng.uniform(lo, hi, n_designs) for k, (lo, hi) in plausible_ranges().items()}
    metrics = ["a_w", "dlc_max", "road_stress", "travel_rms"]
    print(f"2. friction (Gaussian closure) vs linear, {n_designs} plausible designs, class C at 15 m/s, alternated x{rounds}")
    for variant in ("8dof", "9dof"):
        for model in ("linear", "friction"):  # compile / warm
            design_metrics({k: v[:4] for k, v in designs.items()}, variant, metrics=metrics, model=model)
        best = {"linear": np.inf, "friction": np.inf}
        for _ in range(rounds):
            for model in ("linear", "friction"):
                t0 = time.perf_counter()
                design_metrics(designs, variant, metrics=metrics, model=model)
                best[model] = min(best[model], (time.perf_counter() - t0) / n_designs)
        print(f"   {variant}: linear {best['linear'] * 1e3:.3f} ms/design, friction {best['friction'] * 1e3:.3f} ms/design: "
              f"{best['friction'] / best['linear']:.1f}x the linear cost (goal <= 10x)")


def dask_scaling(n_designs: int) -> None:
    study = Study([StudyParameter(n) for n in MC_PARAMETERS], method="monte_carlo", samples=n_designs, seed=2,
                  metrics=("a_w", "road_stress", "rear_wear", "dlc_max", "liftoff_margin"))
    print(f"3. Monte Carlo, {n_designs:,} designs x 2 variants, {len(MC_PARAMETERS)} parameters, chunks of 2000")
    times = {}
    results = {}
    for workers in (1, 2):
        run_study(Study([StudyParameter("m_ch", n=2)], variants=("9dof",)), workers=workers)  # workers start, kernels load
        t0 = time.perf_counter()
        results[workers] = run_study(study, workers=workers)
        times[workers] = time.perf_counter() - t0
        print(f"   {workers} worker(s): {times[workers]:.1f} s ({2 * n_designs / times[workers]:,.0f} evaluations/s)")
    same = results[1].results.drop(columns="error").equals(results[2].results.drop(columns="error"))
    print(f"   speed-up 1 -> 2 workers: {times[1] / times[2]:.2f}x; results identical: {same}")
    per_eval = times[1] / (2 * n_designs)
    estimate = 1e7 * 2 * per_eval / 32
    print(f"   estimate, 10^7 designs x 2 variants on 32 such workers: {estimate / 60:.0f} min "
          f"({per_eval * 1e3:.2f} ms per evaluation and worker, perfect scaling; results ~{1e7 * 2 * 15 * 8 / 1e9:.1f} GB as float64)")
    s = results[2].summary.set_index("metric")
    for metric in study.metrics:
        print(f"   {metric}: P(9dof better) = {s.loc[metric, 'p_b_better']:.3f} ± {s.loc[metric, 'p_b_better_se']:.3f}, "
              f"B − A median {s.loc[metric, 'B-A median']:+.3g} (5–95 %: {s.loc[metric, 'B-A p5']:+.3g} .. {s.loc[metric, 'B-A p95']:+.3g})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--designs", type=int, default=100_000, help="Monte Carlo designs for the Dask run")
    parser.add_argument("--skip-dask", action="store_true")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores")
    loop_vs_batch()
    friction_vs_linear()
    if not args.skip_dask:
        dask_scaling(args.designs)


if __name__ == "__main__":
    main()
