"""Free a closed browser session: ``pn.state.on_session_destroyed(release)``.

Why a closed session stayed in memory (Panel 1.9.4; measured with
``benchmarks/bench_serve.py`` and gc referrer walks, see tests/test_sessions.py):
Panel keeps every JS callback of a widget (``widget.jscallback(...)``,
``Button.js_on_click(...)``, ``widget.jslink(...)``) in one class-level
``panel.links.Callback.registry``, a ``WeakKeyDictionary`` keyed by the
widget.  The value, the ``Callback``, holds the callback's ``args``; the side
view's args hold the widget itself (``"player": self.player``) and the
magnification slider, whose ``from_param`` watcher closes over the
``SessionState``.  A weak key whose value refers back to it is never
collected, so the registry kept the widget, the state, its ``result`` (the
time histories of both sides), every view watching the state and their Bokeh
models: the whole session, for good, after Bokeh had destroyed its document
(~13 MB per closed session at commit f49e029).  The dashboard's own JS
callbacks are now Bokeh-level ``CustomJS`` on Bokeh models (the side view's
sliders and buttons, the copy-link button), so they never enter the registry;
:func:`release` stays as the guard for any Panel-level JS callback a view adds.

:func:`release` removes the closed session's entries from that registry (and
only those: :func:`track`, a Panel preprocessing hook installed on import,
records which Panel objects every document rendered); after that the session
is unreachable and Panel's scheduled ``gc.collect()`` frees it.  Nothing here
touches a live session, nor an object that another live document also shows.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import gc
import json
import logging
import struct
import threading
import weakref
from typing import Any, Callable

from bokeh.settings import settings as bokeh_settings
from panel.io.resources import get_dist_path, patch_model_css
from panel.io.state import state as pn_state
from panel.links import Callback
from panel.viewable import Viewable
from tornado.iostream import StreamClosedError
from tornado.websocket import WebSocketClosedError, WebSocketProtocol13

from dashboard import busy, fast_bokeh, page_resources

__all__ = ["local_style_sheets", "prepare_process", "release", "track", "tracked", "when_closed"]

log = logging.getLogger(__name__)

#: Panel objects rendered into each (live) document, weakly: document -> WeakSet of Viewables.
_RENDERED: "weakref.WeakKeyDictionary[Any, weakref.WeakSet]" = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def track(root_view: Viewable, root_model, changed: Viewable | None = None, old_models=None) -> None:
    """Panel preprocessing hook: remember the Panel objects a document renders (new roots and changed parts).

    Never raises: a bookkeeping error must not break a page (the session would then only not be released).
    """
    try:
        doc = getattr(root_model, "document", None) or pn_state.curdoc
        if doc is None:
            return
        objects = (changed if changed is not None else root_view).select(Viewable)
        with _LOCK:
            seen = _RENDERED.get(doc)
            if seen is None:
                seen = _RENDERED[doc] = weakref.WeakSet()
            seen.update(objects)
    except Exception:  # noqa: BLE001
        log.debug("dashboard.sessions.track failed", exc_info=True)


def _install() -> None:
    if track not in Viewable._preprocessing_hooks:
        Viewable._preprocessing_hooks.append(track)


def tracked(doc) -> set:
    """The Panel objects recorded for a document (for tests and diagnostics)."""
    with _LOCK:
        return set(_RENDERED.get(doc, ()))


def _drop_callbacks(doc, objects: set) -> int:
    """Remove the Callbacks/Links registered on ``objects`` unless another live document shows the same object."""
    registry = Callback.registry  # Link and every Callback subclass share this one dict
    sources = [source for source in list(registry.keys()) if source in objects]
    if not sources:
        return 0
    with _LOCK:
        others = [list(seen) for d, seen in _RENDERED.items() if d is not doc]
    shared = {obj for objs in others for obj in objs}
    dropped = 0
    for source in sources:
        if source not in shared:
            registry.pop(source, None)
            dropped += 1
    return dropped


def websockets_without_delay() -> None:
    """Set TCP_NODELAY on every Bokeh server websocket as it opens (tornado's ``set_nodelay``).

    Bokeh writes one message as several websocket frames (header, metadata, content, then
    each binary buffer), and tornado leaves Nagle's algorithm on: a frame smaller than the
    segment size waits until the browser acknowledges the previous one, and the browser
    delays that acknowledgement (40 ms on Linux).  A slider's new traces reached the browser
    ~40 ms after the server had written them.  Idempotent.
    """
    from bokeh.server.views.ws import WSHandler

    if getattr(WSHandler.open, "_sets_nodelay", False):
        return
    bokeh_open = WSHandler.open

    @functools.wraps(bokeh_open)
    def open_without_delay(self, *args, **kwargs):
        self.set_nodelay(True)
        return bokeh_open(self, *args, **kwargs)

    open_without_delay._sets_nodelay = True
    WSHandler.open = open_without_delay


def _frame(opcode: int, payload: bytes) -> tuple[bytes, bytes]:
    """One final, unmasked websocket frame (RFC 6455 5.2), as tornado writes a server's: its header and payload."""
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x80 | opcode, n)
    elif n <= 0xFFFF:
        head = struct.pack("!BBH", 0x80 | opcode, 126, n)
    else:
        head = struct.pack("!BBQ", 0x80 | opcode, 127, n)
    return head, payload


def _plain_websocket(handler):
    """The handler's websocket protocol if its frames can be written as bytes here (not compressed, not masked)."""
    ws = getattr(handler, "ws_connection", None)
    if not isinstance(ws, WebSocketProtocol13) or ws._compressor is not None or ws.mask_outgoing:
        return None
    return ws


def _message_bytes(msg) -> bytes:
    """A Bokeh message as the frames ``Message.send`` writes one by one: header, metadata, content, then each
    buffer's ref and bytes; joined, the message's one copy (a frame's header and payload are not joined first)."""
    texts = (msg.header_json, msg.metadata_json, msg.content_json)
    parts = [part for text in texts for part in _frame(0x1, text.encode("utf-8"))]
    for buffer in msg._buffers:
        parts += [*_frame(0x1, json.dumps(buffer.ref).encode("utf-8")), *_frame(0x2, buffer.to_bytes())]
    return b"".join(parts)


def _write(ws, data: bytes):
    """Write a message's frames to the websocket's stream at once: the stream's future, or None if it is closed."""
    try:
        written = ws.stream.write(data)
    except StreamClosedError:
        return None
    ws._wire_bytes_out += len(data)
    return written


def dispatch_in_one_write(conn, events=None, msg=None) -> list:
    """Panel's ``dispatch_tornado`` with a message's websocket frames written in one go.

    Bokeh sends a message as 3 frames plus 2 per binary buffer, and a change's traces are ~40
    buffers: Panel wrote each frame on its own (``write_message``: a socket write and an asyncio
    task per frame), ~0.1 ms a frame; measured, a speed change's server CPU fell from ~50 to
    ~45 ms.  The frames are the same, in the same order; with compression negotiated Panel's own
    function writes them.
    """
    ws = _plain_websocket(conn._socket)
    if ws is None:
        return _PANEL_DISPATCH(conn, events, msg)
    if ws.is_closing():
        return []
    if msg is None:
        if not events:
            return []
        msg = conn.protocol.create("PATCH-DOC", events)
    written = _write(ws, _message_bytes(msg))

    async def sent() -> None:
        if written is None:
            raise WebSocketClosedError()
        try:
            await written
        except StreamClosedError:
            raise WebSocketClosedError() from None

    return [asyncio.ensure_future(sent())]


async def send_message_in_one_write(handler, message) -> None:
    """Bokeh's ``WSHandler.send_message`` with the message's frames written in one go (under its write lock).

    The page's whole document (the reply to the browser's PULL-DOC) is ~280 buffers, ~570
    frames: written one by one, a socket write and an await each, a twentieth of a new
    session's server CPU.  The same frames, in the same order; with compression negotiated
    Bokeh's own method writes them.
    """
    ws = _plain_websocket(handler)
    if ws is None:
        return await _BOKEH_SEND_MESSAGE(handler, message)
    with await handler.write_lock.acquire():
        written = None if ws.is_closing() else _write(ws, _message_bytes(message))
        try:
            if written is None:
                raise StreamClosedError()
            await written
        except StreamClosedError:
            log.warning("Failed sending message as connection was closed")  # Bokeh's words; on_close() follows


def websocket_messages_in_one_write() -> None:
    """Make Panel write each patch message, and Bokeh's server every other message (the page's document),
    in one write (:func:`dispatch_in_one_write`, :func:`send_message_in_one_write`; idempotent)."""
    import panel.io.document as panel_document
    from bokeh.server.views.ws import WSHandler

    global _PANEL_DISPATCH, _BOKEH_SEND_MESSAGE
    if panel_document.dispatch_tornado is not dispatch_in_one_write:
        _PANEL_DISPATCH = panel_document.dispatch_tornado
        panel_document.dispatch_tornado = dispatch_in_one_write
    if WSHandler.send_message is not send_message_in_one_write:
        _BOKEH_SEND_MESSAGE = WSHandler.send_message
        WSHandler.send_message = send_message_in_one_write


_PANEL_DISPATCH = None
_BOKEH_SEND_MESSAGE = None


def release(session_context) -> dict:
    """Session-destroyed hook: free what Panel's registries still hold of this session.

    Register it per session (inside the app factory) with ``pn.state.on_session_destroyed(release)``.
    Objects also rendered into another live document are left alone; safe to call twice and for a
    session that never rendered.  Returns what it did: {"callbacks": how many widgets' callbacks were dropped}.
    """
    done = {"callbacks": 0}
    doc = getattr(session_context, "_document", None)
    if doc is None:
        return done
    with _LOCK:
        seen = _RENDERED.pop(doc, None)
    objects = set(seen) if seen is not None else set()
    if not objects:
        return done
    done["callbacks"] = _drop_callbacks(doc, objects)
    return done


_install()


def when_closed(owner, method: str) -> None:
    """Call ``owner.<method>()`` when the current session closes, holding ``owner`` only weakly.

    Does nothing outside a served session (a notebook, a test without a server document).
    """
    doc = pn_state.curdoc
    if doc is None or doc.session_context is None:
        return
    ref = weakref.ref(owner)

    def closed(session_context):  # the parameter name Bokeh requires
        alive = ref()
        if alive is not None:
            getattr(alive, method)()

    doc.on_session_destroyed(closed)


@contextlib.contextmanager
def local_style_sheets(doc):
    """Build a session's page inside this: its style sheets are this server's files, however the session began.

    Panel's models name their CSS files on Panel's CDN, and Panel points them at the
    server's copies when it renders the session's HTML page.  A page that connects its
    websocket after the session's unused lifetime (Bokeh's ``--unused-session-lifetime``,
    15 s: a slow laptop on a crowded classroom network) finds its session discarded, and
    Bokeh builds a new one for the websocket, with no page rendered: every style sheet then
    stayed on the CDN, which an offline classroom cannot reach (a page without Panel's
    styles and 13 failed requests).  So does a websocket that reaches another process of
    ``--num-procs`` than the page's request did (the processes share one socket, and the
    session lives in the first).  Here the server's address is the document's from the
    start (so a tab built later has it too), and a session built for a websocket has its
    page's sheets pointed at the server as Panel's page rendering would.
    """
    variables = doc._template_variables
    variables.setdefault("dist_url", get_dist_path())  # Panel's own choice (its page rendering sets the same)
    yield
    request = getattr(doc.session_context, "request", None)
    if str(getattr(request, "path", "")).endswith("/ws"):
        log.warning("session %s built again for its websocket: its page connected after --unused-session-lifetime, "
                    "or to another process of --num-procs (each such page is built twice)", doc.session_context.id)
        for root in doc.roots:
            patch_model_css(root, dist_url=variables["dist_url"])


_PREPARED = False


def prepare_process(warm: Callable[[], None] | None = None) -> None:
    """Once per server process, before its first session: what makes every later session cheaper.

    - ``warm()``, when given, builds what every session reuses (the app passes one page
      built into a scratch document and dropped: the prototypes, the shared default solve,
      the compiled kernels, the memos), so that it is frozen with the rest below.
    - A session allocates ~10^5 objects, enough to start full collections that
      re-scan every imported module's objects (numba, scipy, bokeh: 0.1-0.2 s each);
      frozen (``gc.freeze``), those are never scanned again.  Only objects alive now
      are frozen; called before any session exists, it keeps no session's memory.
    - Bokeh validates each new document (~10 % of a session's cost).  Every session
      builds the same kind of page, which tests/test_classroom.py validates with all
      its tabs built, so the server skips the check.
    - Bokeh's "expensive error diagnostics" (its words) check the signature of every
      ``on_change`` callback Panel registers, ~7 % of a session; Panel's are right.
    - Bokeh recomputes every property default on each read, about half of a
      session's cost; :mod:`dashboard.fast_bokeh` memoizes them (same documents, tested).
    - Websockets send without Nagle's algorithm (:func:`websockets_without_delay`), and a
      message's frames in one write (:func:`dispatch_in_one_write`, :func:`send_message_in_one_write`).
    - A page's script and style-sheet list is worked out once per configuration
      (:mod:`dashboard.page_resources`), not for each session.
    - A session's busy spinner shows its own work only (:mod:`dashboard.busy`): Panel's
      busy state is process-wide, and set every open session's spinner per change.
    """
    global _PREPARED
    with _LOCK:
        if _PREPARED:
            return
        _PREPARED = True
    bokeh_settings.perform_document_validation.set_value(False)
    bokeh_settings.perform_error_diagnostics.set_value(False)
    fast_bokeh.install()
    websockets_without_delay()
    websocket_messages_in_one_write()
    page_resources.memoize_page_resources()
    busy.install()
    if warm is not None:
        warm()
    gc.collect()
    gc.freeze()
