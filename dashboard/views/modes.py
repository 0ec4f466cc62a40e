"""Natural frequencies, damping ratios and labels of both variants; select one to animate it."""

from __future__ import annotations

import pandas as pd
import panel as pn
import param

from model.modal import LIGHT_DAMPING, UNDAMPED_ZETA

from .base import TabView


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
        self.state.param.watch(self.schedule, ["result"])
        self.schedule()

    def _update(self, *_):
        if self.state.result is not None:
            self.table.value, self.mode_index = mode_rows(self.state.result)
            self.table.selection = []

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
            sizing_mode="stretch_width",
        )
