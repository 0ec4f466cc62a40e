"""Bokeh models that every session builds alike, built once per process and copied for each session.

The time tab's nine figures are ~360 Bokeh models, the same in every new session
until its first data arrive.  Making a model validates and converts every property
it is given; copying a built one takes its values as they are, ~5x cheaper.
:func:`copy_models` copies a structure of models (lists, tuples, dicts, named tuples,
:class:`~dashboard.views.style.FigureParts`), every model in it anew with a new id
and the references among them kept: what a second build would make.

The copy is what a build makes only because a prototype is never shown: it belongs
to no document, has no Python callbacks and no theme (:func:`copy_models` refuses one
that has).  ``tests/test_fast_bokeh.py`` compares the whole page built with copies
against the page Bokeh's own functions build.
"""

from __future__ import annotations

import copy
import functools
from collections import defaultdict
from typing import Any, Callable, TypeVar

import numpy as np
from bokeh.core.property.singletons import Intrinsic, Undefined
from bokeh.core.property.vectorization import Expr, Field, Value
from bokeh.core.property.wrappers import PropertyValueContainer
from bokeh.model import Model
from bokeh.util.dataclasses import Unspecified
from bokeh.util.serialization import make_id

from . import fast_bokeh

__all__ = ["copy_models", "prototype", "COPYABLE"]

T = TypeVar("T")
_IMMUTABLE = (type(None), bool, int, float, complex, str, bytes)
_SINGLETONS = frozenset(map(id, (Undefined, Intrinsic, Unspecified)))
#: Plain Python classes whose instances hold models and are copied with them (their attributes copied in turn).
COPYABLE: set[type] = set()
#: A model's own bookkeeping, made anew for the copy.
_BOOKKEEPING = frozenset({"_id", "_document", "_temp_document", "_callbacks", "_event_callbacks", "_property_values",
                          "_unstable_default_values", "_unstable_themed_values", "_initialized", "_fast_bokeh_ref"})


def copy_models(value: T) -> T:
    """A copy of ``value`` with each Bokeh model in it copied once (shared models stay shared among the copies)."""
    return _copy(value, {})


def _copy(value: Any, memo: dict[int, Any]) -> Any:
    kind = type(value)
    if kind in _IMMUTABLE or id(value) in _SINGLETONS:
        return value
    found = memo.get(id(value))
    if found is not None:
        return found
    if isinstance(value, Model):
        return _copy_model(value, memo)
    # plain containers and Bokeh's (PropertyValueList, ...: the same kind, its owner registered by the caller)
    if isinstance(value, list):
        items = [_copy(item, memo) for item in value]
        return items if kind is list else kind(items)
    if isinstance(value, dict):
        items = {_copy(key, memo): _copy(item, memo) for key, item in value.items()}
        return items if kind is dict else kind(items)
    if kind is tuple:
        return tuple(_copy(item, memo) for item in value)
    if isinstance(value, tuple) and hasattr(value, "_fields"):  # a named tuple
        return kind(*(_copy(item, memo) for item in value))
    if isinstance(value, (set, frozenset)):
        return kind(_copy(item, memo) for item in value)
    if kind is np.ndarray:
        return value.copy()
    if kind in (Field, Value, Expr) or kind in COPYABLE:
        out = memo[id(value)] = copy.copy(value)
        for name, item in vars(value).items():
            object.__setattr__(out, name, _copy(item, memo))
        return out
    raise TypeError(f"copy_models: cannot copy a {kind.__qualname__} (add its class to COPYABLE if it holds models)")


def _copy_model(model: Model, memo: dict[int, Any]) -> Model:
    state = model.__dict__
    if state.get("_document") is not None or state.get("_callbacks") or state.get("_event_callbacks") \
            or state.get("__themed_values__") is not None:
        raise ValueError(f"copy_models: {model} is shown or observed (a document, callbacks or a theme): not a prototype")
    cls = type(model)
    new = object.__new__(cls)
    memo[id(model)] = new
    out = new.__dict__
    out.update(_id=make_id(), _document=None, _temp_document=None, _callbacks={}, _event_callbacks=defaultdict(list),
               _unstable_themed_values={})
    for name in ("_property_values", "_unstable_default_values"):
        values = {}
        for key, item in state[name].items():
            copied = values[key] = _copy(item, memo)
            if isinstance(copied, PropertyValueContainer):  # Bokeh's list or dict of a model knows its owner
                copied._register_owner(new, cls.lookup(key))
        out[name] = values
    for name, item in state.items():
        if name not in _BOOKKEEPING:
            out[name] = _copy(item, memo)  # e.g. a figure's subplot bookkeeping, a view's shared parts
    out["_initialized"] = True
    return new


def prototype(build: Callable[[], T]) -> Callable[[], T]:
    """``build`` run once per process; each call returns a copy of what it made (:func:`copy_models`).

    With Bokeh's own functions (``fast_bokeh`` not installed, as the comparisons run them)
    each call builds anew: the copies are then checked against real builds.
    """
    made = functools.cache(build)

    @functools.wraps(build)
    def copied() -> T:
        if not fast_bokeh.is_installed():
            return build()
        return copy_models(made())

    return copied
