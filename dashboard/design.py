"""The dashboard's design: Panel's Fast, offline and with its per-component modifiers kept.

In a module of its own: ``panel serve dashboard/app.py`` runs the app file anew for
each session, and a class defined there (with its cache) would be new each time.
"""

from __future__ import annotations

import panel as pn

__all__ = ["OfflineFast"]


class OfflineFast(pn.theme.Fast):
    """Panel's Fast design without its Google web font (a classroom network may have no internet), and with its
    per-component modifiers computed once."""

    _resources = {key: value for key, value in pn.theme.Fast._resources.items() if key != "font"}
    _modifier_cache: dict = {}

    @classmethod
    def _get_modifiers(cls, viewable, theme=None, isolated=True):
        # Panel recomputes a component's modifiers on every property update and each time resolves the
        # theme's CSS file names on disk (param.Filename): ~4 ms per update of the busy indicator or a
        # caption, a quarter of a slider update's server time under load.  They depend only on the types
        # (this design's themes have no custom CSS files) and on whether a server runs them.
        served = bool(pn.state.curdoc is not None and pn.state.curdoc.session_context)
        key = (type(viewable), type(theme) if isinstance(theme, pn.theme.Theme) else theme, isolated, served)
        if key not in cls._modifier_cache:
            cls._modifier_cache[key] = super()._get_modifiers(viewable, theme, isolated)
        return tuple({k: list(v) if isinstance(v, list) else v for k, v in part.items()} for part in cls._modifier_cache[key])


OfflineFast.__name__ = "Fast"  # Panel finds the design's bundled files by the class name
