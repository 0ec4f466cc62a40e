"""A served session's life cycle: what it needs when it begins and what is freed when it closes.

- :func:`when_closed` calls a view's clean-up when its session closes, holding the view weakly.
- :func:`release` (``pn.state.on_session_destroyed(release)``) frees what Panel's
  process-wide ``panel.links.Callback.registry`` still holds of a closed session: a
  weak key whose value refers back to it (a widget's JS callback whose ``args`` hold
  the widget) is never collected, and kept the whole session.  :func:`track`, a
  Panel preprocessing hook, records which Panel objects each document rendered, so
  that only a closed session's entries are dropped, never an object another live
  document also shows.  The dashboard's own JS callbacks are Bokeh ``CustomJS``,
  which never enter that registry; :func:`release` guards any a view adds.
- :func:`local_style_sheets` keeps a page styled from this server when Bokeh builds
  its session for a late websocket, with no HTML page rendered.
- :func:`prepare_process` runs once per server process before its first session:
  the speed-ups (:mod:`dashboard.speedups`), then an optional warm-up.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import threading
import weakref
from typing import Any, Callable

from panel.io.resources import get_dist_path, patch_model_css
from panel.io.state import state as pn_state
from panel.links import Callback
from panel.viewable import Viewable

from dashboard import speedups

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
        log.debug("dashboard.lifecycle.track failed", exc_info=True)


def _install() -> None:
    hooks = getattr(Viewable, "_preprocessing_hooks", None)  # Panel's hook list (its extensions use it too)
    if not isinstance(hooks, list):
        log.warning("Panel has no Viewable._preprocessing_hooks: closed sessions' JS callbacks are not released")
    elif track not in hooks:
        hooks.append(track)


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
    variables = getattr(doc, "_template_variables", None)  # Bokeh's, where Panel's page rendering puts dist_url
    if not isinstance(variables, dict):
        yield
        return
    variables.setdefault("dist_url", get_dist_path())  # Panel's own choice (its page rendering sets the same)
    yield
    request = getattr(doc.session_context, "request", None)
    if str(getattr(request, "path", "")).endswith("/ws"):
        log.warning("session %s built again for its websocket: its page connected after --unused-session-lifetime, "
                    "or to another process of --num-procs (each such page is built twice)", doc.session_context.id)
        for root in doc.roots:
            patch_model_css(root, dist_url=variables["dist_url"])


_PREPARED = False


def prepare_process(warm: Callable[[], None] | None = None) -> dict[str, str]:
    """Once per server process, before its first session: install the speed-ups, then ``warm()`` and freeze.

    - The speed-ups ``TANDEM_RIDE_SPEEDUPS`` picks (:func:`dashboard.speedups.install`);
      each that does not fit the installed frameworks is skipped with a warning.
    - With the speed-up ``warm``, ``warm()`` (when given) builds what every session reuses (the
      app passes one page built into a scratch document and dropped: the prototypes, the
      shared default solve, the compiled kernels, the memos), and everything alive then
      is frozen (``gc.freeze``): a session allocates ~10^5 objects, enough to start full
      collections that re-scan every imported module's objects (0.1-0.2 s each).
      Called before any session exists, it keeps no session's memory.

    Returns each selected speed-up's outcome (:func:`dashboard.speedups.install`).
    """
    global _PREPARED
    with _LOCK:
        if _PREPARED:
            return {}
        _PREPARED = True
    outcome = speedups.install()
    if "warm" in speedups.installed():
        if warm is not None:
            warm()
        gc.collect()
        gc.freeze()
    return outcome
