"""Sidebar controls generated from the model's parameter table.

Each truck parameter gets a slider with its unit, the paper's symbol and a
tooltip; its soft range is the slider's, its hard range the typed-in limit.
The sidebar is made of bare Bokeh models in Panel's look (:mod:`dashboard.kit`):
a third of a new session's server CPU went into Panel's objects for them.
"""

from __future__ import annotations

import html
import math

import panel as pn
import param
from bokeh.models import Column

from model import GROUPS, PARAMETER_SPECS, PRESETS, TruckParameters

from .kit import Kit, markdown_html
from .sessions import when_closed
from .state import COMPARISONS, SessionState

#: ms a slider waits for more of a drag before the state takes its value (Panel's own sliders wait 50 ms). Messages
#: that arrive while a solve runs are merged anyway (they wait in the socket), so 10 ms still merges a drag.
SLIDER_DEBOUNCE_MS = 10
_SPECS = {spec.name: spec for spec in PARAMETER_SPECS}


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

    def __init__(self, **params):
        super().__init__(**params)
        s = self.state
        self.kit = Kit()
        when_closed(self.kit, "unbind")
        self.widgets = _Sliders(self._parameter_slider)
        self.beam_length = self._slider("beam length 2·l_Ls = s_3 − s_2 [m]", 0.6, 2.5, s.values["s_3"] - s.values["s_2"], 0.01,
                                        self._beam)
        self.distances = self.kit.markdown("", styles={"font-size": "9pt"}, margin=(0, 5))
        self.reset = self.kit.button("Reset to defaults", s.reset, button_type="warning", sizing_mode="stretch_width")
        self.preset_note = self.kit.markdown(PRESETS[s.preset]["source"], styles={"font-size": "8.5pt"})
        s.param.watch(lambda e: setattr(self.preset_note, "text", markdown_html(PRESETS[e.new]["source"])), "preset")
        s.param.watch(self._sync, "values")
        self._sync()
        self.road_seed_box = self._checked_box("road_seed", "random seed (0-10000)")
        self.comparison_buttons = {
            name: self.kit.button(name, lambda name=name: s.apply_comparison(name), button_type="light", sizing_mode="stretch_width",
                                  margin=(2, 5), css_classes=["comparison"])
            for name in COMPARISONS}
        self.cards: dict[str, object] = {}

    # -- widgets bound to the state ---------------------------------------------------
    def _slider(self, title: str, start: float, end: float, value: float, step: float, apply, **props):
        widget = self.kit.slider(title, start, end, value, step, sizing_mode="stretch_width", **props)
        self.kit.on_value(widget, "value", apply, debounce_ms=SLIDER_DEBOUNCE_MS)
        return widget

    def _parameter_slider(self, spec):
        lo, hi = spec.softbounds or spec.bounds
        value = self.state.values[spec.name]
        widget = self._slider(_label(spec), min(lo, value), max(hi, value), value, _nice_step(lo, hi),
                              lambda new, name=spec.name: self.state.set_value(name, new),
                              format="0[.]000a" if hi >= 1e4 else "0[.]000")
        return widget

    def _setting_slider(self, name: str, label: str, step: float):
        s, p = self.state, self.state.param[name]
        lo, hi = p.softbounds or p.bounds
        value = getattr(s, name)
        widget = self._slider(label, min(lo, value), max(hi, value), value, step, lambda new: setattr(s, name, new))
        s.param.watch(lambda e: set_slider(widget, e.new), name)
        return self.kit.with_help(widget, p.doc)

    def _select(self, name: str, label: str, **props):
        s, p = self.state, self.state.param[name]
        by_label = {str(v): v for v in p.objects}
        widget = self.kit.select(label, list(by_label), str(getattr(s, name)), description=p.doc, **props)
        self.kit.on_value(widget, "value", lambda new: setattr(s, name, by_label[new]))
        s.param.watch(lambda e: setattr(widget, "value", str(e.new)), name)
        return widget

    def _toggle(self, name: str, **props):
        s, p = self.state, self.state.param[name]
        objects = list(p.objects)
        widget = self.kit.toggle([str(v) for v in objects], objects.index(getattr(s, name)), description=p.doc, **props)
        self.kit.on_value(widget, "active", lambda new: setattr(s, name, objects[new]) if new is not None else None)
        s.param.watch(lambda e: setattr(widget, "active", objects.index(e.new)), name)
        return widget

    def _checked_box(self, name: str, label: str):
        s = self.state
        box = self.kit.int_input(label, getattr(s, name), description=s.param[name].doc, sizing_mode="stretch_width")
        typed = _checked(s, name, lambda v: setattr(box, "value", v))
        self.kit.on_value(box, "value", typed)
        s.param.watch(lambda e: setattr(box, "value", e.new), name)
        return box

    def _beam(self, new):
        if abs(new - (self.state.values["s_3"] - self.state.values["s_2"])) > 1e-12:
            self.state.set_beam_length(new)

    def _sync(self, *_):
        values = self.state.values
        for name, w in list(self.widgets.items()):
            if w.value != values[name]:
                set_slider(w, values[name])
        length = round(values["s_3"] - values["s_2"], 6)
        if length > 0:  # an invalid s_2/s_3 pair is the model's to reject, not the slider's
            set_slider(self.beam_length, length)
        try:
            d = TruckParameters(**values).derived_distances()
            text = "Paper's distances [m]: " + ", ".join(f"{k} = {v:.3g}" for k, v in d.items())
            self.distances.text = html.escape(f"<p>{html.escape(text)}</p>")
        except ValueError:
            pass

    # -- cards ----------------------------------------------------------------------
    def _group_content(self, group: str) -> list:
        rows = [self.kit.with_help(self.widgets[spec.name], tooltip(spec)) for spec in PARAMETER_SPECS if spec.group == group]
        if group == "Tandem / walking beam":
            return [self.kit.with_help(self.beam_length, "Walking-beam length; moves s_2 and s_3 symmetrically about the bogie "
                                                         "centre s_p."), *rows]
        if group == "Geometry":
            return [self.distances, *rows]
        if group == "Nonlinear":
            note = self.kit.markdown("Used only by a side whose model is **nonlinear** (leaf and pivot friction, bump stops, "
                                     "tire lift-off); the linear matrices never read these.", styles={"font-size": "8.5pt"},
                                     margin=(0, 5))
            return [note, *rows]
        return rows

    def _group(self, group: str):
        collapsed = group not in ("Tandem / walking beam",)
        # a closed card gets its rows when first opened: a new session builds and renders ~250 fewer models
        card = self.kit.card(group, [] if collapsed else self._group_content(group), collapsed=collapsed)
        if collapsed:
            def fill(new, card=card, group=group):
                if not new and len(card.children) == 1:  # the header only
                    card.children = [*card.children, *self._group_content(group)]
                    if card.document is not None:
                        self.kit.patch_sheets(card.document)
            self.kit.on_value(card, "collapsed", fill)
        return card

    def open(self, title: str):
        """Open a sidebar card by its title (as a click on its header does); returns the card's Bokeh model."""
        card = self.cards[title]
        card.collapsed = False
        return card

    def click(self, button) -> None:
        """Press one of the sidebar's buttons from Python, as a click in the page does."""
        from bokeh.events import ButtonClick

        button._trigger_event(ButtonClick(button))

    def __panel__(self):
        s, kit = self.state, self.kit

        def side(slot: str, style: str):
            # each side is a variant and a model: the linear state space or it with friction, stops and lift-off
            variant = self._select(f"variant_{slot}", f"variant {slot.upper()} ({style})", width=140, min_width=140)
            model = self._toggle(f"model_{slot}", width=150, margin=(27, 5, 5, 5))
            return kit.row([variant, kit.with_help(model, s.param[f"model_{slot}"].doc)])

        cards = [
            kit.card("Compare", [
                side("a", "solid"), side("b", "dashed"),
                kit.markdown("One-click comparisons (variant and model of both sides):", styles={"font-size": "9pt"}, margin=(0, 5)),
                *self.comparison_buttons.values(),
                self._select("preset", "preset", sizing_mode="stretch_width"), self.preset_note, self.reset]),
            kit.card("Road and bump", [
                self._toggle("road", sizing_mode="stretch_width"),
                self._setting_slider("speed", "speed v [m/s]", 0.1),
                self._setting_slider("bump_height", "bump height [m]", 0.005),
                self._setting_slider("ramp_length", "ramp length [m]", 0.05),
                self._setting_slider("plateau_length", "plateau length [m]", 0.05),
                self._setting_slider("start_time", "axle 1 meets the bump at [s]", 0.1),
                self._select("road_class", "ISO 8608 class", sizing_mode="stretch_width"),
                self.road_seed_box]),
            kit.card("Simulation", [
                self._setting_slider("duration", "duration [s]", 0.5),
                self._select("dt", "time step dt [s]", sizing_mode="stretch_width"),
                self._toggle("quantity", sizing_mode="stretch_width")]),
            *[self._group(g) for g in GROUPS],
        ]
        self.cards = {card.name: card for card in cards}
        return pn.pane.Bokeh(Column(children=cards, sizing_mode="stretch_width"), sizing_mode="stretch_width")
