"""Speed of model.simulate against scipy.signal.lsim (interp=True).

Run: ``python benchmarks/bench_simulate.py``  (plain prints, no pytest).

The case is the paper's: 25 s at 1 kHz (25,001 samples) over the default
bump (0.1 m high, 1 m half-cosine ramps, 1 m plateau) at 5 m/s.  Timings are
medians of >= 15 repetitions with time.perf_counter, after a warm-up call
(numba JIT, scipy imports).  Three numbers per model:

* simulate with the model already built (its discretization cached);
* build_model + simulate after a parameter change (a different value every
  repetition, so nothing can be cached);
* scipy.signal.lsim on the same A, B and input, all states as outputs,
  in the same process.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy import signal

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model import Bump, TruckParameters, axle_positions, build_model, simulate, time_grid  # noqa: E402

REPEATS = 15
DURATION, DT, SPEED = 25.0, 1e-3, 5.0
GOAL_BUILT, GOAL_BUILD, GOAL_DEV = 50.0, 20.0, 1e-9


def median_time(fn, repeats=REPEATS, keep_result=True):
    """Median wall time of fn(i).

    With ``keep_result`` the previous result stays alive while the next one is
    computed, as a caller that uses its results does (the dashboard keeps the
    last valid result).  Without it each result is dropped at once, and glibc
    may hand the freed memory back to the OS, so every call pays fresh page
    faults on its ~7 MB of output: both figures are printed.
    """
    times, previous = [], None
    for i in range(repeats):
        t0 = time.perf_counter()
        result = fn(i)
        times.append(time.perf_counter() - t0)
        previous = result if keep_result else None
        del result
    del previous
    return statistics.median(times)


def bench(variant: str, base: TruckParameters):
    t = time_grid(DURATION, DT)
    u = Bump(start=SPEED).inputs(t, SPEED, axle_positions(base))
    model = build_model(base, variant)
    n = model.n_states
    system = signal.StateSpace(model.A, model.B, np.eye(n), np.zeros((n, 3)))

    # warm-up: JIT compilation / cache load, first expm, scipy internals
    r = simulate(model, t, u)
    _, _, x_ref = signal.lsim(system, u, t, X0=np.zeros(n), interp=True)
    deviation = float(np.max(np.max(np.abs(r.x - x_ref), axis=0) / np.max(np.abs(x_ref), axis=0)))

    def run(i):
        r = simulate(model, t, u)
        r.x  # the full state trajectory, as lsim returns it
        return r

    t_sim = median_time(run)
    t_sim_dropped = median_time(run, keep_result=False)
    t_sim_lazy = median_time(lambda i: simulate(model, t, u))

    def rebuild(i):
        p = base.updated(k_s1=base.k_s1 * (1.0 + 1e-3 * (i + 1)), k_Ls=base.k_Ls * (1.0 + 1e-3 * (i + 1)))
        r = simulate(build_model(p, variant), t, u)
        r.x
        return r

    t_build = median_time(rebuild)
    t_lsim = median_time(lambda i: signal.lsim(system, u, t, X0=np.zeros(n), interp=True))
    return t.size, t_sim, t_build, t_lsim, deviation, t_sim_dropped, t_sim_lazy


def main() -> int:
    print(f"simulate vs scipy.signal.lsim(interp=True): {DURATION:g} s at {1 / DT:g} Hz, default bump at {SPEED:g} m/s, "
          f"median of {REPEATS} repetitions (time.perf_counter), after a warm-up")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs, load average {load:.2f}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    base = TruckParameters()
    N, t_sim, t_build, t_lsim, dev, t_dropped, t_lazy = bench("9dof", base)
    print(f"\n9dof, {N:,} samples (simulate timed with the full state r.x formed)")
    print(f"  simulate, model built          {t_sim * 1e3:9.3f} ms")
    print(f"  same, each result dropped      {t_dropped * 1e3:9.3f} ms   ({t_lsim / t_dropped:.1f} x lsim: fresh page faults per call)")
    print(f"  simulate alone (outputs lazy)  {t_lazy * 1e3:9.3f} ms   ({t_lsim / t_lazy:.1f} x lsim: modal trajectory only, outputs formed on access)")
    print(f"  build_model + simulate (new p) {t_build * 1e3:9.3f} ms")
    print(f"  scipy.signal.lsim              {t_lsim * 1e3:9.3f} ms")
    print(f"  speed-up, model built          {t_lsim / t_sim:9.1f} x   (goal >= {GOAL_BUILT:g} x)  {'OK' if t_lsim / t_sim >= GOAL_BUILT else 'MISSED'}")
    print(f"  speed-up, including the build  {t_lsim / t_build:9.1f} x   (goal >= {GOAL_BUILD:g} x)  {'OK' if t_lsim / t_build >= GOAL_BUILD else 'MISSED'}")
    print(f"  max deviation from lsim        {dev:9.2e} of the peak (goal <= {GOAL_DEV:g})  {'OK' if dev <= GOAL_DEV else 'MISSED'}")

    print("\nper variant (10dof with m_Ls = 50 kg)")
    print(f"  {'variant':<11}{'simulate':>11}{'build+sim':>11}{'lsim':>11}{'x built':>9}{'x build':>9}{'deviation':>11}")
    for variant in ("8dof", "9dof-paper", "9dof", "10dof"):
        p = base.updated(m_Ls=50.0) if variant == "10dof" else base
        _, ts, tb, tl, d, _, _ = bench(variant, p)
        print(f"  {variant:<11}{ts * 1e3:9.3f}ms{tb * 1e3:9.3f}ms{tl * 1e3:9.1f}ms{tl / ts:8.1f}x{tl / tb:8.1f}x{d:11.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
