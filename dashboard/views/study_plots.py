"""Figures of the Design study tab (dashboard/views/study.py): made once, each run changes only their sources.

Highlighting designs: a shared Bokeh ColumnDataSource selection, not ``hv.link_selections``.
Every figure here is a plain Bokeh figure built once, as in the other tabs (one look, the 2× PNG
export, legends outside the data), whose data a run replaces; ``link_selections`` would need HoloViews
elements re-rendered per update.  Each design is one row of one source, drawn by every glyph that
shows it: in the Pareto plots the A point, the B point (objective space) and the design point
(parameter space) of a design are one row, so brushing (box select) or tapping designs in one plot
highlights the same designs in the other, and on both sides.  A tap calls ``on_pick(values)`` with
the design under the pointer (the first, when several lie there: 8dof designs that differ only in
c_piv look alike), which the view applies to the sliders; a box selection only highlights.
"""

from __future__ import annotations

import math
import time
from functools import partial

import numpy as np
import panel as pn
from bokeh.models import (BasicTicker, BoxSelectTool, ColorBar, ColumnDataSource, CustomJSHover, FactorRange, HoverTool,
                          LegendItem, LinearColorMapper, Span, TapTool, Whisker)
from bokeh.events import SelectionGeometry
from bokeh.palettes import PuOr11, Viridis256
from bokeh.transform import dodge

from model import DERIVED_PARAMETERS, METRICS, SPECS_BY_NAME

from .style import DASH, SLOT_COLORS, WIDTH, FigureParts, make_figure, outside_legend, set_changed, set_label, slot_color

#: B − A: purple (B lower) to orange (B higher); neither side's blue nor red.
DIFF_PALETTE = tuple(PuOr11)
NAN_COLOR = "#d9d9d9"
#: Bars of the tornado: the parameters with the largest effect.
TORNADO_BARS = 15
#: Seconds within which a selection and a tap's geometry event belong together.
TAP_WINDOW = 0.5
#: Sobol bars: (column, slot, offset on the parameter's row, shade).
SOBOL_BARS = (("s1a", "A", 0.3, 1), ("sta", "A", 0.1, 0), ("s1b", "B", -0.1, 1), ("stb", "B", -0.3, 0))


def unit_of(name: str) -> str:
    """The unit of a metric or a study parameter."""
    if name in METRICS:
        return METRICS[name].unit
    if name in DERIVED_PARAMETERS:
        return DERIVED_PARAMETERS[name][0]
    return SPECS_BY_NAME[name].unit


def axis_label(name: str, prefix: str = "") -> str:
    return f"{prefix}{name} [{unit_of(name)}]"


def fmt(value, unit: str = "") -> str:
    """A number for the screen: thousands separated, 3 significant digits below 1000, 'n/a' when not finite."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        return "n/a"
    if not math.isfinite(value):
        return "n/a"
    text = f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3g}"
    return f"{text} {unit}" if unit not in ("", "-") else text


def texts(values, unit: str = "") -> list[str]:
    return [fmt(v, unit) for v in values]


def finite_span(*arrays) -> tuple[float, float]:
    """(low, high) of the finite values, widened when flat; (0, 1) when none."""
    values = np.concatenate([np.asarray(a, float).ravel() for a in arrays]) if arrays else np.zeros(0)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return 0.0, 1.0
    low, high = float(values.min()), float(values.max())
    if high - low <= 1e-12 * max(abs(low), abs(high), 1e-300):
        pad = 0.01 * abs(low) or 1.0
        return low - pad, high + pad
    return low, high


#: A hover readout of a number as :func:`fmt` writes it ('n/a' for NaN), in the browser: no text columns to send.
NUMBER_JS = """
if (value == null || !isFinite(value)) return 'n/a';
return Math.abs(value) >= 1000 ? Math.round(value).toLocaleString('en-US') : Number(value.toPrecision(3)).toString();
"""


def method_note(kind: str, uncertain: int) -> str:
    """What a method's plot shows (``uncertain``: how many parameters the local and Monte Carlo studies vary)."""
    return {
        "sweep": "Parameter 1 on a grid over its plausible range, everything else at the sliders' values.",
        "map": "Parameter 1 × parameter 2 on a grid over their plausible ranges, the rest at the sliders' values; "
               "the map shows A, B or B − A.",
        "pareto": "Random designs of parameters 1 and 2 (uniform over their plausible ranges); the fronts are the designs "
                  "no other design of that side beats in both metrics. Box-select designs in one plot to see them in the other.",
        "local": f"Elasticities ∂ln m/∂ln p of all {uncertain} parameters at the sliders' design (central differences "
                 "±0.1 %). A parameter whose value is 0 (c_piv, m_Ls) has no elasticity: its bar, marked 'per range', is "
                 "the change of ln m across its whole plausible range (linearized).",
        "sobol": "Sobol indices of parameters 1 and 2 over their plausible ranges: S1 the share of the metric's variance from "
                 "a parameter alone, ST with its interactions; N (samples, rounded to a power of 2) × 4 designs.",
        "monte_carlo": f"Every one of the {uncertain} estimated parameters drawn uniformly over its plausible range: B − A "
                       "on the same truck, and how often B is better.",
    }[kind]


def _hover(fig, renderers, tooltips, numbers=()) -> None:
    """Set the figure's hover readout; the columns in ``numbers`` are written as :func:`fmt` does."""
    hover = fig.select_one(HoverTool)
    hover.renderers, hover.tooltips = list(renderers), tooltips
    if numbers:
        formatter = CustomJSHover(code=NUMBER_JS)
        hover.formatters = {f"@{column}": formatter for column in numbers}


class StudyPlots:
    """The six plots of the Design study tab and their sources.

    ``on_pick(values)`` is called with {parameter: value} when a tap selects one design.
    """

    def __init__(self, on_pick):
        self._parts = FigureParts()  # the stateless models its figures share
        self.on_pick = on_pick
        self._build_sweep()
        self._build_map()
        self._build_pareto()
        self._build_tornado()
        self._build_sobol()
        self._build_mc()
        #: the study parameters of each tappable source's columns, set by each run
        self._picked_names: dict[int, tuple[str, ...]] = {}
        self._tapped = -math.inf  # when the last tap (a point selection) arrived
        self._pending = None  # a selection of several designs waiting to learn whether a tap made it
        for fig in (self.sweep_figure, self.map_figure, self.pareto_figure, self.pareto_space):
            fig.on_event(SelectionGeometry, self._geometry)

    # -- taps --------------------------------------------------------------------------------------
    def _tappable(self, source: ColumnDataSource) -> None:
        source.selected.on_change("indices", partial(self._selected, source))

    def _selected(self, source, attr, old, new) -> None:
        if not new or not self._picked_names.get(id(source)):
            self._pending = None
            return
        self._pending = (source, new[0], time.monotonic())
        if len(new) == 1 or time.monotonic() - self._tapped < TAP_WINDOW:  # one design, or a tap's several
            self._pick()

    def _geometry(self, event) -> None:
        # the browser sends a tap's selected indices and its geometry in either order: the later one picks
        if event.final and (event.geometry or {}).get("type") == "point":
            self._tapped = time.monotonic()
            if self._pending is not None and self._tapped - self._pending[2] < TAP_WINDOW:
                self._pick()

    def _pick(self) -> None:
        (source, i, _), self._pending, self._tapped = self._pending, None, -math.inf
        self.on_pick({name: float(source.data[column][i]) for name, column in self._picked_names[id(source)]})

    def _names(self, pairs, *sources) -> None:
        """Which study parameter each of the sources' columns holds; clears their selections (a new run)."""
        for source in sources:
            self._picked_names[id(source)] = tuple(pairs)
            if source.selected.indices:
                source.selected.indices = []

    # -- 1-D sweep -----------------------------------------------------------------------------------
    def _build_sweep(self) -> None:
        self.sweep_source = ColumnDataSource(dict(x=[], a=[], b=[], design=[]))
        fig = make_figure("1-D sweep", "metric", x_label="parameter", height=360, name="sweep", parts=self._parts)
        items, points = [], []
        for slot, column, marker in (("A", "a", "circle"), ("B", "b", "triangle")):
            style = dict(source=self.sweep_source, color=SLOT_COLORS[slot])
            line = fig.line("x", column, line_dash=DASH[slot], line_width=WIDTH[slot], name=f"{slot} sweep", **style)
            dots = fig.scatter("x", column, marker=marker, size=7, name=f"{slot} sweep points", selection_color="black",
                               nonselection_alpha=0.6, **style)
            points.append(dots)
            items.append(LegendItem(label=slot, renderers=[line, dots]))
        self.sweep_items = items
        outside_legend(fig, items)
        self.sweep_current = Span(location=0.0, dimension="height", line_color="#444444", line_dash="dotted", line_width=1.5)
        fig.add_layout(self.sweep_current)
        fig.add_tools(TapTool(renderers=points))
        _hover(fig, points, [("design", "@design"), ("value", "@x{custom}"), ("A", "@a{custom}"), ("B", "@b{custom}")],
               numbers=("x", "a", "b"))
        self.sweep_figure = fig
        self._tappable(self.sweep_source)

    def show_sweep(self, outcome) -> None:
        study, a, b = outcome.study, outcome.sides["A"], outcome.sides["B"]
        (p,), metric = study.parameters, study.metrics[0]
        unit = unit_of(metric)
        self._names([(p.name, "x")], self.sweep_source)
        fig = self.sweep_figure
        set_changed(self.sweep_source, dict(x=a[p.name].to_numpy(float), a=a[metric].to_numpy(float), b=b[metric].to_numpy(float),
                                            design=a.index.to_numpy()))
        fig.select_one(HoverTool).tooltips = [("design", "@design"), (axis_label(p.name), "@x{custom}"),
                                              (f"A [{unit}]", "@a{custom}"), (f"B [{unit}]", "@b{custom}")]
        fig.title.text = f"{metric} against {p.name} (dotted: the sliders' value), {outcome.road}"
        fig.xaxis.axis_label, fig.yaxis.axis_label = axis_label(p.name), axis_label(metric)
        for item, slot in zip(self.sweep_items, "AB"):
            set_label(item, f"{slot} {study.variants['AB'.index(slot)]}")

    # -- 2-D map -------------------------------------------------------------------------------------
    def _build_map(self) -> None:
        self.map_source = ColumnDataSource(dict(x=[], y=[], w=[], h=[], v=[], a=[], b=[], d=[], design=[]))
        self.map_mapper = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0, nan_color=NAN_COLOR)
        fig = make_figure("2-D map: press Run (×: the sliders' design)", "parameter 2", x_label="parameter 1", height=460,
                          name="map", parts=self._parts)
        cells = fig.rect("x", "y", width="w", height="h", source=self.map_source, name="map cells",
                         fill_color={"field": "v", "transform": self.map_mapper}, line_color=None,
                         selection_line_color="black", selection_line_width=2, nonselection_fill_alpha=1.0)
        self.map_cells = cells
        self.map_current_source = ColumnDataSource(dict(x=[0.0], y=[0.0]))
        fig.scatter("x", "y", source=self.map_current_source, marker="x", size=18, line_width=3, color="black",
                    name="current design")
        self.map_colorbar = ColorBar(color_mapper=self.map_mapper, ticker=BasicTicker(desired_num_ticks=8), width=14,
                                     title="", title_text_font_size="9pt", major_label_text_font_size="8pt")
        fig.add_layout(self.map_colorbar, "right")
        fig.add_tools(TapTool(renderers=[cells]))
        _hover(fig, [cells], [("design", "@design")], numbers=("x", "y", "a", "b", "d"))
        fig.grid.grid_line_color = None
        self.map_figure = fig
        self._tappable(self.map_source)

    def show_map(self, outcome, mode: str) -> None:
        study, a, b = outcome.study, outcome.sides["A"], outcome.sides["B"]
        (p, q), metric = study.parameters, study.metrics[0]
        unit = unit_of(metric)
        self._names([(p.name, "x"), (q.name, "y")], self.map_source)
        ma, mb = a[metric].to_numpy(float), b[metric].to_numpy(float)
        x, y = a[p.name].to_numpy(float), a[q.name].to_numpy(float)
        w, h = np.full(x.size, float(np.diff(p.grid())[0])), np.full(x.size, float(np.diff(q.grid())[0]))
        data = dict(x=x, y=y, w=w, h=h, a=ma, b=mb, d=mb - ma, design=a.index.to_numpy())
        self._map_shown = (study, outcome.road)
        set_changed(self.map_source, {**data, "v": self._colour(mode, data)})
        fig = self.map_figure
        fig.xaxis.axis_label, fig.yaxis.axis_label = axis_label(p.name), axis_label(q.name)
        hover = fig.select_one(HoverTool)
        hover.tooltips = [("design", "@design"), (axis_label(p.name), "@x{custom}"), (axis_label(q.name), "@y{custom}"),
                          (f"A [{unit}]", "@a{custom}"), (f"B [{unit}]", "@b{custom}"), (f"B − A [{unit}]", "@d{custom}")]

    def map_mode(self, mode: str) -> None:
        """Colour the map by A, B or B − A ("A", "B", "B − A") of the last map shown."""
        if getattr(self, "_map_shown", None) is not None:
            # held: Panel may run a widget's pending change without the document lock (a button event flushes it
            # first), and an unheld Bokeh change then fails ("_pending_writes should be non-None")
            with pn.io.hold():
                set_changed(self.map_source, {**self.map_source.data, "v": self._colour(mode, self.map_source.data)})

    def _colour(self, mode: str, data) -> np.ndarray:
        """The map's colour column for ``mode``; sets the colour scale, the colour bar's and the figure's titles."""
        study, road = self._map_shown
        metric = study.metrics[0]
        column = {"A": "a", "B": "b"}.get(mode, "d")
        values = np.asarray(data[column], float)
        if column == "d":  # symmetric about 0: B lower on one side, higher on the other
            finite = np.abs(values[np.isfinite(values)])
            top = float(finite.max()) if finite.size else 0.0
            if not top > 0:  # the same variant on both sides: no difference anywhere
                top = 1e-3 * max(abs(v) for v in finite_span(data["a"]))
            self.map_mapper.update(palette=list(DIFF_PALETTE), low=-top, high=top)
            label = f"B − A: {metric} [{unit_of(metric)}] (purple: B lower)"
        else:
            low, high = finite_span(data["a"], data["b"])  # one scale for A and B
            self.map_mapper.update(palette=list(Viridis256), low=low, high=high)
            label = f"{mode} {study.variants['AB'.index(mode)]}: {metric} [{unit_of(metric)}]"
        self.map_colorbar.title = label
        self.map_figure.title.text = (f"{label} over {study.parameters[0].name} × {study.parameters[1].name} "
                                      f"(×: the sliders' design), {road}")
        return values

    # -- Pareto ----------------------------------------------------------------------------------------
    def _build_pareto(self) -> None:
        self.pareto_source = ColumnDataSource(dict(xa=[], ya=[], xb=[], yb=[], p1=[], p2=[], design=[]))
        self.front_sources = {slot: ColumnDataSource(dict(x=[], y=[], p1=[], p2=[], design=[])) for slot in "AB"}
        fig = make_figure("Pareto", "metric 2", x_label="metric 1", height=420, name="pareto", parts=self._parts)
        space = make_figure("Designs", "parameter 2", x_label="parameter 1", height=420, name="pareto designs", parts=self._parts)
        items, taps, space_taps = [], [], []
        picked = dict(selection_color="black", selection_alpha=1.0, nonselection_alpha=0.15)
        for slot, marker in (("A", "circle"), ("B", "triangle")):
            color = SLOT_COLORS[slot]
            cloud = fig.scatter(f"x{slot.lower()}", f"y{slot.lower()}", source=self.pareto_source, marker=marker, size=5,
                                color=color, alpha=0.4, name=f"{slot} designs", **picked)
            front = self.front_sources[slot]
            line = fig.line("x", "y", source=front, color=color, line_dash=DASH[slot], line_width=WIDTH[slot],
                            name=f"{slot} front")
            dots = fig.scatter("x", "y", source=front, marker=marker, size=10, color=color, line_color="white",
                               name=f"{slot} front points", selection_line_color="black")
            ring = space.scatter("p1", "p2", source=front, marker=marker, size=11, fill_color=None, line_color=color,
                                 line_width=2, name=f"{slot} front designs")
            items += [LegendItem(label=f"{slot} designs", renderers=[cloud]),
                      LegendItem(label=f"{slot} front", renderers=[line, dots, ring])]
            taps += [cloud, dots]
            space_taps.append(ring)
        cloud = space.scatter("p1", "p2", source=self.pareto_source, size=5, color="#7f7f7f", name="designs", **picked)
        space_taps.insert(0, cloud)
        self.pareto_items = items
        outside_legend(fig, items, ncols=4)
        for f, renderers in ((fig, taps), (space, space_taps)):
            f.add_tools(TapTool(renderers=renderers), BoxSelectTool(renderers=renderers))
        _hover(fig, [r for r in taps if r.name.endswith("front points")],  # the clouds' stacks would fill the screen
               [("design", "@design"), ("metric 1", "$x{0.0000}"), ("metric 2", "$y{0.0000}")])
        _hover(space, space_taps, [("design", "@design"), ("parameter 1", "@p1{custom}"), ("parameter 2", "@p2{custom}")],
               numbers=("p1", "p2"))
        self.pareto_figure, self.pareto_space = fig, space
        for source in (self.pareto_source, *self.front_sources.values()):
            self._tappable(source)

    def show_pareto(self, outcome) -> None:
        study, a, b = outcome.study, outcome.sides["A"], outcome.sides["B"]
        (p, q), (m1, m2) = study.parameters, study.metrics[:2]
        self._names([(p.name, "p1"), (q.name, "p2")], self.pareto_source, *self.front_sources.values())
        set_changed(self.pareto_source, dict(xa=a[m1].to_numpy(float), ya=a[m2].to_numpy(float), xb=b[m1].to_numpy(float),
                                             yb=b[m2].to_numpy(float), p1=a[p.name].to_numpy(float), p2=a[q.name].to_numpy(float),
                                             design=a.index.to_numpy()))
        for slot, front in outcome.fronts.items():
            front = front.sort_values(m1)
            set_changed(self.front_sources[slot], dict(x=front[m1].to_numpy(float), y=front[m2].to_numpy(float),
                                                       p1=front[p.name].to_numpy(float), p2=front[q.name].to_numpy(float),
                                                       design=front.index.to_numpy()))
        fig, space = self.pareto_figure, self.pareto_space
        fig.select_one(HoverTool).tooltips = [("design", "@design"), (axis_label(m1), "$x{0.0000}"),
                                              (axis_label(m2), "$y{0.0000}")]
        space.select_one(HoverTool).tooltips = [("design", "@design"), (axis_label(p.name), "@p1{custom}"),
                                                (axis_label(q.name), "@p2{custom}")]
        fig.title.text = f"{m1} vs {m2} of {len(a):,} designs; the non-dominated fronts (large markers), {outcome.road}"
        fig.xaxis.axis_label, fig.yaxis.axis_label = axis_label(m1), axis_label(m2)
        space.title.text = f"The same designs in {p.name} × {q.name} (rings: on a front); box-select to highlight"
        space.xaxis.axis_label, space.yaxis.axis_label = axis_label(p.name), axis_label(q.name)
        for index, slot in enumerate("AB"):
            variant = study.variants[index]
            set_label(self.pareto_items[2 * index], f"{slot} {variant}")
            set_label(self.pareto_items[2 * index + 1], f"{slot} {variant} front")

    # -- tornado (local elasticities) -----------------------------------------------------------------
    def _build_tornado(self) -> None:
        self.tornado_source = ColumnDataSource(dict(param=[], a=[], b=[], ta=[], tb=[]))  # ta, tb: 'n/a' where not finite
        self.tornado_range = FactorRange(factors=["-"])
        fig = make_figure("Local sensitivity", "parameter", x_label="elasticity [-]", y_range=self.tornado_range,
                          height=520, name="tornado", parts=self._parts)
        items = []
        for slot, column, offset in (("A", "a", 0.18), ("B", "b", -0.18)):
            bars = fig.hbar(y=dodge("param", offset, range=self.tornado_range), right=column, height=0.34,
                            source=self.tornado_source, color=SLOT_COLORS[slot], name=f"{slot} elasticity",
                            hatch_pattern=None if slot == "A" else "/", hatch_color="white", hatch_alpha=0.6)
            items.append(LegendItem(label=slot, renderers=[bars]))
        self.tornado_items = items
        outside_legend(fig, items)
        fig.add_layout(Span(location=0.0, dimension="height", line_color="#444444", line_width=1))
        _hover(fig, [r for item in items for r in item.renderers], [("parameter", "@param"), ("A", "@ta"), ("B", "@tb")])
        fig.ygrid.grid_line_color = None
        self.tornado_figure = fig
        self.tornado_note = ""

    def show_tornado(self, outcome) -> None:
        study, summary, metric = outcome.study, outcome.summary, outcome.study.metrics[0]
        rows = summary[summary["metric"] == metric]
        names = [p.name for p in study.parameters]
        values = {}
        for slot, variant in zip("AB", study.variants):
            side = rows[rows["variant"] == variant].set_index("parameter").reindex(names)
            values[slot] = np.where(side["kind"] == "per range", side["per_range"], side["elasticity"]).astype(float)
        kinds = rows[rows["variant"] == study.variants[0]].set_index("parameter").reindex(names)["kind"]
        labels = [f"{n} (per range)" if k == "per range" else n for n, k in zip(names, kinds)]
        size = np.fmax(np.nan_to_num(np.abs(values["A"])), np.nan_to_num(np.abs(values["B"])))
        order = np.argsort(-size, kind="stable")[:TORNADO_BARS][::-1]  # the largest at the top
        shown = [labels[i] for i in order]
        with_nan = {slot: values[slot][order] for slot in "AB"}
        self.tornado_range.factors = shown or ["-"]
        set_changed(self.tornado_source, dict(param=shown, a=np.nan_to_num(with_nan["A"]), b=np.nan_to_num(with_nan["B"]),
                                              ta=texts(with_nan["A"]), tb=texts(with_nan["B"])))
        rest = np.sort(size)[::-1][TORNADO_BARS:] if size.size > TORNADO_BARS else np.zeros(0)
        self.tornado_note = (f"The {len(shown)} largest of {len(names)} parameters; the others have |value| ≤ "
                             f"{fmt(rest.max())}." if rest.size else "")
        fig = self.tornado_figure
        fig.title.text = f"Local sensitivity of {metric} at the sliders' design: ∂ln {metric}/∂ln p, {outcome.road}"
        fig.xaxis.axis_label = f"elasticity of {metric} [-] (% change of {metric} per % change of the parameter)"
        for item, slot, variant in zip(self.tornado_items, "AB", study.variants):
            set_label(item, f"{slot} {variant}")

    # -- Sobol ----------------------------------------------------------------------------------------------
    def _build_sobol(self) -> None:
        columns = {}
        for column, *_ in SOBOL_BARS:
            columns.update({column: [], f"{column}_lo": [], f"{column}_hi": [], f"{column}_t": []})
        self.sobol_source = ColumnDataSource(dict(param=[], **columns))
        self.sobol_range = FactorRange(factors=["-"])
        fig = make_figure("Sobol indices", "parameter", x_label="Sobol index [-]", y_range=self.sobol_range, height=360,
                          name="sobol", parts=self._parts)
        items = []
        for column, slot, offset, shade in SOBOL_BARS:
            y = dodge("param", offset, range=self.sobol_range)
            kind = "S1" if column.startswith("s1") else "ST"
            bars = fig.hbar(y=y, right=column, height=0.18, source=self.sobol_source, color=slot_color(slot, shade, 2),
                            name=f"{slot} {kind}")
            fig.add_layout(Whisker(source=self.sobol_source, base=y, lower=f"{column}_lo", upper=f"{column}_hi",
                                   dimension="width", line_color="#333333", line_width=1.2))
            for end in ("lo", "hi"):  # invisible: the automatic x range takes in the whiskers (an annotation does not)
                fig.scatter(f"{column}_{end}", y, source=self.sobol_source, alpha=0.0, size=1, name=f"{slot} {kind} {end}")
            items.append(LegendItem(label=f"{slot} {kind}", renderers=[bars]))
        self.sobol_items = items
        outside_legend(fig, items, ncols=4)
        fig.add_layout(Span(location=0.0, dimension="height", line_color="#444444", line_width=1))
        _hover(fig, [r for item in items for r in item.renderers],
               [("parameter", "@param"), ("A S1", "@s1a_t"), ("A ST", "@sta_t"), ("B S1", "@s1b_t"), ("B ST", "@stb_t")])
        fig.ygrid.grid_line_color = None
        self.sobol_figure = fig

    def show_sobol(self, outcome) -> None:
        study, summary, metric = outcome.study, outcome.summary, outcome.study.metrics[0]
        names = [p.name for p in study.parameters]
        rows = summary[summary["metric"] == metric]
        data = {"param": names[::-1]}  # the first parameter at the top
        for column, slot, _, _ in SOBOL_BARS:
            side = rows[rows["variant"] == study.variants["AB".index(slot)]].set_index("parameter").reindex(names[::-1])
            kind = "S1" if column.startswith("s1") else "ST"
            value, conf = side[kind].to_numpy(float), side[f"{kind}_conf"].to_numpy(float)
            data[column] = np.nan_to_num(value)
            data[f"{column}_lo"] = np.nan_to_num(value - conf)
            data[f"{column}_hi"] = np.nan_to_num(value + conf)
            data[f"{column}_t"] = [f"{fmt(v)} ± {fmt(c)}" for v, c in zip(value, conf)]
        self.sobol_range.factors = data["param"]
        set_changed(self.sobol_source, data)
        fig = self.sobol_figure
        fig.title.text = (f"Sobol indices of {metric} over the plausible ranges (whiskers: 95 % confidence), "
                          f"{outcome.done:,} designs, {outcome.road}")
        for item, (column, slot, _, _) in zip(self.sobol_items, SOBOL_BARS):
            set_label(item, f"{slot} {study.variants['AB'.index(slot)]} {'S1' if column.startswith('s1') else 'ST'}")

    # -- Monte Carlo ----------------------------------------------------------------------------------------
    def _build_mc(self) -> None:
        self.mc_source = ColumnDataSource(dict(left=[], right=[], top=[], range=[]))
        fig = make_figure("Monte Carlo: B − A", "designs", x_label="B − A", height=340, name="monte carlo", parts=self._parts)
        bars = fig.quad(left="left", right="right", bottom=0, top="top", source=self.mc_source, fill_color="#8073ac",
                        line_color="white", name="B − A")
        fig.add_layout(Span(location=0.0, dimension="height", line_color="black", line_width=2))
        _hover(fig, [bars], [("B − A", "@range"), ("designs", "@top")])
        self.mc_figure = fig

    def show_mc(self, outcome) -> str:
        """Draw the histogram of B − A; returns the text of P(B better) and the spread."""
        study, metric = outcome.study, outcome.study.metrics[0]
        spec, unit = METRICS[metric], unit_of(metric)
        a, b = outcome.sides["A"][metric].to_numpy(float), outcome.sides["B"][metric].to_numpy(float)
        diff = (b - a)[np.isfinite(a) & np.isfinite(b)]
        if diff.size:
            bins = int(np.clip(np.sqrt(diff.size), 10, 60))
            counts, edges = np.histogram(diff, bins=bins)
        else:
            counts, edges = np.zeros(0, int), np.zeros(1)
        set_changed(self.mc_source, dict(left=edges[:-1], right=edges[1:], top=counts,
                                         range=[f"{fmt(lo)} … {fmt(hi)} {unit}" for lo, hi in zip(edges[:-1], edges[1:])]))
        fig = self.mc_figure
        a_name, b_name = study.variants
        fig.title.text = f"Monte Carlo: B {b_name} − A {a_name} of {metric} on the same {diff.size:,} designs, {outcome.road}"
        fig.xaxis.axis_label = axis_label(metric, "B − A: ")
        row = outcome.summary[outcome.summary["metric"] == metric].iloc[0]
        p, se = float(row["p_b_better"]), float(row["p_b_better_se"])
        if spec.sense and math.isfinite(p):
            better = "lower" if spec.sense == "min" else "higher"
            head = (f"**P(B better) = {p:.2f} ± {se:.2f}** (B {b_name} better = a {better} {metric} than A {a_name} on the "
                    f"same truck; ± one standard error)")
        else:
            head = f"**P(B better): not defined**: {metric} ({spec.label}) has no better direction"
        spread = (f"B − A: mean {fmt(row['B-A mean'], unit)}, median {fmt(row['B-A median'], unit)}, "
                  f"90 % of designs between {fmt(row['B-A p5'], unit)} and {fmt(row['B-A p95'], unit)}.")
        failed = (f" {int(row['n_failed']):,} designs could not be evaluated (an undamped mode) and are left out."
                  if row["n_failed"] else "")
        return f"{head}. {spread}{failed}"

    # -- the sliders' design ----------------------------------------------------------------------------------
    def set_current(self, values: dict, sweep_parameter: str | None, map_parameters: tuple | None) -> None:
        """Mark the sliders' design: the sweep's dotted line and the map's ×."""
        if sweep_parameter in values:
            self.sweep_current.location = float(values[sweep_parameter])
        if map_parameters and all(n in values for n in map_parameters):
            set_changed(self.map_current_source, dict(x=[float(values[map_parameters[0]])], y=[float(values[map_parameters[1]])]))
