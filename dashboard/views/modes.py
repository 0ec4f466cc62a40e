"""Natural frequencies, damping ratios and labels of both variants; select one to animate it.

Below the table, the MAC heatmap compares the two sides' undamped mode shapes.
"""

from __future__ import annotations

import math

import pandas as pd
import panel as pn
import param
from bokeh.models import BasicTicker, ColorBar, ColumnDataSource, FactorRange, HoverTool, LinearColorMapper
from bokeh.palettes import Greys256

from model import LIGHT_DAMPING, UNDAMPED_ZETA, MacMatrix, mac_matrix

from .base import TabView
from .style import make_figure, set_changed, side_name

#: White (MAC 0) to dark grey (MAC 1): neutral, so no cell reads as side A's blue or side B's red.
MAC_PALETTE = tuple(reversed(Greys256[48:]))
#: Cells darker than this MAC get white text.
_DARK = 0.5
_NO_MODES = "(no modes)"  # the one factor of an axis whose side has none: keeps the range defined
MAC_TITLE = "MAC: mode shapes of A vs B on their common DOFs"


def shared_dofs(result) -> tuple[str, ...]:
    """The DOFs both sides have, in A's order (the 8 common ones for 8dof vs 9dof, all for the same variant)."""
    dofs_b = set(result.b.modes.dofs)
    return tuple(d for d in result.a.modes.dofs if d in dofs_b)


def side_mac(result) -> MacMatrix:
    """The mass-weighted MAC of side A's modes against side B's, on the DOFs they share."""
    return mac_matrix(result.a.modes, result.b.modes, shared_dofs(result))


def mode_factors(labels, frequencies_hz) -> list[str]:
    """Axis factors "1 chassis pitch · 1.27 Hz": numbered, so two modes of one label stay two factors."""
    return [f"{i} {label} · {f:.2f} Hz" for i, (label, f) in enumerate(zip(labels, frequencies_hz), start=1)] or [_NO_MODES]


def mac_cells(mac: MacMatrix) -> dict[str, list]:
    """One heatmap cell per (mode of A, mode of B): factors, value, printed text and its colour."""
    rows, cols = mode_factors(mac.labels_a, mac.frequency_a_hz), mode_factors(mac.labels_b, mac.frequency_b_hz)
    data: dict[str, list] = {"a": [], "b": [], "mac": [], "text": [], "text_color": []}
    n_a, n_b = mac.matrix.shape
    for i in range(n_a):
        for j in range(n_b):
            value = float(mac.matrix[i, j])
            data["a"].append(rows[i])
            data["b"].append(cols[j])
            data["mac"].append(value)
            data["text"].append(f"{value:.2f}")
            data["text_color"].append("#ffffff" if value > _DARK else "#222222")
    return data


def mode_rows(result) -> tuple[pd.DataFrame, list]:
    """One row per mode of both variants (rigid, oscillatory, overdamped).

    Returns the table and, per row, the oscillatory mode index (None for the others).
    """
    rows, indices = [], []
    for slot, vr in (("A", result.a), ("B", result.b)):
        md = vr.modes
        osc = 0
        for row in md.table():
            index = None
            if row["kind"] == "oscillatory":
                index, osc = osc, osc + 1
            zeta = row["damping_ratio"]
            note = ("⚠ undamped: infinite random-road variance" if row["kind"] == "oscillatory" and zeta < UNDAMPED_ZETA
                    else f"⚠ lightly damped (ζ < {LIGHT_DAMPING:g})" if row["lightly_damped"] else "")
            rows.append({"slot": slot, "variant": vr.label, "kind": row["kind"], "mode": row["label"],
                         "f [Hz]": round(row["frequency_hz"], 3), "ζ": float(f"{zeta:.3g}"), "damping": note})
            indices.append(index)
    return pd.DataFrame(rows), indices


class ModesView(TabView):
    """Mode table; clicking an oscillatory mode animates it in the schematic."""

    def __init__(self, **params):
        super().__init__(**params)
        self.mode_index: list = []
        self.table = pn.widgets.Tabulator(pd.DataFrame(columns=["slot", "variant", "kind", "mode", "f [Hz]", "ζ", "damping"]),
                                          selectable=1, disabled=True, show_index=False,
                                          sizing_mode="stretch_width", height=660, layout="fit_data_stretch")
        self.back = pn.widgets.Button(label="Back to the time response", color="default")
        self.back.on_click(lambda *_: setattr(self.state, "selected_mode", None))
        self.table.param.watch(self._select, "selection")
        self._build_mac()
        self.state.param.watch(self.schedule, ["result"])
        self.schedule()

    def _build_mac(self) -> None:
        """The MAC heatmap, made once: each result changes only its source and its two factor ranges."""
        self.mac_source = ColumnDataSource(dict(a=[], b=[], mac=[], text=[], text_color=[]))
        fig = make_figure(MAC_TITLE, "A: undamped mode", x_label="B: undamped mode", height=560, name="mac",
                          x_range=FactorRange(factors=[_NO_MODES]), y_range=FactorRange(factors=[_NO_MODES]))
        mapper = LinearColorMapper(palette=MAC_PALETTE, low=0.0, high=1.0)
        cells = fig.rect(x="b", y="a", width=1, height=1, source=self.mac_source, name="mac cells",
                         fill_color={"field": "mac", "transform": mapper}, line_color="#ffffff", line_width=1)
        fig.text(x="b", y="a", text="text", source=self.mac_source, name="mac values", text_color={"field": "text_color"},
                 text_align="center", text_baseline="middle", text_font_size="9pt")
        hover = fig.select_one(HoverTool)
        hover.tooltips = [("A", "@a"), ("B", "@b"), ("MAC", "@mac{0.000}")]
        hover.renderers = [cells]
        fig.add_layout(ColorBar(color_mapper=mapper, ticker=BasicTicker(desired_num_ticks=6), title="MAC", width=14,
                                title_text_font_size="9pt", major_label_text_font_size="8pt"), "right")
        fig.xaxis.major_label_orientation = math.pi / 4
        fig.grid.grid_line_color = None
        fig.axis.major_tick_line_color = None
        self.mac_figure = fig

    def _update_mac(self, result) -> None:
        mac = side_mac(result)
        rows = mode_factors(mac.labels_a, mac.frequency_a_hz)[::-1]  # mode 1 at the top
        cols = mode_factors(mac.labels_b, mac.frequency_b_hz)
        fig = self.mac_figure
        with pn.io.hold():
            # the ranges first: cells never name a factor the axis does not have yet
            if list(fig.y_range.factors) != rows:
                fig.y_range.factors = rows
            if list(fig.x_range.factors) != cols:
                fig.x_range.factors = cols
            set_changed(self.mac_source, mac_cells(mac))
            fig.yaxis.axis_label = f"{side_name('A', result.a)}: undamped mode"
            fig.xaxis.axis_label = f"{side_name('B', result.b)}: undamped mode"

    def _update(self, *_):
        if self.state.result is not None:
            self.table.value, self.mode_index = mode_rows(self.state.result)
            self.table.selection = []
            self._update_mac(self.state.result)

    def _select(self, event):
        if not event.new:
            return
        row = self.table.value.iloc[event.new[0]]
        index = self.mode_index[event.new[0]]
        if index is None:
            return
        slot = row["slot"]
        with param.parameterized.batch_call_watchers(self.state):
            self.state.schematic_variant = slot
            self.state.selected_mode = (row["variant"], index)

    def __panel__(self):
        return pn.Column(
            pn.pane.Markdown(
                "Damped modes from the eigenvalues λ of A: f = |λ|/2π, ζ = −Re λ/|λ| (as MATLAB `damp`). "
                "Click an oscillatory mode to animate it in the schematic above. A nonlinear side lists the modes of its "
                "linear model (friction, stops and lift-off have no modes; see the Nonlinear tab for the equivalent walk mode). "
                f"⚠ marks a mode with ζ < {LIGHT_DAMPING:g}: on a random road its narrow resonance can carry most of a "
                "variance, which then hinges on a damping rarely known well (the comfort tab flags such results); an "
                "undamped one makes that variance infinite."
            ),
            self.back,
            self.table,
            pn.pane.Markdown(
                "**MAC** (modal assurance criterion) compares two mode shapes: 1 = the same shape, 0 = orthogonal. "
                "It is mass-weighted, (φᵀMψ)²/((φᵀMφ)(ψᵀMψ)) with A's mass matrix on the DOFs both sides have, so a "
                "pitch angle counts by the kinetic energy it carries next to a wheel's metres. Undamped modes "
                "(K φ = ω² M φ), rigid ones left out; the same variant on both sides gives the identity. On the 8 "
                "common DOFs 9dof's beam walk and beam pitch look alike (they differ only in th_b)."
            ),
            self.mac_figure,
            sizing_mode="stretch_width",
        )
