"""The served dashboard: ``panel serve dashboard/app.py``.

Nothing is computed at import: every browser session calls :func:`create_app`,
which builds its own state (from the factory) and its own views.  A tab's view
is built the first time it is shown, so a new session pays for the side view,
the sidebar and the first tab only.
"""

from __future__ import annotations

import sys
from pathlib import Path

import panel as pn
from bokeh.models import Button, CustomJS

if __package__ in (None, ""):  # run as a script by `panel serve`: make the project importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dashboard.controls import Controls  # noqa: E402
from dashboard.design import OfflineFast  # noqa: E402  (a module of its own: `panel serve` runs this file anew for each session)
from dashboard.kit import Kit, Message, layout_sheets, looks, scratch_page  # noqa: E402
from dashboard.link import TAB_KEYS, LinkSync  # noqa: E402
from dashboard.lifecycle import local_style_sheets, prepare_process, release  # noqa: E402  (imported now: it installs its render hook before any session renders)
from dashboard.speedups import busy  # noqa: E402
from dashboard.state import SessionState, create_state  # noqa: E402
from dashboard.views.base import TabView  # noqa: E402
from dashboard.views.comfort import ComfortView  # noqa: E402
from dashboard.views.equations import EquationsView  # noqa: E402
from dashboard.views.export import ExportView  # noqa: E402
from dashboard.views.frequency import FrequencyView  # noqa: E402
from dashboard.views.hysteresis import HysteresisView  # noqa: E402
from dashboard.views.modes import ModesView  # noqa: E402
from dashboard.views.schematic import SchematicView  # noqa: E402
from dashboard.views.study import StudyView  # noqa: E402
from dashboard.views.tire_loads import TireLoadsView  # noqa: E402
from dashboard.views.time_response import TimeResponseView  # noqa: E402

TITLE = "Tandem ride · Tatra T810 half truck: independent axles vs walking beam"
ABOUT = (
    "Linear state-space half-truck models of the Tatra T810 6x6 (one side), each side optionally nonlinear "
    "(leaf and pivot friction, bump stops, tire lift-off). Parameters are **estimates** "
    "(the source paper publishes none). z up, pitch nose-up, s rearward from the front axle."
)
#: The tabs: (link key, view attribute, view class), in order (titles in dashboard.link.TAB_KEYS).
TABS = (
    ("time", "time_response", TimeResponseView),
    ("tires", "tire_loads", TireLoadsView),
    ("frequency", "frequency", FrequencyView),
    ("comfort", "comfort", ComfortView),
    ("modes", "modes", ModesView),
    ("nonlinear", "hysteresis", HysteresisView),
    ("study", "study", StudyView),
    ("equations", "equations", EquationsView),
    ("files", "export", ExportView),
)
#: Tab position by view attribute.
TAB_INDEX = {attr: index for index, (_, attr, _) in enumerate(TABS)}
#: Copies the page URL (the configuration) to the clipboard; plain http on a classroom network has no
#: clipboard API, so it falls back to a text area copy, and last to a prompt to copy by hand.
COPY_LINK_JS = """
const url = window.location.href;
const done = () => { button.label = 'Link copied'; setTimeout(() => { button.label = label; }, 2000); };
const fallback = () => {
  const area = document.createElement('textarea');
  area.value = url; document.body.appendChild(area); area.select();
  let ok = false;
  try { ok = document.execCommand('copy'); } catch (err) { ok = false; }
  document.body.removeChild(area);
  if (ok) { done(); } else { window.prompt('Copy this link:', url); }
};
if (navigator.clipboard && window.isSecureContext) { navigator.clipboard.writeText(url).then(done, fallback); } else { fallback(); }
"""
#: Keeps the side view on screen while the tabs scroll under it (a projector shows both at 1280x720).
STICKY = {"position": "sticky", "top": "0", "z-index": "20", "background": "var(--background-color, white)"}


class App:
    """One session's dashboard: the state plus every view bound to it."""

    def __init__(self, state: SessionState | None = None, location=None, query: dict | None = None):
        self.state = state if state is not None else create_state()
        s = self.state
        # a Bokeh button with its CustomJS set now (see SchematicView: Panel's js_on_click is slow and keeps sessions alive)
        self._kit = kit = Kit()  # the page's own models (about text, message, top pane) share its style sheets
        self.copy_link = Button(label="Copy link to this configuration", button_type="primary", sizing_mode="stretch_width",
                                margin=(5, 10))
        self.copy_link.js_on_event("button_click", CustomJS(args={"button": self.copy_link, "label": self.copy_link.label},
                                                            code=COPY_LINK_JS))
        # the whole sidebar is one pane: a Panel root costs ~3 ms of every new session
        about = kit.markdown(ABOUT, styles={"font-size": "9pt", "padding": "0"}, margin=(0, 10))  # where it was as a page root
        self.controls = Controls(state=s, header=[about, *kit.as_panes([self.copy_link])])
        self.schematic = SchematicView(state=s)
        self._views: dict[str, object] = {}
        self.error = Message(kit.alert("", visible=False, sizing_mode="stretch_width", margin=(0, 10)))
        s.param.watch(self._show_error, "error")
        # a tab's slot gets its view when first shown (a tab's own object replaced in the page left BokehJS's hidden
        # tab over the shown one: the slot's content is replaced instead). Every slot is rendered from the start:
        # with Panel's dynamic tabs every switch is ~0.6 s slower in the browser, and rendering the other slots at
        # the first switch saves a new session ~7 ms but costs that switch ~0.25 s
        self._slots = [pn.Column(sizing_mode="stretch_width") for _ in TABS]
        self.tabs = pn.Tabs(*((TAB_KEYS[key], slot) for (key, _, _), slot in zip(TABS, self._slots)),
                            dynamic=False, sizing_mode="stretch_width")
        self.tabs.param.watch(self._tab_changed, "active")
        self.link = LinkSync(s, self.tabs, [key for key, _, _ in TABS], location, query or {})
        self._tab_changed()

    # -- tabs, built when first shown ---------------------------------------
    def view(self, name: str):
        """The view of a tab by its attribute name (``"comfort"``), built on first use."""
        if name not in self._views:
            index = TAB_INDEX[name]
            cls = TABS[index][2]
            view = cls(state=self.state, active=False) if issubclass(cls, TabView) else cls(state=self.state)
            self._views[name] = view
            self._slots[index][:] = [view]
        return self._views[name]

    def __getattr__(self, name: str):
        # app.comfort, app.modes ...: the tab views, built on first access
        if name.startswith("_") or name not in TAB_INDEX:
            raise AttributeError(name)
        return self.view(name)

    @property
    def tab_views(self) -> tuple:
        """The tab views in tab order (None where a tab is not built yet or is not a TabView)."""
        return tuple(v if isinstance(v := self._views.get(attr), TabView) else None for _, attr, _ in TABS)

    def show(self, name: str) -> None:
        """Open the tab of a view (by attribute name), building it if needed."""
        self.tabs.active = TAB_INDEX[name]

    def _tab_changed(self, *_) -> None:
        # the shown tab's view is built now; a view redraws only while it is on screen
        with pn.io.hold():
            self.view(TABS[self.tabs.active][1])
            for index, (_, attr, _) in enumerate(TABS):
                view = self._views.get(attr)
                if isinstance(view, TabView):
                    view.active = index == self.tabs.active

    # -- messages -------------------------------------------------------------
    def _show_error(self, event) -> None:
        message = event.new
        self.error.object = f"**Not applied** (every plot still shows the last valid result): {message}" if message else ""
        self.error.visible = bool(message)
        if message and pn.state.notifications is not None:  # where the user is looking, not at the top of a column
            pn.state.notifications.error(message, duration=8000)

    # -- layout -----------------------------------------------------------------
    def main(self) -> pn.Column:
        """The main column: the messages and the side view stay on top while the tabs scroll."""
        # one pane, drawn as Panel's Column of the message and the side view's pane
        kit = self._kit
        top = kit.column([self.error.model, *kit.as_panes([self.schematic.layout])], sizing_mode="stretch_width", styles=STICKY,
                         margin=0)
        return pn.Column(pn.pane.Bokeh(top, sizing_mode="stretch_width", stylesheets=layout_sheets(pn.Column)), self.tabs,
                         sizing_mode="stretch_width")

    def sidebar(self) -> list:
        return [self.controls]  # the about text, the copy-link button and the cards

    def panel(self) -> pn.viewable.Viewable:
        """The whole dashboard as one layout (sidebar beside the main column), e.g. inline in Jupyter."""
        return pn.Row(pn.Column(*self.sidebar(), width=360), self.main(), sizing_mode="stretch_width")

    def template(self) -> pn.template.FastListTemplate:
        return pn.template.FastListTemplate(
            title=TITLE,
            sidebar=self.sidebar(),
            main=[self.main()],
            sidebar_width=340,
            accent="#1f5fbf",
            theme_toggle=False,
            main_layout=None,
            font="system-ui, -apple-system, Segoe UI, Roboto, sans-serif",
            font_url="",
            design=OfflineFast,
        )


def create_app(state: SessionState | None = None) -> pn.template.FastListTemplate:
    """The factory every browser session calls: its own state, views and link to the page URL."""
    served = pn.state.curdoc is not None and pn.state.curdoc.session_context
    location = pn.state.location if served else None
    if served:  # a closed session's objects are released (only in a server session: the list is global otherwise)
        pn.state.on_session_destroyed(release)
    return App(state, location=location, query=dict(pn.state.session_args) if served else None).template()


def warm_process() -> None:
    """Build one page into a scratch document and drop it: what every session reuses is then made (and frozen).

    The prototypes, the default settings' solve, the compiled kernels and the memos; ~0.5 s once
    per server process, before its first session (:func:`dashboard.lifecycle.prepare_process`).
    """
    looks()  # the sidebar's look, read from Panel once per process, before any page is built
    with scratch_page(lambda: App().template()):
        pass  # nothing of it stays in Panel's registries (and so, frozen, for good)


def serve(title: str = "Tandem ride") -> pn.template.FastListTemplate:
    """Build this session's page into the server's current document (what ``panel serve`` runs)."""
    prepare_process(warm=warm_process)
    doc = pn.state.curdoc
    if doc is None:
        return create_app().servable(title=title)
    # Bokeh walks the whole model graph after every root it adds (~10 for the template): walk it once
    with local_style_sheets(doc), doc.models.freeze():
        page = create_app().servable(title=title)
    busy.attach(doc, page.busy_indicator)  # with the speed-up: its spinner turns for this session's work only
    return page


if __name__.startswith("bokeh"):  # served by `panel serve`
    # Panel gives every component class an IDE signature at each call, ~4 ms of every session: none in a server
    pn.extension("tabulator", "mathjax", notifications=True, sizing_mode="stretch_width", apply_signatures=False)
    serve()
