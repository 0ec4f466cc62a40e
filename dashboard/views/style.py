"""Shared look of every plot: one colour per body, solid = variant A, dashed = variant B."""

from __future__ import annotations

import numpy as np
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.plotting import figure

BODY_COLOURS = {
    "ch": "#1f5fbf",  # chassis: blue shades as in the paper's Fig 6
    "c": "#2ca02c",  # cabin: green
    "s": "#ff7f0e",  # seat: orange
    "w1": "#222222",
    "w2": "#8c564b",
    "w3": "#9467bd",
    "b": "#17becf",
    "road": "#7f7f7f",
}
DASH = {"A": "solid", "B": "dashed"}
WIDTH = {"A": 2.0, "B": 2.4}


def colour_of(output: str) -> str:
    """Colour of an output by the body it belongs to (z_w2 → wheel 2, a_z_s → seat...)."""
    name = output.split("_", 1)[1] if output.startswith(("v_", "a_")) else output
    for key in ("w1", "w2", "w3"):
        if key in name:
            return BODY_COLOURS[key]
    if name.startswith("F_t"):
        return BODY_COLOURS["w" + name[-1]]
    if name in ("z_ch", "th_ch") or name.startswith("z_ch_"):
        return BODY_COLOURS["ch"]
    if name in ("z_c", "th_c"):
        return BODY_COLOURS["c"]
    if name == "z_s":
        return BODY_COLOURS["s"]
    if name.startswith("u"):
        return BODY_COLOURS["road"]
    return BODY_COLOURS["b"]


def make_figure(title: str, y_label: str, x_label: str = "t [s]", x_range=None, height: int = 230, **kwargs):
    """A figure with the project's defaults and a hover readout."""
    fig = figure(
        title=title,
        height=height,
        sizing_mode="stretch_width",
        x_axis_label=x_label,
        y_axis_label=y_label,
        tools="pan,xwheel_zoom,box_zoom,reset,save",
        active_scroll="xwheel_zoom",
        toolbar_location="right",
        **({"x_range": x_range} if x_range is not None else {}),
        **kwargs,
    )
    fig.add_tools(HoverTool(tooltips=[("", "$name"), ("x", "@x{0.000}"), ("y", "@y{0.0000}")], mode="mouse"))
    fig.title.text_font_size = "11pt"
    return fig


def empty_trace() -> ColumnDataSource:
    """A line's data source, empty until the first result arrives."""
    return ColumnDataSource(dict(x=np.zeros(0, np.float32), y=np.zeros(0, np.float32)))
