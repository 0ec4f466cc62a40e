"""Speed of model.sweep.speed_sweep: 50 speeds of the 8dof and the 9dof at once, against one call per speed.

Run: ``python benchmarks/bench_sweep.py``  (plain prints, no pytest).

Two cases, both 50 speeds from 2 to 30 m/s, 8dof + 9dof, default T810:

* the ISO 8608 class C random road: ``speed_sweep`` against 50 ``random_road_response`` calls
  per variant (the loop a script would write), alternated repetition by repetition;
* the default-size bump (0.05 m, 0.5 m ramps, 0.5 m plateau): ``speed_sweep`` alone.

Medians of ``--repeats`` repetitions (time.perf_counter) after one warm-up of each; every
repetition is a new design (m_ch nudged), so no model or transfer cache serves it.
The goal is the sweep at least 5x faster than the loop.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model import Bump, TruckParameters, build_model  # noqa: E402
from model.stochastic import random_road_response  # noqa: E402
from model.sweep import speed_sweep  # noqa: E402

GOAL_RATIO = 5.0
VARIANTS = ("8dof", "9dof")
SPEEDS = np.linspace(2.0, 30.0, 50)


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    base = TruckParameters()

    def sweep(p):
        return speed_sweep(p, VARIANTS, SPEEDS, "C")

    def loop(p):
        models = [build_model(p, v) for v in VARIANTS]
        return [random_road_response(m, "C", float(s)) for m in models for s in SPEEDS]

    def bump_sweep(p):
        return speed_sweep(p, VARIANTS, SPEEDS, Bump(0.05, 0.5, 0.5))

    for fn in (sweep, loop, bump_sweep):  # warm-up: imports, numba
        fn(base)
    swept, looped, bumped = [], [], []
    for i in range(args.repeats):  # alternated, so a drift of the machine's speed hits all alike
        p = base.updated(m_ch=base.m_ch * (1.0 + 1e-3 * (i + 1)))  # a new design each time: nothing cached
        swept.append(_timed(lambda: sweep(p)))
        looped.append(_timed(lambda: loop(p)))
        bumped.append(_timed(lambda: bump_sweep(p)))
    t_sweep, t_loop, t_bump = (statistics.median(x) for x in (swept, looped, bumped))
    ratio = t_loop / t_sweep
    print(f"random road, 50 speeds x {len(VARIANTS)} variants: sweep {1e3 * t_sweep:.0f} ms, "
          f"one call per speed {1e3 * t_loop:.0f} ms: {ratio:.1f}x (goal >= {GOAL_RATIO:.0f}x) "
          f"{'OK' if ratio >= GOAL_RATIO else 'MISSED'}")
    print(f"bump, 50 speeds x {len(VARIANTS)} variants: sweep {1e3 * t_bump:.0f} ms")


if __name__ == "__main__":
    main()
