"""The dashboard's design: Panel's Fast, offline.

In a module of its own: ``panel serve dashboard/app.py`` runs the app file anew for
each session, and a class defined there would be new each time.
"""

from __future__ import annotations

import panel as pn

__all__ = ["OfflineFast"]


_FAST_RESOURCES = getattr(pn.theme.Fast, "_resources", None)  # Panel's (private): read with a fallback


class OfflineFast(pn.theme.Fast):
    """Panel's Fast design without its Google web font: a classroom network may have no internet."""

    if isinstance(_FAST_RESOURCES, dict):
        _resources = {key: value for key, value in _FAST_RESOURCES.items() if key != "font"}


OfflineFast.__name__ = "Fast"  # Panel finds the design's bundled files by the class name
