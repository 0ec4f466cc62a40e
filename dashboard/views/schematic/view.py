"""The animated side view: the pure drawing and frames, pushed to Bokeh once per result.

Animation runs in the browser: the frames (one frame vector per frame,
float32) are pushed once per result change; a frame slider, run by play
buttons in the browser (``PLAY_JS``: the server hears nothing while it plays),
and the magnification slider trigger one JS callback (``animate.js``) that recomputes
every glyph's height from them, and restyles the wheels, tires and bump
stops from the frames' flags (tire contact, stop engaged).  Python only
pushes again when the result, the variant or the selected mode changes.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import panel as pn
import param
from bokeh.models import Button, Circle, CustomJS, DataRange1d, Label, MultiLine, Patches, Scatter, Slider
from bokeh.plotting import figure

from model import VARIANTS, same_content

from ...after_change import AfterChange
from ...kit import Kit, layout_sheets, tooltip
from ...reuse import prototype
from ...lifecycle import when_closed
from ...state import SessionState
from ..style import FigureParts, add_glyph, add_png_export, set_changed, share_parts
from .frames import (FLAG_COLUMNS, FPS, Frames, frame_label, glyph_capacity, glyph_data, label_of, mode_index, pad_glyph_data,
                     result_drawing, schematic_frames)
from .geometry import GROUND_DEPTH, GROUPS, STATE_COLORS, TOP, Drawing

__all__ = ["SchematicView", "ANIMATE_JS", "PLAYER_INTERVAL_MS"]

PLAYER_INTERVAL_MS = 33  # ≥ 30 frames/s on screen
SIDES = ("A", "B")  #: the toggle's buttons, in order: the compared sides (state.schematic_variant)
#: The browser callback, read once (see the file for the arguments it is bound to).
ANIMATE_JS = Path(__file__).with_name("animate.js").read_text(encoding="utf-8")
_HEIGHT = 250  # with the controls ~340 px: the side view and a row of plots share a 1280x720 projector
#: The in-browser player: step (±1) or start/stop a timer that advances the frame slider without
#: telling the server (setv sync: false); the slider's own callback (animate.js) redraws each frame.
PLAY_JS = """
const key = '__side_view_timer_' + slider.id;
const stop = () => { clearInterval(window[key]); window[key] = null; play.setv({label: '\u25b6 Play'}, {sync: false}); };
const advance = (by) => {
  const n = slider.end - slider.start + 1;
  const k = slider.start + ((Math.round(slider.value) - slider.start + by) % n + n) % n;
  slider.setv({value: k}, {sync: false});
};
if (step !== 0) { if (window[key]) { stop(); } advance(step); return; }
if (window[key]) { stop(); return; }
play.setv({label: '\u23f8 Pause'}, {sync: false});
window[key] = setInterval(() => advance(1), interval);
"""
#: The state colours, as one-value columns of the meta source (animate.js: m.flight[0] ...).
_LOOKS = {"flight": [STATE_COLORS["flight"]], "pull": [STATE_COLORS["pull"]],
          "comp": [STATE_COLORS["compression"]], "reb": [STATE_COLORS["rebound"]]}


def _sparse(J: np.ndarray) -> dict:
    """The nonzero entries of the kinematic rows: a few hundred instead of vertices × columns."""
    v, c = np.nonzero(J)
    return {"v": v.astype(np.int32), "c": c.astype(np.int32), "w": J[v, c].astype(np.float32)}


class SideViewModels(NamedTuple):
    """The side view's Bokeh models, the same in every session until its first push: see :func:`side_view_models`."""

    parts: FigureParts  #: the sources share their selection policy, the renderers their row filter
    sources: dict  #: glyph group -> its source (fixed length: see SchematicView._push)
    frames_source: object  #: the frames' sent columns, row-major
    road_source: object  #: the road profile (its own length)
    road_s_source: object  #: the drawing's road sample positions, and the axle each lies under (-1: none; there u_i)
    flags_source: object  #: its own source: another length
    geometry_source: object
    jacobian_source: object
    meta_source: object
    box_source: object  #: an invisible box (the drawing's extent) the ranges follow
    time_label: Label
    figure: object
    renderers: dict  #: glyph group -> its renderer
    player: Slider  #: the animation's clock, run by the buttons in the browser
    play: Button
    step_back: Button
    step_on: Button
    magnification: Slider
    toggle: object  #: which side is drawn, A or B (SIDES)
    about: object  #: the (i) icon: what the drawing shows, without taking a line
    callback_args: dict
    layout: object  #: all of it, in the look of a Panel Column of the figure and a Row of the controls


def _side_figure(parts: FigureParts, sources: dict, box_source, time_label) -> tuple:
    """The side view's figure and its renderers by glyph group."""
    # fitted in the browser, never sent back: BokehJS would send each new start and end, which the server never reads
    x_range, y_range = DataRange1d(range_padding=0.02, syncable=False), DataRange1d(range_padding=0.02, syncable=False)
    fig = figure(name="side view", height=_HEIGHT, sizing_mode="stretch_width", match_aspect=True, aspect_scale=1,
                 x_range=x_range, y_range=y_range, tools="pan,wheel_zoom,reset", active_scroll=None,
                 toolbar_location="right", title="", x_axis_label="−s: distance ahead of the front axle (m) → driving direction",
                 y_axis_label="height (m)")
    fig.toolbar.logo = None
    fig.toolbar.autohide = True
    add_png_export(fig)
    fig.grid.grid_line_alpha = 0.25
    # the ranges follow an invisible box (the drawing's extent), not the moving glyphs
    share_parts(fig, parts)
    box = add_glyph(fig, Scatter, box_source, x="x", y="y", alpha=0, size=0)
    x_range.renderers = [box]
    y_range.renderers = [box]
    renderers = {}
    for group, kind, style in GROUPS:
        src = sources[group]
        if kind == "patches":
            renderers[group] = add_glyph(fig, Patches, src, xs="xs", ys="ys", **style)
        elif kind == "multi_line":
            renderers[group] = add_glyph(fig, MultiLine, src, xs="xs", ys="ys", **style)
        else:
            renderers[group] = add_glyph(fig, Circle, src, x="x", y="y", radius="r", **style)
    fig.add_layout(time_label)
    return fig, renderers


@prototype
def side_view_models() -> SideViewModels:
    """The side view's figure, sources, controls and browser callbacks, before any result (a copy per call)."""
    parts = FigureParts()
    sources = {group: parts.source(data) for group, data in pad_glyph_data(glyph_data(None), glyph_capacity()).items()}
    frames_source = parts.source({"f": np.zeros(0, np.float32)})
    road_source = parts.source({"h": np.zeros(0, np.float32)})
    road_s_source = parts.source({"s": np.zeros(0, np.float32), "axle": np.zeros(0, np.int32)})
    flags_source = parts.source({"g": np.zeros(0, np.float32)})
    geometry_source = parts.source({"y0": np.zeros(0, np.float32)})
    jacobian_source = parts.source(_sparse(np.zeros((0, 0))))
    meta_source = parts.source({"ncol": [0], "nsent": [0], "nframe": [0], "nflag": [len(FLAG_COLUMNS)], "t0": [0.0],
                                "dt": [1.0 / FPS], "mode": [0], "x0": [0.0], "dx": [1.0], "v": [0.0], **_LOOKS})
    box_source = parts.source({"x": [-6.7, 2.0], "y": [GROUND_DEPTH, TOP]})
    time_label = Label(x=10, y=10, x_units="screen", y_units="screen", text="no result", text_font_size="12pt",
                       text_color="#333333")
    fig, renderers = _side_figure(parts, sources, box_source, time_label)

    # the frame slider is the animation's clock; the buttons run it in the browser (PLAY_JS), no server round trips
    # a Bokeh model, not a Panel widget: the JS callbacks (CustomJS args) refer to it directly
    player = Slider(start=0, end=1, value=0, step=1, title="", show_value=False, sizing_mode="stretch_width",
                    margin=(12, 10, 5, 10))
    # Bokeh buttons with their CustomJS set before any document holds them: Panel's js_on_click walks the
    # whole document per call (~0.15 s a session each) and its registry of callbacks would keep a closed
    # session's widgets alive
    play = Button(label="▶ Play", width=90, button_type="primary", margin=(5, 5))
    step_back = Button(label="◀", width=40, margin=(5, 2))  # one frame back
    step_on = Button(label="▶|", width=40, margin=(5, 2))  # one frame on
    play_args = {"slider": player, "play": play, "interval": PLAYER_INTERVAL_MS}
    for button, step in ((play, 0), (step_back, -1), (step_on, 1)):
        button.js_on_event("button_click", CustomJS(args={**play_args, "step": step}, code=PLAY_JS))
    # a Bokeh model too (the callbacks' args); the state follows it both ways (SchematicView)
    magnification = Slider(start=0.5, end=50.0, step=0.5, value=1.0, title="magnification ×", width=170, margin=(0, 10))
    # the side view's own controls are bare Bokeh models in Panel's look, in one pane (see __panel__)
    kit = Kit()
    toggle = kit.toggle(["A", "B"], 0, width=230, sizing_mode=None, margin=(5, 5))
    about = kit.help_icon("", margin=(12, 5))

    # the sources go to the callback as two lists, looped over in animate.js
    callback_args = {
        "player": player, "slider": magnification, "frames": frames_source, "flags": flags_source,
        "geom": geometry_source, "jac": jacobian_source, "meta": meta_source, "label": time_label,
        "road": road_source, "road_s": road_s_source,
        "multi": [sources[g] for g, kind, _ in GROUPS if kind != "circle"],
        "flat": [sources[g] for g, kind, _ in GROUPS if kind == "circle"],
    }
    player.js_on_change("value", CustomJS(args=callback_args, code=ANIMATE_JS))
    magnification.js_on_change("value", CustomJS(args=callback_args, code=ANIMATE_JS))
    # a new push redraws the frame the browser is on (the server does not follow a playing animation)
    meta_source.js_on_change("data", CustomJS(args=callback_args, code=ANIMATE_JS))
    controls = [*kit.as_panes([step_back, play, step_on, player, magnification]), toggle, about]
    layout = kit.column([*kit.as_panes([fig]), kit.row(controls, sizing_mode="stretch_width")], sizing_mode="stretch_width")
    return SideViewModels(parts, sources, frames_source, road_source, road_s_source, flags_source, geometry_source,
                          jacobian_source, meta_source, box_source, time_label, fig, renderers, player, play, step_back,
                          step_on, magnification, toggle, about, callback_args, layout)


class SchematicView(pn.viewable.Viewer):
    """Animated, to-scale side view of the variant chosen by ``state.schematic_variant``.

    Shows the time response of the last result, or one cycle of
    ``state.selected_mode`` when that is set and in the result.
    """

    state = param.ClassSelector(class_=SessionState, doc="the session's state")

    def __init__(self, **params):
        super().__init__(**params)
        state = self.state
        self.drawing: Drawing | None = None
        self.frames: Frames | None = None
        self.variant: str | None = None
        self._capacity = dict(glyph_capacity())
        self._pushes = 0
        models = side_view_models()  # a copy of the process's prototype: every session's side view starts alike
        for name, value in zip(models._fields, models):
            setattr(self, name, value)
        # the state follows the magnification and the A/B toggle, and they follow it
        self.magnification.value = state.magnification
        self.magnification.on_change("value", lambda _attr, _old, new: setattr(state, "magnification", float(new)))
        state.param.watch(lambda e: setattr(self.magnification, "value", e.new), "magnification")
        self.toggle.active = SIDES.index(state.schematic_variant)
        self.kit = Kit()  # binds the toggle (its callback is dropped when the session closes)
        when_closed(self.kit, "unbind")
        self.kit.on_value(self.toggle, "active", self._on_toggle)
        self._refresh_after_plots = AfterChange(self.refresh)
        state.param.watch(self._on_state, ["result", "schematic_variant", "selected_mode"])
        # in one pane, drawn as a Panel Column of the figure's pane and a Row of the controls' panes
        self._layout = None  # the pane, made when shown on its own (the app shows self.layout in its own pane)
        self.refresh()

    # -- reactions -------------------------------------------------------------
    def _on_toggle(self, active: int | None) -> None:
        if active is not None and self.state.schematic_variant != SIDES[active]:
            self.state.schematic_variant = SIDES[active]

    def _on_state(self, *events) -> None:
        """One handler for result, variant and mode changes (one call per batch of them)."""
        changed = {e.name for e in events}
        if self.toggle.active != SIDES.index(self.state.schematic_variant):
            self.toggle.active = SIDES.index(self.state.schematic_variant)
        mode = mode_index(self.state.result, self.state.selected_mode, prefer=self._chosen_variant())
        if mode is not None and mode[0] != self._chosen_variant():
            if changed == {"schematic_variant"}:
                self.state.selected_mode = None  # the user picked the other variant: back to its time response
            else:
                # a mode of the other compared variant: the schematic draws that variant, and the toggle says so
                self.state.schematic_variant = "A" if mode[0] == self.state.result.order[0] else "B"
            return  # the nested change refreshes
        # after the change's other messages (the time plots): the drawing and its frames (~10 ms)
        # then do not delay the plots a key press is watched on
        self._refresh_after_plots()

    def _chosen_variant(self) -> str | None:
        """The key of ``result.variants`` (the side) the toggle chooses."""
        result = self.state.result
        if result is None:
            return None
        order = tuple(result.order)
        return order[1] if self.state.schematic_variant == "B" and len(order) > 1 else order[0]

    # -- rebuild ---------------------------------------------------------------
    def refresh(self) -> None:
        """Rebuild the drawing and frames from the state and push them (one hold)."""
        result = self.state.result
        draw, frames = None, None
        if result is not None:
            order = tuple(result.order)
            labels = [f"A: {label_of(result, order[0])}", f"B: {label_of(result, order[-1])}"]
            if self.toggle.labels != labels:
                self.toggle.labels = labels
            self.variant = self._chosen_variant()
            # a time response from the same solve (a slider its side does not read) and the same drawing: nothing to redraw
            solve = result.variants[self.variant].simulation
            if (self.state.selected_mode is None and self._drawn is not None and self._drawn[0] == self.variant
                    and self._drawn[1] is solve and same_content(result_drawing(result, self.variant), self.drawing)):
                return
            draw, frames = schematic_frames(result, self.variant, self.state.selected_mode)
            self._drawn = (self.variant, solve) if self.state.selected_mode is None else None
        self.drawing, self.frames = draw, frames
        self._push()

    _drawn = None  # what the frames shown were made from (see refresh)
    _caption_shown = ""  # the (i) tooltip's text

    def _push(self) -> None:
        self._pushes += 1
        draw, frames = self.drawing, self.frames
        n = frames.n if frames is not None else 0
        k = self.player.value if 0 <= self.player.value < n else 0
        frame = frames.values[k].astype(float) if n else None
        data = glyph_data(draw, frame, float(self.state.magnification), frames.flags[k] if n else None)
        # fixed-length sources (never shorter than before): a shorter one can crash BokehJS's repaint
        for group, d in data.items():
            self._capacity[group] = max(self._capacity[group], len(d["vi"]))
        data = pad_glyph_data(data, self._capacity)
        with pn.io.hold():
            self.player.update(end=max(n - 1, 1), value=k)
            for group, _, _ in GROUPS:
                # only the changed columns: animate.js redraws its own frame from scratch after every push (meta)
                set_changed(self.sources[group], data[group])
            if draw is not None:
                set_changed(self.geometry_source, {"y0": draw.y0.astype(np.float32)})
                set_changed(self.jacobian_source, _sparse(draw.J))
                x0, x1, y0, y1 = draw.extent
                self.box_source.data = {"x": [x0, x1], "y": [y0, y1]}
            else:
                self.geometry_source.data = {"y0": np.zeros(0, np.float32)}
                self.jacobian_source.data = _sparse(np.zeros((0, 0)))
            # per frame only the DOFs and u1..u3: the road samples are read in the browser from the profile
            sent = draw.n_cols - draw.road_s.size if draw is not None else 0
            # unchanged frames (the drawn side's solve was reused) are not sent again; meta's push redraws anyway
            set_changed(self.frames_source, {"f": np.ascontiguousarray(frames.values[:, :sent]).ravel() if n
                                             else np.zeros(0, np.float32)})
            road_on = n and draw.road_s.size and frames.profile.size
            set_changed(self.road_source, {"h": frames.profile if road_on else np.zeros(0, np.float32)})
            set_changed(self.road_s_source, {"s": draw.road_s.astype(np.float32) if road_on else np.zeros(0, np.float32),
                                             "axle": draw.road_axle if road_on else np.zeros(0, np.int32)})
            set_changed(self.flags_source, {"g": frames.flags.ravel() if n else np.zeros(0, np.float32)})
            self.meta_source.data = {
                "ncol": [draw.n_cols if draw is not None else 0],
                "nsent": [sent],
                "push": [self._pushes],  # always new: the browser redraws its frame after each push
                "x0": [frames.profile_x0 if frames is not None else 0.0],
                "dx": [frames.profile_dx if frames is not None else 1.0],
                "v": [frames.speed if frames is not None else 0.0],
                "nframe": [n],
                "nflag": [len(FLAG_COLUMNS)],
                "t0": [frames.t0 if frames is not None else 0.0],
                "dt": [frames.dt if frames is not None else 1.0 / FPS],
                "mode": [1 if frames is not None and frames.mode else 0],
                **_LOOKS,
            }
            self.time_label.text = frame_label(frames, k)
            self.figure.title.text = frames.title if frames is not None else "Side view (no result yet)"
            caption = self._caption(draw, frames).replace("**", "")  # a tooltip shows plain text
            if caption != self._caption_shown:
                self._caption_shown = caption
                self.about.description = tooltip(caption)

    def _caption(self, draw: Drawing | None, frames: Frames | None) -> str:
        if draw is None:
            return "No valid result yet: the side view appears once both variants are solved."
        road = ("the road profile moving under the truck" if draw.road_s.size
                else "straight segments through the road heights u1–u3 under the axles")
        kind = "one cycle of the selected mode (road flat)" if frames is not None and frames.mode else "the time response"
        result = self.state.result
        label = label_of(result, self.variant) if result is not None and self.variant else draw.variant
        return (f"**{label}** — {VARIANTS[draw.variant].description}. To scale, one side; front axle at 0, "
                f"driving to the right. Shows {kind}; road: {road}. Vertical displacements × magnification, "
                "horizontal positions fixed (small angles). Springs blue, dampers red, walking beam green. "
                + self._flags_caption(frames))

    @staticmethod
    def _flags_caption(frames: Frames | None) -> str:
        # the wheel-to-road distance drawn is the magnified change of tire deflection, not a gap: say what is
        stops = ("Grey blocks under the chassis: bump stops, red while the compression stop and purple while the "
                 "rebound stop is engaged (from the simulated stop force; the drawn clearance is not to scale). ")
        if frames is not None and frames.nonlinear:
            return ("Nonlinear run: a wheel off the road (its tire carries no load) has an orange outline and no "
                    "tire drawn; that is the simulated contact, not the magnified drawing. " + stops)
        return ("Linear model: the tires never leave the road and there are no bump stops (grey blocks); a magenta wheel "
                "and tire mark where the linear tire pulls on the road (F_static + F_t ≤ 0).")

    @property
    def payload_bytes(self) -> int:
        """Bytes of the numeric arrays pushed per update (frames, flags, geometry, glyphs)."""
        total = 0
        for src in [self.frames_source, self.flags_source, self.geometry_source, self.jacobian_source, self.road_source,
                    self.road_s_source, *self.sources.values()]:
            for value in src.data.values():
                if isinstance(value, np.ndarray):
                    total += value.nbytes
                elif isinstance(value, list):
                    total += sum(v.nbytes for v in value if isinstance(v, np.ndarray))
        return total

    def __panel__(self):
        if self._layout is None:
            self._layout = pn.pane.Bokeh(self.layout, sizing_mode="stretch_width", stylesheets=layout_sheets(pn.Column))
        return self._layout
