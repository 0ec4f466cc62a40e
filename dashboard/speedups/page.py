"""Speed-ups ``page_memo`` and ``bokehjs_repaints``: a session's HTML page, as Panel bundles it (Panel 1.9).

Both wrap ``panel.io.server.bundle_resources``, which Panel's
``server_html_page_for_session`` calls for every new session:

- ``page_memo``: the bundle (every component class walked for its files, each path
  resolved, the design's resources built: ~6 % of a new session's server CPU)
  depends on the server's resources, Panel's configuration and extensions, the
  component classes defined and whether the page needs MathJax, never on the
  session otherwise; it is kept per all of those (:func:`_key`).
- ``bokehjs_repaints``: the page's scripts end with
  :data:`dashboard.speedups.bokehjs.PAGE_JS`, run before the document is built.
"""

from __future__ import annotations

import copy
import functools
import threading
from typing import Any

import panel.io.server as panel_server
from bokeh.embed.bundle import _use_mathjax
from bokeh.model import Model
from panel.config import config, panel_extension
from panel.io.resources import _panel_use_mathjax
from panel.io.state import state as pn_state

from .bokehjs import PAGE_JS

__all__ = ["install", "page_bundle", "uninstall"]

_BUNDLES: dict[tuple, Any] = {}
_MAX_BUNDLES = 16
_LOCK = threading.Lock()


@functools.cache
def _config_names() -> tuple[str, ...]:
    return tuple(sorted(config.param))


def _uses_mathjax(roots, enable_mathjax) -> bool:
    # bundle_resources' own test, with its cheapest part first (the dashboard loads the extension)
    if isinstance(enable_mathjax, bool):
        return enable_mathjax
    loaded = "mathjax" in panel_extension._loaded_extensions
    return loaded or (bool(roots) and (_use_mathjax(roots) or _panel_use_mathjax(roots)))


def _key(resources, notebook: bool, reloading: bool, use_mathjax: bool) -> tuple:
    """Everything the bundle depends on besides Panel's code."""
    described = tuple(getattr(resources, name, None) for name in ("mode", "root_url", "absolute", "minified", "log_level",
                                                                   "version", "dev", "path_versioner"))
    settings = repr([getattr(config, name) for name in _config_names()])  # read as Panel reads them: a session's own first
    return (type(resources), described, tuple(getattr(resources, "components", ()) or ()), pn_state.rel_path,
            tuple(sorted(panel_extension._loaded_extensions)), settings, len(Model.model_class_reverse_map),
            notebook, reloading, use_mathjax)


def page_bundle(roots, resources, notebook: bool = False, reloading: bool = False, enable_mathjax="auto"):
    """``bundle_resources``, memoized by :func:`_key` (at most 16 kept) with ``page_memo``, plus
    :data:`~dashboard.speedups.bokehjs.PAGE_JS` with ``bokehjs_repaints``."""
    use_mathjax = _uses_mathjax(roots, enable_mathjax)
    memo = "page_memo" in _ON
    key = _key(resources, notebook, reloading, use_mathjax) if memo else None
    found = _BUNDLES.get(key) if memo else None
    if found is None:
        found = _PANEL[0](roots, resources, notebook=notebook, reloading=reloading, enable_mathjax=use_mathjax)
        if "bokehjs_repaints" in _ON:
            found = copy.copy(found)
            found.js_raw = [*found.js_raw, PAGE_JS]  # after BokehJS and its settings, before the document's script
        if memo:
            with _LOCK:
                if len(_BUNDLES) >= _MAX_BUNDLES:
                    _BUNDLES.clear()
                _BUNDLES[key] = found
    return found


_ON: set[str] = set()
_PANEL: list = []  # Panel's own bundle_resources, while either is installed


def install(name: str) -> None:
    """Install ``page_memo`` or ``bokehjs_repaints`` (their shared wrapper once)."""
    if not _PANEL:
        _key(panel_server.Resources(mode="server"), False, False, False)  # every name the key reads is there
        _PANEL.append(panel_server.bundle_resources)
        panel_server.bundle_resources = page_bundle
    _ON.add(name)
    _BUNDLES.clear()


def uninstall(name: str) -> None:
    _ON.discard(name)
    _BUNDLES.clear()
    if not _ON and _PANEL:
        panel_server.bundle_resources = _PANEL.pop()
