"""Shared look of every plot: figures, side colours and dashes, legends outside the data, 2× PNG export, decimation.

Side A is blue and solid, side B red and dashed, in every plot; a plot with several
outputs per side draws them in shades of the side's colour (:func:`slot_color`).
Legends sit outside the plot area (above it, in rows of A/B pairs) and name the side's
variant ("A 8dof: z_ch"); views rename their items from each result with :func:`set_label`.
"""

from __future__ import annotations

import base64
import html
from typing import NamedTuple

import numpy as np
import panel as pn
from bokeh.models import (AllIndices, AllLabels, BasicTicker, BasicTickFormatter, BoxZoomTool, CategoricalAxis,
                          CategoricalScale, CategoricalTicker, CategoricalTickFormatter, CDSView, ColumnDataSource, CustomAction,
                          CustomJS, DataRange1d, Div, FactorRange, Grid, HoverTool, Legend, Line, LinearAxis, LinearScale, LogAxis,
                          LogScale, LogTicker, LogTickFormatter, PanTool, Plot, ResetTool, Title, Toolbar, UnionRenderers,
                          WheelZoomTool)
from bokeh.models.annotations.geometry import DEFAULT_BOX_ANNOTATION_HANDLES
from bokeh.models.tools import DEFAULT_BOX_ZOOM_OVERLAY
from bokeh.plotting import figure

from ..kit import Message
from ..reuse import copyable
from .palette import BODY_COLORS, PART_COLORS, ROAD_COLORS, SLOT_COLORS, SLOT_SHADES, slot_color  # noqa: F401  (re-exported)

DASH = {"A": "solid", "B": "dashed"}
#: The thin y = 0 reference line of the time plots.
ZERO_COLOR = "#9e9e9e"
WIDTH = {"A": 2.0, "B": 2.4}
#: Resolution factor of the toolbar's PNG export, whatever the screen's devicePixelRatio.
PNG_SCALE = 2


class Caption(Message):
    """A one-paragraph caption as a plain Bokeh ``Div``: an update sends its text and nothing else.

    A Markdown pane re-renders through Panel's design system and sets its stylesheets
    again, which makes Bokeh walk the whole document's model graph: ~10 ms of every
    slider update for one line of text.  ``object`` takes the captions' markdown,
    which is text with **bold** spans.
    """

    def __init__(self, text: str = "", margin=(0, 10)):
        super().__init__(Div(text="", margin=margin, sizing_mode="stretch_width"), text)

    @property
    def div(self) -> Div:
        return self.model

    @staticmethod
    def render(text: str) -> str:
        parts = html.escape(text).split("**")
        return "".join(f"<b>{p}</b>" if i % 2 else p for i, p in enumerate(parts))

    def __panel__(self):
        return pn.pane.Bokeh(self.div, sizing_mode="stretch_width", margin=0)


def color_of(output: str) -> str:
    """Colour of an output by the body it belongs to (z_w2 → wheel 2, a_z_s → seat...).

    Kept for views that colour by body; the comparison plots colour by side (:func:`slot_color`).
    """
    name = output.split("_", 1)[1] if output.startswith(("v_", "a_")) else output
    for key in ("w1", "w2", "w3"):
        if key in name:
            return BODY_COLORS[key]
    if name.startswith("F_t"):
        return BODY_COLORS["w" + name[-1]]
    if name in ("z_ch", "th_ch") or name.startswith("z_ch_"):
        return BODY_COLORS["ch"]
    if name in ("z_c", "th_c"):
        return BODY_COLORS["c"]
    if name == "z_s":
        return BODY_COLORS["s"]
    if name.startswith("u"):
        return BODY_COLORS["road"]
    return BODY_COLORS["b"]


def side_name(slot: str, vr) -> str:
    """How a legend names a side: its slot and the side's label, e.g. "B 9dof nonlinear"."""
    return f"{slot} {vr.label}" if vr is not None else slot


def set_label(item, text: str) -> None:
    """Rename a LegendItem (sent to the browser only when the text changed)."""
    try:
        same = item.label["value"] == text  # a bokeh Value (or dict) {"value": text}
    except (KeyError, TypeError):
        same = False
    if not same:
        item.label = {"value": text}


def outside_legend(fig, items, ncols: int = 2, place: str = "above", **kwargs) -> Legend:
    """A clickable (hide) legend in a side panel of ``fig``: never over the data.

    Above the plot, horizontal, ``ncols`` items a row: with items in A/B pairs and
    ``ncols=2`` each row is one output, A beside B.
    """
    style = dict(orientation="horizontal", ncols=ncols, click_policy="hide", location="bottom_left" if place == "above" else "top_left",
                 label_text_font_size="8pt", glyph_width=22, glyph_height=12, label_standoff=4, spacing=8,
                 padding=0, margin=1, border_line_alpha=0, background_fill_alpha=0,
                 inactive_fill_color="#ffffff", inactive_fill_alpha=0.7)
    style.update(kwargs)
    legend = Legend(items=list(items), **style)
    fig.add_layout(legend, place)
    return legend


# -- PNG export at 2× ----------------------------------------------------------------------------------
#: BokehJS exports a plot with ``PlotView.export("png")``: a new CanvasLayer whose pixel ratio is
#: ``window.devicePixelRatio`` when it is built, into which the plot repaints itself (vector, at that
#: ratio).  The action below sets devicePixelRatio to the scale for the duration of that synchronous
#: call, so the plot is re-rendered at 2×, not upscaled.  The legend is DOM-based in Bokeh 3.9: its
#: glyph swatches are small canvases that the export copies as they are, so they are repainted at the
#: scale first and back at the screen's ratio after.
_PNG_JS = """
// a CustomJS function body (no ES module: nothing is imported from a blob URL); args: figure, scale
const view = cb_context.index.find_one(figure)
if (view == null) {
  console.warn("PNG export: no view of", figure)
  return
}
const legends = [...view.renderer_views.values()].filter((v) => typeof v._paint_glyphs === "function")
const own = Object.getOwnPropertyDescriptor(window, "devicePixelRatio")
let layer
try {
  Object.defineProperty(window, "devicePixelRatio", {value: scale, configurable: true, writable: true})
  for (const legend of legends) legend._paint_glyphs()
  layer = view.export("png", true)
} finally {
  if (own !== undefined) Object.defineProperty(window, "devicePixelRatio", own)
  else delete window.devicePixelRatio
  for (const legend of legends) legend._paint_glyphs()
}
const title = (figure.title != null && figure.title.text) ? figure.title.text : "plot"
const stem = title.normalize("NFKD").replace(/[^A-Za-z0-9_]+/g, "-").replace(/^-+|-+$/g, "").slice(0, 60) || "plot"
layer.to_blob().then((blob) => {
  const url = URL.createObjectURL(blob)
  const link = document.createElement("a")
  link.href = url
  link.download = `tandem-ride-${stem}@${scale}x.png`
  document.body.appendChild(link)
  link.click()
  link.remove()
  setTimeout(() => URL.revokeObjectURL(url), 30000)
})
"""
_ICON_SVG = (
    "<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 24 24'>"
    "<path d='M12 2v9M8 7.5l4 4 4-4M4 14v2h16v-2' fill='none' stroke='#555' stroke-width='2' "
    "stroke-linecap='round' stroke-linejoin='round'/>"
    "<text x='12' y='23.5' text-anchor='middle' font-family='Arial,Helvetica,sans-serif' font-weight='bold' "
    "font-size='8.5' fill='#555'>2×</text></svg>"
)
PNG_ICON = "data:image/svg+xml;base64," + base64.b64encode(_ICON_SVG.encode()).decode()
PNG_DESCRIPTION = "Save PNG (2×)"


def _png_action(fig, scale: int) -> CustomAction:
    return CustomAction(icon=PNG_ICON, description=PNG_DESCRIPTION, name="png2x",
                        callback=CustomJS(args=dict(figure=fig, scale=scale), code=_PNG_JS, module=False))


def add_png_export(fig, scale: int = PNG_SCALE) -> CustomAction:
    """Add a toolbar action to ``fig`` that downloads it as a PNG re-rendered at ``scale`` × its CSS size.

    Independent of the screen's devicePixelRatio (1 on a projector): a 900×300 px plot
    gives an 1800×600 PNG.  Returns the action (idempotent: a second call returns the first).
    """
    for tool in fig.tools:
        if isinstance(tool, CustomAction) and tool.description == PNG_DESCRIPTION:
            return tool
    action = _png_action(fig, scale)
    fig.add_tools(action)
    return action


class _AxisKind(NamedTuple):
    """The models bokeh.plotting picks for an axis kind, and its ticker's settings."""

    scale: type
    axis: type
    ticker: type
    formatter: type
    ticker_props: dict


_AXES = {
    "linear": _AxisKind(LinearScale, LinearAxis, BasicTicker, BasicTickFormatter, {}),
    "log": _AxisKind(LogScale, LogAxis, LogTicker, LogTickFormatter, {"num_minor_ticks": 10}),
    "categorical": _AxisKind(CategoricalScale, CategoricalAxis, CategoricalTicker, CategoricalTickFormatter, {}),
}


class FigureParts:
    """The stateless models that the figures of one view share.

    A ``bokeh.plotting.figure`` makes its own scales, tickers, tick formatters and label
    policies, and each line its own row filter and selection policy: 16 of a one-output
    time plot's 47 models, none of which holds state (BokehJS copies a scale for each plot,
    and a ticker or formatter computes from its arguments).  Each costs server CPU to make,
    walk and send in every new session, and the browser as much to build.  A view's
    figures always live in one document; never share parts between views (Bokeh refuses a
    model in two documents).
    """

    def __init__(self) -> None:
        self._made: dict[tuple[str, str], object] = {}
        self.labels = AllLabels()
        self.rows = AllIndices()
        self.selection_policy = UnionRenderers()
        self.box_handles = DEFAULT_BOX_ANNOTATION_HANDLES()

    def _shared(self, kind: str, role: str):
        """The view's one model of ``role`` ("scale", "ticker", "formatter") for axes of ``kind``."""
        key = (kind, role)
        if key not in self._made:
            spec = _AXES[kind]
            self._made[key] = getattr(spec, role)(**(spec.ticker_props if role == "ticker" else {}))
        return self._made[key]

    def scale(self, kind: str):
        return self._shared(kind, "scale")

    def axis(self, kind: str, label: str, **props):
        """A new axis of ``kind`` ("linear", "log", "categorical") with the shared ticker, formatter and label policy."""
        if label:
            props["axis_label"] = label
        return _AXES[kind].axis(ticker=self._shared(kind, "ticker"), formatter=self._shared(kind, "formatter"),
                                major_label_policy=self.labels, **props)

    def source(self, data: dict) -> ColumnDataSource:
        """A new data source with the shared selection policy."""
        return ColumnDataSource(data=data, selection_policy=self.selection_policy)

    def view(self) -> CDSView:
        """A renderer's view of all its source's rows (a view is per renderer: BokehJS keeps its indices on it)."""
        return CDSView(filter=self.rows)

    def box_zoom(self) -> BoxZoomTool:
        """A box zoom tool (its overlay is per tool: each plot draws its own drag box)."""
        overlay = DEFAULT_BOX_ZOOM_OVERLAY()  # Bokeh's default overlay, made as bokeh.plotting makes it
        overlay.handles = self.box_handles
        return BoxZoomTool(dimensions="both", overlay=overlay)  # as bokeh.plotting makes "box_zoom"


copyable(FigureParts)  # a prototype's copy (dashboard.reuse) has its own parts


#: The hover readout of a plot's lines: the line's name and the point under the mouse.
TOOLTIPS = [("", "$name"), ("x", "@x{0.000}"), ("y", "@y{0.0000}")]


def _axis_kind(rng, axis_type: str) -> str:
    return "categorical" if isinstance(rng, FactorRange) else axis_type


def make_figure(title: str, y_label: str, x_label: str = "t [s]", x_range=None, height: int = 230, *,
                parts: FigureParts | None = None, x_axis_type: str = "linear", y_range=None, tooltips=TOOLTIPS,
                **kwargs) -> figure:
    """A figure with the project's defaults, a hover readout and the 2× PNG export.

    The tools are pan, x-wheel zoom (active), box zoom, 2× PNG, reset and hover (with
    ``tooltips``).  ``parts`` are the view's shared stateless models (:class:`FigureParts`);
    without them the figure has its own.  A range not given fits the data in the browser
    and is never sent back (BokehJS would send every new start and end, which the server
    never reads).
    The figure is the one ``bokeh.plotting.figure(...)`` makes with these options, with
    every model given at construction: Bokeh's makes a default scale, range, title and
    toolbar and then replaces each.
    """
    parts = parts if parts is not None else FigureParts()
    x_range = x_range if x_range is not None else DataRange1d(syncable=False)
    y_range = y_range if y_range is not None else DataRange1d(syncable=False)
    x_kind, y_kind = _axis_kind(x_range, x_axis_type), _axis_kind(y_range, "linear")
    x_axis, y_axis = parts.axis(x_kind, x_label), parts.axis(y_kind, y_label)
    wheel = WheelZoomTool(dimensions="width")
    # the PNG action right after the gestures (before reset), and no logo: on short plots the
    # toolbar overflows into its "⋯" menu from the end
    png = _png_action(None, PNG_SCALE)  # its figure is set once the figure exists
    tools = [PanTool(), wheel, parts.box_zoom(), png, ResetTool(),
             HoverTool(tooltips=tooltips, mode="mouse")]
    fig = figure.__new__(figure)  # bokeh.plotting's figure (its glyph methods), built as the Plot it is
    Plot.__init__(fig, title=Title(text=title, text_font_size="11pt"), height=height, sizing_mode="stretch_width",
                  x_range=x_range, y_range=y_range, x_scale=parts.scale(x_kind), y_scale=parts.scale(y_kind),
                  below=[x_axis], left=[y_axis], center=[Grid(dimension=0, axis=x_axis), Grid(dimension=1, axis=y_axis)],
                  toolbar=Toolbar(tools=tools, active_scroll=wheel, logo=None), toolbar_location="right", **kwargs)
    png.callback.args = {**png.callback.args, "figure": fig}
    share_parts(fig, parts)
    return fig


def share_parts(fig, parts: FigureParts) -> None:
    """Give the renderers that :func:`add_glyph` adds to ``fig`` the row filter of ``parts`` (make_figure does this)."""
    fig._figure_parts = parts


def add_glyph(fig, glyph_class, source, *, name: str | None = None, view=None, **kwargs):
    """``fig.<glyph>(..., source=source)`` without the glyph's selected, unselected and muted copies.

    A figure's glyph methods build the glyph three times, two of a plain renderer's
    five models; these views never select or mute, so the browser derives those
    looks itself ("auto").  ``color`` and ``alpha`` set every visual the glyph has,
    as in the glyph methods; prefixed properties (``line_color``) override them.
    """
    props = glyph_class.properties()
    common = {key: kwargs.pop(key) for key in ("color", "alpha") if key in kwargs}
    shared = {f"{prefix}{key}": value for key, value in common.items()
              for prefix in ("line_", "fill_", "hatch_", "text_") if f"{prefix}{key}" in props}
    renderer = {"name": name} if name is not None else {}
    parts = getattr(fig, "_figure_parts", None)
    if view is not None or parts is not None:
        renderer["view"] = view if view is not None else parts.view()
    return fig.add_glyph(source, glyph_class(**{**shared, **kwargs}), **renderer)


def zero_line(figures, x0: float = 0.0, x1: float = 1.0) -> ColumnDataSource:
    """A thin grey y = 0 line in each figure, from one source (update its x when the run's span changes).

    A reference for the eye, and data that keeps every figure's automatic y range
    defined: without it BokehJS warns "could not set initial ranges" for a figure
    whose lines are empty (8dof: no th_b) or are laid out while their tab is hidden.
    """
    source = ColumnDataSource(dict(x=[float(x0), float(x1)], y=[0.0, 0.0]))
    for fig in figures:
        add_glyph(fig, Line, source, x="x", y="y", line_color=ZERO_COLOR, line_width=0.8, name="zero")
    return source


def span_zero_line(source: ColumnDataSource, t) -> None:
    """Stretch a :func:`zero_line` over the run's time span ``t[0]..t[-1]``."""
    set_changed(source, dict(x=[float(t[0]), float(t[-1])], y=[0.0, 0.0]))


def empty_trace(parts: FigureParts | None = None) -> ColumnDataSource:
    """A line's data source, empty until the first result arrives (with ``parts``' selection policy if given)."""
    data = dict(x=np.zeros(0, np.float32), y=np.zeros(0, np.float32))
    return parts.source(data) if parts is not None else ColumnDataSource(data)


def decimate_minmax(t: np.ndarray, y: np.ndarray, max_points: int = 700) -> tuple[np.ndarray, np.ndarray]:
    """Min-max decimation that keeps every peak: at most ``max_points`` samples.

    Each of max_points/2 buckets contributes its smallest and largest sample,
    in time order.  Returned as float32: a 25,001-sample trace travels to the
    browser as ~6 KB instead of 400 KB.
    """
    t = np.asarray(t)
    y = np.asarray(y)
    n = t.size
    if n <= max_points:
        return t.astype(np.float32), y.astype(np.float32)
    buckets = max_points // 2
    size = -(-n // buckets)
    pad = buckets * size - n
    yp = np.concatenate([y, np.full(pad, y[-1])]).reshape(buckets, size)
    base = np.arange(buckets) * size
    i_min, i_max = base + yp.argmin(axis=1), base + yp.argmax(axis=1)
    # each bucket's two samples in time order: the indices come out sorted, repeats only side by side
    pairs = np.minimum(np.stack([np.minimum(i_min, i_max), np.maximum(i_min, i_max)], axis=1).ravel(), n - 1)
    idx = np.concatenate([[0], pairs, [n - 1]])
    idx = idx[np.concatenate([[True], idx[1:] != idx[:-1]])]
    return t[idx].astype(np.float32), y[idx].astype(np.float32)


def _same(a, b) -> bool:
    """Equal columns: arrays by value, lists (of arrays, e.g. a multi_line's ys) element by element."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    if len(a) != len(b):
        return False
    return all(_same(x, y) if isinstance(x, (np.ndarray, list)) or isinstance(y, (np.ndarray, list)) else x == y
               for x, y in zip(a, b))


def set_changed(source, data: dict) -> None:
    """Give a ColumnDataSource ``data``, sending the browser only the columns that changed.

    Bokeh sends every column on ``source.data = ...``; ``source.data.update``
    sends just the ones given, so a drawing whose styles and vertex indices
    are the same as before costs only its moving heights.
    """
    old = source.data
    if set(old) != set(data) or any(len(old[k]) != len(v) for k, v in data.items()):
        source.data = data
        return
    changed = {k: v for k, v in data.items() if not _same(old[k], v)}
    if changed:
        source.data.update(changed)
