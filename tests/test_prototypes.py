"""The speed-up prototypes (dashboard.speedups.prototypes): a copy of built Bokeh models is what a second build makes, and shares nothing with it."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from bokeh.document import Document
from bokeh.models import ColumnDataSource, Div, Line, Range1d

from dashboard import speedups
from dashboard.reuse import prototype
from dashboard.speedups.prototypes import copy_models
from dashboard.views.style import FigureParts, add_glyph, empty_trace, make_figure

pytestmark = pytest.mark.xdist_group("bokeh_patches")  # the speed-ups are process-wide


def _sent(roots) -> str:
    """The roots as a browser receives them, ids made positional."""
    doc = Document()
    for root in roots:
        doc.add_root(root)
    text = json.dumps(doc.to_json(deferred=False), sort_keys=True)
    ids: dict[str, str] = {}
    return re.sub(r"\bp\d{2,}\b", lambda m: ids.setdefault(m.group(0), f"#{len(ids)}"), text)


def _build():
    parts = FigureParts()
    x_range = Range1d(0, 10)
    figures = []
    for title in ("one", "two"):
        fig = make_figure(title, "y [m]", x_range=x_range, parts=parts)
        source = empty_trace(parts)
        source.data = {"x": np.arange(3.0), "y": np.array([0.0, 1.0, 0.5])}
        add_glyph(fig, Line, source, x="x", y="y", line_color="#1f5fbf", name=f"line {title}")
        figures.append(fig)
    return {"parts": parts, "x_range": x_range, "figures": figures}


def test_a_copy_is_sent_as_a_new_build_is_and_shares_no_model_with_the_prototype():
    original = _build()
    copied = copy_models(original)
    originals = {m.id for fig in original["figures"] for m in fig.references()}
    copies = {m.id for fig in copied["figures"] for m in fig.references()}
    assert len(copies) == len(originals) > 40 and not copies & originals
    # the references among the models are kept: both figures share the copy's x range and parts, not the prototype's
    first, second = copied["figures"]
    assert first.x_range is second.x_range is copied["x_range"] is not original["x_range"]
    assert first.x_scale is second.x_scale is copied["parts"].scale("linear")
    assert first.renderers[0].view.filter is copied["parts"].rows is not original["parts"].rows
    assert first._figure_parts is copied["parts"]  # a glyph added to a copy uses the copy's parts
    assert _sent(copied["figures"]) == _sent(_build()["figures"])


def test_a_copy_changes_and_notifies_on_its_own():
    original = _build()
    copied = copy_models(original)
    source = copied["figures"][0].renderers[0].data_source
    before = original["figures"][0].renderers[0].data_source.data["y"].copy()
    source.data["y"][0] = 7.0  # the arrays are the copy's own
    assert np.array_equal(original["figures"][0].renderers[0].data_source.data["y"], before)
    seen = []
    copied["figures"][0].on_change("renderers", lambda attr, old, new: seen.append(len(new)))
    copied["figures"][0].renderers.append(copied["figures"][1].renderers[0])  # Bokeh's list of the copy knows its owner
    assert seen == [2] and len(original["figures"][0].renderers) == 1


def test_only_a_model_that_nothing_shows_or_observes_is_copied():
    shown = Div(text="x")
    Document().add_root(shown)
    with pytest.raises(ValueError, match="not a prototype"):
        copy_models([shown])
    observed = Div(text="x")
    observed.on_change("text", lambda attr, old, new: None)
    with pytest.raises(ValueError, match="not a prototype"):
        copy_models({"div": observed})
    with pytest.raises(TypeError, match="cannot copy"):
        copy_models([object()])


def test_a_prototype_is_built_once_and_copied_or_with_bokehs_own_functions_built_each_time():
    builds = []

    @prototype
    def made():
        builds.append(1)
        return [ColumnDataSource(data={"x": [1, 2]})]

    with speedups.only(["prototypes"]):
        first, second = made(), made()
        assert len(builds) == 1 and first[0] is not second[0] and first[0].data == second[0].data
    with speedups.only([]):
        made()
        made()
        assert len(builds) == 3


def test_each_sessions_sidebar_is_a_copy_bound_to_its_own_state():
    """The sidebar is copied from one prototype; each copy's widgets drive, and show, their own session's state only."""
    from dashboard.controls import Controls
    from dashboard.state import COMPARISONS, create_state

    with speedups.only(["bokeh_models", "bokeh_wire", "prototypes"]):
        first, second = Controls(state=create_state()), Controls(state=create_state(speed=12.0, road_seed=7, model_b="nonlinear"))
    ids = [{m.id for m in c.root.references()} for c in (first, second)]
    assert len(ids[0]) > 100 and not ids[0] & ids[1]
    # a session's state that is not the defaults is what its copy shows
    speed = second.cards["Road and bump"].children[2].children[0]
    assert speed.title.startswith("speed") and speed.value == 12.0 and second.road_seed_box.value == 7
    model_b = second.cards["Compare"].children[2].children[1].children[0]
    assert model_b.labels[model_b.active] == "nonlinear"
    # a widget of one copy drives its own state, not the other's (nor the prototype's)
    first.widgets["k_Ls"].value = 7.5e5
    assert first.state.values["k_Ls"] == 7.5e5 and second.state.values["k_Ls"] != 7.5e5
    second.click(second.reset)
    assert second.state.speed == second.state.param.speed.default and first.state.values["k_Ls"] == 7.5e5
    defaults = tuple(first.state.param[p].default for p in ("variant_a", "model_a", "variant_b", "model_b"))
    name = next(name for name, sides in COMPARISONS.items() if sides != defaults)
    first.click(first.comparison_buttons[name])
    assert (first.state.variant_a, first.state.model_a, first.state.variant_b, first.state.model_b) == COMPARISONS[name]
    assert (second.state.variant_a, second.state.model_a, second.state.variant_b, second.state.model_b) == defaults
    # a closed card is filled when first opened, with sliders bound to its session's state
    card = first.open("Masses and inertias")
    slider = next(m for m in card.references() if getattr(m, "title", "").startswith("m_ch"))
    assert slider is first.widgets["m_ch"]
    slider.value = 6000.0
    assert first.state.values["m_ch"] == 6000.0 and second.state.values["m_ch"] != 6000.0
    # and the state's changes are shown by its own copy only
    second.state.speed = 3.0
    assert speed.value == 3.0 and first.cards["Road and bump"].children[2].children[0].value != 3.0
