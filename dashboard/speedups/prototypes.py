"""Speed-up ``prototypes``: a view's session-independent models built once per process and copied per session.

Making a Bokeh model validates and converts every property it is given; copying a
built one takes its values as they are, ~5x cheaper (the time tab's nine figures
are ~360 models).  :func:`copy_models` copies a structure of models (lists, tuples,
dicts, named tuples, :func:`dashboard.reuse.copyable` classes), every model anew with
a new id and the references among them kept: what a second build would make.  It
copies a model's private bookkeeping (``_property_values`` and its kin), so it is
verified per Bokeh minor version.

A copy is what a build makes only because a prototype is never shown: it belongs
to no document, has no Python callbacks and no theme (:func:`copy_models` refuses
one that has).  ``tests/test_prototypes.py`` compares copies with new builds.
"""

from __future__ import annotations

import copy
from collections import defaultdict
from typing import Any, TypeVar

import numpy as np
from bokeh.core.property.singletons import Intrinsic, Undefined
from bokeh.core.property.vectorization import Expr, Field, Value
from bokeh.core.property.wrappers import PropertyValueContainer
from bokeh.model import Model
from bokeh.util.dataclasses import Unspecified
from bokeh.util.serialization import make_id

from .. import reuse

__all__ = ["copy_models", "install", "uninstall"]

T = TypeVar("T")
_IMMUTABLE = (type(None), bool, int, float, complex, str, bytes)
_SINGLETONS = frozenset(map(id, (Undefined, Intrinsic, Unspecified)))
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
    if kind in (Field, Value, Expr) or kind in reuse.COPYABLE:
        out = memo[id(value)] = copy.copy(value)
        for name, item in vars(value).items():
            object.__setattr__(out, name, _copy(item, memo))
        return out
    raise TypeError(f"copy_models: cannot copy a {kind.__qualname__} (mark its class dashboard.reuse.copyable if it holds models)")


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


def install(name: str = "prototypes") -> None:
    """Make :func:`dashboard.reuse.prototype` copy, once a new model is seen to keep the bookkeeping copied here."""
    from bokeh.models import Div

    missing = sorted(_BOOKKEEPING - {"_fast_bokeh_ref"} - set(vars(Div())))
    if missing:
        raise AttributeError(f"Bokeh's models no longer keep {', '.join(missing)}")
    reuse.set_copier(copy_models)


def uninstall(name: str = "prototypes") -> None:
    reuse.set_copier(None)
