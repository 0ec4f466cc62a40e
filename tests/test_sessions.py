"""Closed browser sessions are released: nothing of a closed session (its SessionState, its Panel objects,
its Bokeh document) survives on the server.

A real Panel server runs in a thread of this process (``panel.io.server.get_server``)
and serves a small wrapper of the real app (``dashboard.app.serve``, as `panel serve` runs it) that
registers :func:`dashboard.lifecycle.release`; ``bokeh.client.ClientSession`` opens
real websocket sessions (the server builds each one's document; the client does not
pull it: deserializing the document in this process would cost seconds per session).
The server discards a closed session after 100 ms (``unused_session_lifetime``), so
the test only polls, with generous timeouts, for the server's own cleanup.  Without
``release``, Panel's ``Callback.registry`` keeps every widget with a JS callback of a
closed session, see dashboard/lifecycle.py.  The serving tests run with the speed-ups on and off
(``TANDEM_RIDE_SPEEDUPS``), each server in a process whose speed-ups were taken out first.
"""

from __future__ import annotations

import asyncio
import gc
import socket
import threading
import time
import weakref
from contextlib import contextmanager
from pathlib import Path

import pytest

pytestmark = pytest.mark.xdist_group("sessions")

ROOT = Path(__file__).resolve().parents[1]
WRAPPER = f"""
import sys
sys.path.insert(0, {str(ROOT)!r})
import panel as pn
from dashboard.app import serve
from dashboard.lifecycle import release

pn.state.on_session_destroyed(release)
serve()  # as `panel serve dashboard/app.py` builds a page (gc.freeze and one model-graph walk included)
"""
TIMEOUT = 60.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(predicate, what: str, timeout: float = TIMEOUT) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(0.05)


def _new_states(before: set[int]) -> list:
    from dashboard.state import SessionState

    gc.collect()
    return [o for o in gc.get_objects() if isinstance(o, SessionState) and id(o) not in before]


class _Server:
    """get_server() on its own IOLoop in a daemon thread."""

    def __init__(self, app: Path):
        from panel.io.server import get_server
        from tornado.ioloop import IOLoop

        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}/{app.stem}"
        self.path = "/" + app.stem
        ready = threading.Event()
        self.error: BaseException | None = None

        def run():
            try:
                asyncio.set_event_loop(asyncio.new_event_loop())
                self.loop = IOLoop.current()
                self.server = get_server({app.stem: app}, port=self.port, address="127.0.0.1",
                                         websocket_origin=[f"127.0.0.1:{self.port}"], loop=self.loop, start=False,
                                         show=False, check_unused_sessions_milliseconds=100,
                                         unused_session_lifetime_milliseconds=100)
                self.server.start()
            except BaseException as err:  # noqa: BLE001 - reported to the test thread
                self.error = err
                ready.set()
                return
            ready.set()
            self.loop.start()
            self.loop.close()

        self.thread = threading.Thread(target=run, daemon=True, name="panel-server")
        self.thread.start()
        ready.wait(TIMEOUT)
        if self.error is not None:
            raise self.error

    @property
    def context(self):
        return self.server._tornado._applications[self.path]

    def session_count(self) -> int:
        return len(list(self.context.sessions))

    def server_document(self, session_id: str):
        return self.context.get_session(session_id).document

    def stop(self) -> None:
        def shutdown():
            self.server.stop()
            self.loop.stop()

        self.loop.add_callback(shutdown)
        self.thread.join(TIMEOUT)


def _open(url: str):
    """A real websocket session: the server builds the app's document for it (as for a browser tab)."""
    from bokeh.client import ClientSession
    from bokeh.util.token import generate_session_id

    client = ClientSession(session_id=generate_session_id(), websocket_url=url.replace("http://", "ws://", 1) + "/ws")
    client.connect()
    assert client.connected, f"no websocket session at {url}: {client.error_reason} {client.error_detail}"
    return client


@contextmanager
def _served(tmp_path, monkeypatch, speedups_value: str):
    """The app served in this process as a new server process would serve it: no speed-up installed before."""
    from dashboard import lifecycle, speedups

    monkeypatch.setenv(speedups.ENV, speedups_value)
    speedups.uninstall()
    monkeypatch.setattr(lifecycle, "_PREPARED", False)
    from panel.io.state import state as pn_state

    app = tmp_path / "app_released.py"
    app.write_text(WRAPPER)
    # Panel's process-wide list of busy spinners, as a new process has it: empty.  Without the speed-up busy, a
    # change sets every listed spinner, and the pages other tests of this process rendered, or a stopped server
    # (which destroys no session), left theirs there, tied to event loops that are closed now
    indicators = list(pn_state._indicators)
    pn_state._indicators.clear()
    srv = _Server(app)
    try:
        yield srv
    finally:
        srv.stop()
        speedups.uninstall()
        pn_state._indicators[:] = indicators


@pytest.fixture(params=["speedups", "no_speedups"])
def server(request, tmp_path, monkeypatch):
    with _served(tmp_path, monkeypatch, "1" if request.param == "speedups" else "0") as srv:
        srv.speedups = request.param == "speedups"
        yield srv


def test_closed_sessions_are_released(server):
    from panel.links import Callback

    from dashboard import lifecycle as sessions
    from dashboard.state import SessionState

    gc.collect()
    before = {id(o) for o in gc.get_objects() if isinstance(o, SessionState)}

    clients = [_open(server.url) for _ in range(4)]
    keep, closing = clients[0], clients[1:]
    # one state per open session: the check below would see a survivor
    states = _new_states(before)
    assert len(states) == len(clients), f"{len(states)} new SessionState objects for {len(clients)} open sessions"
    refs = [weakref.ref(s) for s in states]
    del states
    keep_doc = server.server_document(keep.id)
    keep_objects = sessions.tracked(keep_doc)
    assert keep_objects, "dashboard.sessions.track recorded nothing for a rendered session"
    keep_callbacks = [obj for obj in keep_objects if obj in Callback.registry]
    # every Panel object and the Bokeh document of the sessions about to close, weakly
    closing_docs = [server.server_document(client.id) for client in closing]
    closing_objects = [weakref.ref(obj) for doc in closing_docs for obj in sessions.tracked(doc)]
    closing_docs = [weakref.ref(doc) for doc in closing_docs]
    assert len(closing_objects) >= len(closing) * len(keep_objects) // 2

    for client in closing:
        client.close()
    _wait(lambda: server.session_count() == 1, "the server to discard the closed sessions")

    def one_left() -> bool:
        gc.collect()
        return sum(r() is not None for r in refs) == 1

    _wait(one_left, "the closed sessions' SessionState objects to be collected", timeout=20)
    # not only the states: nothing of what the closed sessions rendered (e.g. a button with a JS callback) stays
    survivors = [type(r()).__name__ for r in closing_objects if r() is not None]
    assert not survivors, f"{len(survivors)} Panel objects of closed sessions survived: {sorted(set(survivors))}"
    assert all(r() is None for r in closing_docs), "a closed session's Bokeh document survived"

    # releasing the closed sessions left the open one alone: its document, state and JS callbacks
    assert server.server_document(keep.id) is keep_doc
    (alive,) = [r() for r in refs if r() is not None]
    assert alive.result is not None and alive.param.watchers
    assert all(obj in Callback.registry for obj in keep_callbacks)
    assert sessions.tracked(keep_doc) >= keep_objects

    del alive, keep_objects, keep_callbacks, keep_doc
    keep.close()
    _wait(lambda: server.session_count() == 0, "the server to discard the last session")

    def none_left() -> bool:
        gc.collect()
        return all(r() is None for r in refs)

    _wait(none_left, "the last session's SessionState to be collected", timeout=20)


def test_each_served_session_has_its_own_spinner(server):
    """With the speed-up, a served page's busy spinner is attached to its session, not to Panel's process-wide
    busy state; without it, each page's spinner is in Panel's own list."""
    from panel.io.state import state as pn_state

    from dashboard.speedups import busy

    indicators = len(pn_state._indicators)
    clients = [_open(server.url) for _ in range(2)]
    try:
        docs = [server.server_document(client.id) for client in clients]
        if not server.speedups:
            assert not busy.installed() and all(busy._spinner(doc) is None for doc in docs)
            assert len(pn_state._indicators) == indicators + 2, "each page's spinner is in Panel's own list"
            return
        spinners = [busy._spinner(doc) for doc in docs]
        assert all(s is not None for s in spinners) and spinners[0] is not spinners[1]
        assert busy.installed() and not any(s in pn_state._indicators for s in spinners)
    finally:
        for client in clients:
            client.close()


def test_a_change_reaches_the_browser_in_valid_bokeh_frames(server):
    """The page's document and a change's patch message, each written in one go (sessions.send_message_in_one_write,
    sessions.dispatch_in_one_write), are Bokeh's protocol: a Bokeh client builds the document from the one and
    applies the other, and holds the server's traces, binary buffers included."""
    import numpy as np
    import panel.io.document as panel_document
    from bokeh.events import DocumentReady
    from bokeh.models import Slider

    from dashboard.speedups import websocket

    client = _open(server.url)
    try:
        from bokeh.server.views.ws import WSHandler

        # installed by the first page served, or Panel's and Bokeh's own
        assert (panel_document.dispatch_tornado is websocket.dispatch_in_one_write) == server.speedups
        assert (WSHandler.send_message is websocket.send_message_in_one_write) == server.speedups
        client.pull()  # the client's copy of the document (PULL-DOC: one write), which the server's patches then change
        doc = server.server_document(client.id)
        slider = next(m for m in doc.models if isinstance(m, Slider) and m.title == "speed v [m/s]")
        trace = next(m for m in doc.models if getattr(m, "name", None) == "A z_ch").data_source
        mirror = client.document.get_model_by_id(trace.id)
        before = np.array(mirror.data["y"])
        assert before.size > 100 and np.array_equal(before, trace.data["y"])
        # what the browser sends: the page is drawn (Panel then writes to it directly), and a slider move
        client.document.callbacks.send_event(DocumentReady())
        client.document.get_model_by_id(slider.id).value = slider.value + 2.0
        deadline = time.monotonic() + TIMEOUT

        def changed() -> bool:
            y = np.asarray(mirror.data["y"])
            return time.monotonic() > deadline or y.shape != before.shape or not np.array_equal(y, before)

        def run_client_until(predicate) -> None:  # the client applies messages while its loop runs
            loop = client._connection._loop
            stop = loop.call_later(TIMEOUT, loop.stop)
            client._connection._loop_until(predicate)
            loop.remove_timeout(stop)

        run_client_until(changed)
        run_client_until(lambda: time.monotonic() > deadline or np.array_equal(np.asarray(mirror.data["x"]), trace.data["x"]))
        for column in ("x", "y"):
            received, sent = np.asarray(mirror.data[column]), np.asarray(trace.data[column])
            assert received.dtype == np.float32 and np.array_equal(received, sent), column
        assert not np.array_equal(np.asarray(mirror.data["y"]), before), "the new trace never arrived"
    finally:
        client.close()


def test_a_tab_first_shown_reaches_the_browser_with_its_data_in_one_message(server):
    """A tab is built when first shown: its plots and their first data are one patch message.  Sent apart, the
    browser built, laid out and painted the plots empty and then again with their data (~300 ms more of a first
    opening, bench_browser)."""
    from bokeh.events import DocumentReady

    client = _open(server.url)
    try:
        client.pull()
        tabs = next(m for m in client.document.models if type(m).__name__ == "Tabs")
        titles = [panel.title for panel in tabs.tabs]
        patches = []
        apply = client.document.apply_json_patch

        def recording_apply(patch, *args, **kwargs):
            patches.append({(e["kind"], e.get("attr")) for e in getattr(patch, "content", patch)["events"]})
            return apply(patch, *args, **kwargs)

        client.document.apply_json_patch = recording_apply
        client.document.callbacks.send_event(DocumentReady())
        tabs.active = titles.index("Tire loads")
        loop, deadline = client._connection._loop, time.monotonic() + TIMEOUT
        stop = loop.call_later(TIMEOUT, loop.stop)
        client._connection._loop_until(
            lambda: time.monotonic() > deadline or any(("ColumnDataChanged", "data") in p for p in patches))
        loop.remove_timeout(stop)
        built = [p for p in patches if ("ModelChanged", "children") in p]
        assert built, f"the tab never arrived: {patches}"
        assert ("ColumnDataChanged", "data") in built[0], f"the tab's plots came without their data: {patches}"
    finally:
        client.close()


def test_warming_the_process_builds_what_sessions_reuse_and_keeps_nothing_of_its_page(monkeypatch):
    """dashboard.app.warm_process builds one page in a scratch document: the default solve is then shared,
    and the page itself (its document, its state, Panel's registry entries) is gone, as it must be before the
    process freezes what is alive (gc.freeze: never collected)."""
    import bokeh.document
    import panel as pn
    from bokeh.document import Document
    from panel.io.state import state as pn_state

    import dashboard.app as app
    from dashboard.shared_solves import shared_solves, solve_key

    documents, states = [], []

    class Recorded(Document):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            documents.append(weakref.ref(self))

    def recorded_state(*args, **kwargs):
        state = create_state(*args, **kwargs)
        states.append(weakref.ref(state))
        return state

    create_state = app.create_state
    monkeypatch.setattr(bokeh.document, "Document", Recorded)
    monkeypatch.setattr(app, "create_state", recorded_state)
    monkeypatch.setattr(pn.config, "notifications", True)  # as served: the page shows Panel's notification area
    names = ("_views", "_indicators", "_fake_roots", "_stylesheets", "_locations", "_templates", "_notifications")
    before = {name: len(getattr(pn_state, name, ())) for name in names}
    shared_solves.clear()
    app.warm_process()
    gc.collect()
    assert len(states) == 1 and states[0]() is None, "the scratch page's state is still alive"
    assert documents and all(ref() is None for ref in documents), "the scratch document is still alive"
    assert {name: len(getattr(pn_state, name, ())) for name in names} == before
    hits = shared_solves.hits
    session = create_state()
    assert shared_solves.hits == hits + 1 and solve_key(session) in shared_solves._results  # the default solve, made once


def _page_is_whole(client) -> None:
    """The session's document is the dashboard: its tabs, sliders and traces (not an empty Bokeh application)."""
    client.pull()
    kinds = {type(model).__name__ for model in client.document.models}
    assert {"Tabs", "Slider", "ColumnDataSource", "GlyphRenderer"} <= kinds, sorted(kinds)
    tabs = next(m for m in client.document.models if type(m).__name__ == "Tabs")
    assert len(tabs.tabs) == 9


@pytest.mark.parametrize("package, version", [("bokeh", "3.8.2"), ("panel", "1.10.0"), ("tornado", "6.5.2")])
def test_a_speed_up_for_other_framework_versions_is_skipped_with_a_warning_and_the_app_serves(package, version, tmp_path,
                                                                                               monkeypatch, caplog):
    """A framework version outside a speed-up's verified ones (Bokeh 3.8.2, as a clean install could resolve before
    the bounds; the next Panel or Tornado minor): each such speed-up is skipped with one warning naming the version,
    the others install, Bokeh validates documents unless document_checks is installed, and the page is whole."""
    import urllib.request

    from bokeh.settings import settings as bokeh_settings

    from dashboard import speedups

    real = speedups._installed_version
    monkeypatch.setattr(speedups, "_installed_version", lambda name: version if name == package else real(name))
    with caplog.at_level("WARNING", logger="dashboard.speedups"), _served(tmp_path, monkeypatch, "1") as srv:
        assert urllib.request.urlopen(srv.url, timeout=TIMEOUT).status == 200
        client = _open(srv.url)
        try:
            _page_is_whole(client)
        finally:
            client.close()
        affected = {s.name for s in speedups.SPEEDUPS if package in s.verified}
        warnings = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
        assert affected and {w.split()[1] for w in warnings} == affected and len(warnings) == len(affected)
        assert all(f"{package} {version} is not among the verified" in w for w in warnings)
        assert set(speedups.installed()) == {s.name for s in speedups.SPEEDUPS} - affected
        assert bokeh_settings.perform_document_validation() is ("document_checks" in affected)


def test_a_speed_up_missing_a_private_name_is_skipped_with_a_warning_and_the_app_serves(tmp_path, monkeypatch, caplog):
    """Where a private name a speed-up needs is gone upstream (simulated: each looks one more name up, which does not
    exist), it leaves the framework as it was, with one warning naming it, and the page is whole."""
    import panel.io.server as panel_server
    from bokeh.core.has_props import HasProps
    from bokeh.core.serialization import Serializer

    from dashboard import speedups
    from dashboard.speedups import bokeh_models, bokeh_wire, bokehjs, busy, checks, prototypes, warm, websocket

    gone = "_renamed_upstream"
    for module, names in ((bokeh_models, "_WALKS"), (bokeh_wire, "_SERIALIZER_STATE"), (checks, "_SETTINGS"),
                          (bokehjs, "_PANEL_NAMES"), (busy, "_PANEL_NAMES"), (websocket, "_BOKEH_METHODS"),
                          (websocket, "_TORNADO_FIELDS"), (warm, "_REGISTRIES")):
        monkeypatch.setattr(module, names, (*getattr(module, names), gone))
    monkeypatch.setattr(prototypes, "_BOOKKEEPING", prototypes._BOOKKEEPING | {gone})
    upstream = (HasProps.__init__, Serializer.encode, panel_server.bundle_resources)
    with caplog.at_level("WARNING", logger="dashboard.speedups"), _served(tmp_path, monkeypatch, "1") as srv:
        client = _open(srv.url)
        try:
            _page_is_whole(client)
        finally:
            client.close()
        warnings = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
        assert {w.split()[1] for w in warnings} == {s.name for s in speedups.SPEEDUPS} and len(warnings) == len(speedups.SPEEDUPS)
        assert all(gone in w for w in warnings), warnings
        assert speedups.installed() == () and (HasProps.__init__, Serializer.encode, panel_server.bundle_resources) == upstream
