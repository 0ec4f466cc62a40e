"""The sidebar's bare Bokeh models (dashboard.kit): drawn as Panel draws its widgets, and leaving nothing behind."""

from __future__ import annotations

import gc
import weakref

import panel as pn
import pytest
from bokeh.document import Document
from bokeh.models import Slider, Tooltip
from panel.io.state import set_curdoc, state as pn_state

from dashboard.app import OfflineFast
from dashboard.kit import Kit, Merge, looks


def _panel_model(widget) -> object:
    """The Bokeh model Panel renders for ``widget`` in the dashboard's design (in a sidebar, as the page's)."""
    doc = Document()
    with set_curdoc(doc):
        page = pn.template.FastListTemplate(sidebar=[pn.Column(widget)], design=OfflineFast, theme_toggle=False)
        page.server_doc(doc)
    return next(iter(widget._models.values()))[0]


def _sheets(model) -> list[str]:
    return [s if isinstance(s, str) else s.url for s in model.stylesheets]


def test_a_kit_slider_is_drawn_as_panels_slider():
    ours = Kit().slider("k [N/m]", 0.0, 10.0, 5.0, 0.5, sizing_mode="stretch_width")
    theirs = _panel_model(pn.widgets.FloatSlider(label="k [N/m]", start=0.0, end=10.0, value=5.0, step=0.5,
                                                 sizing_mode="stretch_width"))
    assert isinstance(ours, Slider) and type(ours) is type(theirs)
    assert _sheets(ours) == _sheets(theirs)
    for prop in ("css_classes", "margin", "sizing_mode", "title", "start", "end", "value", "step"):
        assert getattr(ours, prop) == getattr(theirs, prop), prop


def test_a_kit_card_is_drawn_as_panels_card():
    ours = Kit().card("Tires", [])
    theirs = _panel_model(pn.Card(title="Tires", sizing_mode="stretch_width"))
    for a, b in [(ours, theirs), (ours.children[0], theirs.children[0]), (ours.children[0].children[0], theirs.children[0].children[0])]:
        assert type(a) is type(b)
        assert _sheets(a) == _sheets(b)
        for prop in ("css_classes", "margin", "sizing_mode", "align"):
            assert getattr(a, prop) == getattr(b, prop), (type(a).__name__, prop)
    assert ours.children[0].children[0].text == theirs.children[0].children[0].text  # the escaped <h3> title


def test_a_kit_grid_in_one_pane_is_drawn_as_panels_grid_of_panes():
    from bokeh.plotting import figure

    def figures():
        return [figure(height=240, sizing_mode="stretch_width"), figure(height=300, sizing_mode="stretch_width"),
                figure(height=240, sizing_mode="stretch_width")]

    theirs = _panel_model(pn.GridBox(*[pn.pane.Bokeh(f) for f in figures()], ncols=2, sizing_mode="stretch_width"))
    grid = Kit().grid(figures(), ncols=2, sizing_mode="stretch_width")
    ours = _panel_model(pn.pane.Bokeh(grid, sizing_mode="stretch_width", stylesheets=list(pn.GridBox._stylesheets)))
    assert ours is grid and type(ours) is type(theirs)
    assert sorted(map(str, _sheets(ours))) == sorted(map(str, _sheets(theirs)))  # the same sheets (gridbox.css after the theme's)
    for prop in ("css_classes", "margin", "sizing_mode", "align", "min_width", "rows", "cols"):
        assert getattr(ours, prop) == getattr(theirs, prop), prop
    assert [cell[1:] for cell in ours.children] == [cell[1:] for cell in theirs.children]
    for (a, *_), (b, *_) in zip(ours.children, theirs.children):
        assert _sheets(a) == _sheets(b)


def test_kit_columns_and_rows_of_models_in_one_pane_are_drawn_as_panels_layouts_of_panes():
    """The side view's layout: a Column of a figure and a Row of buttons, a slider and an (i) icon, in one pane."""
    from bokeh.models import Button
    from bokeh.plotting import figure

    def models():
        return figure(height=250, sizing_mode="stretch_width"), Button(label="go", width=90), Slider(start=0, end=1, value=0)

    fig, button, slider = models()
    theirs = _panel_model(pn.Column(pn.pane.Bokeh(fig, sizing_mode="stretch_width"),
                                    pn.Row(pn.pane.Bokeh(button), pn.pane.Bokeh(slider), pn.widgets.TooltipIcon(value="help"),
                                           sizing_mode="stretch_width"),
                                    sizing_mode="stretch_width"))
    kit = Kit()
    fig, button, slider = models()
    column = kit.column([*kit.as_panes([fig]), kit.row([*kit.as_panes([button, slider]), kit.help_icon("help")],
                                                       sizing_mode="stretch_width")], sizing_mode="stretch_width")
    ours = _panel_model(pn.pane.Bokeh(column, sizing_mode="stretch_width", stylesheets=list(pn.Column._stylesheets)))
    assert ours is column
    assert sorted(map(str, _sheets(ours))) == sorted(map(str, _sheets(theirs)))  # the pane's root: order aside

    def walk(model):
        yield model
        for child in getattr(model, "children", []):
            yield from walk(child)

    pairs = list(zip(walk(ours), walk(theirs)))
    assert len(pairs) == 6 and len(list(walk(ours))) == len(list(walk(theirs)))
    for a, b in pairs:
        assert type(a) is type(b)
        if a is not ours:
            assert _sheets(a) == _sheets(b), type(a).__name__
        for prop in ("css_classes", "margin", "sizing_mode", "align"):
            assert getattr(a, prop) == getattr(b, prop), (type(a).__name__, prop)
    # the same tooltip; a text without Markdown is its own content (Panel's: that text rendered as HTML)
    assert ours.children[1].children[-1].description.content == "help"
    assert "".join(theirs.children[1].children[-1].description.content.html).strip() == "<p>help</p>"


def test_every_sidebar_tooltip_stays_in_the_browser():
    """BokehJS gives a shown input's description a DOM element as its target: a synced one would send it and break the page."""
    from dashboard.controls import Controls
    from dashboard.state import create_state

    controls = Controls(state=create_state())
    sidebar = controls.__panel__().object
    for title in controls.cards:
        controls.open(title)
    tooltips = [m for m in sidebar.references() if isinstance(m, Tooltip)]
    assert len(tooltips) >= 20
    assert [t for t in tooltips if t.syncable] == []


def test_a_tooltip_is_its_text_unless_it_has_markdown():
    from bokeh.models.dom import HTML as DomHTML

    from dashboard.kit import tooltip

    plain = tooltip("k_Ls: leaf stiffness, must be > 0 [N/m]")
    assert plain.content == "k_Ls: leaf stiffness, must be > 0 [N/m]"  # shown as text: nothing to escape or render
    marked = tooltip("the **coupled** tandem")
    assert isinstance(marked.content, DomHTML) and "<strong>coupled</strong>" in marked.content.html


def test_reading_the_looks_leaves_nothing_in_panels_state(monkeypatch):
    """The scratch page Panel renders the samples into is forgotten, and its document freed."""
    import bokeh.document

    made = []

    class Recorded(Document):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(weakref.ref(self))

    names = ("_views", "_indicators", "_fake_roots", "_stylesheets", "_locations", "_templates")
    before = {name: len(getattr(pn_state, name, ())) for name in names}
    monkeypatch.setattr(bokeh.document, "Document", Recorded)
    looks.cache_clear()
    try:
        assert looks()["slider"]["stylesheets"]
        gc.collect()
        assert {name: len(getattr(pn_state, name, ())) for name in names} == before
        assert made and all(ref() is None for ref in made), "the scratch document is still alive"
    finally:
        monkeypatch.undo()
        looks.cache_clear()
        looks()


def test_unbind_drops_the_models_callbacks():
    kit = Kit()
    seen = []
    slider = kit.slider("x", 0.0, 1.0, 0.5, 0.1)
    kit.on_value(slider, "value", seen.append)
    slider.value = 0.7
    assert seen == [0.7]  # outside a served page the change applies at once
    kit.unbind()
    slider.value = 0.9
    assert seen == [0.7] and slider._callbacks == {}


class _Clock:
    """A hand-moved ms clock, and a scheduler that records what it was asked to run."""

    def __init__(self):
        self.now = 0.0
        self.scheduled: list[tuple] = []

    def __call__(self) -> float:
        return self.now

    def schedule(self, fn, ms):
        self.scheduled.append((fn, ms))


def test_a_change_after_a_quiet_spell_is_applied_at_once_and_a_burst_as_its_last_value():
    clock, applied = _Clock(), []

    def apply(value):
        applied.append(value)
        clock.now += 30.0  # a solve: what comes meanwhile queues

    merge = Merge(apply, 10, clock.schedule, clock)
    merge(1)
    assert applied == [1] and clock.scheduled == []  # a key press: no wait
    clock.now += 2.0  # what queued during the solve arrives now, 2 ms after it ended
    merge(2)
    merge(3)
    assert applied == [1] and len(clock.scheduled) == 1  # kept, one later apply asked for
    fn, ms = clock.scheduled.pop()
    assert ms == 8.0  # 10 ms after the last apply ended
    clock.now += ms
    fn()
    assert applied == [1, 3]  # one apply, the last value
    clock.now += 10.0  # quiet again (10 ms since that apply ended)
    merge(4)
    assert applied == [1, 3, 4] and clock.scheduled == []


def test_a_failed_apply_still_counts_as_the_last_one():
    clock, seen = _Clock(), []

    def apply(value):
        seen.append(value)
        raise ValueError("rejected")

    merge = Merge(apply, 10, clock.schedule, clock)
    with pytest.raises(ValueError):
        merge(1)
    merge(2)  # 0 ms later: merged, not lost
    assert seen == [1] and len(clock.scheduled) == 1
    fn, _ = clock.scheduled.pop()
    with pytest.raises(ValueError):
        fn()
    assert seen == [1, 2]
    clock.now += 10.0
    with pytest.raises(ValueError):
        merge(3)
    assert seen == [1, 2, 3]


def test_without_panels_private_markdown_helpers_the_text_is_the_same(monkeypatch):
    """markdown_html and the tooltips fall back to Panel's public rendering when its private helpers are gone
    (simulated: each is looked up by another name)."""
    from dashboard import kit

    texts = ["plain words", "**bold** and `code`, k_Ls [N/m]", "a list:\n\n- one\n- two", "x < y & z"]
    own = [(kit.markdown_html.__wrapped__(t), kit._tooltip_html.__wrapped__(t)) for t in texts]
    monkeypatch.setattr(kit, "_MARKDOWN_TRANSFORM", "_renamed_upstream")
    monkeypatch.setattr(kit, "_MARKDOWN_PARSER", "_renamed_upstream")
    fallback = [(kit.markdown_html.__wrapped__(t), kit._tooltip_html.__wrapped__(t)) for t in texts]
    assert fallback == own
