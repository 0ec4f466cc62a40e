"""Work that can follow a change's other messages: run once, on a server's next tick."""

from __future__ import annotations

from typing import Callable

import panel as pn


class AfterChange:
    """Call ``fn`` once after the change being processed, however often it is asked meanwhile.

    On a server it runs on the next tick, after the messages the change has produced so far
    (the plots a user watches) have been written; without a server session it runs at once.
    """

    def __init__(self, fn: Callable[[], None]):
        self.fn = fn
        self.pending = False

    def __call__(self, *_) -> None:
        if not self.pending:
            self.pending = True
            pn.state.execute(self._run, schedule=True)

    def _run(self) -> None:
        self.pending = False
        self.fn()
