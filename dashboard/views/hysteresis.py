"""The Nonlinear tab: friction hysteresis of the leaf springs and the beam pivot, and the equivalent linearization.

Leaf spring i: total force k·δ + c·δ̇ + G against its extension δ (d_Ls2/d_Ls3,
or d_s2/d_s3 for 8dof), with the friction part G alone; pivot: T_piv + c_piv·ω
against the beam's rotation relative to its pin (th_b − th_ch, or th_b for
9dof-paper).  Beside it the viscous dampers that replace the friction at this
run's motion and what they do to the walk mode and the r.m.s. responses.
"""

from __future__ import annotations

import html

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, LegendItem

from model import friction_dampers

from ..state import RMS_OUTPUTS
from .base import TabView
from .style import DASH, SLOT_COLORS, Caption, make_figure, outside_legend, set_label, side_name, slot_color

#: Most points per hysteresis curve (x-y loops cannot be min/max decimated in time).
MAX_POINTS = 2500
#: Rear axles with a friction leaf spring, and the shade of the side's colour each is drawn in (dark, light).
LEAF = {2: 0, 3: 1}
#: The friction part of a force is dotted; the total takes the side's dash (A solid, B dashed).
FRICTION_DASH = "dotted"


def _stride(y: np.ndarray) -> np.ndarray:
    step = max(1, -(-y.size // MAX_POINTS))
    return np.asarray(y[::step], dtype=np.float32)


def _empty() -> dict:
    return dict(x=np.zeros(0, np.float32), y=np.zeros(0, np.float32))


def leaf_curves(vr) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per rear axle: (extension δ [m], total spring force k·δ + c·δ̇ + G [N], friction force G [N])."""
    sim, values = vr.simulation, vr.model.values
    model = vr.model
    rows = {e.output for e in sim.elements}
    dampers = friction_dampers(vr.variant)
    out = {}
    for axle in (2, 3):
        g = f"G_f{axle}"
        if g not in rows:
            continue
        name = f"d_Ls{axle}" if f"d_Ls{axle}" in model.outputs.names else f"d_s{axle}"
        c_name = dampers[g]
        k = values["k_" + c_name[2:]]
        delta, friction = sim[name], sim[g]
        delta_rate = sim.element_motion(g)[1]
        out[axle] = (delta, k * delta + values[c_name] * delta_rate + friction, friction)
    return out


def pivot_curve(vr) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(relative rotation [rad], total pivot torque T_piv + c_piv·ω [N·m], friction torque T_piv [N·m]), or None."""
    sim, model = vr.simulation, vr.model
    if "T_piv" not in {e.output for e in sim.elements}:
        return None
    angle, rate = sim.element_motion("T_piv")  # th_b − th_ch (th_b for 9dof-paper): the friction row itself
    friction = sim["T_piv"]
    return angle, friction + model.values["c_piv"] * rate, friction


class HysteresisView(TabView):
    """Hysteresis loops and equivalent linearization of one nonlinear side."""

    side = param.Selector(default="B", objects=["A", "B"], doc="which nonlinear side is shown")

    def __init__(self, **params):
        super().__init__(**params)
        self.leaf = make_figure("Rear leaf springs: force vs extension", "F [N] (total k·δ + c·δ̇ + G)",
                                x_label="extension δ [mm] (+ = rebound)", height=380, parts=self.parts)
        self.pivot = make_figure("Beam pivot: torque vs rotation on its pin", "T [N·m]",
                                 x_label="relative rotation [mrad]", height=380, parts=self.parts)
        for fig in (self.leaf, self.pivot):  # the origin: data for the ranges when a side has no beam (8dof)
            fig.scatter([0.0], [0.0], marker="cross", size=8, color="#9e9e9e", name="origin")
        self.sources: dict[str, ColumnDataSource] = {}
        #: (LegendItem, renderer, what, part, shade) per line: recoloured and renamed for the side shown
        self.lines: list[tuple[LegendItem, object, str, str, int]] = []
        self._styles: dict[str, tuple[str, str]] = {}  # renderer id -> (colour, dash) last applied
        items = []
        for axle, shade in LEAF.items():
            for part, width in (("total", 1.8), ("friction", 1.5)):
                src = ColumnDataSource(_empty())
                self.sources[f"leaf{axle} {part}"] = src
                r = self.leaf.line("x", "y", source=src, color=slot_color("B", shade, 2), line_width=width,
                                   name=f"leaf {axle} {part}")
                what = f"leaf {axle} total" if part == "total" else f"leaf {axle} friction G_f{axle}"
                items.append(LegendItem(label=what, renderers=[r]))
                self.lines.append((items[-1], r, what, part, shade))
        outside_legend(self.leaf, items, ncols=1)  # one line each: a side's name is long
        items = []
        for part in ("total", "friction"):
            src = ColumnDataSource(_empty())
            self.sources[f"pivot {part}"] = src
            r = self.pivot.line("x", "y", source=src, color=SLOT_COLORS["B"], line_width=1.8, name=f"pivot {part}")
            what = "pivot T_piv + c_piv·ω" if part == "total" else "pivot friction T_piv"
            items.append(LegendItem(label=what, renderers=[r]))
            self.lines.append((items[-1], r, what, part, 0))
        outside_legend(self.pivot, items, ncols=1)
        self.caption = Caption(margin=(5, 10))
        self.linearization = pn.pane.HTML("", sizing_mode="stretch_width")
        self.side_toggle = pn.widgets.RadioButtonGroup.from_param(self.param.side, width=300,
                                                                  color="primary", variant="outline")
        self.method = pn.widgets.RadioButtonGroup.from_param(self.state.param.linearization_method, width=330,
                                                             color="primary", variant="outline")
        self.explain = pn.pane.Markdown(
            "Neither side uses the nonlinear model, so there is no friction to show. Pick **nonlinear** beside a variant "
            "in the sidebar, or switch side B here: leaf-spring and pivot friction (Dahl/Fancher), bump stops and tire "
            "lift-off then act in the time response.", sizing_mode="stretch_width")
        self.switch = pn.widgets.Button(label="Switch B to nonlinear", color="primary", width=220)
        self.switch.on_click(lambda *_: setattr(self.state, "model_b", "nonlinear"))
        self.empty = pn.Column(self.explain, self.switch, sizing_mode="stretch_width")
        self.content = pn.Column(
            pn.Row(self.side_toggle, pn.pane.Markdown("equivalent linearization:", margin=(12, 5)), self.method),
            self.caption,
            pn.GridBox(self.leaf, self.pivot, ncols=2, sizing_mode="stretch_width"),
            self.linearization, sizing_mode="stretch_width")
        self.state.param.watch(self.schedule, ["result", "linearization_method"])
        self.param.watch(self.schedule, ["side"])
        self.schedule()

    def chosen(self):
        """The nonlinear side shown (the chosen one if nonlinear, else the other), or None."""
        result = self.state.result
        if result is None:
            return None, None
        sides = {"A": result.a, "B": result.b}
        for slot in (self.side, "B" if self.side == "A" else "A"):
            if sides[slot].nonlinear:
                return slot, sides[slot]
        return None, None

    def _update(self, *_) -> None:
        result = self.state.result
        if result is None:
            return
        slot, vr = self.chosen()
        self.empty.visible, self.content.visible = vr is None, vr is not None
        if vr is None:
            return
        self.side_toggle.options = {f"A ({result.a.label})": "A", f"B ({result.b.label})": "B"}
        with pn.io.hold():
            self._restyle(slot, vr)
            leaves = leaf_curves(vr)
            for axle in LEAF:
                delta, total, friction = leaves.get(axle, (np.zeros(0),) * 3)
                x = _stride(1e3 * delta)
                self.sources[f"leaf{axle} total"].data = dict(x=x, y=_stride(total))
                self.sources[f"leaf{axle} friction"].data = dict(x=x, y=_stride(friction))
            pivot = pivot_curve(vr)
            angle, total, friction = pivot if pivot is not None else (np.zeros(0),) * 3
            x = _stride(1e3 * angle)
            self.sources["pivot total"].data = dict(x=x, y=_stride(total))
            self.sources["pivot friction"].data = dict(x=x, y=_stride(friction))
            self.pivot.title.text = ("Beam pivot: torque vs rotation on its pin" if pivot is not None
                                     else f"Beam pivot: {vr.variant} has no walking beam")
            sim = vr.simulation
            energy = {k: float(sim[k][-1]) for k in ("E_f2", "E_f3", "E_piv") if k in sim.units}
            rel = {"8dof": "none (no walking beam)", "9dof-paper": "th_b (the pin is fixed in space)"}.get(vr.variant, "th_b − th_ch")
            self.caption.object = (
                f"**{slot}: {vr.label}**, the run shown ({result.road_label}, {result.speed:g} m/s). Leaf extension δ = "
                f"{'d_s2/d_s3' if vr.variant == '8dof' else 'd_Ls2/d_Ls3'}; pivot rotation {rel}. Energy dissipated by friction "
                "over the run: " + ", ".join(f"{k} = {v:.4g} J" for k, v in energy.items())
                + f" (total {sum(energy.values()):.4g} J). The loop's area is the energy one cycle dissipates."
            )
            self.linearization.object = self._linearization_html(vr)

    def _restyle(self, slot: str, vr) -> None:
        """Colour the lines in the shown side's colours (A blues, B reds) and name the side in the legends.

        Leaf springs: axle 2 the side's dark shade, axle 3 its light one; pivot: the side's colour
        (total) and dark shade (friction).  Totals take the side's dash, friction parts are dotted.
        """
        for item, r, what, part, shade in self.lines:
            colour = slot_color(slot, shade, 2) if what.startswith("leaf") else (SLOT_COLORS[slot] if part == "total" else slot_color(slot, 0, 2))
            style = (colour, DASH[slot] if part == "total" else FRICTION_DASH)
            if self._styles.get(r.id) != style:
                r.glyph.update(line_color=style[0], line_dash=style[1])
                self._styles[r.id] = style
            set_label(item, f"{side_name(slot, vr)}: {what}")

    def _linearization_html(self, vr) -> str:
        try:
            eq, rms = self.state.equivalent(vr.label)
        except ValueError as err:
            return f"<p>Equivalent linearization not available: {html.escape(str(err))}</p>"
        dampers = friction_dampers(vr.variant)
        values = vr.model.values
        rows = "".join(
            f"<tr><th>{html.escape(name)}</th><td>{eq.rms_rate[name]:.4g} {'rad/s' if name == 'T_piv' else 'm/s'}</td>"
            f"<td>{c:.4g} {'N·m·s/rad' if name == 'T_piv' else 'N·s/m'}</td><td>{html.escape(dampers[name])} = "
            f"{values[dampers[name]]:.4g}</td></tr>" for name, c in eq.damping.items())
        if eq.walk_mode is None:
            walk = "<p>Walk mode: none (independent rear axles).</p>"
        else:
            (f0, z0), (f1, z1) = eq.walk_mode
            walk = (f"<p><b>Walk mode</b> (wheels 2 and 3 in anti-phase): linear {f0:.3g} Hz, ζ = {z0:.3g}; "
                    f"equivalent linear {f1:.3g} Hz, ζ = {z1:.3g}.</p>")
        units = vr.simulation.units
        spectral = ("<th>equivalent linear, frequency domain (stationary)</th>"
                    if any(len(v) > 3 for v in rms.values()) else "")
        rms_rows = "".join(f"<tr><th>{n} [{html.escape(units[n])}]</th>" + "".join(f"<td>{v:.4g}</td>" for v in rms[n]) + "</tr>"
                           for n in RMS_OUTPUTS)
        return (
            f"<h4>Equivalent linearization ({html.escape(eq.method)})</h4>"
            "<table class='equivalent' style='font-size:10pt'><tr><th>friction element</th><th>r.m.s. rate σ</th>"
            f"<th>equivalent c_eq</th><th>linear damper on its row</th></tr>{rows}</table>{walk}"
            "<table class='rms' style='font-size:10pt'><tr><th>r.m.s. over the run</th><th>nonlinear</th>"
            f"<th>equivalent linear</th><th>plain linear</th>{spectral}</tr>{rms_rows}</table>"
            "<p style='font-size:9pt'>statistical: c_eq = √(2/π)·F/σ (Gaussian rate, Roberts & Spanos 1990); harmonic: "
            "4F/(π·√2·σ) (describing function); energy: the damper that dissipates the run's friction energy. All assume "
            "deflections large against the transition β; c_eq is added to the damper on the same row (the beam's one c_Ls "
            "takes the mean of both ends). The equivalent model keeps bump stops and lift-off out.</p>"
        )

    def __panel__(self):
        return pn.Column(self.empty, self.content, sizing_mode="stretch_width")
