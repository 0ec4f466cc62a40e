"""Speed-up ``bokeh_wire``: what is sent of a model, picked and encoded without Bokeh's detours (Bokeh 3.9).

- ``HasProps.query_properties_with_values(include_defaults=False)`` reads every
  property's value, computing defaults, before it drops those never set (its own
  comment: "this should happen before get_value()"); here they are skipped first.
- ``Serializer.encode`` encodes strings, numbers, flags and plain lists of them
  directly, as Bokeh encodes them, without its reference look-ups.
- ``Serializer.__init__`` copies the ref of every model the browser has into each
  message's serializer; here a model is looked up in that set when met.
- ``Model.ref`` is kept per model; a data spec's value type without strings is
  made once per property.

``tests/test_fast_bokeh.py`` compares the whole page and an update, sent with and without this.
"""

from __future__ import annotations

import functools
from typing import Any, Callable

from bokeh.core.has_props import HasProps
from bokeh.core.property.dataspec import DataSpec
from bokeh.core.property.descriptors import PropertyDescriptor, UnsetValueError
from bokeh.core.property.nothing import Nothing
from bokeh.core.property.primitive import String
from bokeh.core.property.singletons import Undefined
from bokeh.core.property.vectorization import Field, Value
from bokeh.core.property.wrappers import PropertyValueContainer
from bokeh.core.serialization import _MAX_SAFE_INT, Serializer
from bokeh.model import Model

__all__ = ["ORIGINAL", "install", "is_installed", "uninstall"]

_SERIALIZER_METHODS = ("__init__", "has_ref", "add_ref", "get_ref", "encode")
#: The serializer's private state the replacements keep as Bokeh's own does.
_SERIALIZER_STATE = ("_references", "_deferred", "_check_circular", "_circular", "_buffers", "_encoders")


def _originals() -> dict[str, Any]:
    """Bokeh's own functions that :func:`install` replaces (a missing one raises before anything changes)."""
    probe = Serializer()
    missing = [name for name in _SERIALIZER_STATE if not hasattr(probe, name)]
    if missing:
        raise AttributeError(f"Bokeh's Serializer has no {', '.join(missing)}")
    return {
        "query_properties_with_values": HasProps.query_properties_with_values,
        "ref": Model.__dict__["ref"],
        "dataspec_to_serializable": DataSpec.__dict__["to_serializable"],
        **{f"serializer.{name}": Serializer.__dict__[name] for name in _SERIALIZER_METHODS},
    }


#: Bokeh's own functions, while installed.
ORIGINAL: dict[str, Any] = {}


@functools.cache
def _required(cls: type[HasProps]) -> frozenset[str]:
    """The properties of ``cls`` without a default: reading one that is unset raises, as it must."""
    return frozenset(name for name, prop in cls.properties(_with_props=True).items() if prop._default is Undefined)


@functools.cache
def _property_order(cls: type[HasProps]) -> dict[str, int]:
    """Each property of ``cls`` by its place in Bokeh's order (``properties(_with_props=True)``)."""
    return {name: index for index, name in enumerate(cls.properties(_with_props=True))}


def _query_properties_with_values(self: HasProps, query: Callable[[PropertyDescriptor[Any]], bool], *,
                                  include_defaults: bool = True, include_undefined: bool = False) -> dict[str, Any]:
    if include_defaults:
        return ORIGINAL["query_properties_with_values"](self, query, include_defaults=True,
                                                       include_undefined=include_undefined)
    # Bokeh's loop with its final filter moved ahead of the read: a property never set, never given
    # an unstable default and not themed is skipped without computing its default (a property
    # without a default is still read, so that an unset one raises as in Bokeh)
    selected = self._property_values.keys() | self._unstable_default_values.keys()
    themed_values = self.themed_values()
    themed_keys = set(themed_values) if themed_values is not None else set()
    selected |= themed_keys
    cls = type(self)
    order = _property_order(cls)
    keys = [key for key in selected | _required(cls) if key in order]
    keys.sort(key=order.__getitem__)  # Bokeh's order: the same attributes in the same order
    result: dict[str, Any] = {}
    for key in keys:
        descriptor = self.lookup(key)
        if not query(descriptor):
            continue
        try:
            value = descriptor.get_value(self)
        except UnsetValueError:
            if not include_undefined:
                raise
            value = Undefined
        else:
            if key not in selected:
                continue
            if key not in themed_keys and isinstance(value, PropertyValueContainer) \
                    and key in self._unstable_default_values:
                continue
        result[key] = value
    return result


def _ref(self: Model) -> dict[str, Any]:
    # A model's id never changes, and neither Bokeh nor Panel changes a ref it was given.
    ref = self.__dict__.get("_fast_bokeh_ref")
    if ref is None or ref["id"] != self._id:
        ref = self.__dict__["_fast_bokeh_ref"] = {"id": self._id}
    return ref


def _dataspec_to_serializable(self: DataSpec, obj: HasProps, name: str, val: Any) -> Any:
    # Bokeh's own, with its value type "without strings" made once per property instead of for every
    # value of every model it serializes (~300 property objects built per page)
    memo = self.__dict__.get("_fast_bokeh_value_type")
    if memo is None or memo[0] is not self.value_type:
        memo = self.__dict__["_fast_bokeh_value_type"] = (self.value_type, self.value_type.replace(String, Nothing()))
    try:
        memo[1].validate(val, False)
        return Value(val)
    except ValueError:
        pass
    if isinstance(val, str):
        return Field(val)
    return val


# Bokeh's Serializer starts every message with {id(model): model.ref} of every model the browser
# already has (references=doc.models.synced_references, ~850 here): a tenth of a slider update's
# CPU for messages that encode a few dozen models.  These look a model up in that set when it is
# met instead; a ref added while encoding (a new model) is kept as in Bokeh.
def _serializer_init(self: Serializer, *, references=frozenset(), deferred: bool = True, check_circular: bool = False) -> None:
    self._known = references if isinstance(references, (set, frozenset)) else set(references)
    self._references = {}
    self._deferred = deferred
    self._check_circular = check_circular
    self._circular = {}
    self._buffers = []


def _serializer_get_ref(self: Serializer, obj: Any) -> dict[str, Any] | None:
    ref = self._references.get(id(obj))
    if ref is None and isinstance(obj, Model) and obj in self._known:
        return obj.ref
    return ref


def _serializer_has_ref(self: Serializer, obj: Any) -> bool:
    return _serializer_get_ref(self, obj) is not None


def _serializer_add_ref(self: Serializer, obj: Any, ref: dict[str, Any]) -> None:
    assert not _serializer_has_ref(self, obj)
    self._references[id(obj)] = ref


def _serializer_encode(self: Serializer, obj: Any) -> Any:
    # Bokeh's encoding of the plain values, without its look-ups: such a value is never a referenced
    # model, and its record against circular references is read only when they are checked
    kind = type(obj)
    if kind not in self._encoders:  # a registered encoder comes first, as in Bokeh
        if kind is str or kind is bool or obj is None:
            return obj
        if kind is float:
            if obj - obj == 0.0:  # finite (Bokeh sends NaN and infinities as numbers by name)
                return obj
        elif kind is int:
            if -_MAX_SAFE_INT < obj <= _MAX_SAFE_INT:
                return obj
        elif (kind is list or kind is tuple) and not self._check_circular:
            return [self.encode(item) for item in obj]
    return ORIGINAL["serializer.encode"](self, obj)


_SERIALIZER = {"__init__": _serializer_init, "has_ref": _serializer_has_ref, "add_ref": _serializer_add_ref,
               "get_ref": _serializer_get_ref, "encode": _serializer_encode}


def install(name: str = "bokeh_wire") -> None:
    if is_installed():
        return
    ORIGINAL.update(_originals())
    HasProps.query_properties_with_values = _query_properties_with_values
    Model.ref = property(_ref)
    DataSpec.to_serializable = _dataspec_to_serializable
    for name, fn in _SERIALIZER.items():
        setattr(Serializer, name, fn)


def uninstall(name: str = "bokeh_wire") -> None:
    if not is_installed():
        return
    HasProps.query_properties_with_values = ORIGINAL["query_properties_with_values"]
    Model.ref = ORIGINAL["ref"]
    DataSpec.to_serializable = ORIGINAL["dataspec_to_serializable"]
    for name in _SERIALIZER:
        setattr(Serializer, name, ORIGINAL[f"serializer.{name}"])
    _required.cache_clear()
    _property_order.cache_clear()


def is_installed() -> bool:
    return Serializer.encode is _serializer_encode
