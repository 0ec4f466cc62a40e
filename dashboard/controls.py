"""Sidebar controls generated from the model's parameter table.

Each truck parameter gets a slider with its unit, the paper's symbol and a
tooltip; its soft range is the slider's, its hard range the typed-in limit.
"""

from __future__ import annotations

import math

import panel as pn
import param

from model import GROUPS, PARAMETER_SPECS, PRESETS, TruckParameters

from .state import COMPARISONS, SessionState


def _nice_step(lo: float, hi: float) -> float:
    raw = (hi - lo) / 200
    return 10 ** math.floor(math.log10(raw)) if raw > 0 else 0.01


class QuickSlider(pn.widgets.FloatSlider):
    """A FloatSlider whose moves reach the server's callbacks after 10 ms instead of Panel's 50 ms.

    Panel waits ``_debounce`` ms after a browser change before processing it, so that
    a burst (a drag) becomes one update.  Messages that arrive while a solve runs are
    merged anyway (they wait in the socket and are read together), so 10 ms still
    merges a drag, and a key press is answered 40 ms sooner.
    """

    _debounce = 10


def parameter_widget(spec) -> pn.widgets.FloatSlider:
    """The slider of one truck parameter.

    Plain sliders, not EditableFloatSlider: each editable one adds a JS link,
    and 40 of them cost seconds of page build time.
    """
    lo, hi = spec.softbounds or spec.bounds
    symbol = f" ({spec.symbol})" if spec.symbol not in ("-", spec.name) else ""
    return QuickSlider(
        label=f"{spec.name}{symbol} [{spec.unit}]",
        start=lo,
        end=hi,
        step=_nice_step(lo, hi),
        value=spec.default,
        sizing_mode="stretch_width",
        format="0[.]000a" if hi >= 1e4 else "0[.]000",
    )


def set_slider(widget: pn.widgets.FloatSlider, value: float) -> None:
    """Show ``value`` on a slider, widening its range when a preset or file goes beyond it."""
    if math.isfinite(value):
        widget.param.update(start=min(widget.start, value), end=max(widget.end, value), value=value)


def checked_input(state: SessionState, name: str, label: str, **kwargs) -> pn.widgets.Widget:
    """A typed-in box for the setting ``name`` whose refusals are said, not swallowed.

    The box has no bounds of its own (a bounded Bokeh input silently ignores a
    value beyond them): the state checks every value, says in ``error`` what is
    allowed when it refuses one, and the box returns to the value in use.
    """
    cls = pn.widgets.IntInput if isinstance(state.param[name], param.Integer) else pn.widgets.FloatInput
    box = cls(name=label, value=getattr(state, name), description=state.param[name].doc, **kwargs)

    def typed(event):
        if event.new == getattr(state, name):
            return  # the box returning to (or showing) the value in use
        if event.new is None or not state.set_checked(name, event.new):
            box.value = getattr(state, name)

    box.param.watch(typed, "value")
    state.param.watch(lambda e: setattr(box, "value", e.new), name)
    return box


def toggle_group(parameter, **kwargs) -> pn.widgets.RadioButtonGroup:
    """A button group whose chosen button is filled and the others outlined (visible on a projector)."""
    return pn.widgets.RadioButtonGroup.from_param(parameter, button_type="primary", button_style="outline", **kwargs)


def tooltip(spec) -> str:
    return f"{spec.doc}. Paper symbol: {spec.symbol}. Allowed {spec.range_text()}."


def with_tooltip(widget, text: str) -> pn.Row:
    """A widget with an (i) tooltip beside it (sliders have no description of their own)."""
    return pn.Row(widget, pn.widgets.TooltipIcon(value=text, width=20, margin=(30, 0, 0, 0)), sizing_mode="stretch_width")


class Controls(pn.viewable.Viewer):
    """All sidebar widgets of one session, kept in sync with its state."""

    state = param.ClassSelector(class_=SessionState)

    def __init__(self, **params):
        super().__init__(**params)
        s = self.state
        self.widgets = {spec.name: parameter_widget(spec) for spec in PARAMETER_SPECS}
        for name, w in self.widgets.items():
            w.param.watch(lambda e, name=name: s.set_value(name, e.new), "value")
        self.beam_length = QuickSlider(
            label="beam length 2·l_Ls = s_3 − s_2 [m]", start=0.6, end=2.5, step=0.01,
            value=s.values["s_3"] - s.values["s_2"], sizing_mode="stretch_width")
        self.beam_length.param.watch(self._beam, "value")
        self.distances = pn.pane.Markdown("", styles={"font-size": "9pt"}, margin=(0, 5))
        self.reset = pn.widgets.Button(label="Reset to defaults", color="warning", sizing_mode="stretch_width")
        self.reset.on_click(lambda *_: s.reset())
        self.preset_note = pn.pane.Markdown(PRESETS[s.preset]["source"], styles={"font-size": "8.5pt"})
        s.param.watch(lambda e: setattr(self.preset_note, "object", PRESETS[e.new]["source"]), "preset")
        s.param.watch(self._sync, "values")
        self._sync()
        self.road_seed_box = checked_input(s, "road_seed", "random seed (0-10000)")

    def _beam(self, event):
        if abs(event.new - (self.state.values["s_3"] - self.state.values["s_2"])) > 1e-12:
            self.state.set_beam_length(event.new)

    def _sync(self, *_):
        values = self.state.values
        for name, w in self.widgets.items():
            if w.value != values[name]:
                set_slider(w, values[name])
        length = round(values["s_3"] - values["s_2"], 6)
        if length > 0:  # an invalid s_2/s_3 pair is the model's to reject, not the slider's
            set_slider(self.beam_length, length)
        try:
            d = TruckParameters(**values).derived_distances()
            self.distances.object = "Paper's distances [m]: " + ", ".join(f"{k} = {v:.3g}" for k, v in d.items())
        except ValueError:
            pass

    def _group_content(self, group: str) -> list:
        widgets = [with_tooltip(w, tooltip(spec)) for spec, w in zip(PARAMETER_SPECS, self.widgets.values()) if spec.group == group]
        if group == "Tandem / walking beam":
            return [with_tooltip(self.beam_length, "Walking-beam length; moves s_2 and s_3 symmetrically about the bogie centre s_p."),
                    *widgets]
        if group == "Geometry":
            return [self.distances, *widgets]
        if group == "Nonlinear":
            note = pn.pane.Markdown("Used only by a side whose model is **nonlinear** (leaf and pivot friction, bump stops, "
                                    "tire lift-off); the linear matrices never read these.", styles={"font-size": "8.5pt"}, margin=(0, 5))
            return [note, *widgets]
        return widgets

    def _group(self, group: str):
        collapsed = group not in ("Tandem / walking beam",)
        # a collapsed card gets its rows when first opened: a new session builds and renders ~250 fewer models
        card = pn.Card(*([] if collapsed else self._group_content(group)), title=group, collapsed=collapsed,
                       sizing_mode="stretch_width")
        if collapsed:
            def fill(event, card=card, group=group):
                if not event.new and not len(card):
                    card[:] = self._group_content(group)
            card.param.watch(fill, "collapsed")
        return card

    def __panel__(self):
        s = self.state
        def side(slot: str, style: str):
            # each side is a variant and a model: the linear state space or it with friction, stops and lift-off
            variant = pn.widgets.Select.from_param(s.param[f"variant_{slot}"], label=f"variant {slot.upper()} ({style})", width=150)
            model = toggle_group(s.param[f"model_{slot}"], name=f"model {slot.upper()}", width=160, margin=(27, 5, 5, 5))
            return pn.Row(variant, with_tooltip(model, s.param[f"model_{slot}"].doc), sizing_mode="stretch_width")

        self.comparison_buttons = {name: pn.widgets.Button(label=name, color="light", sizing_mode="stretch_width",
                                                           margin=(2, 5), css_classes=["comparison"])
                                   for name in COMPARISONS}
        for name, button in self.comparison_buttons.items():
            button.on_click(lambda _event, name=name: s.apply_comparison(name))
        compare = pn.Card(
            side("a", "solid"),
            side("b", "dashed"),
            pn.pane.Markdown("One-click comparisons (variant and model of both sides):", styles={"font-size": "9pt"}, margin=(0, 5)),
            *self.comparison_buttons.values(),
            pn.widgets.Select.from_param(s.param.preset, label="preset"),
            self.preset_note,
            self.reset,
            title="Compare", sizing_mode="stretch_width",
        )

        def slider(name: str, label: str, step: float):
            widget = QuickSlider.from_param(s.param[name], label=label, step=step, sizing_mode="stretch_width")
            return with_tooltip(widget, s.param[name].doc)

        road = pn.Card(
            toggle_group(s.param.road, sizing_mode="stretch_width"),
            slider("speed", "speed v [m/s]", 0.1),
            slider("bump_height", "bump height [m]", 0.005),
            slider("ramp_length", "ramp length [m]", 0.05),
            slider("plateau_length", "plateau length [m]", 0.05),
            slider("start_time", "axle 1 meets the bump at [s]", 0.1),
            pn.widgets.Select.from_param(s.param.road_class, label="ISO 8608 class"),
            self.road_seed_box,
            title="Road and bump", sizing_mode="stretch_width",
        )
        sim = pn.Card(
            slider("duration", "duration [s]", 0.5),
            pn.widgets.Select.from_param(s.param.dt, label="time step dt [s]"),
            toggle_group(s.param.quantity, sizing_mode="stretch_width"),
            title="Simulation", sizing_mode="stretch_width",
        )
        return pn.Column(compare, road, sim, *[self._group(g) for g in GROUPS], sizing_mode="stretch_width")
