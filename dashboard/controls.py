"""Sidebar controls generated from the model's parameter table.

Each truck parameter gets a slider with its unit, the paper's symbol and a
tooltip; its soft range is the slider's, its hard range the typed-in limit.
The sidebar is made of bare Bokeh models in Panel's look (:mod:`dashboard.kit`):
Panel's objects for them would cost a third of a new session's server CPU.

Its models are the same in every new session, so they are built once per process
(:func:`sidebar_models`, a prototype) and copied for each; what each model is bound
to travels with them as data (``bindings``), and a session's :class:`Controls`
binds its copy to its own state.
"""

from __future__ import annotations

import html
import math
from typing import Callable, NamedTuple

import panel as pn
import param
from bokeh.events import ButtonClick
from bokeh.models import Column

from model import GROUPS, PARAMETER_SPECS, PRESETS

from .kit import Kit, markdown_html
from .reuse import prototype
from .shared_solves import shared_parameters
from .lifecycle import when_closed
from .state import COMPARISONS, SessionState, create_state

#: A slider's change after a quiet spell is applied at once; the next ones within this many ms of the last applied
#: one (a drag, and what queued while it solved) are merged into one (kit.Merge). Panel's own sliders wait 50 ms
#: before every change; a wait of 10 ms here cost every key press those 10 ms.
SLIDER_MERGE_MS = 10
_SPECS = {spec.name: spec for spec in PARAMETER_SPECS}
#: The card open on a new page; the others get their rows when first opened (~250 fewer models to build and send).
OPEN_GROUP = "Tandem / walking beam"
BEAM_HELP = "Walking-beam length; moves s_2 and s_3 symmetrically about the bogie centre s_p."
NONLINEAR_NOTE = ("Used only by a side whose model is **nonlinear** (leaf and pivot friction, bump stops, tire lift-off); "
                  "the linear matrices never read these.")


def _nice_step(lo: float, hi: float) -> float:
    raw = (hi - lo) / 200
    return 10 ** math.floor(math.log10(raw)) if raw > 0 else 0.01


def set_slider(widget, value: float) -> None:
    """Show ``value`` on a slider, widening its range when a preset or file goes beyond it."""
    if math.isfinite(value):
        widget.update(start=min(widget.start, value), end=max(widget.end, value), value=value)


def _checked(state: SessionState, name: str, write):
    """The handler of a typed-in box for the setting ``name``: the state checks the value and says in ``error``
    what is allowed when it refuses one; the box then returns to the value in use."""
    def typed(new):
        if new == getattr(state, name):
            return  # the box returning to (or showing) the value in use
        if new is None or not state.set_checked(name, new):
            write(getattr(state, name))
    return typed


def checked_input(state: SessionState, name: str, label: str, **kwargs) -> pn.widgets.Widget:
    """A typed-in Panel box for the setting ``name`` whose refusals are said, not swallowed.

    The box has no bounds of its own (a bounded Bokeh input silently ignores a
    value beyond them): the state checks every value (see :func:`_checked`).
    """
    cls = pn.widgets.IntInput if isinstance(state.param[name], param.Integer) else pn.widgets.FloatInput
    box = cls(label=label, value=getattr(state, name), description=state.param[name].doc, **kwargs)
    typed = _checked(state, name, lambda v: setattr(box, "value", v))
    box.param.watch(lambda e: typed(e.new), "value")
    state.param.watch(lambda e: setattr(box, "value", e.new), name)
    return box


def tooltip(spec) -> str:
    return f"{spec.doc}. Paper symbol: {spec.symbol}. Allowed {spec.range_text()}."


def _label(spec) -> str:
    symbol = f" ({spec.symbol})" if spec.symbol not in ("-", spec.name) else ""
    return f"{spec.name}{symbol} [{spec.unit}]"


class _Builder:
    """Makes sidebar models for a state's values; ``bind(method, model, *args)`` is told what each is bound to.

    A binding is data (a :class:`Controls` method's name, the model, plain arguments),
    so it can be recorded with a prototype and copied with its models.
    """

    def __init__(self, kit: Kit, state: SessionState, bind: Callable[..., None]):
        self.kit, self.state, self.bind = kit, state, bind

    def slider(self, title: str, start: float, end: float, value: float, step: float, **props):
        return self.kit.slider(title, start, end, value, step, sizing_mode="stretch_width", **props)

    def parameter_slider(self, spec):
        lo, hi = spec.softbounds or spec.bounds
        value = self.state.values[spec.name]
        widget = self.slider(_label(spec), min(lo, value), max(hi, value), value, _nice_step(lo, hi),
                             format="0[.]000a" if hi >= 1e4 else "0[.]000")
        self.bind("_bind_parameter", widget, spec.name)
        return widget

    def beam_slider(self):
        values = self.state.values
        widget = self.slider("beam length 2·l_Ls = s_3 − s_2 [m]", 0.6, 2.5, values["s_3"] - values["s_2"], 0.01)
        self.bind("_bind_beam", widget)
        return widget

    def setting_slider(self, name: str, label: str, step: float):
        s, p = self.state, self.state.param[name]
        lo, hi = p.softbounds or p.bounds
        value = getattr(s, name)
        widget = self.slider(label, min(lo, value), max(hi, value), value, step)
        self.bind("_bind_setting", widget, name)
        return self.kit.with_help(widget, p.doc)

    def select(self, name: str, label: str, **props):
        s, p = self.state, self.state.param[name]
        widget = self.kit.select(label, [str(v) for v in p.objects], str(getattr(s, name)), description=p.doc, **props)
        self.bind("_bind_select", widget, name)
        return widget

    def toggle(self, name: str, **props):
        s, p = self.state, self.state.param[name]
        objects = list(p.objects)
        widget = self.kit.toggle([str(v) for v in objects], objects.index(getattr(s, name)), description=p.doc, **props)
        self.bind("_bind_toggle", widget, name)
        return widget

    def checked_box(self, name: str, label: str):
        s = self.state
        box = self.kit.int_input(label, getattr(s, name), description=s.param[name].doc, sizing_mode="stretch_width")
        self.bind("_bind_checked", box, name)
        return box

    def button(self, label: str, action: str, *args, **props):
        """A button that calls ``state.<action>(*args)``."""
        button = self.kit.button(label, **props)
        self.bind("_bind_click", button, action, *args)
        return button

    def group_content(self, group: str, sliders: dict, beam_length, distances) -> list:
        """The rows of a truck-parameter card; its sliders go into ``sliders`` by parameter name."""
        rows = []
        for spec in PARAMETER_SPECS:
            if spec.group == group:
                widget = sliders[spec.name] = sliders.get(spec.name) or self.parameter_slider(spec)
                rows.append(self.kit.with_help(widget, tooltip(spec)))
        if group == "Tandem / walking beam":
            return [self.kit.with_help(beam_length, BEAM_HELP), *rows]
        if group == "Geometry":
            return [distances, *rows]
        if group == "Nonlinear":
            note = self.kit.markdown(NONLINEAR_NOTE, styles={"font-size": "8.5pt"}, margin=(0, 5))
            return [note, *rows]
        return rows


class SidebarModels(NamedTuple):
    """The sidebar's Bokeh models, the same in every new session: see :func:`sidebar_models`."""

    kit: Kit  #: makes the rows of a card opened later, in the same style-sheet models
    root: Column
    cards: dict  #: title -> Card
    sliders: dict  #: truck parameter -> its slider (those of the open card)
    beam_length: object
    distances: object  #: the paper's derived distances (the Geometry card's first row)
    reset: object
    preset_note: object
    road_seed_box: object
    comparison_buttons: dict
    bindings: list  #: (Controls method, model, arguments): what each model is bound to


@prototype
def sidebar_models() -> SidebarModels:
    """The sidebar for the default state, with its bindings recorded (a copy per call)."""
    state, kit, bindings = create_state(), Kit(), []
    build = _Builder(kit, state, lambda method, model, *args: bindings.append((method, model, args)))
    beam_length = build.beam_slider()
    distances = kit.markdown("", styles={"font-size": "9pt"}, margin=(0, 5))
    reset = build.button("Reset to defaults", "reset", button_type="warning", sizing_mode="stretch_width")
    preset_note = kit.markdown(PRESETS[state.preset]["source"], styles={"font-size": "8.5pt"})
    road_seed_box = build.checked_box("road_seed", "random seed (0-10000)")
    comparison_buttons = {name: build.button(name, "apply_comparison", name, button_type="light", sizing_mode="stretch_width",
                                             margin=(2, 5), css_classes=["comparison"])
                          for name in COMPARISONS}

    def side(slot: str, style: str):
        # each side is a variant and a model: the linear state space or it with friction, stops and lift-off
        variant = build.select(f"variant_{slot}", f"variant {slot.upper()} ({style})", width=140, min_width=140)
        model = build.toggle(f"model_{slot}", width=150, margin=(27, 5, 5, 5))
        return kit.row([variant, kit.with_help(model, state.param[f"model_{slot}"].doc)])

    sliders: dict = {}

    def group(title: str):
        if title != OPEN_GROUP:
            card = kit.card(title, [], collapsed=True)
            build.bind("_bind_card", card, title)  # filled when first opened
            return card
        return kit.card(title, build.group_content(title, sliders, beam_length, distances))

    cards = [
        kit.card("Compare", [
            side("a", "solid"), side("b", "dashed"),
            kit.markdown("One-click comparisons (variant and model of both sides):", styles={"font-size": "9pt"}, margin=(0, 5)),
            *comparison_buttons.values(),
            build.select("preset", "preset", sizing_mode="stretch_width"), preset_note, reset]),
        kit.card("Road and bump", [
            build.toggle("road", sizing_mode="stretch_width"),
            build.setting_slider("speed", "speed v [m/s]", 0.1),
            build.setting_slider("bump_height", "bump height [m]", 0.005),
            build.setting_slider("ramp_length", "ramp length [m]", 0.05),
            build.setting_slider("plateau_length", "plateau length [m]", 0.05),
            build.setting_slider("start_time", "axle 1 meets the bump at [s]", 0.1),
            build.select("road_class", "ISO 8608 class", sizing_mode="stretch_width"),
            road_seed_box]),
        kit.card("Simulation", [
            build.setting_slider("duration", "duration [s]", 0.5),
            build.select("dt", "time step dt [s]", sizing_mode="stretch_width"),
            build.toggle("quantity", sizing_mode="stretch_width")]),
        *[group(title) for title in GROUPS],
    ]
    root = Column(children=cards, sizing_mode="stretch_width")
    return SidebarModels(kit, root, {card.name: card for card in cards}, sliders, beam_length, distances, reset, preset_note,
                         road_seed_box, comparison_buttons, bindings)


class _Sliders(dict):
    """The truck parameters' sliders by name, each made when first asked for (most sit in closed cards)."""

    def __init__(self, make):
        super().__init__()
        self._make = make

    def __missing__(self, name: str):
        if name not in _SPECS:
            raise KeyError(name)
        widget = self[name] = self._make(_SPECS[name])
        return widget


class Controls(pn.viewable.Viewer):
    """All sidebar widgets of one session, kept in sync with its state."""

    state = param.ClassSelector(class_=SessionState)
    header = param.List(default=[], doc="Bokeh models shown above the cards (the page's own lines)")

    def __init__(self, **params):
        super().__init__(**params)
        s = self.state
        models = sidebar_models()  # a copy of the process's prototype, bound below to this session's state
        self.kit = models.kit
        when_closed(self.kit, "unbind")
        self._build = _Builder(self.kit, s, self._bind)  # for the rows of a card opened later
        self.widgets = _Sliders(self._build.parameter_slider)
        self.widgets.update(models.sliders)
        self.beam_length, self.distances, self.reset = models.beam_length, models.distances, models.reset
        self.preset_note, self.road_seed_box = models.preset_note, models.road_seed_box
        self.comparison_buttons, self.cards = models.comparison_buttons, models.cards
        self.root = models.root
        if self.header:
            self.root.children = [*self.header, *self.root.children]
        for method, model, args in models.bindings:
            self._bind(method, model, *args)
        self._show_preset()
        s.param.watch(self._show_preset, "preset")
        s.param.watch(self._sync, "values")
        self._sync()
        self._pane = None

    # -- bindings (see _Builder) ----------------------------------------------------
    def _bind(self, method: str, model, *args) -> None:
        getattr(self, method)(model, *args)

    def _on_slider(self, widget, apply) -> None:
        self.kit.on_value(widget, "value", apply, merge_ms=SLIDER_MERGE_MS)

    def _bind_parameter(self, widget, name: str) -> None:
        self._on_slider(widget, lambda new: self.state.set_value(name, new))  # shown by _sync

    def _bind_beam(self, widget) -> None:
        self._on_slider(widget, self._beam)

    def _bind_setting(self, widget, name: str) -> None:
        s = self.state
        if widget.value != getattr(s, name):
            set_slider(widget, getattr(s, name))
        self._on_slider(widget, lambda new: setattr(s, name, new))
        s.param.watch(lambda e: set_slider(widget, e.new), name)

    def _bind_select(self, widget, name: str) -> None:
        s = self.state
        by_label = {str(v): v for v in s.param[name].objects}
        widget.value = str(getattr(s, name))
        self.kit.on_value(widget, "value", lambda new: setattr(s, name, by_label[new]))
        s.param.watch(lambda e: setattr(widget, "value", str(e.new)), name)

    def _bind_toggle(self, widget, name: str) -> None:
        s = self.state
        objects = list(s.param[name].objects)
        widget.active = objects.index(getattr(s, name))
        self.kit.on_value(widget, "active", lambda new: setattr(s, name, objects[new]) if new is not None else None)
        s.param.watch(lambda e: setattr(widget, "active", objects.index(e.new)), name)

    def _bind_checked(self, box, name: str) -> None:
        s = self.state
        box.value = getattr(s, name)
        self.kit.on_value(box, "value", _checked(s, name, lambda v: setattr(box, "value", v)))
        s.param.watch(lambda e: setattr(box, "value", e.new), name)

    def _bind_click(self, button, action: str, *args) -> None:
        self.kit.on_click(button, lambda: getattr(self.state, action)(*args))

    def _bind_card(self, card, group: str) -> None:
        def fill(new):
            if not new and len(card.children) == 1:  # the header only
                card.children = [*card.children, *self._build.group_content(group, self.widgets, self.beam_length,
                                                                            self.distances)]
                if card.document is not None:
                    self.kit.patch_sheets(card.document)
        self.kit.on_value(card, "collapsed", fill)

    # -- the state shown ------------------------------------------------------------
    def _beam(self, new):
        if abs(new - (self.state.values["s_3"] - self.state.values["s_2"])) > 1e-12:
            self.state.set_beam_length(new)

    def _show_preset(self, *_):
        self.preset_note.text = markdown_html(PRESETS[self.state.preset]["source"])

    def _sync(self, *_):
        values = self.state.values
        for name, w in list(self.widgets.items()):
            if w.value != values[name]:
                set_slider(w, values[name])
        length = round(values["s_3"] - values["s_2"], 6)
        if length > 0 and self.beam_length.value != length:  # an invalid s_2/s_3 pair is the model's to reject
            set_slider(self.beam_length, length)
        try:
            d = shared_parameters(values).derived_distances()  # built once per set of values, as the solve's
            text = "Paper's distances [m]: " + ", ".join(f"{k} = {v:.3g}" for k, v in d.items())
            self.distances.text = html.escape(f"<p>{html.escape(text)}</p>")
        except ValueError:
            pass

    # -- cards ----------------------------------------------------------------------
    def open(self, title: str):
        """Open a sidebar card by its title (as a click on its header does); returns the card's Bokeh model."""
        card = self.cards[title]
        card.collapsed = False
        return card

    def click(self, button) -> None:
        """Press one of the sidebar's buttons from Python, as a click in the page does."""
        button._trigger_event(ButtonClick(button))

    def __panel__(self):
        if self._pane is None:  # one pane of the one sidebar: its models are shown once
            self._pane = pn.pane.Bokeh(self.root, sizing_mode="stretch_width")
        return self._pane
