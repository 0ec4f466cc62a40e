"""Serving many students: memory per closed session, server CPU per new session, latency under load.

Starts a real ``panel serve dashboard/app.py`` on a free loopback port and opens
real sessions the way a browser does: ``GET /app`` (the server builds the
session's document and renders the page with its token), then the websocket
``/app/ws`` with that token, ``PULL-DOC-REQ`` (the server serializes the whole
document) and the browser's ``document_ready`` event.  The client speaks
Bokeh's own wire protocol (``bokeh.protocol``: the messages ``bokeh.client``
and BokehJS send) but never deserializes the document into Python models:
it only indexes the JSON, so 30 clients cost little of the 2 cores the server
needs.  ``bokeh.client.pull_session(url=".../app")`` works against this server
too (with ``panel.models`` imported on the client), see tests/test_sessions.py.

Phases (numbers are the server process tree's, via psutil):

1. warm-up: ``--warmup`` sessions opened and closed (numba, imports, caches);
   then wait until the server has destroyed them and its RSS settles.
2. session cost and memory: ``--more`` sessions opened one by one and closed;
   server CPU (user + system) per session, and the RSS growth over them after
   the server destroyed them (a leak shows as MB kept per closed session).
   The machine's own speed is timed just before and after (:func:`reference_ms`), so that a
   slow hour of this VM shows as such and not as slower code.
3. load: ``--sessions`` sessions open at once, each moving the "speed" slider
   once per second for ``--duration`` s; latency = from sending the change to
   receiving the new data of the "A z_ch" time trace; p50 / p95.

The server runs with ``--check-unused-sessions 500 --unused-session-lifetime 500``
(Bokeh's defaults, 17 s and 15 s, would delay each wait for the discard of closed
sessions; a session whose websocket comes later than that after its GET is built
again, and the benchmark then says how many were) and ``--rest-session-info``: ``/rest/session_info`` reports the live sessions, so
the benchmark waits for the server's own cleanup instead of sleeping.

    python benchmarks/bench_serve.py                  # 30 + 30 + 30 sessions: ~90 x (session cost + 0.5 s) + 1 min
    python benchmarks/bench_serve.py --quick          # 10 + 10 + 10 sessions, 10 s of load
    python benchmarks/bench_serve.py --sessions 60 --num-procs 2
    python benchmarks/bench_serve.py --app /tmp/app_with_hook.py   # another app file (served at /<its stem>)
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import psutil
from bokeh.client.websocket import WebSocketClientConnectionWrapper
from bokeh.protocol import Protocol
from bokeh.protocol.messages.patch_doc import patch_doc
from bokeh.protocol.receiver import Receiver
from bokeh.util.token import get_session_id
from tornado.httpclient import AsyncHTTPClient, HTTPRequest
from tornado.websocket import websocket_connect

ROOT = Path(__file__).resolve().parents[1]
APP = ROOT / "dashboard" / "app.py"

GOAL_GROWTH_MB = 30.0
GOAL_SESSION_CPU_S = 0.3
GOAL_P95_MS = 500.0
#: reference_ms() on this VM in one of its faster hours (2026-12-18, 19:00 UTC): the speed verdicts are the raw ones; a slower hour
#: shows as a ratio above 1 next to them.
REFERENCE_NOMINAL_MS = 97.0

SLIDER_TITLE = "speed v [m/s]"  # Controls' speed slider (state.speed)
TRACE = "A z_ch"  # a time-response renderer: its data source gets the new result
MAX_MESSAGE = 200 * 1024 * 1024
#: What the server logs for a session built again for its websocket: it came after the session's unused
#: lifetime, or reached another process of --num-procs than the page's request
#: (dashboard.lifecycle.local_style_sheets).
REBUILT = "built again for its websocket"
PROTOCOL = Protocol()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# -- the server -------------------------------------------------------------------------------------------------


class PanelServer:
    """``panel serve APP`` in a subprocess, with its process tree's RSS and CPU."""

    def __init__(self, app: Path = APP, num_procs: int = 1, lifetime_ms: int = 500, extra: tuple[str, ...] = (),
                 env: dict[str, str] | None = None):
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.url = f"{self.base}/{Path(app).stem}"
        self.log = tempfile.NamedTemporaryFile("w+", prefix="bench_serve_", suffix=".log", delete=False)
        cmd = [sys.executable, "-m", "panel", "serve", str(app), "--address", "127.0.0.1", "--port", str(self.port),
               f"--allow-websocket-origin=127.0.0.1:{self.port}", "--num-procs", str(num_procs),
               "--check-unused-sessions", str(lifetime_ms), "--unused-session-lifetime", str(lifetime_ms),
               "--rest-session-info", *extra]
        self.proc = subprocess.Popen(cmd, cwd=ROOT, stdout=self.log, stderr=subprocess.STDOUT, env={**os.environ, **(env or {})})
        self.ps = psutil.Process(self.proc.pid)

    def wait_listening(self, timeout: float = 120.0) -> None:
        deadline = time.monotonic() + timeout
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError("panel serve exited:\n" + self.log_text())
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=1):
                    return
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError("panel serve did not listen:\n" + self.log_text()) from None
                time.sleep(0.1)

    def processes(self) -> list[psutil.Process]:
        try:
            return [self.ps, *self.ps.children(recursive=True)]
        except psutil.NoSuchProcess:
            return []

    def rss_mb(self) -> float:
        """RSS of the process tree (with --num-procs > 1, pages shared since the fork count once per process)."""
        total = 0
        for p in self.processes():
            try:
                total += p.memory_info().rss
            except psutil.NoSuchProcess:
                pass
        return total / 2**20

    def cpu_s(self) -> float:
        total = 0.0
        for p in self.processes():
            try:
                t = p.cpu_times()
                total += t.user + t.system
            except psutil.NoSuchProcess:
                pass
        return total

    def log_text(self) -> str:
        self.log.flush()
        return Path(self.log.name).read_text(errors="replace")

    def stop(self) -> None:
        """Terminate the server and, with --num-procs > 1, its forked workers (they outlive a terminated parent)."""
        workers = self.processes()[1:]
        self.proc.terminate()
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for p in workers:
            try:
                p.terminate()
            except psutil.NoSuchProcess:
                pass
        _, alive = psutil.wait_procs(workers, timeout=15)
        for p in alive:
            p.kill()
        self.log.close()


# -- the client: one browser session on Bokeh's wire protocol ---------------------------------------------------


def _index(doc_json: dict) -> dict[str, dict]:
    """Every serialized model of a PULL-DOC-REPLY by id (the reply nests them at their first reference)."""
    found: dict[str, dict] = {}
    stack = [doc_json]
    while stack:
        obj = stack.pop()
        if isinstance(obj, dict):
            if obj.get("type") == "object" and "id" in obj and "attributes" in obj:
                found[obj["id"]] = obj
            stack.extend(obj.values())
        elif isinstance(obj, list):
            stack.extend(obj)
    return found


@dataclass
class Session:
    """One session opened like a browser: GET the page, connect the websocket, pull the document."""

    url: str
    id: str = ""
    models: int = 0
    slider_id: str = ""
    trace_id: str = ""
    pending: dict[float, float] = field(default_factory=dict)  # sent value -> send time
    latencies: list[float] = field(default_factory=list)
    lost: int = 0
    received: int = 0  # server -> client PATCH-DOC messages
    _ws: WebSocketClientConnectionWrapper | None = None
    _reader: asyncio.Task | None = None
    _trace_changed: asyncio.Event = field(default_factory=asyncio.Event)

    async def open(self, probe=None) -> None:
        """``probe(label)``, when given, is called after each step: "page" (GET done), "document" (pulled)."""
        probe = probe or (lambda label: None)
        page = await AsyncHTTPClient().fetch(HTTPRequest(self.url, request_timeout=300))
        probe("page")
        token = re.search(r'"token":\s*"([^"]+)"', page.body.decode()).group(1)
        self.id = get_session_id(token)
        ws_url = self.url.replace("http://", "ws://", 1) + "/ws"
        sock = await websocket_connect(HTTPRequest(ws_url, request_timeout=300), subprotocols=["bokeh", token],
                                       max_message_size=MAX_MESSAGE)
        sock.protocol.set_nodelay(True)  # as a browser's socket (Chromium sets TCP_NODELAY): no Nagle wait per frame
        self._ws = WebSocketClientConnectionWrapper(sock)
        receiver = Receiver(PROTOCOL)
        ack = await self._read(receiver)
        if ack is None or ack.msgtype != "ACK":
            raise RuntimeError(f"expected ACK, got {ack!r}")
        await PROTOCOL.create("PULL-DOC-REQ").send(self._ws)
        reply = await self._read(receiver)
        if reply is None or reply.msgtype != "PULL-DOC-REPLY":
            raise RuntimeError(f"expected PULL-DOC-REPLY, got {reply!r}")
        probe("document")
        models = _index(reply.content["doc"])
        self.models = len(models)
        for mid, m in models.items():
            attrs = m["attributes"]
            if attrs.get("title") == SLIDER_TITLE and m["name"].endswith("Slider"):
                self.slider_id = mid
            elif attrs.get("name") == TRACE and m["name"].endswith("GlyphRenderer"):
                self.trace_id = attrs["data_source"]["id"]
        if not (self.slider_id and self.trace_id):
            raise RuntimeError(f"no {SLIDER_TITLE!r} slider or {TRACE!r} renderer in the document")
        # what BokehJS sends once the page is drawn (Panel's onload callbacks and session bookkeeping run on it)
        await self._send_events([{"kind": "MessageSent", "msg_type": "bokeh_event",
                                  "msg_data": {"type": "event", "name": "document_ready", "values": {}}}])
        self._reader = asyncio.ensure_future(self._read_loop(receiver))

    async def _read(self, receiver: Receiver):
        while True:
            fragment = await self._ws.read_message()
            if fragment is None:
                return None
            message = await receiver.consume(fragment)
            if message is not None:
                return message

    async def _read_loop(self, receiver: Receiver) -> None:
        while True:
            message = await self._read(receiver)
            if message is None:
                return
            if message.msgtype != "PATCH-DOC":
                continue
            self.received += 1
            for event in message.content.get("events", ()):
                if event.get("model", {}).get("id") == self.trace_id and event.get("attr") == "data" \
                        or event.get("column_source", {}).get("id") == self.trace_id:
                    now = time.perf_counter()
                    for sent in self.pending.values():
                        self.latencies.append(now - sent)
                    self.pending.clear()
                    self._trace_changed.set()

    async def _send_events(self, events: list[dict]) -> None:
        await patch_doc(patch_doc.create_header(), {}, {"events": events}).send(self._ws)

    async def move_slider(self, value: float) -> None:
        """A user's slider change: the browser's ModelChanged of the Bokeh Slider's value."""
        self._trace_changed.clear()
        self.pending[value] = time.perf_counter()
        await self._send_events([{"kind": "ModelChanged", "model": {"id": self.slider_id}, "attr": "value", "new": value}])

    async def wait_trace(self, timeout: float) -> bool:
        try:
            await asyncio.wait_for(self._trace_changed.wait(), timeout)
            return True
        except asyncio.TimeoutError:
            return False

    def close(self) -> None:
        if self._ws is not None:
            self._ws.close(1000, "closed")
            self._ws = None
        if self._reader is not None:
            self._reader.cancel()


# -- measurements -------------------------------------------------------------------------------------------------


async def live_sessions(server: PanelServer) -> int:
    """Sessions the server has not destroyed yet (Panel's /rest/session_info; summed over the processes asked)."""
    resp = await AsyncHTTPClient().fetch(f"{server.base}/rest/session_info", request_timeout=30)
    return int(json.loads(resp.body)["session_info"]["live"])


async def wait_destroyed(server: PanelServer, timeout: float = 60.0, settle: float = 7.0) -> tuple[float, float]:
    """Wait until the server has no live session, then for its RSS to settle (Panel runs gc 5 s after a destroy).

    Returns (seconds waited, RSS MB).  With --num-procs > 1 each request reaches one process, so the
    session count is only read as a hint there and the wait falls back to the RSS settling.
    """
    t0 = time.monotonic()
    quiet = 0
    while time.monotonic() - t0 < timeout:
        try:
            live = await live_sessions(server)
        except Exception:  # noqa: BLE001 - the endpoint is a convenience
            live = 0
        if live == 0:
            quiet += 1
            if quiet >= 3:  # three polls in a row (a process that was not asked may still hold one)
                break
        else:
            quiet = 0
        await asyncio.sleep(0.5)
    await asyncio.sleep(settle)
    rss = server.rss_mb()
    while time.monotonic() - t0 < timeout:  # keep reading while it still shrinks
        await asyncio.sleep(2.0)
        now = server.rss_mb()
        if now > rss - 0.5:
            break
        rss = now
    return time.monotonic() - t0, server.rss_mb()


async def open_close(url: str, n: int, concurrency: int) -> list[Session]:
    sem = asyncio.Semaphore(concurrency)

    async def one():
        async with sem:
            s = Session(url)
            await s.open()
            s.close()
            return s

    return list(await asyncio.gather(*(one() for _ in range(n))))


async def one_by_one(server: PanelServer, n: int) -> tuple[list[float], list[float], dict[str, list[float]]]:
    """n sessions opened one at a time: server CPU and wall time from GET to document_ready handled, per session.

    Also the CPU per step: "page" (GET: the document built and the page rendered), "document" (websocket,
    PULL-DOC: the document serialized), "ready" (document_ready: Panel's onload work; 0.2 s allowed).
    """
    cpu, wall = [], []
    steps: dict[str, list[float]] = {"page": [], "document": [], "ready": []}
    for _ in range(n):
        marks = [("start", server.cpu_s())]
        t0 = time.perf_counter()
        s = Session(server.url)
        await s.open(probe=lambda label: marks.append((label, server.cpu_s())))
        await asyncio.sleep(0.2)  # the server handles document_ready (and any onload work)
        marks.append(("ready", server.cpu_s()))
        for (_, before), (label, after) in zip(marks, marks[1:]):
            steps[label].append(after - before)
        cpu.append(marks[-1][1] - marks[0][1])
        wall.append(time.perf_counter() - t0 - 0.2)
        s.close()
    return cpu, wall, steps


async def load(server: PanelServer, n: int, duration: float, open_concurrency: int) -> dict:
    sem = asyncio.Semaphore(open_concurrency)
    sessions: list[Session] = []

    async def opened():
        async with sem:
            s = Session(server.url)
            await s.open()
            sessions.append(s)

    t0 = time.perf_counter()
    await asyncio.gather(*(opened() for _ in range(n)))
    open_s = time.perf_counter() - t0
    rss_open = server.rss_mb()
    rng = random.Random(1)
    c0 = server.cpu_s()
    stop_at = time.perf_counter() + duration
    sent = 0

    async def student(s: Session, k: int):
        nonlocal sent
        await asyncio.sleep(rng.random())  # students are not in step
        step = 0
        while time.perf_counter() < stop_at:
            tick = time.perf_counter()
            step += 1
            await s.move_slider(round(5.0 + 0.1 * ((7 * k + step) % 150), 1) + 0.001 * (step % 2))
            sent += 1
            await asyncio.sleep(max(0.0, 1.0 - (time.perf_counter() - tick)))

    await asyncio.gather(*(student(s, k) for k, s in enumerate(sessions)))
    # answers still on the way count as latency (up to 30 s), unanswered ones as lost
    drain_until = time.perf_counter() + 30.0
    while any(s.pending for s in sessions) and time.perf_counter() < drain_until:
        await asyncio.sleep(0.05)
    cpu = server.cpu_s() - c0
    elapsed = duration + (time.perf_counter() - stop_at)
    latencies = sorted(x for s in sessions for x in s.latencies)
    lost = sum(len(s.pending) for s in sessions)
    for s in sessions:
        s.close()
    return {"open_s": open_s, "rss_open": rss_open, "latencies": latencies, "lost": lost, "sent": sent,
            "cpu": cpu, "elapsed": elapsed, "received": sum(s.received for s in sessions),
            "models": sessions[0].models if sessions else 0}


def reference_ms(repeats: int = 5) -> float:
    """How fast this machine runs now: CPU ms of a fixed workload like a session's, the fastest of ``repeats``.

    50 Bokeh widgets and a figure are made, put in a document and serialized, in
    this (the client's) process while the server idles.  This 2-core VM runs the
    same code up to twice as slowly in some hours; the ratio of this figure to
    :data:`REFERENCE_NOMINAL_MS` tells such an hour from slower code.
    """
    from bokeh.document import Document
    from bokeh.models import Column, Div, Slider
    from bokeh.plotting import figure

    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        doc = Document()
        widgets = [Slider(title=f"s{i}", start=0, end=10, value=i % 10, step=0.1) for i in range(30)]
        texts = [Div(text=f"<b>{i}</b>") for i in range(20)]
        fig = figure(height=200, title="reference")
        fig.line(list(range(100)), [i * 0.5 for i in range(100)])
        doc.add_root(Column(children=[*widgets, *texts, fig]))
        json.dumps(doc.to_json(deferred=False), default=str)
        best = min(best, time.process_time() - t0)
    return 1e3 * best


def pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def verdict(ok: bool) -> str:
    return "OK" if ok else "MISSED"


async def run(args) -> int:
    server = PanelServer(Path(args.app).resolve(), args.num_procs, args.lifetime_ms)
    started = time.perf_counter()
    try:
        server.wait_listening()
        load_avg = os.getloadavg()
        rss_start = server.rss_mb()
        print(f"panel serve {Path(args.app).name} --num-procs {args.num_procs} on {server.url} "
              f"(--check-unused-sessions/--unused-session-lifetime {args.lifetime_ms} ms); "
              f"{psutil.cpu_count()} cores, load average before {load_avg[0]:.2f}")
        print(f"server RSS at start (nothing opened): {rss_start:.0f} MB")

        t0 = time.perf_counter()
        warm = await open_close(server.url, args.warmup, args.open_concurrency)
        warm_s = time.perf_counter() - t0
        waited, rss_warm = await wait_destroyed(server)
        print(f"warm-up: {args.warmup} sessions opened and closed in {warm_s:.0f} s "
              f"({warm[0].models if warm else 0} models each), destroyed and settled after {waited:.0f} s: "
              f"RSS {rss_warm:.0f} MB")

        reference_before = reference_ms()
        cpu, wall, steps = await one_by_one(server, args.more)
        reference_after = reference_ms()
        waited, rss_more = await wait_destroyed(server)
        growth = rss_more - rss_warm
        per = growth / max(args.more, 1)
        mean_cpu = statistics.mean(cpu) if cpu else float("nan")
        print(f"{args.more} more sessions opened one by one and closed; destroyed and settled after {waited:.0f} s: "
              f"RSS {rss_more:.0f} MB; server CPU per session, median: "
              + ", ".join(f"{label} {statistics.median(v):.2f} s" for label, v in steps.items() if v)
              + " (page = GET: build + page render; document = PULL-DOC: serialize; ready = document_ready)")

        res = await load(server, args.sessions, args.duration, args.open_concurrency)
        waited, rss_load = await wait_destroyed(server)
        lat = res["latencies"]
        p50, p95 = 1e3 * pct(lat, 0.5), 1e3 * pct(lat, 0.95)
        print(f"load: {args.sessions} sessions opened in {res['open_s']:.0f} s (RSS {res['rss_open']:.0f} MB with all open), "
              f"{res['sent']} slider changes in {res['elapsed']:.0f} s, {len(lat)} answered, {res['lost']} unanswered; "
              f"server CPU {res['cpu'] / res['elapsed']:.2f} cores; closed and destroyed after {waited:.0f} s: "
              f"RSS {rss_load:.0f} MB")

        speed = 0.5 * (reference_before + reference_after) / REFERENCE_NOMINAL_MS  # > 1: a slower hour than the nominal
        print(f"machine speed: the reference workload took {reference_before:.0f} ms before the sessions and "
              f"{reference_after:.0f} ms after ({REFERENCE_NOMINAL_MS:.0f} ms nominal): this hour runs {speed:.2f}x the "
              f"nominal time; per session at the nominal speed: {mean_cpu / speed:.2f} s")

        rows = [
            ("memory kept per closed session", f"{per:.2f} MB ({growth:+.0f} MB over {args.more})",
             f"growth <= {GOAL_GROWTH_MB:.0f} MB", growth / GOAL_GROWTH_MB, growth <= GOAL_GROWTH_MB),
            ("server CPU per new session", f"{mean_cpu:.2f} s (median {statistics.median(cpu):.2f}, wall {statistics.median(wall):.2f} s)",
             f"<= {GOAL_SESSION_CPU_S} s", mean_cpu / GOAL_SESSION_CPU_S, mean_cpu <= GOAL_SESSION_CPU_S),
            (f"slider -> trace, {args.sessions} sessions at 1/s", f"p50 {p50:.0f} ms, p95 {p95:.0f} ms",
             f"p95 <= {GOAL_P95_MS:.0f} ms", p95 / GOAL_P95_MS, p95 <= GOAL_P95_MS and res["lost"] == 0),
        ]
        print()
        print(f"{'measure':<36} {'measured':<44} {'goal':<18} {'ratio':>6}  verdict")
        for name, measured, goal, ratio, ok in rows:
            print(f"{name:<36} {measured:<44} {goal:<18} {ratio:6.2f}  {verdict(ok)}")
        rebuilt = server.log_text().count(REBUILT)
        if rebuilt:
            print(f"{rebuilt} sessions were built twice (their websocket came after --unused-session-lifetime "
                  f"{args.lifetime_ms} ms, or reached another process than their page): the CPU and load figures "
                  "include those second builds")
        print(f"(total {time.perf_counter() - started:.0f} s; load average after {os.getloadavg()[0]:.2f})")
        return 0 if all(ok for *_, ok in rows) else 1
    finally:
        server.stop()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sessions", type=int, default=None, help="concurrent sessions of the load phase (default 30)")
    p.add_argument("--duration", type=float, default=None, help="seconds of slider moves in the load phase (default 20)")
    p.add_argument("--num-procs", type=int, default=1, help="panel serve --num-procs (default 1)")
    p.add_argument("--warmup", type=int, default=None, help="sessions opened and closed before measuring (default 30)")
    p.add_argument("--more", type=int, default=None,
                   help="sessions opened one by one after the warm-up: CPU per session and memory growth (default 30)")
    p.add_argument("--open-concurrency", type=int, default=2, help="sessions being opened at once (default 2)")
    p.add_argument("--lifetime-ms", type=int, default=500,
                   help="--check-unused-sessions and --unused-session-lifetime of the server (default 500)")
    p.add_argument("--app", default=str(APP), help="the app file to serve (default dashboard/app.py)")
    p.add_argument("--quick", action="store_true",
                   help="a short run: --warmup 10 --more 10 --sessions 10 --duration 10 (unless given)")
    args = p.parse_args(argv)
    for name, full, quick in (("sessions", 30, 10), ("duration", 20.0, 10.0), ("warmup", 30, 10), ("more", 30, 10)):
        if getattr(args, name) is None:
            setattr(args, name, quick if args.quick else full)
    return asyncio.run(run(args))


if __name__ == "__main__":
    sys.exit(main())
