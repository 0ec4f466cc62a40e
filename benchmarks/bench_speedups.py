"""What each speed-up buys, in one alternated run: server CPU per new session and per slider change.

Each configuration is a fresh ``panel serve dashboard/app.py`` (bench_serve's) with
``TANDEM_RIDE_SPEEDUPS`` set: all on, each speed-up off with the others on
(``-name``), and all off.  Per configuration: ``--warmup`` sessions opened and
closed, ``--more`` sessions opened one by one (server CPU from GET to
document_ready, each), then one session moves the speed slider ``--changes``
times, one change at a time (server CPU from the change to its trace's arrival
plus the server's quiet 0.3 s after it, which the idle server's own CPU barely
touches).  The configurations run in ``--rounds`` rounds, the order reversed every
other round, so that the machine's drift between hours falls on all alike.

A speed-up's gain is (median with it off − median with all on) / median with it off:
what turning it off costs, as a share of the cost without it.

    python benchmarks/bench_speedups.py                     # 2 rounds, 12 configurations
    python benchmarks/bench_speedups.py --rounds 1 --only bokeh_models,busy
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench_serve import APP, PanelServer, Session, one_by_one, open_close, reference_ms, wait_destroyed  # noqa: E402

from dashboard.speedups import ENV, SPEEDUPS  # noqa: E402


async def slider_changes(server: PanelServer, n: int) -> tuple[list[float], list[float]]:
    """Server CPU (s) and latency (s) of ``n`` speed-slider changes of one session, one at a time."""
    session = Session(server.url)
    await session.open()
    cpu, latency = [], []
    try:
        for k in range(n + 2):  # the first two warm this session's views
            c0, t0 = server.cpu_s(), time.perf_counter()
            await session.move_slider(round(6.0 + 0.5 * (k % 20), 1) + 0.001 * k)
            if not await session.wait_trace(30.0):
                raise RuntimeError("a slider change was not answered within 30 s")
            latency.append(time.perf_counter() - t0)
            await asyncio.sleep(0.3)
            cpu.append(server.cpu_s() - c0)
    finally:
        session.close()
    return cpu[2:], latency[2:]


async def measure(value: str, args) -> dict:
    server = PanelServer(APP, 1, 500, env={ENV: value})
    try:
        server.wait_listening()
        await open_close(server.url, args.warmup, 2)
        await wait_destroyed(server, settle=1.0)
        cpu, _, _ = await one_by_one(server, args.more)
        change_cpu, change_latency = await slider_changes(server, args.changes)
        skipped = server.log_text().count("skipped")
    finally:
        server.stop()
    return {"session": statistics.median(cpu), "change": statistics.median(change_cpu),
            "latency": statistics.median(change_latency), "skipped": skipped}


async def run(args) -> None:
    names = [s.name for s in SPEEDUPS if not args.only or s.name in args.only.split(",")]
    configs = [("all on", "1"), *((f"without {name}", f"-{name}") for name in names), ("all off", "0")]
    results: dict[str, list[dict]] = {label: [] for label, _ in configs}
    print(f"reference workload before: {reference_ms():.0f} ms (bench_serve's machine-speed probe)")
    for r in range(args.rounds):
        for label, value in (configs if r % 2 == 0 else configs[::-1]):
            res = await measure(value, args)
            results[label].append(res)
            print(f"round {r + 1} {label:<32} session {1e3 * res['session']:6.0f} ms  change {1e3 * res['change']:5.1f} ms  "
                  f"latency {1e3 * res['latency']:5.0f} ms" + (f"  ({res['skipped']} skipped!)" if res["skipped"] else ""),
                  flush=True)
    print(f"reference workload after: {reference_ms():.0f} ms")

    def med(label: str, key: str) -> float:
        return statistics.median(res[key] for res in results[label])

    on_session, on_change = med("all on", "session"), med("all on", "change")
    print(f"\n{'configuration':<32} {'CPU/session':>12} {'gain':>7} {'CPU/change':>11} {'gain':>7} {'latency':>8}")
    for label, _ in configs:
        session, change = med(label, "session"), med(label, "change")
        gains = ("", "") if label == "all on" else (f"{100 * (session - on_session) / session:6.1f}%",
                                                     f"{100 * (change - on_change) / change:6.1f}%")
        print(f"{label:<32} {1e3 * session:10.0f} ms {gains[0]:>7} {1e3 * change:9.1f} ms {gains[1]:>7} "
              f"{1e3 * med(label, 'latency'):6.0f} ms")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--warmup", type=int, default=6, help="sessions opened and closed first (default 6)")
    p.add_argument("--more", type=int, default=8, help="sessions opened one by one: CPU per session (default 8)")
    p.add_argument("--changes", type=int, default=12, help="slider changes of one session (default 12)")
    p.add_argument("--only", default="", help="a comma list of speed-ups to take out one by one (default: all)")
    asyncio.run(run(p.parse_args(argv)))


if __name__ == "__main__":
    main()
