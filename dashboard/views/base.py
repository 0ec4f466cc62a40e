"""Tab views redraw only while on screen: a slider move pays for the visible views alone."""

from __future__ import annotations

import panel as pn
import param

from ..state import SessionState
from .style import FigureParts


class TabView(pn.viewable.Viewer):
    """Base of the tabbed views: ``refresh`` now if ``active``, else when shown next."""

    state = param.ClassSelector(class_=SessionState)
    active = param.Boolean(default=True, doc="the view is on screen (set by the app from the active tab)")

    def __init__(self, **params):
        super().__init__(**params)
        self._stale = True
        #: the stateless models the view's figures share (make_figure(..., parts=self.parts))
        self.parts = FigureParts()

    def _update(self, *_) -> None:  # pragma: no cover - every view implements it
        raise NotImplementedError

    def schedule(self, *_) -> None:
        """Redraw now when visible, otherwise remember to."""
        if self.active:
            self._stale = False
            self._update()
        else:
            self._stale = True

    @param.depends("active", watch=True)
    def _shown(self) -> None:
        if self.active and self._stale:
            self._stale = False
            self._update()
