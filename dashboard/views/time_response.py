"""Time traces: chassis, cabin, seat, wheels, beam and road; side A blue solid vs B red dashed."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, CustomJS, LegendItem, Line, Range1d, Span

from ..kit import Kit, layout_sheets
from ..reuse import prototype
from .base import TabView
from .contact_strip import ContactStrip
from ..state import QUANTITY_PREFIX
from .style import (DASH, ROAD_COLORS, WIDTH, ZERO_COLOR, Caption, FigureParts, add_glyph, decimate_minmax, empty_trace,
                    make_figure, outside_legend, set_changed, set_label, side_name, slot_color)

#: (title, DOF outputs) per plot; the quantity switch prefixes v_ / a_.
PLOTS = (
    ("Chassis bounce z_ch", ("z_ch",)),
    ("Chassis pitch th_ch", ("th_ch",)),
    ("Cabin bounce z_c", ("z_c",)),
    ("Cabin pitch th_c", ("th_c",)),
    ("Driver seat z_s", ("z_s",)),
    ("Wheels z_w1, z_w2, z_w3", ("z_w1", "z_w2", "z_w3")),
    ("Walking beam pitch th_b", ("th_b",)),
)
_UNITS = {"": ("m", "rad"), "v_": ("m/s", "rad/s"), "a_": ("m/s²", "rad/s²")}


#: Fits the y range of the plot whose line ``cb_obj`` changed to that plot's lines and y = 0, as
#: :func:`fit_y_range` does; ``groups`` holds each plot's [y range, [sources]] (one callback for all plots).
FIT_Y_JS = """
for (const [y_range, sources] of groups) {
  if (!sources.includes(cb_obj)) continue;
  let lo = 0, hi = 0;
  for (const source of sources) {
    const y = source.data.y;
    for (let i = 0; i < y.length; i++) { const v = y[i]; if (v < lo) lo = v; if (v > hi) hi = v; }
  }
  const span = hi - lo, pad = span > 0 ? padding * span : 1.0;
  const start = lo - pad, end = hi + pad;
  if (y_range.start !== start || y_range.end !== end) y_range.setv({start: start, end: end, reset_start: start, reset_end: end});
}
"""


def fit_y_range(y_range: Range1d, columns, padding: float = 0.05) -> None:
    """Fit a y range to the data of its lines and to y = 0, ``padding`` of the span on each side.

    Here for the page's first data; after that the browser fits it (:data:`FIT_Y_JS`)
    as each update arrives.  Not a DataRange1d: it repaints its plot twice per update
    (once for the data, once for its new range), and these plots all change together;
    nor the server: its 28 range changes per update cost more than the traces.
    """
    lo = min([0.0, *(float(np.min(c)) for c in columns if len(c))])
    hi = max([0.0, *(float(np.max(c)) for c in columns if len(c))])
    span = hi - lo
    pad = padding * span if span > 0 else 1.0  # all zero (a DOF neither side has): any range shows the zero line
    start, end = lo - pad, hi + pad
    if (y_range.start, y_range.end) != (start, end):
        y_range.update(start=start, end=end, reset_start=start, reset_end=end)


def y_label(output: str, prefix: str) -> str:
    linear, angular = _UNITS[prefix]
    return f"{prefix}{output} [{angular if output.startswith('th') else linear}]"


class TimeModels(NamedTuple):
    """The time tab's Bokeh models (the same in every session until its first data): see :func:`time_models`."""

    parts: FigureParts
    x_range: Range1d
    figures: list  #: one per PLOTS entry, then the road plot
    legends: list
    sources: dict  #: (slot, output) or ("road", "u1"...) -> its line's source
    items: list  #: (LegendItem, slot, DOF output) of every side's line: renamed from each result
    strip: ContactStrip  #: the tire-contact strip under the plots, on the same x range


def _figure_sources() -> list[list[tuple[str, str]]]:
    """The source keys drawn in each figure of :class:`TimeModels` (its y range is fitted to them)."""
    keys = [[(slot, out) for out in outputs for slot in ("A", "B")] for _, outputs in PLOTS]
    return [*keys, [("road", f"u{i}") for i in range(1, len(ROAD_COLORS) + 1)]]


@prototype
def time_models() -> TimeModels:
    """The time plots with empty traces, their legends, the browser's fit of their y ranges and the contact strip
    (a copy per call)."""
    parts = FigureParts()
    x_range = Range1d(0, 1)
    sources: dict[tuple[str, str], ColumnDataSource] = {}
    figures, legends, all_items = [], [], []
    for title, outputs in PLOTS:
        fig = make_figure(title, outputs[0], x_range=x_range, y_range=Range1d(-1.0, 1.0),
                          height=240 if len(outputs) == 1 else 300, parts=parts)
        items = []
        for index, out in enumerate(outputs):
            for slot in ("A", "B"):  # A/B pairs: one legend row per output
                src = sources[(slot, out)] = empty_trace(parts)
                r = add_glyph(fig, Line, src, x="x", y="y", line_color=slot_color(slot, index, len(outputs)),
                              line_dash=DASH[slot], line_width=WIDTH[slot], name=f"{slot} {out}")
                item = LegendItem(label=f"{slot}: {out}", renderers=[r])
                items.append(item)
                all_items.append((item, slot, out))
        legends.append(outside_legend(fig, items, ncols=2))
        figures.append(fig)
    road = make_figure("Road height under each axle u1, u2, u3", "u [m]", x_range=x_range, y_range=Range1d(-1.0, 1.0),
                       height=240, parts=parts)
    items = []
    for i, colour in enumerate(ROAD_COLORS, start=1):
        src = sources[("road", f"u{i}")] = empty_trace(parts)
        items.append(LegendItem(label=f"u{i}: axle {i}",
                                renderers=[add_glyph(road, Line, src, x="x", y="y", line_color=colour, line_width=2, name=f"u{i}")]))
    legends.append(outside_legend(road, items, ncols=3))
    figures.append(road)
    groups = []
    for fig, keys in zip(figures, _figure_sources()):
        fig.y_range.syncable = False  # fitted in the browser: nothing to send back
        groups.append([fig.y_range, [sources[key] for key in keys]])
    fit = CustomJS(args=dict(groups=groups, padding=0.05), code=FIT_Y_JS)
    for keys in _figure_sources():
        for key in keys:
            sources[key].js_on_change("data", fit)
    for fig in figures:  # y = 0 for the eye (the fitted ranges always include it)
        fig.add_layout(Span(location=0.0, dimension="width", line_color=ZERO_COLOR, line_width=0.8, level="underlay"))
    return TimeModels(parts, x_range, figures, legends, sources, all_items, ContactStrip(x_range, parts))


class TimeResponseView(TabView):
    """Linked time plots of both sides; data sources and legends are created once and updated."""

    def __init__(self, **params):
        super().__init__(**params)
        models = time_models()  # a copy of the process's prototype: every session's plots start alike
        self.parts, self.x_range, self.sources = models.parts, models.x_range, models.sources
        self.x_range.end = self.state.duration
        self.figures, self.legends, self.items = list(models.figures), models.legends, models.items
        self._figure_sources = _figure_sources()
        self._fitted = False
        self.strip = models.strip
        self.figures.append(self.strip.figure)
        self.caption = Caption()
        self.state.param.watch(self.schedule, ["result", "quantity"])
        self.schedule()

    def _update(self, *_):
        result = self.state.result
        if result is None:
            return
        prefix = QUANTITY_PREFIX[self.state.quantity]
        slots = {"A": result.a, "B": result.b}
        with pn.io.hold():
            for (slot, out), src in self.sources.items():
                if slot == "road":
                    x, y = decimate_minmax(result.t, result.u[:, int(out[1]) - 1])
                else:
                    vr = slots[slot]
                    if out not in vr.model.dofs:
                        x = y = np.zeros(0, np.float32)
                    else:
                        x, y = decimate_minmax(result.t, vr.simulation[prefix + out])
                set_changed(src, dict(x=x, y=y))  # an unchanged trace (the side a slider does not touch) stays put
            for item, slot, out in self.items:
                vr = slots[slot]
                missing = "" if out in vr.model.dofs else f" (none in {vr.variant})"
                set_label(item, f"{side_name(slot, vr)}: {prefix}{out}{missing}")
            for fig, (title, outputs) in zip(self.figures, PLOTS):
                fig.yaxis.axis_label = y_label(outputs[0], prefix)
            if not self._fitted:  # the first data, in the page as it is sent; then the browser fits (FIT_Y_JS)
                self._fitted = True
                for fig, keys in zip(self.figures, self._figure_sources):
                    fit_y_range(fig.y_range, [self.sources[key].data["y"] for key in keys])
            self.strip.update(result)
            self.x_range.update(start=float(result.t[0]), end=float(result.t[-1]))
            self.caption.object = (
                f"**A = {result.a.label}** (blue, solid) vs **B = {result.b.label}** (red, dashed) · {result.road_label} · "
                f"{result.speed:g} m/s · {result.t.size:,} samples, shown decimated (min/max kept)"
            )

    def __panel__(self):
        kit = Kit()
        grid = kit.grid(self.figures, ncols=2, sizing_mode="stretch_width", stylesheets=layout_sheets(pn.GridBox))
        # one pane, drawn as Panel's Column of the caption's pane and the grid's
        return pn.pane.Bokeh(kit.column([*kit.as_panes([self.caption.div]), grid], sizing_mode="stretch_width"),
                             sizing_mode="stretch_width", stylesheets=layout_sheets(pn.Column))
