"""The script and style-sheet list of a session's HTML page, worked out once per server process.

Panel's ``server_html_page_for_session`` bundles the page's resources for every new
session (``panel.io.resources.bundle_resources``): it walks every Panel component
class for the files it needs, resolves each path and builds the design's resources,
~6 % of a new session's server CPU.  The result depends on the server's resources,
Panel's configuration and extensions (the session's, as Panel resolves them), the
component classes defined, and whether the page needs MathJax, never on the
session otherwise; so it is kept per all of those (:func:`_key`).

The page's scripts end with the dashboard's own fixes of BokehJS's repaints
(:data:`dashboard.bokehjs_fixes.PAGE_JS`), which must run before the document is built.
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
from panel.io.resources import _panel_use_mathjax, bundle_resources
from panel.io.state import state as pn_state

from .bokehjs_fixes import PAGE_JS

__all__ = ["memoize_page_resources", "page_bundle"]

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
    """``bundle_resources`` plus :data:`~dashboard.bokehjs_fixes.PAGE_JS`, memoized by :func:`_key` (at most 16 kept)."""
    use_mathjax = _uses_mathjax(roots, enable_mathjax)
    key = _key(resources, notebook, reloading, use_mathjax)
    found = _BUNDLES.get(key)
    if found is None:
        found = copy.copy(bundle_resources(roots, resources, notebook=notebook, reloading=reloading, enable_mathjax=use_mathjax))
        found.js_raw = [*found.js_raw, PAGE_JS]  # after BokehJS and its settings, before the document's script
        with _LOCK:
            if len(_BUNDLES) >= _MAX_BUNDLES:
                _BUNDLES.clear()
            _BUNDLES[key] = found
    return found


def memoize_page_resources() -> None:
    """Make Panel's server pages use :func:`page_bundle` (idempotent)."""
    panel_server.bundle_resources = page_bundle
