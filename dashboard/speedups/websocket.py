"""Speed-up ``websocket_one_write``: a served session's messages reach the browser in one write each.

Bokeh sends a message as 3 frames plus 2 per binary
buffer (a change's traces are ~40 buffers; the page's document ~570 frames), each
a socket write and an asyncio task.  The same frames, in the same order, are
written in one go; with compression negotiated, Panel's and Bokeh's own functions
write them.  The frames are built here (RFC 6455 5.2) on Tornado's private stream
fields, verified per Tornado minor version.  One write per message also keeps
Nagle's algorithm from holding a message's small frames for the browser's delayed
acknowledgement.
"""

from __future__ import annotations

import asyncio
import json
import logging
import struct

from tornado.iostream import StreamClosedError
from tornado.websocket import WebSocketClosedError, WebSocketProtocol13

__all__ = ["install", "uninstall"]

log = logging.getLogger(__name__)
#: The fields of Tornado's websocket protocol that the one-write path reads and writes.
_TORNADO_FIELDS = ("_compressor", "mask_outgoing", "stream", "_wire_bytes_out")
#: Bokeh's and Panel's functions replaced.
_BOKEH_METHODS = ("send_message",)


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
    for name in _BOKEH_METHODS:
        getattr(WSHandler, name)  # a missing one raises before anything changes
    # the fields written here are those Tornado's protocol sets up
    probe = {*WebSocketProtocol13.__init__.__code__.co_names, *WebSocketProtocol13.__mro__[1].__init__.__code__.co_names}
    missing = [name for name in _TORNADO_FIELDS if name not in probe]
    if missing:
        raise AttributeError(f"Tornado's WebSocketProtocol13 no longer sets {', '.join(missing)}")
    if panel_document.dispatch_tornado is not dispatch_in_one_write:
        _PANEL_DISPATCH = panel_document.dispatch_tornado
        panel_document.dispatch_tornado = dispatch_in_one_write
    if WSHandler.send_message is not send_message_in_one_write:
        _BOKEH_SEND_MESSAGE = WSHandler.send_message
        WSHandler.send_message = send_message_in_one_write


_PANEL_DISPATCH = None
_BOKEH_SEND_MESSAGE = None


def install(name: str = "websocket_one_write") -> None:
    websocket_messages_in_one_write()


def uninstall(name: str = "websocket_one_write") -> None:
    import panel.io.document as panel_document
    from bokeh.server.views.ws import WSHandler

    global _PANEL_DISPATCH, _BOKEH_SEND_MESSAGE
    if _PANEL_DISPATCH is not None:
        panel_document.dispatch_tornado, _PANEL_DISPATCH = _PANEL_DISPATCH, None
    if _BOKEH_SEND_MESSAGE is not None:
        WSHandler.send_message, _BOKEH_SEND_MESSAGE = _BOKEH_SEND_MESSAGE, None
