"""A compact strip under the time traces: when each tire is off the road and each bump stop is hit.

Nonlinear sides mark what their model did (contact == 0, F_bs != 0); linear
sides mark where the linear tire would pull on the road (F_static + F_t ≤ 0),
which is where that model leaves its range.  Bars are in the side's colour (A blue,
B red, each on a faint band of it); the kind of event is the fill: solid lift-off,
cross-hatched bump stop, light hatched linear pull.  Created once; each result only
replaces the three sources' data.
"""

from __future__ import annotations

import numpy as np
from bokeh.models import BoxAnnotation, CDSView, FixedTicker, GroupFilter, HBar, HoverTool, LegendItem, Range1d

from ..reuse import copyable
from .style import SLOT_COLORS, FigureParts, add_glyph, make_figure, outside_legend, set_label, side_name, slot_color

#: Row of each (slot, axle), top to bottom: A axles 1-3, then B axles 1-3.
ROWS = {(slot, axle): 5 - 3 * i - (axle - 1) for i, slot in enumerate(("A", "B")) for axle in (1, 2, 3)}
#: kind -> (description, fill alpha, hatch pattern, which model can show it)
KINDS = {
    "liftoff": ("tire off the road", 0.85, None, "nonlinear"),
    "stop": ("stop in contact", 0.3, "x", "nonlinear"),
    "pulls": ("linear tire pulls (F_static + F_t ≤ 0)", 0.2, "/", "linear"),
}


SHORT = {"liftoff": "lift-off", "stop": "bump-stop contact", "pulls": "linear tire pull"}
TINY = {"liftoff": "lift-off", "stop": "stop", "pulls": "pull"}  # the title's counts


def runs(t: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """(start, end) times of each run of True samples in ``mask`` (end: the first sample after the run)."""
    m = np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]])
    d = np.diff(m)
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    last = t.size - 1
    return [(float(t[a]), float(t[min(b, last)])) for a, b in zip(starts, ends)]


def _empty() -> dict:
    return dict(y=np.zeros(0), left=np.zeros(0), right=np.zeros(0), what=[], side=[])


def side_intervals(vr) -> dict[str, list[tuple[int, float, float]]]:
    """Per kind, (axle, start, end) intervals of one side.

    A linear side's pull intervals are those of its tire-load report (F_static + F_t ≤ 0)
    to the sample, taken from the traces already computed: the full report costs ~3 ms
    a side, on every slider move.
    """
    out: dict[str, list] = {kind: [] for kind in KINDS}
    sim = vr.simulation
    t = np.asarray(sim.t)
    for axle in (1, 2, 3):
        if vr.nonlinear:
            out["liftoff"] += [(axle, a, b) for a, b in runs(t, sim[f"contact{axle}"] == 0)]
            out["stop"] += [(axle, a, b) for a, b in runs(t, sim[f"F_bs{axle}"] != 0)]
        else:
            total = vr.static_loads.forces[axle - 1] + sim[f"F_t{axle}"]
            out["pulls"] += [(axle, a, b) for a, b in runs(t, total <= 0)]
    return out


class ContactStrip:
    """The strip figure and its three sources (lift-off, bump stop, linear tire pulls), drawn per side."""

    def __init__(self, x_range, parts: FigureParts | None = None):
        parts = parts if parts is not None else FigureParts()
        self.figure = make_figure("Tire contact and bump stops per axle (bars: when it happens)", "", x_range=x_range,
                                  y_range=Range1d(-0.6, 5.6), height=240, parts=parts,
                                  tooltips=[("", "@what"), ("from", "@left{0.000} s"), ("to", "@right{0.000} s")])
        self.figure.title.text_font_size = "10pt"
        self.figure.yaxis.ticker = FixedTicker(ticks=sorted(ROWS.values()))
        self.figure.ygrid.grid_line_alpha = 0.3
        self.figure.yaxis.major_label_overrides = {row: f"{slot} axle {axle}" for (slot, axle), row in ROWS.items()}
        # a faint band of the side's colour behind its three rows
        for slot, (bottom, top) in (("A", (2.5, 5.6)), ("B", (-0.6, 2.5))):
            self.figure.add_layout(BoxAnnotation(bottom=bottom, top=top, fill_color=SLOT_COLORS[slot], fill_alpha=0.06,
                                                 line_alpha=0, level="underlay", handles=parts.box_handles))
        self.sources = {kind: parts.source(_empty()) for kind in KINDS}
        #: (slot, kind) -> LegendItem; the legend lists those a side's model can show
        self.items: dict[tuple[str, str], LegendItem] = {}
        # BokehJS draws a legend swatch only for a renderer with data: each item also names a proxy
        # of one bar at NaN (never drawn), so a side's swatch shows before its first event
        proxy_source = parts.source(dict(y=np.full(1, np.nan), left=np.full(1, np.nan), right=np.full(1, np.nan)))
        for slot in ("A", "B"):
            colour = slot_color(slot, 0, 1)
            for kind, (label, alpha, hatch, _model) in KINDS.items():
                style = dict(height=0.7, fill_color=colour, line_color=colour, fill_alpha=alpha, hatch_pattern=hatch,
                             hatch_color=colour, hatch_alpha=0.9)
                # one source per kind (both sides' intervals), one renderer per side through a filter
                name = f"contact {kind}" if slot == "A" else f"contact {kind} B"
                r = add_glyph(self.figure, HBar, self.sources[kind], y="y", left="left", right="right",
                              view=CDSView(filter=GroupFilter(column_name="side", group=slot)), name=name, **style)
                proxy = add_glyph(self.figure, HBar, proxy_source, y="y", left="left", right="right", name=f"legend {kind} {slot}",
                                  **style)
                self.items[(slot, kind)] = LegendItem(label=f"{slot}: {SHORT[kind]}", renderers=[proxy, r])
        hover = next(tool for tool in self.figure.tools if isinstance(tool, HoverTool))
        hover.renderers = [item.renderers[1] for item in self.items.values()]
        # below the bars, not over them (the strip is short and the bars are the point): one row per side
        self.legends = {slot: outside_legend(self.figure, self._legend_items(slot, False), ncols=2, place="below")
                        for slot in ("A", "B")}
        self.summary = ""

    def _legend_items(self, slot: str, nonlinear: bool) -> list[LegendItem]:
        """A side's items of the kinds its model can show (the nonlinear lift-off and stops, or the linear pull)."""
        return [self.items[(slot, kind)] for kind, spec in KINDS.items() if spec[3] == ("nonlinear" if nonlinear else "linear")]

    def update(self, result) -> None:
        """Fill the sources from a result (only those whose intervals changed)."""
        data = {kind: _empty() for kind in KINDS}
        counts = []
        for slot, vr in (("A", result.a), ("B", result.b)):
            found = side_intervals(vr)
            for kind, intervals in found.items():
                d = data[kind]
                for axle, a, b in intervals:
                    d["y"] = np.append(d["y"], ROWS[(slot, axle)])
                    d["left"] = np.append(d["left"], a)
                    d["right"] = np.append(d["right"], b)
                    d["what"].append(f"{slot} ({vr.label}), axle {axle}: {KINDS[kind][0]}")
                    d["side"].append(slot)
                set_label(self.items[(slot, kind)], f"{side_name(slot, vr)}: {SHORT[kind]}")
            counts.append(f"{slot}: " + ", ".join(f"{len(v)} {TINY[k]}" for k, v in found.items() if v) if any(found.values())
                          else f"{slot}: none")
        for kind, src in self.sources.items():
            old = src.data
            # most slider moves change no interval: send nothing then
            if list(old["what"]) != data[kind]["what"] or not (np.array_equal(old["left"], data[kind]["left"])
                                                               and np.array_equal(old["right"], data[kind]["right"])):
                src.data = data[kind]
        for slot, vr in (("A", result.a), ("B", result.b)):
            items = self._legend_items(slot, vr.nonlinear)
            if list(self.legends[slot].items) != items:
                self.legends[slot].items = items
        self.summary = "; ".join(counts)
        # in the title, not a caption: a canvas redraw, no page reflow
        self.figure.title.text = f"Contact and stops · {self.summary}"


copyable(ContactStrip)  # it holds only its models and text: a prototype's copy (the time tab's) is its own
