"""Frequency response: magnitude and phase per road input or combined at speed.

One output, or a group of three (the wheels, the tire forces) drawn in shades
of each side's colour: A blues solid, B reds dashed.
"""

from __future__ import annotations

import numpy as np
import panel as pn
import param
from bokeh.models import Range1d, ColumnDataSource, LegendItem

from .base import TabView
from ..state import FREQUENCIES_HZ, FREQUENCY_OUTPUTS
from .style import DASH, SLOT_COLORS, WIDTH, make_figure, outside_legend, set_label, side_name, slot_color

OUTPUT_LABELS = {
    "a_z_s": "seat acceleration a_z_s [m/s² per m]",
    "z_s": "seat displacement z_s [m/m]",
    "a_z_c": "cabin acceleration a_z_c [m/s² per m]",
    "z_c": "cabin displacement z_c [m/m]",
    "z_ch": "chassis bounce z_ch [m/m]",
    "th_ch": "chassis pitch th_ch [rad/m]",
    "z_w1": "wheel 1 z_w1 [m/m]",
    "z_w2": "wheel 2 z_w2 [m/m]",
    "z_w3": "wheel 3 z_w3 [m/m]",
    "F_t1": "tire force F_t1 [N/m]",
    "F_t2": "tire force F_t2 [N/m]",
    "F_t3": "tire force F_t3 [N/m]",
}
#: Choices that draw several outputs at once (same unit), each side in three shades of its colour.
GROUPS = {
    "z_w": ("z_w1", "z_w2", "z_w3"),
    "F_t": ("F_t1", "F_t2", "F_t3"),
}
GROUP_LABELS = {
    "z_w": "wheels z_w1, z_w2, z_w3 [m/m]",
    "F_t": "tire forces F_t1, F_t2, F_t3 [N/m]",
}
#: Most outputs one choice draws.
MAX_LINES = max(len(g) for g in GROUPS.values())
INPUTS = {"combined (one road, axle delays at the current speed)": "combined", "road under axle 1": 1, "road under axle 2": 2, "road under axle 3": 3}


def outputs_of(choice: str) -> tuple[str, ...]:
    """The outputs one choice of the output menu draws."""
    return GROUPS.get(choice, (choice,))


class FrequencyView(TabView):
    """Bode plots of one output (or a group of three) for both sides; natural frequencies marked."""

    output = param.Selector(default="a_z_s", objects={**{v: k for k, v in OUTPUT_LABELS.items()},
                                                      **{v: k for k, v in GROUP_LABELS.items()}})
    road_input = param.Selector(default="combined", objects=INPUTS)
    scale = param.Selector(default="dB", objects=["dB", "linear"])

    def __init__(self, **params):
        super().__init__(**params)
        assert set(OUTPUT_LABELS) == set(FREQUENCY_OUTPUTS)
        # a fixed frequency axis (the grid's): a log DataRange1d of a hidden plot has nothing to range over
        self.magnitude = make_figure("Magnitude", "|H| [dB]", x_label="f [Hz]", x_axis_type="log", height=300,
                                     x_range=Range1d(float(FREQUENCIES_HZ[0]), float(FREQUENCIES_HZ[-1])), parts=self.parts)
        self.phase = make_figure("Phase", "phase [deg]", x_label="f [Hz]", x_axis_type="log", x_range=self.magnitude.x_range, height=240,
                                 parts=self.parts)
        #: (slot, line index) -> source; ``sources[slot]`` is line 0, the chosen output (or the group's first)
        self.lines: dict[tuple[str, int], ColumnDataSource] = {}
        self.renderers: dict[tuple[str, int], list] = {}
        self.mode_sources = {}
        self.items: dict[tuple[str, int], LegendItem] = {}
        zeros = np.zeros(FREQUENCIES_HZ.size, np.float32)
        for index in range(MAX_LINES):
            for slot in ("A", "B"):
                src = ColumnDataSource(dict(x=FREQUENCIES_HZ.astype(np.float32), mag=zeros, ph=zeros))
                self.lines[(slot, index)] = src
                name = slot if index == 0 else f"{slot} {index + 1}"
                style = dict(source=src, color=SLOT_COLORS[slot], line_dash=DASH[slot], line_width=WIDTH[slot], name=name)
                rs = [self.magnitude.line("x", "mag", **style), self.phase.line("x", "ph", **style)]
                self.renderers[(slot, index)] = rs
                self.items[(slot, index)] = LegendItem(label=slot, renderers=rs)  # hides both curves of the line
        self.sources = {slot: self.lines[(slot, 0)] for slot in ("A", "B")}
        for slot in ("A", "B"):
            modes = ColumnDataSource(dict(x=np.zeros(0)))
            self.mode_sources[slot] = modes
            for fig in (self.magnitude, self.phase):
                fig.vspan(x="x", source=modes, line_color=SLOT_COLORS[slot], line_dash=DASH[slot], line_alpha=0.35, line_width=1)
        # the ranges follow the curves only (a vertical span has no y extent to range over)
        for fig, k in ((self.magnitude, 0), (self.phase, 1)):
            curves = [rs[k] for rs in self.renderers.values()]
            fig.y_range.renderers = curves
        # above the magnitude plot, one row per output: A beside B
        self.legend = outside_legend(self.magnitude, [self.items[("A", 0)], self.items[("B", 0)]], ncols=2,
                                     label_text_font_size="9pt")
        self.controls = pn.Param(self.param, parameters=["output", "road_input", "scale"], show_name=False,
                                 widgets={"scale": {"type": pn.widgets.RadioButtonGroup, "color": "primary", "variant": "outline"}}, default_layout=pn.Row)
        self.note = pn.pane.Markdown("", margin=(0, 10))
        self.state.param.watch(self.schedule, ["result"])
        self.param.watch(self.schedule, ["output", "road_input", "scale"])
        self.schedule()

    def _update(self, *_):
        result = self.state.result
        if result is None:
            return
        outputs = outputs_of(self.output)
        empty = np.zeros(0, np.float32)
        with pn.io.hold():
            for slot, vr in (("A", result.a), ("B", result.b)):
                fr = vr.frequency
                linear_of = " (its linear model)" if vr.nonlinear else ""
                for index in range(MAX_LINES):
                    src = self.lines[(slot, index)]
                    if index >= len(outputs):
                        if len(src.data["x"]):
                            src.data = dict(x=empty, mag=empty, ph=empty)
                        continue
                    out = outputs[index]
                    mag = fr.magnitude(out, self.road_input, db=self.scale == "dB")
                    phase = fr.phase_deg(out, self.road_input)
                    src.data = dict(x=FREQUENCIES_HZ.astype(np.float32), mag=mag.astype(np.float32), ph=phase.astype(np.float32))
                    colour = slot_color(slot, index, len(outputs))
                    for r in self.renderers[(slot, index)]:
                        if r.glyph.line_color != colour:
                            r.glyph.line_color = colour
                    set_label(self.items[(slot, index)], f"{side_name(slot, vr)}{linear_of}: {out}")
                self.mode_sources[slot].data = dict(x=vr.modes.frequency_hz[vr.modes.frequency_hz <= FREQUENCIES_HZ[-1]])
            items = [self.items[(slot, index)] for index in range(len(outputs)) for slot in ("A", "B")]
            if list(self.legend.items) != items:
                self.legend.items = items
            self.magnitude.yaxis.axis_label = "|H| [dB]" if self.scale == "dB" else "|H|"
            label = GROUP_LABELS.get(self.output) or OUTPUT_LABELS[self.output]
            self.magnitude.title.text = f"Magnitude: {label}"
            self.phase.title.text = f"Phase: {label.rsplit(' [', 1)[0]}"
            where = "combined" if self.road_input == "combined" else f"axle {self.road_input}"
            self.note.object = (
                f"Input: {where}" + (f" at {result.speed:g} m/s (axle delays s_i/v)" if where == "combined" else "")
                + ". A blue solid, B red dashed" + (" (darker to lighter: 1, 2, 3)" if len(outputs) > 1 else "")
                + ". Faint vertical lines: damped natural frequencies |λ|/2π of each variant."
                + (" A nonlinear side has no transfer function: it is shown by its linear model (friction, stops and "
                   "lift-off left out; the Nonlinear tab gives its equivalent linearization)."
                   if result.a.nonlinear or result.b.nonlinear else "")
            )

    def __panel__(self):
        return pn.Column(self.controls, self.note, self.magnitude, self.phase, sizing_mode="stretch_width")
