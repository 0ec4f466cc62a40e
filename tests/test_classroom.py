"""Classroom use of the dashboard, headless: typed-in values, links, whole-state files, damping warnings, lazy tabs.

Every expectation comes from the model or from the rules stated to the user
(the allowed ranges), never from the dashboard's own output.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from dashboard.app import App
from dashboard.link import LinkSync, query_from_state, settings_from_query
from dashboard.state import SETTINGS, create_state
from model import PRESETS, TruckParameters, build_model, modes
from model.modal import LIGHT_DAMPING

UNDAMPED = {"c_Ls": 0.0, "c_piv": 0.0, "c_t1": 0.0, "c_t2": 0.0, "c_t3": 0.0}
PAPER = "Paper: undamped tires and pivot (linear, estimate)"


@pytest.fixture
def app():
    return App()


# -- typed-in values -------------------------------------------------------------------------------------
@pytest.mark.parametrize("name, bad, allowed", [
    ("road_seed", 99999, "[0, 10000]"), ("road_seed", -5, "[0, 10000]"),
    ("exposure_hours", 0, "[0.1, 24]"), ("exposure_hours", -3, "[0.1, 24]"), ("exposure_hours", 1e9, "[0.1, 24]"),
    ("route_length_km", 0, "[0.1, 1000]"), ("route_length_km", 5000, "[0.1, 1000]"),
])
def test_typed_value_out_of_range_is_refused_aloud(app, name, bad, allowed):
    """The box says what is allowed, returns to the value in use, and the results do not change."""
    app.show("comfort")
    boxes = {"road_seed": app.controls.road_seed_box} if name == "road_seed" else app.comfort.typed
    box = boxes[name]
    before, result = getattr(app.state, name), app.state.result
    box.value = bad
    assert allowed in app.state.error and str(bad) in app.state.error
    assert getattr(app.state, name) == before and box.value == before and app.state.result is result
    good = {"road_seed": 7, "exposure_hours": 2.0, "route_length_km": 50.0}[name]
    box.value = good
    assert getattr(app.state, name) == good and app.state.error == ""


# -- a configuration is a link ----------------------------------------------------------------------------
def test_link_round_trip_restores_settings_parameters_and_tab():
    s = create_state()
    s.param.update(variant_a="9dof-paper", model_b="nonlinear", road="ISO 8608 random", road_class="D", speed=12.5,
                   road_seed=42, duration=30.0, exposure_hours=2.5)
    s.set_value("k_Ls", 5.5e5)
    query = query_from_state(s, "comfort")
    assert query["variant_a"] == "9dof-paper" and query["k_Ls"] == "550000" and query["tab"] == "comfort"
    assert "variant_b" not in query and "m_ch" not in query  # defaults stay out of the link
    settings, tab = settings_from_query({k: [v.encode()] for k, v in query.items()})  # as pn.state.session_args has it
    other = create_state()
    other.apply_settings(settings)
    assert tab == "comfort" and other.settings() == s.settings()


def test_opening_a_link_restores_the_state_and_writing_follows_changes():
    class Location:  # pn.state.location's one attribute the sync uses
        search = ""

    location = Location()
    app = App(location=location, query={"variant_b": [b"10dof"], "m_Ls": [b"120"], "tab": [b"modes"], "speed": [b"8"]})
    assert app.state.error == "" and app.state.variant_b == "10dof" and app.state.values["m_Ls"] == 120.0
    assert app.state.result.order[1] == "10dof" and app.state.result.speed == 8.0
    assert app.tabs.active == 4 and app.modes.active  # the modes tab is open and drawn
    app.state.speed = 9.0
    assert "speed=9" in location.search and "variant_b=10dof" in location.search and "tab=modes" in location.search
    app.show("time_response")
    assert "tab=" not in location.search


@pytest.mark.parametrize("query, word", [({"speed": [b"400"]}, "speed"), ({"k_Ls": [b"abc"]}, "k_Ls"),
                                         ({"bogus": [b"1"]}, "bogus"), ({"tab": [b"nope"]}, "tab")])
def test_a_bad_link_is_refused_with_a_message(query, word):
    app = App(location=type("L", (), {"search": ""})(), query=query)
    assert "Link rejected" in app.state.error and word in app.state.error
    assert app.state.result is not None and app.state.settings() == create_state().settings()


# -- JSON: the whole state ---------------------------------------------------------------------------------
def test_json_file_restores_the_whole_state():
    s = create_state()
    s.param.update(variant_a="10dof", variant_b="9dof-paper", model_a="nonlinear", road="ISO 8608 random", speed=14.0,
                   duration=12.0, dt=0.001, road_seed=9, comfort_threshold=1.0, route_length_km=20.0)
    s.set_value("m_Ls", 80.0)
    text = s.parameters_json()
    other = create_state()
    other.load_parameters_json(text)
    assert other.error == "" and other.settings() == s.settings()
    assert other.result.order == s.result.order and other.result.t.size == s.result.t.size
    assert set(SETTINGS) <= set(json.loads(text)["settings"]) | {"variant_a", "variant_b", "model_a", "model_b"}


def test_json_file_of_parameters_only_and_a_bad_file():
    other = create_state(speed=11.0)
    other.load_parameters_json(json.dumps({"parameters": {"k_Ls": 6e5}}))  # a file from before: parameters only
    assert other.error == "" and other.values["k_Ls"] == 6e5 and other.speed == 11.0
    before = other.settings()
    other.load_parameters_json(json.dumps({"parameters": {"k_Ls": 6e5}, "simulation": {"dt_s": 0.003}}))
    assert "dt" in other.error and other.settings() == before  # nothing applied


# -- undamped and lightly damped modes --------------------------------------------------------------------
def test_undamped_mode_gives_a_message_and_no_number(app):
    app.state.param.update(road="ISO 8608 random", values={**app.state.values, **UNDAMPED})
    assert app.state.error == ""  # the run itself exists
    app.show("comfort")
    view = app.comfort
    table = view.metrics.object
    row_b = table[table.index("B: 9dof"):]
    assert "no number" in row_b and "infinite" in row_b and "c_piv" in row_b
    assert view.run_sources["B"].data["x"] == []  # nothing marked for B on the sweep
    assert "No speed sweep" in view.sweep_text.object and len(view.sweep_sources["B"].data["aw"]) == 0
    # the modes table says so too, for the mode the eigenvalues call undamped
    app.show("modes")
    frame = app.modes.table.value
    zeta = modes(build_model(TruckParameters(**{**app.state.values}), "9dof")).damping_ratio
    assert zeta.min() < 1e-6
    assert frame[(frame.slot == "B")]["damping"].str.contains("undamped").sum() == int(np.count_nonzero(zeta < 1e-6))


def test_lightly_damped_modes_are_flagged_where_they_dominate(app):
    app.state.preset = PAPER
    app.state.road = "ISO 8608 random"
    app.show("modes")
    frame = app.modes.table.value
    analysis = modes(build_model(TruckParameters(**PRESETS[PAPER]["values"]), "9dof"))
    light = int(np.count_nonzero(analysis.damping_ratio < LIGHT_DAMPING))
    assert light >= 1 and frame[frame.slot == "B"]["damping"].str.contains("lightly").sum() == light
    app.show("comfort")
    view = app.comfort
    assert "⚠" in view.metrics.object and "lightly damped mode" in view.metrics.object
    assert "lightly damped mode" in view.sweep_text.object and len(view.light_sources["B"].data["x"]) > 0
    assert len(view.light_sources["A"].data["x"]) == 0  # 8dof: no lightly damped mode


def test_defaults_flag_nothing(app):
    app.state.road = "ISO 8608 random"
    app.show("comfort")
    assert "⚠" not in app.comfort.metrics.object and "⚠" not in app.comfort.sweep_text.object


# -- a new session builds what it shows ---------------------------------------------------------------------
def test_tabs_are_built_when_first_shown(app):
    assert set(app._views) == {"time_response"}
    app.show("frequency")
    assert set(app._views) == {"time_response", "frequency"} and app.frequency.active and not app.time_response.active


def test_collapsed_parameter_cards_get_their_sliders_when_opened(app):
    from bokeh.models import Slider

    app.controls.__panel__()
    masses = app.controls.cards["Masses and inertias"]
    assert masses.collapsed and len(masses.children) == 1  # a closed card renders its header only
    assert not list(masses.select({"type": Slider}))
    masses.collapsed = False  # as a click on its header does
    sliders = list(masses.select({"type": Slider}))
    assert sliders and all(any(s is w for w in app.controls.widgets.values()) for s in sliders)
    sliders[0].value = sliders[0].value * 1.01 if sliders[0].value else 1.0  # and they drive the state
    assert app.state.result.parameters != create_state().result.parameters


def test_the_whole_page_passes_bokehs_document_validation(whole_page):
    """The server skips Bokeh's per-session validation (the speed-up document_checks, dashboard.speedups.checks): the page must pass it.

    Every tab is built, every parameter card opened and every variant pair shown, so each kind of
    model a session can hold is checked (missing renderers, bad column references, empty layouts...).
    """
    from bokeh.core.validation.check import check_integrity

    from model import VARIANT_NAMES

    with whole_page() as (doc, app):
        for variant in VARIANT_NAMES:
            app.state.param.update(variant_a=variant, variant_b=variant)
        issues = check_integrity(doc.models)
    assert len(doc.models) > 500  # the whole page, not an empty document
    assert not issues.error, issues.error
    assert not issues.warning, issues.warning

