"""Speed-up ``design_memo``: the design's per-component modifiers computed once per component type (Panel 1.9).

Panel recomputes a component's design modifiers (``Design._get_modifiers``) on every
property update, each time resolving the theme's CSS file names on disk
(``param.Filename``): ~4 ms per update of the busy indicator or a caption.  They
depend only on the component's type, the theme, isolation and whether a server runs
them (the dashboard's design has no custom CSS files), so they are memoized by those.
"""

from __future__ import annotations

import panel as pn

from ..design import OfflineFast

__all__ = ["install", "uninstall"]

_CACHE: dict = {}


def _get_modifiers(cls, viewable, theme=None, isolated=True):
    served = bool(pn.state.curdoc is not None and pn.state.curdoc.session_context)
    key = (type(viewable), type(theme) if isinstance(theme, pn.theme.Theme) else theme, isolated, served)
    if key not in _CACHE:
        _CACHE[key] = _PANEL[0].__func__(cls, viewable, theme, isolated)
    # a copy of each part's lists: Panel extends them in place
    return tuple({k: list(v) if isinstance(v, list) else v for k, v in part.items()} for part in _CACHE[key])


_PANEL: list = []
#: The Panel method this replaces for the dashboard's design.
_PANEL_METHOD = "_get_modifiers"


def install(name: str = "design_memo") -> None:
    original = vars(pn.theme.Design).get(_PANEL_METHOD)
    if not isinstance(original, classmethod):
        raise AttributeError(f"Panel's Design has no classmethod {_PANEL_METHOD}")
    _PANEL[:] = [original]
    OfflineFast._get_modifiers = classmethod(_get_modifiers)


def uninstall(name: str = "design_memo") -> None:
    if "_get_modifiers" in OfflineFast.__dict__:
        del OfflineFast._get_modifiers
    _CACHE.clear()
