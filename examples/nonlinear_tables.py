"""Linear vs nonlinear, 8dof vs 9dof: the tables of docs/nonlinear.md.

Run: ``python examples/nonlinear_tables.py``  (prints Markdown tables).

Every run starts at static equilibrium and lasts 25 s (bump) or 60 s (ISO
roads, seed 1) at dt = 1 ms, with the T810 loaded defaults.  Metrics: seat
a_w and VDV (ISO 2631-1 Wk) from a_z_s; from the tire forces the worst DLC
of the three axles, the time with any tire off the road, and the r.m.s.
axle 2/3 load-sharing imbalance ((S2 + F2) − (S3 + F3)) / S̄.  The first 2 s
(the start on a rough road from flat-road equilibrium) are left out of all
of them.  The linear model lets a tire pull on the road: its "lift-off" is
the time its total tire force is ≤ 0.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model import (  # noqa: E402
    Bump,
    RandomRoad,
    TruckParameters,
    axle_positions,
    build_model,
    ride_comfort,
    simulate,
    simulate_nonlinear,
    static_axle_loads,
    time_grid,
    tire_loads_from_signals,
)

SPEEDS = (5.0, 10.0, 15.0)
DT = 1e-3
SETTLE = 2.0  # s left out of every metric: the start on a rough road from flat-road equilibrium is a transient


def row(model, t, u):
    """Seat a_w, VDV, worst DLC, lift-off time and load-sharing r.m.s., linear then nonlinear."""
    static = static_axle_loads(model)
    kept = t >= SETTLE
    out = []
    for result in (simulate(model, t, u), simulate_nonlinear(model, t, u)):
        ride = ride_comfort(t, result["a_z_s"], settle_time=SETTLE)
        loads = tire_loads_from_signals(t[kept], result.outputs(["F_t1", "F_t2", "F_t3"])[kept], static)
        out.append((ride.a_w, ride.vdv, loads.worst_dlc, loads.any_liftoff_fraction * (t[-1] - SETTLE), loads.imbalance_rms))
    return out


def main() -> None:
    parameters = TruckParameters()
    roads = [("bump 0.1 m", lambda v: Bump(0.1, 1.0, 1.0, start=v * 1.0), 25.0)]
    roads += [(f"ISO {c}", lambda v, c=c: RandomRoad(c, 1, 1500.0), 60.0) for c in ("C", "D")]
    print("| road | v [m/s] | variant | a_w lin / nonlin [m/s²] | VDV lin / nonlin [m/s^1.75] | worst DLC lin / nonlin "
          "| lift-off lin / nonlin [s] | load sharing r.m.s. lin / nonlin |")
    print("|---|---|---|---|---|---|---|---|")
    for label, make_road, duration in roads:
        t = time_grid(duration, DT)
        for v in SPEEDS:
            road = make_road(v)
            for variant in ("8dof", "9dof"):
                model = build_model(parameters, variant)
                u = road.inputs(t, v, axle_positions(parameters))
                (lin, nonlin) = row(model, t, u)
                cells = [f"{a:.3g} / {b:.3g}" for a, b in zip(lin, nonlin)]
                print(f"| {label} | {v:g} | {variant} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
