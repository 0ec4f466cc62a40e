"""Speed-up ``busy``: Panel's busy indicator per browser session, not per server process (Panel 1.9).

Panel (1.9) keeps one busy state for the whole process: every event any session's
widget sends (``state._add_busy_event``) sets ``state.busy``, and that sets the
header spinner of *every* open session.  In a class of 30, each student's
spinner turns whenever anyone moves a slider, and every slider move pays for
30 spinner changes on and 30 off (each a property change scheduled into another
session's document), a cost that grows with the square of the class size.

:func:`install` (once per server process) routes a busy event to the spinner of
the session whose document is current when it starts (every Panel event and
periodic callback runs with its session's document current); a session's
spinner is registered with :func:`attach` and taken out of Panel's process-wide
list.  An event with no attached session (none current, or a page that did not
attach its spinner) goes to Panel's own handling.
"""

from __future__ import annotations

import threading
import weakref

from bokeh.document import Document
from panel.io.state import state as pn_state

__all__ = ["attach", "install", "installed", "uninstall"]

_LOCK = threading.Lock()
# weak both ways: a spinner refers to its document (through its Bokeh model), and a value kept strongly would keep its key
_spinners: "weakref.WeakKeyDictionary[Document, weakref.ref]" = weakref.WeakKeyDictionary()
_running: "weakref.WeakKeyDictionary[Document, set[str]]" = weakref.WeakKeyDictionary()
_owner: dict[str, "weakref.ref[Document]"] = {}  # a running event's session document
_panel: dict[str, object] = {}  # Panel's own handlers, while installed
#: Panel's private names this replaces or edits.
_PANEL_NAMES = ("_add_busy_event", "_remove_busy_event", "_indicators")


def attach(doc: Document, spinner) -> None:
    """Make ``spinner`` (a Panel boolean indicator) show the busy state of ``doc``'s session only (when installed)."""
    if not installed():
        return
    if spinner in getattr(pn_state, "_indicators", []):
        pn_state._indicators.remove(spinner)
    with _LOCK:
        _spinners[doc] = weakref.ref(spinner)


def _spinner(doc: Document | None):
    ref = _spinners.get(doc) if doc is not None else None
    return ref() if ref is not None else None


def _add_busy_event(event_id: str) -> None:
    doc = pn_state.curdoc
    spinner = _spinner(doc)
    if spinner is None:
        _panel["add"](event_id)
        return
    with _LOCK:
        running = _running.setdefault(doc, set())
        first = not running
        running.add(event_id)
        _owner[event_id] = weakref.ref(doc)
    if first:
        spinner.value = True


def _remove_busy_event(event_id: str) -> None:
    with _LOCK:
        ref = _owner.pop(event_id, None)
        doc = ref() if ref is not None else None
        running = _running.get(doc) if doc is not None else None
        if running is not None:
            running.discard(event_id)
        spinner = _spinner(doc)
    if ref is None:
        _panel["remove"](event_id)
    elif spinner is not None and not running:
        spinner.value = False


def install(name: str = "busy") -> None:
    """Route every later busy event of this process to its own session's spinner (idempotent)."""
    with _LOCK:
        if _panel:
            return
        add, remove, _ = (getattr(pn_state, name) for name in _PANEL_NAMES)  # a missing one raises here
        _panel["add"], _panel["remove"] = add, remove
        pn_state._add_busy_event = _add_busy_event
        pn_state._remove_busy_event = _remove_busy_event


def uninstall(name: str = "busy") -> None:
    """Panel's own busy state again; spinners attached since are given back to Panel's list."""
    with _LOCK:
        if not _panel:
            return
        del pn_state._add_busy_event, pn_state._remove_busy_event  # the instance's: Panel's methods show again
        _panel.clear()
        spinners = [ref() for ref in _spinners.values()]
        _spinners.clear()
        _running.clear()
        _owner.clear()
    for spinner in spinners:
        if spinner is not None and spinner not in pn_state._indicators:
            pn_state._indicators.append(spinner)


def installed() -> bool:
    return bool(_panel)
