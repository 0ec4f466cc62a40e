"""The served dashboard: ``panel serve dashboard/app.py``.

Nothing is computed at import: every browser session calls :func:`create_app`,
which builds its own state (from the factory) and its own views.
"""

from __future__ import annotations

import sys
from pathlib import Path

import panel as pn

if __package__ in (None, ""):  # run as a script by `panel serve`: make the project importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dashboard.controls import Controls  # noqa: E402
from dashboard.state import SessionState, create_state  # noqa: E402
from dashboard.views.base import TabView  # noqa: E402
from dashboard.views.comfort import ComfortView  # noqa: E402
from dashboard.views.equations import EquationsView  # noqa: E402
from dashboard.views.export import ExportView  # noqa: E402
from dashboard.views.frequency import FrequencyView  # noqa: E402
from dashboard.views.hysteresis import HysteresisView  # noqa: E402
from dashboard.views.modes import ModesView  # noqa: E402
from dashboard.views.schematic import SchematicView  # noqa: E402
from dashboard.views.tire_loads import TireLoadsView  # noqa: E402
from dashboard.views.time_response import TimeResponseView  # noqa: E402

TITLE = "Tandem ride · Tatra T810 half truck: independent axles vs walking beam"
ABOUT = (
    "Linear state-space half-truck models of the Tatra T810 6x6 (one side), each side optionally nonlinear "
    "(leaf and pivot friction, bump stops, tire lift-off). Parameters are **estimates** "
    "(the source paper publishes none). z up, pitch nose-up, s rearward from the front axle."
)


class App:
    """One session's dashboard: the state plus every view bound to it."""

    def __init__(self, state: SessionState | None = None):
        self.state = state if state is not None else create_state()
        s = self.state
        self.controls = Controls(state=s)
        self.schematic = SchematicView(state=s)
        # only the first tab is on screen at start; the others draw when first shown
        self.time_response = TimeResponseView(state=s, active=True)
        self.tire_loads = TireLoadsView(state=s, active=False)
        self.comfort = ComfortView(state=s, active=False)
        self.frequency = FrequencyView(state=s, active=False)
        self.modes = ModesView(state=s, active=False)
        self.equations = EquationsView(state=s, active=False)
        self.hysteresis = HysteresisView(state=s, active=False)
        self.export = ExportView(state=s)
        pages = (
            ("Time response", self.time_response),
            ("Tire loads", self.tire_loads),
            ("Frequency response", self.frequency),
            ("Ride comfort & loads", self.comfort),
            ("Modes", self.modes),
            ("Nonlinear", self.hysteresis),
            ("Equations", self.equations),
            ("Export / files", self.export),
        )
        self.tab_views = tuple(view if isinstance(view, TabView) else None for _, view in pages)
        self.error = pn.pane.Alert("", alert_type="danger", visible=False, sizing_mode="stretch_width")
        s.param.watch(self._show_error, "error")
        self.tabs = pn.Tabs(
            *pages,
            dynamic=False,
            sizing_mode="stretch_width",
        )

        self.tabs.param.watch(self._tab_changed, "active")

    def _tab_changed(self, event):
        # a tab's view redraws only while it is on screen
        for index, view in enumerate(self.tab_views):
            if view is not None:
                view.active = index == event.new

    def _show_error(self, event):
        self.error.object = f"**Input rejected** (the plots keep the last valid result): {event.new}" if event.new else ""
        self.error.visible = bool(event.new)

    def panel(self) -> pn.viewable.Viewable:
        """The whole dashboard as one layout (sidebar beside the main column), e.g. inline in Jupyter."""
        sidebar = pn.Column(pn.pane.Markdown(ABOUT, styles={"font-size": "9pt"}), self.controls, width=360)
        return pn.Row(sidebar, pn.Column(self.error, self.schematic, self.tabs, sizing_mode="stretch_width"),
                      sizing_mode="stretch_width")

    def template(self) -> pn.template.FastListTemplate:
        return pn.template.FastListTemplate(
            title=TITLE,
            sidebar=[pn.pane.Markdown(ABOUT, styles={"font-size": "9pt"}), self.controls],
            main=[pn.Column(self.error, self.schematic, self.tabs, sizing_mode="stretch_width")],
            sidebar_width=360,
            accent="#1f5fbf",
            theme_toggle=False,
            font="system-ui, -apple-system, Segoe UI, Roboto, sans-serif",
            font_url="",  # no web font: the page must work offline
        )


def create_app(state: SessionState | None = None) -> pn.template.FastListTemplate:
    """The factory every browser session calls."""
    return App(state).template()


pn.extension("tabulator", notifications=False, sizing_mode="stretch_width")

if __name__.startswith("bokeh"):  # served by `panel serve`
    create_app().servable(title="Tandem ride")
