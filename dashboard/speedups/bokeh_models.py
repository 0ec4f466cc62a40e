"""Speed-up ``bokeh_models``: Bokeh's per-property bookkeeping, memoized (Bokeh 3.9).

Building a Bokeh document reads every property's default many times, and Bokeh
recomputes each one on every read (``Property.themed_default`` merges the class's
overridden defaults over its MRO, copies and validates; ``has_unstable_default``
inspects the type; ``themed_values`` raises and catches two exceptions per read).
Defaults depend only on a class and a property, so they are memoized here: an
immutable default is shared, an empty container or a data spec is still a new one
for each model.  Also: ``HasProps.__init__`` lists each class's eagerly made
defaults once, a value given to a new model is set against its memoized default
(without making a default model only to throw it away, and without notifying a
model nothing observes yet), the model-graph walks read set values directly, and
``Model.select`` of one type is an ``isinstance`` test.

``tests/test_fast_bokeh.py`` builds and serializes the whole page, and a patch of
it, with and without this and compares.  ``docs/upstream.md`` says what upstream
change would retire it.
"""

from __future__ import annotations

import functools
from collections import deque
from copy import copy
from typing import Any, Callable, Iterable, NamedTuple

from bokeh.core.has_props import HasProps
from bokeh.core.property.bases import Property
from bokeh.core.property.descriptors import PropertyDescriptor
from bokeh.core.property.singletons import Intrinsic, Undefined
from bokeh.core.property.vectorization import Field, Value
from bokeh.core.property.wrappers import PropertyValueContainer, PropertyValueDict, PropertyValueList, PropertyValueSet
from bokeh.model import Model
from bokeh.model import model as bokeh_model_module, util as bokeh_model_util
from bokeh.settings import settings as bokeh_settings
from bokeh.util.dataclasses import Unspecified, entries, is_dataclass

__all__ = ["install", "is_installed", "uninstall"]

_IMMUTABLE = (type(None), bool, int, float, str)
_WALKS = ("collect_filtered_models", "visit_immediate_value_references", "visit_value_and_its_immediate_references")


def _originals() -> dict[str, Any]:
    """Bokeh's own functions that :func:`install` replaces (a missing one raises before anything changes)."""
    return {
        "overridden_defaults": HasProps.__dict__["_overridden_defaults"],
        "themed_default": Property.themed_default,
        "has_unstable_default": PropertyDescriptor.has_unstable_default,
        "descriptor_set": PropertyDescriptor.__set__,
        "hasprops_init": HasProps.__init__,
        "themed_values": HasProps.themed_values,
        "apply_theme": HasProps.apply_theme,
        "select": Model.select,
        "model_visit": bokeh_model_module.visit_value_and_its_immediate_references,
        **{f"util.{name}": getattr(bokeh_model_util, name) for name in _WALKS},
        # the private state the replacements read
        **{f"state.{name}": getattr(HasProps, name) for name in ("_overridden_defaults", "properties_with_refs", "lookup")},
    }


_ORIGINAL: dict[str, Any] = {}
_EMPTY_CONTAINERS = (PropertyValueList, PropertyValueDict, PropertyValueSet, list, dict, set)
_SPECS = (Field, Value)


class _Fresh(NamedTuple):
    kind: type


class _Copied(NamedTuple):
    value: Any


def _is_immutable(value: Any) -> bool:
    kind = type(value)
    return kind in _IMMUTABLE or (kind is tuple and all(type(item) in _IMMUTABLE for item in value))


@functools.cache
def _overridden_defaults(cls: type[HasProps]) -> dict[str, Any]:
    # a class's MRO, and each class's own __overridden_defaults__, are fixed when the class is made
    return _ORIGINAL["overridden_defaults"].__func__(cls)


def _themed_default(self: Property, cls: type[HasProps], name: str, theme_overrides: dict[str, Any] | None,
                    *, no_eval: bool = False) -> Any:
    cache = self.__dict__.get("_fast_bokeh_defaults")
    if cache is None:
        cache = self.__dict__["_fast_bokeh_defaults"] = {}
    if theme_overrides is not None and name in theme_overrides:
        # a theme's value (Panel's designs theme every axis and grid): kept by the value itself
        themed = theme_overrides[name]
        if not _is_immutable(themed):
            return _ORIGINAL["themed_default"](self, cls, name, theme_overrides, no_eval=no_eval)
        key = (cls, name, no_eval, type(themed), themed)
    else:
        key = (cls, name, no_eval)
    try:
        value = cache[key]
    except KeyError:
        value = _ORIGINAL["themed_default"](self, cls, name, theme_overrides, no_eval=no_eval)
        kind = type(value)
        if _is_immutable(value) or value is Undefined:
            cache[key] = value
        elif kind in _EMPTY_CONTAINERS and not value:
            cache[key] = _Fresh(kind)  # a new empty container for every model, as Bokeh makes
        elif kind in _SPECS and all(_is_immutable(v) or v is Unspecified for v in vars(value).values()):
            cache[key] = _Copied(value)  # a data spec's field or value: a copy for every model, as Bokeh makes
        return value
    kind = type(value)
    if kind is _Fresh:
        return value.kind()
    if kind is _Copied:
        return copy(value.value)
    return value


def _has_unstable_default(self: PropertyDescriptor, obj: HasProps) -> bool:
    cache = self.__dict__.get("_fast_bokeh_unstable")
    if cache is None:
        cache = self.__dict__["_fast_bokeh_unstable"] = {}
    cls = type(obj)
    try:
        return cache[cls]
    except KeyError:
        unstable = cache[cls] = _ORIGINAL["has_unstable_default"](self, obj)
        return unstable


#: The old value of a property set on a model under construction, instead of its default made
#: for the purpose: it equals no value, so the set goes ahead as it did for a new default model.
_NOT_READ = object()
_MODEL_DEFAULTS: dict[tuple[PropertyDescriptor, type[HasProps]], bool] = {}


def _makes_model_default(descriptor: PropertyDescriptor, cls: type[HasProps]) -> bool:
    """Whether reading the unset property makes a new model (a default made on demand, e.g. ``InstanceDefault``)."""
    key = (descriptor, cls)
    makes = _MODEL_DEFAULTS.get(key)
    if makes is None:
        prop = descriptor.property
        default = cls._overridden_defaults().get(descriptor.name, prop._default)
        # made once here to see what it makes: a fresh model equals no given value
        makes = _MODEL_DEFAULTS[key] = PropertyDescriptor.is_unstable(default) \
            and isinstance(prop.themed_default(cls, descriptor.name, None), HasProps)
    return makes


def _unthemed_entry(descriptor: PropertyDescriptor, cls: type[HasProps]) -> Any:
    """The memo's entry of the unthemed default (a value, ``_Fresh`` or ``_Copied``; computed first if need be),
    or the default itself when the memo does not keep it (made now)."""
    key = (cls, descriptor.name, False)
    entry = descriptor.property.__dict__.get("_fast_bokeh_defaults", {}).get(key, _NOT_READ)
    if entry is _NOT_READ:
        value = descriptor.property.themed_default(cls, descriptor.name, None)
        entry = descriptor.property.__dict__["_fast_bokeh_defaults"].get(key, value)
    return entry


def _default_to_compare(descriptor: PropertyDescriptor, cls: type[HasProps]) -> Any:
    """The unthemed default of a property, to compare a given value with: the memo's own (compared, never changed)."""
    entry = _unthemed_entry(descriptor, cls)
    kind = type(entry)
    if kind is _Copied:
        return entry.value
    if kind is _Fresh:
        return entry.kind()
    return entry


#: Prepared values memoized per property (a bound: a slider's value, say, differs between sessions).
_PREPARED_PER_PROPERTY = 256


def _prepare_given(prop: Property, obj: HasProps, name: str, value: Any) -> Any:
    """``prop.prepare_value`` (validate, convert) memoized for an immutable value that prepares to an immutable one.

    Preparing depends only on the property and the value, but for a property's assertions on its owner
    (then not memoized); half of a new model's cost is validating the same colours, names and numbers.
    """
    if prop.assertions or not _is_immutable(value):
        return prop.prepare_value(obj, name, value)
    cache = prop.__dict__.get("_fast_bokeh_prepared")
    if cache is None:
        cache = prop.__dict__["_fast_bokeh_prepared"] = {}
    # by type too: 1, 1.0 and True are equal keys, (5, 10) and (5.0, 10.0) too
    key = (type(value), value) if type(value) is not tuple else (tuple, tuple(map(type, value)), value)
    try:
        return cache[key]
    except KeyError:
        prepared = prop.prepare_value(obj, name, value)
        if _is_immutable(prepared) and len(cache) < _PREPARED_PER_PROPERTY:
            cache[key] = prepared
        return prepared


def _descriptor_set(self: PropertyDescriptor, obj: HasProps, value: Any, *, setter: Any = None) -> None:
    state = obj.__dict__
    if obj._initialized or "_property_values" not in state or self.name in obj._property_values \
            or state.get("__themed_values__") is not None or state.get("_callbacks") or state.get("_document") is not None:
        return _ORIGINAL["descriptor_set"](self, obj, value, setter=setter)
    # HasProps.__init__ setting a given value: Bokeh's __set__ (and _set) for a model with no document, no
    # callbacks and no theme, so nothing to notify; compared with its default as Bokeh compares (an equal
    # value leaves the property unset), where a default model is not made at all and a stable default is
    # read from the memo
    cls = type(obj)
    if _makes_model_default(self, cls):
        old = _NOT_READ
    elif self.name in _unstable_defaults(obj).lazy:
        old = _default_to_compare(self, cls)  # an empty container, made when first read (see _hasprops_init)
    elif self.has_unstable_default(obj):
        return _ORIGINAL["descriptor_set"](self, obj, value, setter=setter)
    else:
        old = _default_to_compare(self, cls)
    value = _prepare_given(self.property, obj, self.name, value)
    if value is Undefined:
        raise RuntimeError(f"internal error attempting to set Undefined value for property {self.name!r}")
    if self.property.matches(value, old):
        return
    if isinstance(value, PropertyValueContainer):
        value._register_owner(obj, self)
    obj._property_values[self.name] = value


class _UnstableDefaults(NamedTuple):
    """A class's properties whose default is a new object for each model (Bokeh makes them all in __init__)."""

    eager: tuple[tuple[str, PropertyDescriptor], ...]  #: made in __init__ as Bokeh makes them (a model, ...)
    lazy: frozenset[str]  #: an empty Bokeh container, made when first read (~5 a model, ~30 us: nothing observes it before)


_UNSTABLE_DEFAULTS: dict[type[HasProps], _UnstableDefaults] = {}


def _unstable_defaults(obj: HasProps) -> _UnstableDefaults:
    cls = type(obj)
    found = _UNSTABLE_DEFAULTS.get(cls)
    if found is None:
        unstable = [(name, descriptor) for name in cls.properties(_with_props=True)
                    if (descriptor := cls.lookup(name)).has_unstable_default(obj)]
        lazy = frozenset(name for name, descriptor in unstable if _is_fresh_container(descriptor, cls))
        found = _UNSTABLE_DEFAULTS[cls] = _UnstableDefaults(tuple(item for item in unstable if item[0] not in lazy), lazy)
    return found


def _is_fresh_container(descriptor: PropertyDescriptor, cls: type[HasProps]) -> bool:
    """Whether the unthemed default is a new empty property container for each model (the memo's ``_Fresh``).

    Only Bokeh's containers (``PropertyValueList``...): the serializer leaves an unchanged one out, but sends a
    plain list default (``Selection.indices``) made in ``__init__``.
    """
    entry = _unthemed_entry(descriptor, cls)
    return type(entry) is _Fresh and issubclass(entry.kind, PropertyValueContainer)


def _hasprops_init(self: HasProps, **properties: Any) -> None:
    # Bokeh's HasProps.__init__, with the properties whose default it makes at once (the unstable ones) listed
    # once per class instead of looked up among all of them for every model, and those that are a plain empty
    # container left to be made when first read, as Bokeh makes any default it did not make here: reads and
    # the serializer see the same value (an unchanged default container is not sent), walks skip it (no model)
    super(HasProps, self).__init__()
    values = self.__dict__
    values["_property_values"] = {}
    values["_unstable_default_values"] = {}
    values["_unstable_themed_values"] = {}
    for name, value in properties.items():
        if value is Undefined or value is Intrinsic:
            continue
        setattr(self, name, value)
    for name, descriptor in _unstable_defaults(self).eager:
        if name not in properties:
            descriptor._get(self)  # this fills in `_unstable_*_values`
    values["_initialized"] = True


def _apply_theme(self: HasProps, property_values: dict[str, Any]) -> None:
    # a model that no theme touches (~600 of a page's ~650, at each document it joins): Bokeh's own
    # finds nothing to change, after an AttributeError raised and caught (hasattr(__themed_values__))
    if not property_values and self.__dict__.get("__themed_values__") is None:
        return
    _ORIGINAL["apply_theme"](self, property_values)


def _themed_values(self: HasProps) -> dict[str, Any] | None:
    # Bokeh's getattr(self, "__themed_values__", None) raises and catches two AttributeErrors
    # (through HasProps.__getattr__) for every unthemed model, at every default read
    return self.__dict__.get("__themed_values__")


# Bokeh walks a model graph (Model.references: select, Document.add_root, the models' recompute) by reading
# every reference property through its descriptor, with an import statement and a new dict of the class's
# reference properties for every value it visits: ~40 walks of up to ~850 models per new session, about an
# eighth of its CPU (adding the page to its document: ~200 -> ~115 ms). These walk the same graph in the
# same order: a set value is read directly, an unset one (its default) through the descriptor as before.
_LEAVES = frozenset({int, float, str, bool, type(None)})


@functools.cache
def _reference_properties(cls: type[HasProps]) -> tuple[str, ...]:
    return tuple(cls.properties_with_refs())


_MODEL_FREE: dict[type[HasProps], frozenset[str]] = {}


def _model_free_defaults(obj: HasProps) -> frozenset[str]:
    """The reference properties of ``type(obj)`` whose unthemed default is stable and holds no model, or is an
    empty container made when first read (see :func:`_hasprops_init`).

    Reading one unset yields nothing to visit, so a walk need not read it.
    """
    cls = type(obj)
    free = _MODEL_FREE.get(cls)
    if free is None:
        lazy = _unstable_defaults(obj).lazy
        free = _MODEL_FREE[cls] = frozenset(
            name for name in _reference_properties(cls)
            if name in lazy or (not (descriptor := cls.lookup(name)).has_unstable_default(obj)
                                and _is_immutable(descriptor.property.themed_default(cls, name, None))))
    return free


def _visit_references(obj: HasProps, visitor: Callable[[Model], None]) -> None:
    values = obj._property_values
    unstable = obj._unstable_default_values
    themed = obj.__dict__.get("__themed_values__")
    free = _model_free_defaults(obj)
    for name in _reference_properties(type(obj)):
        if name in values:
            child = values[name]
        elif themed is not None and name in themed:
            child = getattr(obj, name)
        else:
            child = unstable.get(name, Undefined)
            if child is Undefined:
                if name in free:
                    continue
                child = getattr(obj, name)  # the default, made now; an unset required property raises, as in Bokeh
        _visit_value(child, visitor)


def _visit_immediate_value_references(value: Any, visitor: Callable[[Model], None]) -> None:
    if isinstance(value, HasProps):
        _visit_references(value, visitor)
    else:
        _visit_value(value, visitor)


def _visit_value(obj: Any, visitor: Callable[[Model], None]) -> None:
    typ = type(obj)
    if typ in _LEAVES:
        return
    if typ is list or issubclass(typ, (list, tuple)):
        for item in obj:
            _visit_value(item, visitor)
    elif issubclass(typ, dict):
        for key, value in obj.items():
            _visit_value(key, visitor)
            _visit_value(value, visitor)
    elif issubclass(typ, HasProps):
        if issubclass(typ, Model):
            visitor(obj)
        else:
            _visit_references(obj, visitor)
    elif is_dataclass(obj):
        for _, value in entries(obj):
            _visit_value(value, visitor)


def _collect_filtered_models(discard: Callable[[Model], bool] | None, *input_values: Any) -> list[Model]:
    ids: set[str] = set()
    collected: list[Model] = []
    queued: deque[Model] = deque()
    keep = (lambda obj: True) if not callable(discard) else (lambda obj: not discard(obj))

    def queue_one(obj: Model) -> None:
        if obj.id not in ids and keep(obj):
            queued.append(obj)

    for value in input_values:
        _visit_value(value, queue_one)
    while queued:
        obj = queued.popleft()
        if obj.id not in ids:
            ids.add(obj.id)
            collected.append(obj)
            _visit_references(obj, queue_one)
    return collected


def _select(self: Model, selector: Any) -> Iterable[Model]:
    # Bokeh matches every model against the selector in general (bokeh.core.query.match); a selector of
    # one type, the one Panel uses for every root it adds (remove_root), pane and style-sheet patch, is an
    # isinstance test (match's own), without the matching around it
    if type(selector) is dict and len(selector) == 1:
        kind = selector.get("type")
        if isinstance(kind, type):
            return (model for model in self.references() if isinstance(model, kind))
    return _ORIGINAL["select"](self, selector)


_WALK = {"collect_filtered_models": _collect_filtered_models,
         "visit_immediate_value_references": _visit_immediate_value_references,
         "visit_value_and_its_immediate_references": _visit_value}


#: Settings Bokeh reads for every model it creates (``simple_ids``, in ``make_id``) or serializes;
#: each read looks the environment up (``os.environ``) and the config files.
_PER_MODEL_SETTINGS = ("simple_ids", "serialize_include_defaults")
#: Those of them that install() set (uninstall() unsets them).
_FROZEN: set[str] = set()


def _freeze_settings() -> None:
    # a value set in Python takes precedence over the environment: set each to what it resolves to now
    for name in _PER_MODEL_SETTINGS:
        setting = getattr(bokeh_settings, name)
        provenance = getattr(setting, "get_value_with_provenance", None)  # Bokeh >= 3.9
        if provenance is None or provenance()[1].name != "USER_SET":
            setting.set_value(setting())
            _FROZEN.add(name)


def install(name: str = "bokeh_models") -> None:
    """Memoize Bokeh's default look-ups in this process (idempotent); fix the per-model settings."""
    if is_installed():
        return
    _ORIGINAL.update(_originals())
    _freeze_settings()
    HasProps._overridden_defaults = classmethod(_overridden_defaults)
    Property.themed_default = _themed_default
    PropertyDescriptor.has_unstable_default = _has_unstable_default
    PropertyDescriptor.__set__ = _descriptor_set
    HasProps.__init__ = _hasprops_init
    HasProps.themed_values = _themed_values
    HasProps.apply_theme = _apply_theme
    Model.select = _select
    for name, fn in _WALK.items():
        setattr(bokeh_model_util, name, fn)
    bokeh_model_module.visit_value_and_its_immediate_references = _visit_value


def uninstall(name: str = "bokeh_models") -> None:
    """Restore Bokeh's own functions and settings (and drop the memo)."""
    if not is_installed():
        return
    HasProps._overridden_defaults = _ORIGINAL["overridden_defaults"]
    Property.themed_default = _ORIGINAL["themed_default"]
    PropertyDescriptor.has_unstable_default = _ORIGINAL["has_unstable_default"]
    PropertyDescriptor.__set__ = _ORIGINAL["descriptor_set"]
    HasProps.__init__ = _ORIGINAL["hasprops_init"]
    HasProps.themed_values = _ORIGINAL["themed_values"]
    HasProps.apply_theme = _ORIGINAL["apply_theme"]
    Model.select = _ORIGINAL["select"]
    for walk in _WALK:
        setattr(bokeh_model_util, walk, _ORIGINAL[f"util.{walk}"])
    bokeh_model_module.visit_value_and_its_immediate_references = _ORIGINAL["model_visit"]
    _overridden_defaults.cache_clear()
    _reference_properties.cache_clear()
    _MODEL_FREE.clear()
    _MODEL_DEFAULTS.clear()
    _UNSTABLE_DEFAULTS.clear()
    while _FROZEN:
        getattr(bokeh_settings, _FROZEN.pop()).unset_value()


def is_installed() -> bool:
    return Property.themed_default is _themed_default
