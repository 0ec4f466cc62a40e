"""dashboard.views.style.make_figure builds Bokeh's own figure, and a view's figures share their stateless parts.

The figure is compared with the one ``bokeh.plotting.figure(...)`` makes from the same options
(as the dashboard made them before), model by model with every property value: built directly,
it must be the same plot in the browser.
"""

from __future__ import annotations

import math

import pytest
from bokeh.document import Document
from bokeh.models import (CustomAction, DataRange1d, FactorRange, HoverTool, Line, Model, Range1d, ResetTool, WheelZoomTool)
from bokeh.plotting import figure

from dashboard.app import App
from dashboard.views.style import PNG_SCALE, TOOLTIPS, FigureParts, add_glyph, add_png_export, empty_trace, make_figure


def _expanded(obj, stack=()):
    """A model as nested plain values: its type and every property's value, models expanded in place (no ids)."""
    if isinstance(obj, Model):
        if any(obj is seen for seen in stack):
            return f"<cycle to {type(obj).__name__}>"
        values = obj.properties_with_values(include_defaults=True)
        values.pop("id", None)
        return {"type": obj.__qualified_model__,
                **{key: _expanded(value, (*stack, obj)) for key, value in sorted(values.items())}}
    if isinstance(obj, dict):
        return {key: _expanded(value, stack) for key, value in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_expanded(value, stack) for value in obj]
    if isinstance(obj, float) and math.isnan(obj):
        return "nan"
    return obj


def _bokehs_figure(title, y_label, x_label, x_range=None, y_range=None, x_axis_type="auto", height=230):
    """The figure as bokeh.plotting makes it from the options make_figure stands for."""
    ranges = {key: value for key, value in (("x_range", x_range), ("y_range", y_range)) if value is not None}
    fig = figure(title=title, height=height, sizing_mode="stretch_width", x_axis_label=x_label, y_axis_label=y_label,
                 tools="pan,xwheel_zoom,box_zoom", active_scroll="xwheel_zoom", toolbar_location="right",
                 x_axis_type=x_axis_type, **ranges)
    add_png_export(fig)
    for rng in (fig.x_range, fig.y_range):
        if isinstance(rng, DataRange1d):
            rng.syncable = False
    fig.add_tools(ResetTool(), HoverTool(tooltips=TOOLTIPS, mode="mouse"))
    fig.toolbar.logo = None
    fig.title.text_font_size = "11pt"
    return fig


@pytest.mark.parametrize("options", [
    {},
    {"x_range": Range1d(0, 5), "y_range": Range1d(-1, 1)},
    {"x_axis_type": "log", "x_range": Range1d(0.1, 100)},
    {"x_range": FactorRange(factors=["a", "b"]), "y_range": FactorRange(factors=["c"])},
], ids=["auto ranges", "given ranges", "log x", "factors"])
def test_the_figure_is_the_one_bokeh_makes_from_the_same_options(options):
    ours = make_figure("T", "y [m]", x_label="t [s]", height=250, **options)
    theirs = _bokehs_figure("T", "y [m]", "t [s]", height=250, **options)
    assert type(ours) is figure
    assert _expanded(ours) == _expanded(theirs)
    # and it still has bokeh.plotting's glyph methods
    ours.line([0, 1], [0, 1], name="line")
    assert ours.select_one({"name": "line"}).glyph.x == "x"


def test_the_png_action_points_at_its_own_figure():
    first, second = make_figure("a", "y"), make_figure("b", "y")
    for fig in (first, second):
        (action,) = [t for t in fig.tools if isinstance(t, CustomAction)]
        assert action.callback.args == {"figure": fig, "scale": PNG_SCALE}
    assert add_png_export(first) is [t for t in first.tools if isinstance(t, CustomAction)][0]  # not a second one


def test_a_views_figures_share_the_stateless_parts_and_nothing_else():
    parts = FigureParts()
    figures = [make_figure(str(i), "y", parts=parts) for i in range(3)]
    lines = []
    for fig in figures:
        source = empty_trace(parts)
        lines.append(add_glyph(fig, Line, source, x="x", y="y", name="line"))
    shared = {id(parts.scale("linear")), id(parts.rows), id(parts.selection_policy), id(parts.labels)}
    for fig, renderer in zip(figures, lines):
        assert fig.x_scale is fig.y_scale is parts.scale("linear")
        assert {id(fig.xaxis[0].ticker), id(fig.yaxis[0].ticker)} == {id(parts.axis("linear", "").ticker)}
        assert renderer.view.filter is parts.rows and renderer.data_source.selection_policy is parts.selection_policy
    # what holds state stays each figure's (or line's) own
    for attribute in ("x_range", "y_range", "toolbar", "title"):
        assert len({id(getattr(fig, attribute)) for fig in figures}) == 3, attribute
    assert len({id(r.view) for r in lines}) == len({id(r.data_source) for r in lines}) == 3
    assert len({id(r.data_source.selected) for r in lines}) == 3
    overlays = [next(t for t in fig.tools if t.__class__.__name__ == "BoxZoomTool").overlay for fig in figures]
    assert len({id(o) for o in overlays}) == 3 and all(o.handles is parts.box_handles for o in overlays)
    assert all(id(obj) not in shared for fig in figures for obj in (fig.x_range, fig.y_range, fig.toolbar))
    wheel = [next(t for t in fig.tools if isinstance(t, WheelZoomTool)) for fig in figures]
    assert all(fig.toolbar.active_scroll is w and w.dimensions == "width" for fig, w in zip(figures, wheel))


def test_the_time_tab_shares_its_parts_and_is_one_document():
    app = App()
    doc = Document()
    app.template().server_doc(doc)
    view = app.time_response
    scales = {id(fig.x_scale) for fig in view.figures} | {id(fig.y_scale) for fig in view.figures}
    assert len(scales) == 1
    assert all(model.document is doc for fig in view.figures for model in fig.references())
