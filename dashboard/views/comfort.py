"""Ride comfort & loads: ISO 2631 seat metrics, weighted seat trace, total tire forces, speed sweep."""

from __future__ import annotations

import html

import numpy as np
import panel as pn
from bokeh.models import BoxAnnotation, ColumnDataSource, Label, LegendItem, Range1d, Span

from model import COMFORT_BANDS, EU_A8_ACTION, EU_A8_LIMIT, Bump, DistanceRoad, RandomRoad

from ..controls import checked_input
from ..state import SWEEP_SPEEDS, TIME_SWEEP_DURATION, TIME_SWEEP_SPEEDS, sweep_record
from .base import TabView
from .style import (DASH, SLOT_COLORS, WIDTH, decimate_minmax, empty_trace, make_figure, outside_legend, set_label,
                    side_name, slot_color, span_zero_line, zero_line)

BAND_COLORS = ("#e8f5e9", "#f1f8e9", "#fffde7", "#fff3e0", "#fbe9e7", "#ffebee")


def limit_text(limit, speeds) -> str:
    """The highest acceptable speed of a sweep in words."""
    if limit.speed is None:
        return f"Not acceptable even at the lowest swept speed {speeds[0]:g} m/s ({limit.limited_by})."
    if limit.limited_by == "none within the sweep":
        return f"Acceptable up to the highest swept speed, {speeds[-1]:g} m/s (the limit lies above)."
    return (f"Highest acceptable speed about {limit.speed:.3g} m/s ({3.6 * limit.speed:.3g} km/h), "
            f"limited by {limit.limited_by}.")


def liftoff_cell(vr, tires) -> str:
    """The lift-off verdict of one side in a table cell: none, modelled, or the linear tire pulling."""
    if not any(tires.liftoff_intervals):
        return "none"
    if vr.nonlinear:
        return f"modelled ({100 * tires.any_liftoff_fraction:.2g} % of the time)"
    return "<b>linear tire pulls</b> (out of range)"


def time_sweep_text(sweep) -> str:
    """What the time-domain sweep found, what it cost and what it assumes."""
    lines = []
    for name in sweep.variants:
        lift = sweep.liftoff_fraction[name]
        worst = int(np.argmax(lift))
        where = (f"tires off the road up to {100 * lift[worst]:.2g} % of the time (at {sweep.speeds[worst]:g} m/s)"
                 if lift[worst] > 0 else "every tire stays on the road at every speed")
        lines.append(f"- **{name} nonlinear**: a_w {sweep.a_w[name].min():.3g}-{sweep.a_w[name].max():.3g} m/s², {where}")
    return (f"**Time-domain nonlinear sweep** (dotted, markers): {sweep.speeds.size} speeds {sweep.speeds[0]:g}-"
            f"{sweep.speeds[-1]:g} m/s, one {sweep.duration:g} s run of the nonlinear model per speed and variant "
            f"(friction, bump stops, lift-off) at dt = {1e3 * sweep.dt:g} ms, on the same distance road; a_w and VDV "
            f"from the seat history after 2 s of settling, DLC about the static load. Computed in "
            f"{sweep.compute_seconds:.1f} s. On a random road a 30 s run is a short sample: expect scatter of a few "
            "per cent against the spectral curves.\n" + "\n".join(lines))


def sweep_road_text(road, route_length_km: float, result=None) -> str:
    """What the sweep drove on, and over which record."""
    if isinstance(road, RandomRoad):
        return (f"ISO 8608 class {road.road_class} (r.m.s. from the road PSD; VDV and MSDV over a "
                f"{route_length_km:g} km route)")
    what = "the bump" if isinstance(road, Bump) else "the uploaded profile"
    if result is None:
        return what
    record = sweep_record(result)
    return (f"{what}, every speed over this run's record ({record['record_time']:g} s at dt = {1e3 * record['dt']:g} ms, "
            f"axle 1 reaching the road's start at {record['lead_time']:.3g} s), so at {result.speed:g} m/s it is this run (★)")


class ComfortView(TabView):
    """Computed only while its tab is shown: a slider move elsewhere stays fast."""

    def __init__(self, **params):
        super().__init__(**params)
        self.metrics = pn.pane.HTML("", sizing_mode="stretch_width")
        self.x_range = Range1d(0, self.state.duration)
        self.weighted = make_figure("Seat acceleration, Wk-weighted (ISO 2631-1)", "a_w(t) [m/s²]", x_range=self.x_range, height=230,
                                    parts=self.parts)
        self.tires = make_figure("Total tire force = static + dynamic (lift-off at F ≤ 0)", "F [kN]", x_range=self.x_range, height=260,
                                 parts=self.parts)
        self.tires.add_layout(Span(location=0, dimension="width", line_color="black", line_width=2, line_dash="dotted"))
        self.tires.add_layout(Label(x=5, y=0, x_units="screen", text="lift-off", text_font_size="9pt", y_offset=3))
        self.sources: dict[tuple[str, str], ColumnDataSource] = {}
        w_items, t_items = [], []
        for slot in ("A", "B"):
            src = empty_trace()
            self.sources[(slot, "a_wk")] = src
            r = self.weighted.line("x", "y", source=src, color=SLOT_COLORS[slot], line_dash=DASH[slot], line_width=WIDTH[slot] - 0.8, name=f"{slot} Wk seat")
            w_items.append(LegendItem(label=slot, renderers=[r]))
            for axle in (1, 2, 3):
                src = empty_trace()
                self.sources[(slot, f"F{axle}")] = src
                r = self.tires.line("x", "y", source=src, color=slot_color(slot, axle - 1, 3), line_dash=DASH[slot],
                                    line_width=WIDTH[slot] - 0.6, name=f"{slot} total F_t{axle}")
                t_items.append(LegendItem(label=f"{slot} axle {axle}", renderers=[r]))
        # above the plots, in A/B pairs: no legend covers data
        self.w_legend = outside_legend(self.weighted, w_items)
        order = [t_items[i + 3 * j] for i in range(3) for j in range(2)]  # axle 1 A, axle 1 B, axle 2 A ...
        self.t_legend = outside_legend(self.tires, order)

        self.sweep_aw = make_figure("Speed sweep: seat a_w (bands: ISO 2631-1 comfort classes)", "a_w [m/s²]", x_label="v [m/s]",
                                    height=300, y_range=Range1d(0, 2.0), parts=self.parts)
        for band, colour in zip(COMFORT_BANDS, BAND_COLORS):
            top = band.upper if np.isfinite(band.upper) else 100.0
            self.sweep_aw.add_layout(BoxAnnotation(bottom=band.lower, top=top, fill_color=colour, fill_alpha=0.9, level="underlay",
                                                  handles=self.parts.box_handles))
            self.sweep_aw.add_layout(Label(x=4, y=band.lower, x_units="screen", text=band.label, text_font_size="8pt", text_color="#555"))
        self.threshold_span = Span(location=self.state.comfort_threshold, dimension="width", line_color="black", line_dash="dashed")
        self.sweep_aw.add_layout(self.threshold_span)
        self.sweep_dlc = make_figure("Speed sweep: worst dynamic load coefficient", "DLC", x_label="v [m/s]",
                                     height=260, x_range=self.sweep_aw.x_range, parts=self.parts)
        self.sweep_dlc.add_layout(Span(location=1 / 3, dimension="width", line_color="black", line_dash="dotted"))
        self.sweep_dlc.add_layout(Label(x=4, y=1 / 3, x_units="screen", text="DLC = 1/3: 3σ reaches lift-off", text_font_size="8pt"))
        self.sweep_sources = {}
        a_items, d_items = [], []
        for slot in ("A", "B"):
            src = ColumnDataSource(dict(x=np.zeros(0), aw=np.zeros(0), dlc=np.zeros(0)))
            self.sweep_sources[slot] = src
            r = self.sweep_aw.line("x", "aw", source=src, color=SLOT_COLORS[slot], line_dash=DASH[slot], line_width=2.5, name=f"{slot} a_w")
            r_dlc = self.sweep_dlc.line("x", "dlc", source=src, color=SLOT_COLORS[slot], line_dash=DASH[slot], line_width=2.5,
                                        name=f"{slot} DLC")
            a_items.append(LegendItem(label=slot, renderers=[r]))
            d_items.append(LegendItem(label=slot, renderers=[r_dlc]))
        self.sweep_legend = outside_legend(self.sweep_aw, a_items)
        self.dlc_legend = outside_legend(self.sweep_dlc, d_items)
        self.td_sources = {}
        self.td_renderers = []
        for slot in ("A", "B"):
            src = ColumnDataSource(dict(x=np.zeros(0), aw=np.zeros(0), dlc=np.zeros(0)))
            self.td_sources[slot] = src
            for fig, col in ((self.sweep_aw, "aw"), (self.sweep_dlc, "dlc")):
                self.td_renderers.append(fig.line("x", col, source=src, color=SLOT_COLORS[slot], line_dash="dotted", line_width=2,
                                                  name=f"time-domain {slot} {col}"))
                self.td_renderers.append(fig.scatter("x", col, source=src, color=SLOT_COLORS[slot], size=7,
                                                     marker="circle" if slot == "A" else "square", name=f"time-domain {slot} {col} points"))
        # this run on the sweep (same record: the run's duration, dt and bump timing), and lightly damped speeds
        self.run_sources = {slot: ColumnDataSource(dict(x=[], aw=[], dlc=[])) for slot in ("A", "B")}
        self.light_sources = {slot: ColumnDataSource(dict(x=[], aw=[], dlc=[])) for slot in ("A", "B")}
        for slot in ("A", "B"):
            for fig, col in ((self.sweep_aw, "aw"), (self.sweep_dlc, "dlc")):
                fig.scatter("x", col, source=self.run_sources[slot], marker="star", size=16, color=SLOT_COLORS[slot],
                            line_color="black", name=f"this run {slot} {col}")
                fig.scatter("x", col, source=self.light_sources[slot], marker="circle", size=9, fill_alpha=0,
                            line_color="#ff7f0e", line_width=2, name=f"lightly damped {slot} {col}")
        self.status = pn.pane.Alert("", alert_type="warning", visible=False, sizing_mode="stretch_width")
        self.zero = zero_line([self.weighted, self.tires], 0.0, self.state.duration)
        self.sweep_zero = zero_line([self.sweep_aw, self.sweep_dlc], float(SWEEP_SPEEDS[0]), float(SWEEP_SPEEDS[-1]))
        self.sweep_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.td_toggle = pn.widgets.Checkbox.from_param(self.state.param.time_sweep_on, label="time-domain nonlinear sweep", width=220)
        self.td_run = pn.widgets.Button(label="Run time-domain sweep", color="primary", width=200,
                                        disabled=not self.state.time_sweep_on)
        self.td_run.on_click(self._run_time_sweep)
        self.td_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.state.param.watch(self._time_sweep_shown, ["time_sweep_on"])
        self.typed = {"exposure_hours": checked_input(self.state, "exposure_hours", "daily exposure [h] (0.1-24)", width=170),
                      "route_length_km": checked_input(self.state, "route_length_km", "route length, random road [km] (0.1-1000)",
                                                       width=230)}
        self.controls = pn.Row(
            pn.widgets.Select.from_param(self.state.param.comfort_threshold, label="comfort limit a_w [m/s²]", width=220),
            *self.typed.values(),
        )
        self.state.param.watch(self.schedule, ["result", "comfort_threshold", "exposure_hours", "route_length_km"])
        self.schedule()

    def _update(self, *_) -> None:
        """Recompute (through the model) and redraw."""
        result = self.state.result
        if result is None:
            return
        try:
            comfort = self.state.comfort()
        except ValueError as err:
            # no numbers of an older run beside this one: the table and traces empty, the reason in their place
            with pn.io.hold():
                self._say(f"No ISO 2631 figures for this run: {err}")
                self.metrics.object = ""
                for src in list(self.sources.values()) + list(self.run_sources.values()):
                    src.data = {k: [] for k in src.data}
            self._schedule_sweep()
            return
        checks = self.state.random_road_check()
        slots = {"A": result.a, "B": result.b}
        with pn.io.hold():
            self._say("")
            rows, warnings = [], []
            for slot, vr in slots.items():
                c = comfort[vr.label]
                ride, tires = c["ride"], c["tires"]
                undamped, light = checks.get(vr.label, (None, {}))
                if undamped:  # the variance is infinite: a finite-run number would only measure the run's length
                    rows.append(f"<tr><th>{slot}: {html.escape(vr.label)}</th><td colspan='10' style='color:#b00'>"
                                f"no number: {html.escape(undamped)}</td></tr>")
                    self.run_sources[slot].data = dict(x=[], aw=[], dlc=[])
                    continue
                warnings += [f"<li>⚠ <b>{slot}: {html.escape(vr.label)}</b>, {'seat a_w' if m == 'a_w' else 'DLC of axle ' + m[-1]}: "
                             f"{html.escape(text)}; that number hinges on a small, poorly known damping.</li>" for m, text in light.items()]
                mark = lambda metric: " ⚠" if metric in light else ""  # noqa: E731
                x, y = decimate_minmax(result.t, c["a_wk"])
                self.sources[(slot, "a_wk")].data = dict(x=x, y=y)
                sim = vr.simulation
                for axle in (1, 2, 3):
                    total = (vr.static_loads.forces[axle - 1] + sim[f"F_t{axle}"]) / 1e3
                    x, y = decimate_minmax(result.t, total)
                    self.sources[(slot, f"F{axle}")].data = dict(x=x, y=y)
                dlc = ", ".join(f"{d:.2f}{mark(f'dlc{i}')}" for i, d in enumerate(tires.dlc, start=1))
                self.run_sources[slot].data = dict(x=[result.speed], aw=[ride.a_w], dlc=[float(np.max(tires.dlc))])
                name = side_name(slot, vr)
                set_label(self.w_legend.items[0 if slot == "A" else 1], f"{name}: Wk seat")
                for axle in (1, 2, 3):
                    set_label(self.t_legend.items[2 * (axle - 1) + (slot == "B")], f"{name}: axle {axle}")
                rows.append(
                    f"<tr><th>{slot}: {html.escape(vr.label)}</th><td>{ride.a_w:.3f}{mark('a_w')}</td><td>{html.escape(ride.comfort)}</td>"
                    f"<td>{ride.vdv:.2f}</td><td>{ride.msdv:.3f}</td><td>{ride.crest_factor:.1f}</td>"
                    f"<td>{ride.a8:.3f} ({html.escape(ride.a8_status)})</td><td>{ride.motion_sickness_incidence_pct:.1f} %</td>"
                    f"<td>{dlc}</td><td>{tires.imbalance_dynamic_rms:.3f}</td>"
                    f"<td>{liftoff_cell(vr, tires)}</td></tr>"
                )
            notes = "".join(
                f"<li><b>{html.escape(vr.label)}</b>: {html.escape(comfort[vr.label]['tires'].message)}"
                + (f" {html.escape(vr.static_loads.note)}" if vr.static_loads.note else "") + "</li>"
                for vr in result.variants.values()
            )
            self.metrics.object = (
                "<table class='comfort' style='font-size:10pt'><tr><th></th><th>a_w [m/s²]</th><th>ISO 2631 class</th>"
                "<th>VDV [m/s^1.75]</th><th>MSDV [m/s^1.5]</th><th>crest</th>"
                f"<th>A({self.state.exposure_hours:g} h → 8 h) [m/s²]</th><th>motion sickness</th><th>DLC axles 1-3</th>"
                "<th>imbalance 2-3</th><th>tire lift-off</th></tr>" + "".join(rows) + "</table>"
                + (f"<ul style='font-size:9pt;color:#8a4b00'>{''.join(warnings)}</ul>" if warnings else "")
                + f"<ul style='font-size:9pt'>{notes}</ul><p style='font-size:9pt'>This run (★ on the sweep): seat vertical acceleration, "
                f"Wk (a_w, VDV), Wf (MSDV, motion-sickness incidence for a mixed adult population, K_m = 1/3). EU 2002/44/EC "
                f"whole-body A(8): action {EU_A8_ACTION} m/s², limit {EU_A8_LIMIT} m/s². Imbalance: r.m.s. (F_t2 − F_t3) "
                "over the mean static rear-axle load.</p>"
            )
            self.x_range.update(start=float(result.t[0]), end=float(result.t[-1]))
            span_zero_line(self.zero, result.t)
        self._schedule_sweep()

    def _say(self, message: str) -> None:
        """A message in the tab, where its numbers would be ('' hides it)."""
        self.status.object = message
        self.status.visible = bool(message)

    def _schedule_sweep(self) -> None:
        # the sweep (~0.1-0.3 s) follows on the next tick, so the run's own figures show at once
        self.sweep_text.object = "Speed sweep: computing..."
        pn.state.execute(self._refresh_sweep, schedule=True)

    def _refresh_sweep(self) -> None:
        result = self.state.result
        if result is None:
            return
        if not isinstance(result.road, DistanceRoad):
            with pn.io.hold():
                for src in self.sweep_sources.values():
                    src.data = dict(x=np.zeros(0), aw=np.zeros(0), dlc=np.zeros(0))  # no stale sweep beside the text
                self.sweep_text.object = "Speed sweep: a time-history road is the same at every speed, so it has no speed sweep."
            self._time_sweep_shown()
            return
        try:
            sweep = self.state.sweep()
        except ValueError as err:
            with pn.io.hold():
                for src in list(self.sweep_sources.values()) + list(self.light_sources.values()):
                    src.data = {k: [] for k in src.data}  # no numbers: the curves of an older sweep would mislead
                self.sweep_text.object = f"**No speed sweep**: {err}"
            self._time_sweep_shown()
            return
        slots = {"A": result.a, "B": result.b}
        with pn.io.hold():
            lines = []
            top = 0.0
            for slot, vr in slots.items():
                vs = sweep[vr.variant]
                self.sweep_sources[slot].data = dict(x=vs.speeds, aw=vs.a_w, dlc=vs.worst_dlc)
                flags = vs.light_flags
                flagged = flags.get("a_w", np.zeros(vs.speeds.size, bool)) | flags.get("dlc", np.zeros(vs.speeds.size, bool))
                self.light_sources[slot].data = dict(x=vs.speeds[flagged], aw=vs.a_w[flagged], dlc=vs.worst_dlc[flagged])
                for metric, name in (("a_w", "seat a_w"), ("dlc", "worst DLC")):
                    n_flag = int(np.count_nonzero(flags.get(metric, [])))
                    if n_flag:
                        modes = ", ".join(f"'{m}' ({f:.3g} Hz, ζ = {z:.2g})" for m, f, z in vs.light_modes)
                        lines.append(f"- ⚠ **{slot}: {vr.variant}**, {name}: at {n_flag} of {vs.speeds.size} speeds (orange rings) "
                                     f"at least 10 % of it comes from the lightly damped mode {modes}; there it hinges on that small damping.")
                model = " (its linear model)" if vr.nonlinear else ""
                for legend in (self.sweep_legend, self.dlc_legend):
                    set_label(legend.items[0 if slot == "A" else 1], f"{side_name(slot, vr)}{model}: spectral sweep, ★ this run")
                top = max(top, float(np.nanmax(vs.a_w)))
                lines.append(f"- **{slot}: {vr.variant}** (linear model): {limit_text(vs.limit, vs.speeds)}")
            self.sweep_aw.y_range.update(start=0.0, end=max(1.0, min(3.0, 1.1 * top)))
            self.threshold_span.location = self.state.comfort_threshold
            self.sweep_text.object = (
                f"Speed sweep on {sweep_road_text(result.road, self.state.route_length_km, result)}, {SWEEP_SPEEDS.size} speeds "
                f"{SWEEP_SPEEDS[0]:g}-{SWEEP_SPEEDS[-1]:g} m/s, through the frequency domain. "
                f"Acceptable = seat a_w below {self.state.comfort_threshold} m/s² and every tire on the ground"
                " (random road: static − 3σ > 0). The spectral sweep needs a transfer function, so it always uses the "
                "linear model; tick the time-domain nonlinear sweep below for friction, stops and lift-off.\n" + "\n".join(lines)
            )
        self._time_sweep_shown()

    def _time_sweep_shown(self, *_) -> None:
        """Show the cached time-domain sweep of this result, or say how to get one."""
        on = self.state.time_sweep_on
        self.td_run.disabled = not on
        result = self.state.result
        sweep = self.state.time_sweep(run=False) if on and result is not None else None
        with pn.io.hold():
            for r in self.td_renderers:
                r.visible = sweep is not None
            for slot, vr in (("A", result.a), ("B", result.b)) if sweep is not None else ():
                self.td_sources[slot].data = dict(x=sweep.speeds, aw=sweep.a_w[vr.variant], dlc=sweep.worst_dlc[vr.variant])
            if sweep is not None:
                self.td_text.object = time_sweep_text(sweep)
            elif on:
                self.td_text.object = (f"Press **Run time-domain sweep**: {TIME_SWEEP_SPEEDS.size} speeds "
                                       f"{TIME_SWEEP_SPEEDS[0]:g}-{TIME_SWEEP_SPEEDS[-1]:g} m/s, {TIME_SWEEP_DURATION:g} s "
                                       "each, nonlinear model of both variants (a few seconds).")
            else:
                self.td_text.object = ""

    def _run_time_sweep(self, *_) -> None:
        if self.state.result is None or not self.state.time_sweep_on:
            return
        self.td_text.object = "Time-domain sweep: computing..."
        try:
            self.state.time_sweep(run=True)
        except ValueError as err:
            self.td_text.object = f"Time-domain sweep: {err}"
            return
        self._time_sweep_shown()

    def __panel__(self):
        return pn.Column(self.controls, self.status, self.metrics, pn.GridBox(self.weighted, self.tires, ncols=2, sizing_mode="stretch_width"),
                         self.sweep_text, pn.Row(self.td_toggle, self.td_run), self.td_text,
                         pn.GridBox(self.sweep_aw, self.sweep_dlc, ncols=2, sizing_mode="stretch_width"),
                         sizing_mode="stretch_width")

