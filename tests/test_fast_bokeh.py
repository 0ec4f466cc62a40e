"""The speed-ups bokeh_models and bokeh_wire (dashboard.speedups) memoize Bokeh's property bookkeeping: the documents and models must not change.

Each check builds the same thing with Bokeh's own functions (``installed(False)``) and with the
memo (``installed(True)``) and compares: the whole served page as the browser receives it, every
default of every Bokeh model class, the serialized attributes, themes and the error for an unset
required property.
"""

from __future__ import annotations

import itertools
import json
import math
import re

import pytest
from bokeh.core.property.descriptors import PropertyDescriptor, UnsetValueError
from bokeh.core.property.wrappers import PropertyValueContainer
from bokeh.document import Document
from bokeh.model import Model
from bokeh.models import Div, GlyphRenderer, Plot, Title
from bokeh.themes import Theme

from dashboard import speedups
from dashboard.speedups import bokeh_models, bokeh_wire
from dashboard.speedups import bokeh_models as fast_bokeh

#: The speed-ups that change how Bokeh builds, walks and sends models.
BOKEH = ("bokeh_models", "bokeh_wire", "prototypes")


def installed(enabled: bool = True):
    """``with installed(enabled):`` Bokeh's models built with the speed-ups (True) or with Bokeh's own functions."""
    return speedups.only(BOKEH if enabled else ())

pytestmark = pytest.mark.xdist_group("bokeh_patches")  # the functions are process-wide


def _canonical(doc: Document) -> str:
    """The document as the browser receives it, with the per-build ids and counters made positional."""
    from bokeh.core.serialization import Buffer

    def walk(obj):
        if isinstance(obj, dict):
            return {key: walk(value) for key, value in obj.items()}
        if isinstance(obj, (list, tuple)):
            return [walk(value) for value in obj]
        if isinstance(obj, Buffer):
            return {"buffer": obj.id, "bytes": obj.to_bytes().hex()}
        return obj

    return _positional(json.dumps(walk(doc.to_json(deferred=False)), sort_keys=True))


def _positional(text: str) -> str:
    """Bokeh's ids and Panel's counters replaced by their order of appearance."""
    ids: dict[str, str] = {}
    text = re.sub(r"\bp\d{2,}\b", lambda m: ids.setdefault(m.group(0), f"#{len(ids)}"), text)  # Bokeh's model ids
    text = re.sub(r"-\d{9,}\b", "-#", text)  # Panel's id()-based names
    return re.sub(r"\b([A-Z][A-Za-z_]*?)\d{5}\b", r"\1#", text)  # Panel's instance counters


def _page(whole_page) -> Document:
    """The whole page (tests/conftest.py) with a nonlinear side B too."""
    with whole_page() as (doc, app):
        app.state.model_b = app.state.param.model_b.objects[-1]
    return doc


def test_the_whole_page_is_built_and_serialized_the_same(whole_page):
    with installed(False):
        own = _canonical(_page(whole_page))
    with installed(True):
        doc = _page(whole_page)
        memo = _canonical(doc)
    assert len(own) > 200_000  # the whole page, not an empty document
    assert memo == own
    with installed(False):  # Bokeh's own serializer on the memo-built document
        assert _canonical(doc) == own


def _events(doc: Document, change) -> list:
    events = []
    doc.on_change(events.append)
    change()
    doc.remove_on_change(events.append)
    return events


def _patch_message(doc: Document, events: list) -> tuple[str, list[str]]:
    """The PATCH-DOC message (content and buffers) that ``events`` of a served document send."""
    from bokeh.protocol import Protocol

    new_models = set(doc.models._new_models)
    message = Protocol().create("PATCH-DOC", events)
    doc.models._new_models = new_models  # as before the message: the same message can be made again
    return _positional(message.content_json), [buffer.to_bytes().hex() for buffer in message.buffers]


def test_a_patch_is_serialized_the_same(whole_page):
    """A change's message: known models as refs, a new model in full, data as buffers (Bokeh's own Serializer vs the memo)."""
    import numpy as np
    from bokeh.models import ColumnDataSource, Line

    with installed(True):
        doc = _page(whole_page)
    doc.models.flush_synced()  # every model is known to the browser, as after the page was sent
    figure = next(m for m in doc.models if isinstance(m, Plot) and m.renderers)
    source = next(m for m in doc.models if isinstance(m, ColumnDataSource) and "y" in m.data)

    def change():
        source.data = {"x": [0.0, 1.0, 2.0], "y": [0.5, -0.5, 0.25]}
        figure.title.text = "changed"
        figure.add_glyph(ColumnDataSource({"x": [0, 1], "y": [1, 0]}), Line(x="x", y="y"))  # new models

    def data():
        source.data = {"x": np.arange(5.0), "y": np.linspace(0, 1, 5)}  # buffers

    changes = [_events(doc, change), _events(doc, data)]
    messages = {}
    for enabled in (False, True):
        with installed(enabled):
            messages[enabled] = [_patch_message(doc, events) for events in changes]
    assert '"changed"' in messages[False][0][0] and '"name":"GlyphRenderer"' in messages[False][0][0]
    assert messages[False][1][1], "the data went as buffers"
    assert messages[True] == messages[False]


def _walk(root: Model) -> list[str]:
    from bokeh.model import util

    return [model.id for model in util.collect_models(root)]  # the module's function: the one installed() swaps


def test_the_whole_page_is_walked_in_bokehs_order(whole_page):
    """Model.references, select and the document's recompute walk the graph: the same models in the same order."""
    with installed(True):
        doc = _page(whole_page)
        fresh = Plot(title=Title(text="fresh"))  # its toolbar is an unset default, made when first read
        memo = [_walk(root) for root in (fresh, *doc.roots)]
    with installed(False):
        own = [_walk(root) for root in (fresh, *doc.roots)]
        everything = {model.id for model in doc.models}
    assert memo == own
    assert fresh.toolbar.id in memo[0]
    assert set().union(*own[1:]) == everything and len(everything) > 800


def test_every_model_class_is_walked_as_bokeh_walks_it():
    for cls in _concrete_models():
        found = {}
        for enabled in (False, True):
            with installed(enabled):
                obj = cls()
                try:
                    walked = [type(model).__name__ for model in fast_bokeh.bokeh_model_util.collect_models(obj)]
                except UnsetValueError as error:  # a required reference left unset stops the walk, as in Bokeh
                    walked = f"refused: {error}".replace(obj.id, "")
                found[enabled] = (walked, _sent(obj))
        assert found[True] == found[False], cls.__qualified_model__


def _comparable(value):
    if isinstance(value, Model):
        return ("model", type(value).__name__)
    if isinstance(value, dict):
        return {key: _comparable(v) for key, v in value.items()}
    if isinstance(value, (list, tuple, set)):
        return (type(value).__name__, [_comparable(v) for v in value])
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    return value


def _defaults(obj: Model) -> dict:
    values = {}
    for name in sorted(type(obj).properties()):
        try:
            values[name] = _comparable(getattr(obj, name))
        except UnsetValueError:  # required, and not given
            values[name] = "unset"
    return values


def _sent(obj: Model) -> set | str:
    try:
        return set(obj.properties_with_values(include_defaults=False))
    except UnsetValueError as error:
        return f"refused: {error}".replace(obj.id, "")


def _concrete_models() -> list[type[Model]]:
    import bokeh.models  # noqa: F401 (registers every model class)
    import panel.models  # noqa: F401

    classes = []
    for cls in sorted(Model.model_class_reverse_map.values(), key=lambda c: c.__qualified_model__):
        try:
            cls()
        except Exception:  # noqa: BLE001 (abstract, or needs arguments)
            continue
        classes.append(cls)
    return classes


def test_every_default_of_every_model_class_is_bokehs_own():
    classes = _concrete_models()
    assert len(classes) > 300
    for cls in classes:
        with installed(False):
            own = cls()
            own_values = _defaults(own)
            own_sent = _sent(own)
        with installed(True):
            memo = cls()
            memo_values = _defaults(memo)
            memo_sent = _sent(memo)
        assert memo_values == own_values, cls.__qualified_model__
        assert memo_sent == own_sent, cls.__qualified_model__


def test_a_mutable_default_is_a_new_container_for_each_model():
    with installed(True):
        for _ in range(2):  # the second round is served from the memo
            first, second = Div(), Div()
            first.css_classes.append("a")
            first.tags.append(1)
            assert second.css_classes == [] and second.tags == []
            assert first.css_classes is not second.css_classes
            assert isinstance(second.css_classes, PropertyValueContainer)


def test_a_changed_default_container_is_sent_and_an_untouched_one_is_not():
    with installed(True):
        div = Div()
        assert "tags" not in div.properties_with_values(include_defaults=False)
        div.tags.append("x")
        assert div.properties_with_values(include_defaults=False)["tags"] == ["x"]


def test_an_empty_container_default_is_made_when_first_read_and_behaves_as_bokehs():
    """Bokeh makes ``tags``, ``css_classes``... in ``__init__``; the memo when first read: the same object from then on,
    a change notifies the same (old, new) and is sent, an untouched one is not."""
    seen = {}
    for enabled in (False, True):
        with installed(enabled):
            div = Div(text="x")
            assert ("tags" in div._unstable_default_values) is not enabled  # the memo has not made it yet
            tags = div.tags
            assert tags is div.tags == [] and isinstance(tags, PropertyValueContainer)
            events = seen[enabled] = []
            div.on_change("tags", lambda attr, old, new: events.append((attr, list(old), list(new))))
            div.tags.append("a")
            assert div.properties_with_values(include_defaults=False)["tags"] == ["a"]
            assert "css_classes" not in div.properties_with_values(include_defaults=False)
    assert seen[True] == seen[False] == [("tags", [], ["a"])]


def test_a_given_value_is_validated_and_converted_as_bokeh_does_every_time():
    """A given immutable value is prepared once per property and value: an invalid one still raises each time,
    a colour or a column name is sent as Bokeh sends it, and 1 and 1.0, or (0, 1) and (0.0, 1.0), stay apart."""
    from bokeh.models import Circle, Range1d, Scatter, Slider

    def build():
        return [Range1d(bounds=(0, 1)), Range1d(bounds=(0.0, 1.0)), Scatter(fill_color=(10, 20, 30)), Scatter(fill_color="x"),
                Slider(start=0, end=1, value=1), Slider(start=0, end=1, value=1.0)]

    def sent(model) -> str:  # its attributes as the browser receives them (5 and 5.0 differ)
        from bokeh.core.serialization import Serializer

        return json.dumps(Serializer().encode(model)["attributes"], sort_keys=True)

    with installed(False):
        own = [sent(model) for model in build()]
    with installed(True):
        for _ in range(2):  # the second round is served from the memo
            assert [sent(model) for model in build()] == own
            with pytest.raises(ValueError, match="Distances must be positive"):
                Circle(radius=-1.0)
            with pytest.raises(ValueError, match="failed to validate"):
                Slider(start=0, end=1, value=0.5, bar_color="not a colour")
    assert '"bounds": [0, 1]' in own[0] and '"bounds": [0.0, 1.0]' in own[1]
    assert '"value": [10, 20, 30]' in own[2] and '"field": "x"' in own[3]  # a colour value, a column name
    assert '"value": 1}' in own[4] and '"value": 1.0}' in own[5]


def test_theme_values_still_win_over_defaults():
    theme = Theme(json={"attrs": {"Title": {"text_font_size": "31px"}, "Plot": {"width": 321}}})
    for enabled in (False, True):
        with installed(enabled):
            doc = Document()
            doc.theme = theme
            plot = Plot(title=Title(text="t"))
            doc.add_root(plot)
            assert plot.width == 321 and plot.title.text_font_size == "31px"
            sent = plot.properties_with_values(include_defaults=False)
            assert sent["width"] == 321
            doc.theme = Theme(json={})
            assert plot.width == Plot().width != 321  # back to the default


def test_each_theme_value_is_its_own_and_a_data_spec_default_is_a_new_copy():
    from bokeh.models import Line

    with installed(True):
        for size in ("31px", "12px", "31px"):  # the memo is keyed by the themed value
            doc = Document()
            doc.theme = Theme(json={"attrs": {"Title": {"text_font_size": size}}})
            title = Title(text="t")
            doc.add_root(title)
            assert title.text_font_size == size
        first, second = Line(), Line()
        assert first.x == second.x and first.x is not second.x  # Bokeh's own copy per model: a Field is mutable
        first.x.field = "changed"
        assert second.x.field == "x" and Line().x.field == "x"


def test_an_unset_required_property_still_refuses_to_serialize():
    for enabled in (False, True):
        with installed(enabled):
            renderer = GlyphRenderer()  # no glyph, which has no default
            with pytest.raises(UnsetValueError):
                renderer.properties_with_values(include_defaults=False)
            assert "glyph" in renderer.query_properties_with_values(
                lambda _: True, include_defaults=False, include_undefined=True)


def _made_during(build) -> list[str]:
    """The class names of the models that ``build()`` makes."""
    from bokeh.core.has_props import HasProps

    made, init = [], HasProps.__init__

    def counting(self, *args, **kwargs):
        made.append(type(self).__name__)
        init(self, *args, **kwargs)

    HasProps.__init__ = counting
    try:
        build()
    finally:
        HasProps.__init__ = init
    return made


def test_a_model_given_to_a_new_model_is_set_without_making_the_default():
    from bokeh.models import BoxAnnotation, Range1d

    def build():
        return Plot(x_range=Range1d(0, 1), title=Title(text="t"))

    with installed(False):
        own = _made_during(build)
    with installed(True):
        plot = build()  # the first one also makes each default once, to learn that it is a model
        memo = _made_during(build)
        assert plot.x_range.end == 1 and plot.title.text == "t"
        assert Plot(title=None).title is None  # an explicit None is kept, not replaced by the default
        assert "title" in Plot(title=None).properties_with_values(include_defaults=False)
        box = BoxAnnotation(left=0.5)
        assert box.left == 0.5 and type(box.right).__name__ == "Node"  # an unset one still gets its default
    # Bokeh reads (makes) the old default of each given model: a DataRange1d and a Title thrown away
    assert own.count("DataRange1d") == memo.count("DataRange1d") + 1
    assert own.count("Title") == memo.count("Title") + 1
    assert sorted(set(own)) == sorted(set(memo))


def test_a_value_given_equal_to_its_default_is_sent_as_bokeh_sends_it():
    from bokeh.models import Slider

    def build():
        return [Div(tags=[], text=""), Div(css_classes=["x"]), Slider(start=0, end=1, value=0.5, title="")]

    with installed(False):
        own = [_sent(model) for model in build()]
    with installed(True):
        memo = [_sent(model) for model in build()]
    assert memo == own


def test_a_change_after_construction_still_reports_the_old_value():
    from bokeh.models import Range1d

    with installed(True):
        plot = Plot(x_range=Range1d(0, 1))
        seen = []
        plot.on_change("x_range", lambda attr, old, new: seen.append((old, new)))
        first, second = plot.x_range, Range1d(0, 2)
        plot.x_range = second
        assert seen == [(first, second)]


def test_a_models_ref_is_its_id_and_kept():
    from bokeh.models import Slider

    with installed():
        slider = Slider(start=0, end=1, value=0.5)
        assert slider.ref == {"id": slider.id} and slider.ref is slider.ref
    with installed(False):
        assert slider.ref == {"id": slider.id} and slider.ref is not slider.ref  # Bokeh's own: a new dict each read


def test_uninstall_restores_bokehs_functions():
    from bokeh.core.has_props import HasProps
    from bokeh.core.property.bases import Property
    from bokeh.model import Model

    from bokeh.core.serialization import Serializer

    with installed(False):
        bokeh_own = (Property.themed_default, HasProps.query_properties_with_values, HasProps.__dict__["_overridden_defaults"],
                     Model.__dict__["ref"], PropertyDescriptor.__set__, HasProps.__init__, Serializer.encode)
    with installed(True):
        for module in (bokeh_models, bokeh_wire):
            module.install()  # idempotent
            assert module.is_installed()
        assert Property.themed_default is not bokeh_own[0] and Serializer.encode is not bokeh_own[-1]
        with installed(False):
            assert not bokeh_models.is_installed() and not bokeh_wire.is_installed()
            assert (Property.themed_default, HasProps.query_properties_with_values, HasProps.__dict__["_overridden_defaults"],
                    Model.__dict__["ref"], PropertyDescriptor.__set__, HasProps.__init__, Serializer.encode) == bokeh_own


def test_plain_values_are_encoded_as_bokehs_serializer_encodes_them():
    """The direct encoding of strings, numbers, flags and plain lists and tuples (dashboard.speedups.bokeh_wire) is Bokeh's."""
    import warnings

    import numpy as np
    from bokeh.core.serialization import Serializer

    nan, inf = float("nan"), float("inf")
    values = ["x", "", True, False, None, 0, -3, 2**53 - 1, 2**53, -(2**53), 10**20, 1.5, -0.0, nan, inf, -inf,
              [1, 2.5, "a", None, [nan, -inf]], (1, (2, (3.5,))), [], (), {"a": [1, (2,)], "b": inf},
              np.float64(1.5), np.int64(3), {1, 2}, Div(text="a model in a list").tags]

    def encoded(enabled: bool):
        with installed(enabled), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = [Serializer().encode(value) for value in values]
        return json.dumps(out), [str(w.message) for w in caught]

    assert encoded(True) == encoded(False)  # the same encodings, and the same warnings (integers beyond 2**53)
    circular: list = [1]
    circular.append(circular)
    for enabled in (True, False):
        with installed(enabled), pytest.raises(Exception, match="circular"):
            Serializer(check_circular=True).encode(circular)


def test_each_models_attributes_are_sent_in_bokehs_order(whole_page):
    """The serializer's pick of a model's properties (dashboard.speedups.bokeh_wire) keeps Bokeh's order, not only its set."""
    doc = _page(whole_page)
    models = sorted(doc.models, key=lambda model: model.id)
    with installed(True):
        ours = [list(model.properties_with_values(include_defaults=False)) for model in models]
    with installed(False):
        theirs = [list(model.properties_with_values(include_defaults=False)) for model in models]
    assert len(models) > 500 and ours == theirs


def test_a_select_by_type_finds_what_bokehs_query_finds(whole_page):
    """Model.select of one type (dashboard.speedups.bokeh_models._select) against Bokeh's general query."""
    from bokeh.core.query import find
    from bokeh.models import CustomJS, ImportedStyleSheet, LayoutDOM

    doc = _page(whole_page)
    selectors = ({"type": Model}, {"type": CustomJS}, {"type": ImportedStyleSheet}, {"type": LayoutDOM},
                 {"type": Div, "visible": True}, {"name": "A z_ch"})
    with installed(True):
        for root, selector in itertools.product(doc.roots, selectors):
            assert list(root.select(selector)) == list(find(root.references(), selector))
