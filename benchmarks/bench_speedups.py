"""What each speed-up buys, measured in adjacent pairs: server CPU per new session and per slider change.

Each measurement is a fresh ``panel serve dashboard/app.py`` (bench_serve's) with
``TANDEM_RIDE_SPEEDUPS`` set.  Per server: ``--warmup`` sessions opened and closed
(and 2 s for their clean-up), ``--more`` sessions opened one by one (the mean server
CPU from GET to document_ready), then, with ``--idle`` other sessions open, one
session moves the speed slider ``--changes`` times, one change at a time (the mean
server CPU from a change to its trace's arrival plus the server's quiet 0.3 s after
it, which the idle server's own CPU barely touches).

Each speed-up is measured off (``-name``, the others on) right beside all on, in
``--pairs`` pairs in ABBA order, so that this machine's drift between hours falls
on both sides of each pair; its gain per pair is (off − all on) / off, what turning
it off costs as a share of the cost without it.  So are "all off"
(``TANDEM_RIDE_SPEEDUPS=0``) and, with ``--before``, an earlier checkout.

    python benchmarks/bench_speedups.py                     # ~25 min
    python benchmarks/bench_speedups.py --in-process        # the page-building ones, in one process: ~1 min
    python benchmarks/bench_speedups.py --ab /tmp/before --rounds 4   # this checkout against another, in-process
    python benchmarks/bench_speedups.py --pairs 1 --only bokeh_models,busy
    git worktree add /tmp/before HEAD~5 && python benchmarks/bench_speedups.py --before /tmp/before
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench_serve import APP, PanelServer, Session, one_by_one, open_close, reference_ms  # noqa: E402

from dashboard.speedups import ENV, SPEEDUPS  # noqa: E402
from session_cost import PROTOCOL, build_and_send  # noqa: E402


async def slider_changes(server: PanelServer, n: int) -> tuple[float, list[float]]:
    """Server CPU per change (s, the mean) and each latency (s) of ``n`` speed-slider changes of one session,
    one at a time."""
    session = Session(server.url)
    await session.open()
    latency = []
    try:
        for k in range(n + 2):  # the first two warm this session's views
            if k == 2:
                c0 = server.cpu_s()
            t0 = time.perf_counter()
            await session.move_slider(round(6.0 + 0.5 * (k % 20), 1) + 0.001 * k)
            if not await session.wait_trace(30.0):
                raise RuntimeError("a slider change was not answered within 30 s")
            latency.append(time.perf_counter() - t0)
            await asyncio.sleep(0.3)
        cpu = (server.cpu_s() - c0) / n  # the process's CPU counts in clock ticks: summed, then divided
    finally:
        session.close()
    return cpu, latency[2:]


async def measure(value: str, args, app: Path = APP) -> dict:
    server = PanelServer(app, 1, 500, env={ENV: value})
    idle: list[Session] = []
    try:
        server.wait_listening()
        await open_close(server.url, args.warmup, 2)
        await asyncio.sleep(2.0)  # the closed sessions' clean-up (500 ms lifetime), before measuring
        c0 = server.cpu_s()
        await one_by_one(server, args.more)
        session_cpu = (server.cpu_s() - c0) / args.more  # summed over the sessions (clock ticks), then divided
        for _ in range(args.idle):  # other students' pages, open while one moves a slider
            idle.append(Session(server.url))
            await idle[-1].open()
        change_cpu, change_latency = await slider_changes(server, args.changes)
        skipped = server.log_text().count("skipped")
    finally:
        for session in idle:
            session.close()
        server.stop()
    return {"session": session_cpu, "change": change_cpu, "latency": statistics.median(change_latency),
            "skipped": skipped}


def _gain(without: float, on: float) -> float:
    return 100.0 * (without - on) / without


async def run(args) -> None:
    names = [s.name for s in SPEEDUPS if not args.only or s.name in args.only.split(",")]
    pairs = [(f"without {name}", f"-{name}", APP) for name in names] + [("all off", "0", APP)]
    if args.before:  # an earlier checkout's app (its own dashboard package), with its defaults
        pairs.append((f"before: {args.before}", "1", Path(args.before) / "dashboard" / "app.py"))
    print(f"reference workload before: {reference_ms():.0f} ms (bench_serve's machine-speed probe)")
    rows = []
    for label, value, app in pairs:
        gains: dict[str, list[float]] = {"session": [], "change": []}
        seen: dict[str, list[dict]] = {"on": [], "other": []}
        for r in range(args.pairs):
            order = [("on", "1", APP), ("other", value, app)]
            for which, v, a in (order if r % 2 == 0 else order[::-1]):
                res = await measure(v, args, a)
                seen[which].append(res)
                print(f"  {label:<30} {'all on' if which == 'on' else 'it':<6} session {1e3 * res['session']:6.0f} ms  "
                      f"change {1e3 * res['change']:5.1f} ms  latency {1e3 * res['latency']:4.0f} ms"
                      + (f"  ({res['skipped']} skipped!)" if res["skipped"] else ""), flush=True)
            for key in gains:
                gains[key].append(_gain(seen["other"][-1][key], seen["on"][-1][key]))
        rows.append((label, {key: statistics.median(res[key] for res in seen["other"]) for key in ("session", "change")},
                     {key: statistics.median(res[key] for res in seen["on"]) for key in ("session", "change")}, gains))
    print(f"reference workload after: {reference_ms():.0f} ms")
    print(f"\neach against all on, {args.pairs} adjacent pairs (ABBA); gain = (it - all on) / it, per pair")
    print(f"{'configuration':<32} {'CPU/session':>12} {'all on':>8} {'gains':>16} {'CPU/change':>11} {'all on':>8} {'gains':>16}")
    for label, it, on, gains in rows:
        fmt = lambda values: " ".join(f"{g:+.0f}%" for g in values)  # noqa: E731
        print(f"{label:<32} {1e3 * it['session']:9.0f} ms {1e3 * on['session']:5.0f} ms {fmt(gains['session']):>16} "
              f"{1e3 * it['change']:8.1f} ms {1e3 * on['change']:5.1f} ms {fmt(gains['change']):>16}")


#: The speed-ups that act on building and sending a page, which --in-process measures.
IN_PROCESS = ("bokeh_models", "bokeh_wire", "prototypes", "document_checks")


def in_process(args) -> None:
    """A new session's page built and sent, and a slider change, in this process, each configuration in turn.

    The page as :func:`session_cost.build_and_send` builds and sends it; then one slider change (a new solve and
    every view's update, without the busy indicator, which only a served session has) and its PATCH-DOC.
    Configurations alternate within each round, in a shuffled order, so that drift falls on all alike; process
    CPU time (``time.process_time``).
    """
    import itertools
    import random

    import panel as pn
    from panel.io.state import set_curdoc

    from dashboard import speedups
    from dashboard.app import create_app
    from dashboard.kit import forget

    pn.extension("tabulator", "mathjax", notifications=True, sizing_mode="stretch_width", apply_signatures=False)
    everything = {s.name for s in SPEEDUPS}
    configs = {"all on": everything, **{f"without {name}": everything - {name} for name in IN_PROCESS}, "all off": set()}

    def session() -> tuple[float, float]:
        """One session's page built and sent, then one k_Ls slider change and its patch: CPU seconds of each."""
        built, doc, page = build_and_send(create_app)
        with set_curdoc(doc):
            events = []
            doc.callbacks.on_change(events.append)
            slider = next(m for m in doc.models if getattr(m, "title", None) == "k_Ls [N/m]")
            t0 = time.process_time()
            slider.value = slider.value + next(new_values)  # never set before: a new solve, not a shared one
            patch = PROTOCOL.create("PATCH-DOC", events)
            _ = patch.header_json, patch.metadata_json, patch.content_json
            changed = time.process_time() - t0
        forget(doc, page)
        return built, changed

    new_values = itertools.count(1.0)
    times: dict[str, list[tuple[float, float]]] = {label: [] for label in configs}
    rng = random.Random(1)
    for r in range(args.warmup_rounds + args.rounds):
        order = list(configs)
        rng.shuffle(order)
        for label in order:
            with speedups.only(configs[label]):
                spent = session()
            if r >= args.warmup_rounds:
                times[label].append(spent)
    on = [statistics.median(t[k] for t in times["all on"]) for k in (0, 1)]
    print(f"a session's page built and sent, and one slider change and its patch, in-process, {args.rounds} rounds "
          f"(after {args.warmup_rounds} warm-up rounds)")
    print(f"{'configuration':<32} {'CPU/session':>12} {'gain':>7} {'CPU/change':>11} {'gain':>7}")
    for label, values in times.items():
        med = [statistics.median(t[k] for t in values) for k in (0, 1)]
        gains = ["" if label == "all on" else f"{100 * (m - o) / m:6.1f}%" for m, o in zip(med, on)]
        print(f"{label:<32} {1e3 * med[0]:9.0f} ms {gains[0]:>7} {1e3 * med[1]:8.1f} ms {gains[1]:>7}")


#: Run in a child process for --ab: a checkout's served process prepared as `panel serve` prepares it, then
#: sessions' pages built and sent (session_cost.build_and_send); prints each session's CPU seconds as JSON.
_AB_CHILD = """
import json, sys
sys.path[:0] = [sys.argv[1], sys.argv[3]]  # the checkout measured, then this benchmark's folder
import panel as pn
import dashboard.app as app
from dashboard.kit import forget
from session_cost import build_and_send
assert app.__file__.startswith(sys.argv[1]), app.__file__
pn.extension("tabulator", "mathjax", notifications=True, sizing_mode="stretch_width", apply_signatures=False)
app.prepare_process(warm=app.warm_process)
spent = []
for _ in range(int(sys.argv[2])):
    seconds, doc, page = build_and_send(app.create_app)
    spent.append(seconds)
    forget(doc, page)
print(json.dumps(spent))
"""


def ab(args) -> None:
    """This checkout against ``--ab``'s, alternated in child processes: a new session's page, built and sent."""
    import json
    import subprocess

    roots = {"this": str(Path(__file__).resolve().parents[1]), "before": str(Path(args.ab).resolve())}
    costs: dict[str, list[float]] = {name: [] for name in roots}
    for r in range(args.rounds):
        for name in (roots if r % 2 == 0 else list(roots)[::-1]):
            out = subprocess.run([sys.executable, "-c", _AB_CHILD, roots[name], str(args.sessions),
                                  str(Path(__file__).resolve().parent)], capture_output=True,
                                 text=True, check=True, cwd="/", env={**os.environ, ENV: "1"})
            spent = json.loads(out.stdout.strip().splitlines()[-1])[2:]  # the first two warm this process's caches
            costs[name].extend(spent)
            print(f"round {r + 1} {name:<7} median {1e3 * statistics.median(spent):.0f} ms", flush=True)
    this, before = (statistics.median(costs[name]) for name in ("this", "before"))
    print(f"a new session's page built and sent, all speed-ups on: this checkout {1e3 * this:.0f} ms, "
          f"{args.ab} {1e3 * before:.0f} ms: {this / before:.2f}x")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--pairs", type=int, default=2, help="adjacent (all on, it) pairs per speed-up, in ABBA order (default 2)")
    p.add_argument("--warmup", type=int, default=10, help="sessions opened and closed first (default 10)")
    p.add_argument("--more", type=int, default=15, help="sessions opened one by one: CPU per session (default 15)")
    p.add_argument("--idle", type=int, default=5, help="other sessions open during the slider changes (default 5)")
    p.add_argument("--changes", type=int, default=20, help="slider changes of one session (default 20)")
    p.add_argument("--only", default="", help="a comma list of speed-ups to take out one by one (default: all)")
    p.add_argument("--before", default="", help="a checkout of an earlier commit, measured as one more configuration")
    p.add_argument("--in-process", action="store_true",
                   help="only the page-building speed-ups, in this process, alternated per round (~1 min)")
    p.add_argument("--rounds", type=int, default=8, help="--in-process: measured rounds (default 8)")
    p.add_argument("--warmup-rounds", type=int, default=2, help="--in-process: rounds not counted (default 2)")
    p.add_argument("--ab", default="", help="a checkout of an earlier commit: sessions built in-process, alternated")
    p.add_argument("--sessions", type=int, default=12, help="--ab: sessions per child process (default 12)")
    args = p.parse_args(argv)
    if args.ab:
        ab(args)
    elif args.in_process:
        in_process(args)
    else:
        asyncio.run(run(args))


if __name__ == "__main__":
    main()
