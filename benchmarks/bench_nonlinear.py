"""Speed of simulate_nonlinear against the linear simulate and a stiff ODE solve.

Run: ``python benchmarks/bench_nonlinear.py``  (plain prints, no pytest).

The case of issue 8: 9dof, 25 s at 1 kHz (25,001 samples), the default bump
(0.1 m high, 1 m half-cosine ramps, 1 m plateau) at 5 m/s, friction, bump
stops and lift-off all on, and the same for 8dof, 10dof and 9dof-paper.
Timings are medians over repetitions taken in turn (linear, nonlinear,
linear, ...) after a warm-up, so that both see the same machine load; the
ratio is the median of the ratios of each pair, since this machine's speed
drifts within a minute.  The benchmark re-runs itself with glibc's mmap and
trim thresholds raised (MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_): by
default a result array of a few MB may come from fresh pages at every call,
and on this VM faulting them in costs 2-3 ms, more than the whole linear run,
in some call sequences and not in others.  The reference is the independent solve of the tests
(``tests/test_nonlinear.py``: the same equations written out, a numba
right-hand side, scipy's LSODA at rtol 1e-10 with max_step = dt), and the
same with Radau at rtol 1e-8; their times count the solve only.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from model import Bump, TruckParameters, axle_positions, build_model, simulate, simulate_nonlinear, time_grid  # noqa: E402
from test_nonlinear import Reference, compared_outputs, rel_errors  # noqa: E402

REPEATS = 15
DURATION, DT, SPEED = 25.0, 1e-3, 5.0
GOAL_VS_LINEAR, GOAL_VS_REFERENCE = 10.0, 100.0


def _alternated(m, t, u, repeats: int) -> tuple[float, float, float]:
    """Medians of the linear and nonlinear run times, taken in turn, and the median of their
    pairwise ratios (robust to this machine's speed drifting during the run)."""
    simulate(m, t, u), simulate_nonlinear(m, t, u)  # warm-up: JIT, discretizations
    linear, nonlinear = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(m, t, u)
        linear.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        simulate_nonlinear(m, t, u)  # discarded, like the linear result
        nonlinear.append(time.perf_counter() - t0)
    ratios = [b / a for a, b in zip(linear, nonlinear)]
    return statistics.median(linear), statistics.median(nonlinear), statistics.median(ratios)


def main() -> None:
    p = TruckParameters()
    m = build_model(p, "9dof")
    t = time_grid(DURATION, DT)
    u = Bump(0.1, 1.0, 1.0, start=SPEED * 1.0).inputs(t, SPEED, axle_positions(p))
    lin, nl, ratio_lin = _alternated(m, t, u, REPEATS)
    r = simulate_nonlinear(m, t, u)
    Reference(m, t[:101], u[:101])  # compile its right-hand side
    t0 = time.perf_counter()
    ref = Reference(m, t, u)
    reference = time.perf_counter() - t0
    t0 = time.perf_counter()
    Reference(m, t, u, method="Radau", rtol=1e-8)
    radau = time.perf_counter() - t0
    errors = rel_errors(r, ref.outputs(), compared_outputs(m))
    worst = max(errors, key=lambda k: errors[k][0])

    print(f"simulate_nonlinear: 9dof, {DURATION:g} s at {1 / DT:g} Hz, default bump at {SPEED:g} m/s, everything on; "
          f"medians of {REPEATS}, taken in turn")
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(f"  simulate (linear)              {1e3 * lin:8.2f} ms")
    print(f"  simulate_nonlinear             {1e3 * nl:8.2f} ms   ({r.substeps} of {t.size - 1} steps sub-stepped)")
    print(f"  reference solve (LSODA)        {1e3 * reference:8.0f} ms   (rtol 1e-10, max_step = dt)")
    print(f"  reference solve (Radau)        {1e3 * radau:8.0f} ms   (rtol 1e-8, max_step = dt)")
    print(f"  nonlinear / linear             {ratio_lin:8.1f} x   (median of the pairs; goal <= {GOAL_VS_LINEAR:g} x)  "
          f"{'OK' if ratio_lin <= GOAL_VS_LINEAR else 'MISSED'}")
    for label, ref_time in (("LSODA", reference), ("Radau", radau)):
        ratio = ref_time / nl
        print(f"  {label} reference / nonlinear   {ratio:8.0f} x   (goal >= {GOAL_VS_REFERENCE:g} x)  "
              f"{'OK' if ratio >= GOAL_VS_REFERENCE else 'MISSED'}")
    print(f"  largest deviation from the reference: {errors[worst][0]:.1e} of the peak ({worst})")
    for variant in ("8dof", "10dof", "9dof-paper"):
        mv = build_model(p.updated(m_Ls=100.0) if variant == "10dof" else p, variant)
        a, b, ratio = _alternated(mv, t, u, REPEATS)
        goal = "" if variant == "9dof-paper" else (f"  {'OK' if ratio <= GOAL_VS_LINEAR else 'MISSED'}")
        print(f"  {variant:<11} linear {1e3 * a:6.2f} ms, nonlinear {1e3 * b:6.2f} ms, ratio {ratio:5.1f} x{goal}")


_STEADY_MALLOC = {"MALLOC_MMAP_THRESHOLD_": str(2**30), "MALLOC_TRIM_THRESHOLD_": str(2**30)}

if __name__ == "__main__":
    if any(os.environ.get(k) != v for k, v in _STEADY_MALLOC.items()):
        os.execve(sys.executable, [sys.executable, *sys.argv], {**os.environ, **_STEADY_MALLOC})
    main()
