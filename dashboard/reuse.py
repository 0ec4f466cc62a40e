"""Models a view builds alike in every session: ``prototype(build)`` and ``copyable``.

A view wraps a builder of its session-independent Bokeh models in :func:`prototype`
and calls it per session.  By default each call builds anew, with Bokeh's public
API.  The optional speed-up ``prototypes`` (:mod:`dashboard.speedups.prototypes`)
sets a copier here: the builder then runs once per process and each call returns
a copy of what it made, the same models at a fifth of the cost.  A plain class
whose instances hold models is marked :func:`copyable` so that a copy copies it too.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, TypeVar

__all__ = ["COPYABLE", "copyable", "prototype", "set_copier"]

T = TypeVar("T")
C = TypeVar("C", bound=type)
#: Plain Python classes whose instances hold models and are copied with them (their attributes copied in turn).
COPYABLE: set[type] = set()
_copier: Callable[[Any], Any] | None = None


def copyable(cls: C) -> C:
    """Class decorator: instances of ``cls`` hold Bokeh models and are copied with a prototype's models."""
    COPYABLE.add(cls)
    return cls


def set_copier(copier: Callable[[Any], Any] | None) -> None:
    """Make every prototype a copy made by ``copier`` (None: each call builds anew)."""
    global _copier
    _copier = copier


def prototype(build: Callable[[], T]) -> Callable[[], T]:
    """``build`` for each call, or, with a copier set, built once per process and copied for each call."""
    made = functools.cache(build)

    @functools.wraps(build)
    def built() -> T:
        copier = _copier
        return build() if copier is None else copier(made())

    return built
