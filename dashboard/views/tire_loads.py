"""Dynamic tire force per axle for both sides (A blue solid, B red dashed): the tandem's load equalization."""

from __future__ import annotations

import panel as pn
from bokeh.models import ColumnDataSource, LegendItem, Range1d

from .base import TabView
from .style import (DASH, SLOT_COLORS, WIDTH, decimate_minmax, empty_trace, make_figure, outside_legend, set_changed,
                    set_label, side_name, span_zero_line, zero_line)


class TireLoadsView(TabView):
    """F_t1..F_t3 (N, + = more compression), A solid vs B dashed, and a summary table."""

    def __init__(self, **params):
        super().__init__(**params)
        self.x_range = Range1d(0, self.state.duration)
        self.sources: dict[tuple[str, str], ColumnDataSource] = {}
        self.figures = []
        #: (LegendItem, slot, what) of every line: renamed from each result
        self.items: list[tuple[LegendItem, str, str]] = []
        for axle in (1, 2, 3):
            out = f"F_t{axle}"
            fig = make_figure(f"Axle {axle} dynamic tire force {out} (+ = compression)", "F [N]", x_range=self.x_range, height=240,
                              parts=self.parts)
            self._add_lines(fig, out, out)
        # the rear-axle difference shows the equalization directly
        diff = make_figure("Rear load sharing F_t2 − F_t3 (0 = equal)", "ΔF [N]", x_range=self.x_range, height=240,
                           parts=self.parts)
        self._add_lines(diff, "dF23", "F_t2 − F_t3")
        self.table = pn.pane.HTML("", sizing_mode="stretch_width")
        self.state.param.watch(self.schedule, ["result"])
        self.schedule()

    def _add_lines(self, fig, key: str, what: str) -> None:
        items = []
        for slot in ("A", "B"):
            src = empty_trace()
            self.sources[(slot, key)] = src
            name = f"{slot} F_t2 - F_t3" if key == "dF23" else f"{slot} {key}"
            r = fig.line("x", "y", source=src, color=SLOT_COLORS[slot], line_dash=DASH[slot], line_width=WIDTH[slot], name=name)
            item = LegendItem(label=f"{slot}: {what}", renderers=[r])
            items.append(item)
            self.items.append((item, slot, what))
        outside_legend(fig, items, ncols=2)
        self.figures.append(fig)
        self.zero = zero_line(self.figures, 0.0, self.state.duration)

    def _update(self, *_):
        result = self.state.result
        if result is None:
            return
        slots = {"A": result.a, "B": result.b}
        rows = []
        with pn.io.hold():
            for (slot, out), src in self.sources.items():
                sim = slots[slot].simulation
                y = sim["F_t2"] - sim["F_t3"] if out == "dF23" else sim[out]
                x, y = decimate_minmax(result.t, y)
                set_changed(src, dict(x=x, y=y))
            for item, slot, what in self.items:
                set_label(item, f"{side_name(slot, slots[slot])}: {what}")
            reports = self.state.tire_loads()
            for slot, vr in slots.items():
                rep = reports[vr.label]
                cells = [f"<td>{rep.static[i] / 1e3:.1f}</td><td>{rep.dynamic_rms[i] / 1e3:.2f}</td>"
                         f"<td>{rep.dynamic_min[i] / 1e3:.2f} / {rep.dynamic_max[i] / 1e3:.2f}</td>" for i in range(3)]
                d23 = rep.imbalance_dynamic_rms * 0.5 * (rep.static[1] + rep.static[2])
                rows.append(f"<tr><th style='color:{SLOT_COLORS[slot]}'>{slot}: {vr.label}</th>{''.join(cells)}<td>{d23 / 1e3:.2f}</td></tr>")
            head = "".join(f"<th>static {a} [kN]</th><th>r.m.s. dyn. {a} [kN]</th><th>min / max dyn. {a} [kN]</th>" for a in (1, 2, 3))
            self.table.object = (
                "<table class='loads'><tr><th></th>" + head + "<th>r.m.s. F_t2 − F_t3 [kN]</th></tr>" + "".join(rows) + "</table>"
                "<p style='font-size:9pt'>Static loads from gravity through the model's static equilibrium. A nonlinear side's "
                "tire cannot pull: while it is off the road its dynamic force is −static (total zero). "
                + " ".join(vr.static_loads.note for vr in result.variants.values() if vr.static_loads.note) + "</p>"
            )
            self.x_range.update(start=float(result.t[0]), end=float(result.t[-1]))
            span_zero_line(self.zero, result.t)

    def __panel__(self):
        return pn.Column(self.table, pn.GridBox(*self.figures, ncols=2, sizing_mode="stretch_width"), sizing_mode="stretch_width")
