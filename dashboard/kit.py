"""The sidebar's widgets as the very Bokeh models Panel renders, built without Panel's Python objects.

A Panel widget is a ``param.Parameterized`` with its own watchers, design
modifiers and layout bookkeeping on top of the Bokeh model the browser sees:
~2 ms of server CPU each, ~5 ms for a slider with its (i) tooltip beside it.
The sidebar's ~110 Panel objects would be a third of a new session's CPU.  Here the
same Bokeh models (``Slider``, Panel's ``CustomSelect``, ``RadioButtonGroup``,
``Button``, ``Card``, ``HTML``, ``TooltipIcon``) are made directly, with the
properties Panel's design gives them, so the page looks and behaves the same
(and its browser tests find the same DOM); each costs ~0.3 ms.

The design's look of each kind (style sheets, CSS classes, margins) is read
once per process from Panel itself, by rendering one Panel component of each
kind in the dashboard's design (:func:`looks`).  :class:`Kit` makes one
document's models; they share that document's style-sheet models.
"""

from __future__ import annotations

import functools
import html
import time
import uuid
from contextlib import contextmanager
from typing import Callable

import panel as pn
from bokeh.models import Div, GridBox, ImportedStyleSheet, Row, Slider, Spinner, Tooltip
from bokeh.models.dom import HTML as DomHTML
from panel.io.resources import patch_stylesheet
from panel.io.state import set_curdoc, state as pn_state
from panel.models.layout import Card, Column as PanelColumn
from panel.models.markup import HTML
from panel.models.widgets import Button, CustomSelect, RadioButtonGroup, TooltipIcon

from .design import OfflineFast
from .reuse import copyable

__all__ = ["Kit", "Merge", "Message", "busy", "forget", "layout_sheets", "looks", "markdown_html", "scratch_page"]

#: What a look keeps of Panel's rendered model: how it is drawn, not what it holds.
_LOOK_PROPERTIES = ("stylesheets", "css_classes", "margin", "min_width", "align", "sizing_mode", "button_type", "disable_math",
                    "header_css_classes", "button_css_classes", "header_background", "header_color", "mode", "width")


def _samples() -> dict[str, pn.viewable.Viewable]:
    return {
        "slider": pn.widgets.FloatSlider(label="x", start=0.0, end=1.0, value=0.5, sizing_mode="stretch_width"),
        "select": pn.widgets.Select(label="x", options=["a", "b"]),
        "toggle": pn.widgets.RadioButtonGroup(options=["a", "b"], color="primary", variant="outline"),
        "button": pn.widgets.Button(label="x", sizing_mode="stretch_width"),
        "int_input": pn.widgets.IntInput(label="x", value=1),
        "markdown": pn.pane.Markdown("x"),
        "alert": pn.pane.Alert("x", alert_type="danger"),
        "row": pn.Row(sizing_mode="stretch_width"),
        "column": pn.Column(sizing_mode="stretch_width"),
        "tooltip_icon": pn.widgets.TooltipIcon(value="x"),
        "card": pn.Card(title="x", sizing_mode="stretch_width"),
        "gridbox": pn.GridBox(ncols=2, sizing_mode="stretch_width"),
        "bokeh_pane": pn.pane.Bokeh(Div(), sizing_mode="stretch_width"),
    }


#: Panel's process-wide registries (private) that a page's document is dropped from by :func:`forget`, by document.
BY_DOCUMENT = ("_locations", "_templates", "_notifications", "_periodic", "_stylesheets")
#: Every registry :func:`forget` reads (looked up with a default: one that moved is left alone).
REGISTRIES = ("_indicators", "_views", "_fake_roots", *BY_DOCUMENT)


def forget(doc, page) -> None:
    """Drop what Panel's process-wide state registered for a scratch page (a session's is dropped on close)."""
    indicators = getattr(pn_state, "_indicators", [])
    if page.busy_indicator in indicators:
        indicators.remove(page.busy_indicator)
    getattr(page, "_refs", {}).pop(doc, None)
    views = getattr(pn_state, "_views", {})
    for ref in [ref for ref, entry in views.items() if entry[2] is doc]:
        del views[ref]
        fake_roots = getattr(pn_state, "_fake_roots", [])
        if ref in fake_roots:
            fake_roots.remove(ref)
    for name in BY_DOCUMENT:
        getattr(pn_state, name, {}).pop(doc, None)
    # outside a served session a page renders Panel's one process-wide notification area, which keeps the page's document
    area = getattr(pn_state, "_notification", None)
    if area is not None:
        area._documents.pop(doc, None)
        for ref in [ref for ref, (model, _) in area._models.items() if model.document is doc]:
            del area._models[ref]


@contextmanager
def scratch_page(make: Callable[[], "pn.template.BaseTemplate"]):
    """``with scratch_page(make) as page``: the page ``make()`` returns, rendered into a scratch document, then
    forgotten (:func:`forget`): nothing of it may belong to, or keep, the session that asked."""
    from bokeh.document import Document

    doc = Document()
    with set_curdoc(doc):
        page = make()
        with doc.models.freeze():  # one walk of the page's models, not one per root
            page.server_doc(doc)
    try:
        yield page
    finally:
        forget(doc, page)


@functools.cache
def looks() -> dict[str, dict]:
    """Per kind, the drawing properties Panel's design (the dashboard's) gives its Bokeh model.

    Style sheets are kept as text (inline CSS) or ``("url", url)``.  The card's
    header row and title are the kinds ``"card_header"`` and ``"card_title"``.
    """
    samples: dict[str, pn.viewable.Viewable] = {}

    def page():
        samples.update(_samples())  # made with the scratch document current
        return pn.template.FastListTemplate(sidebar=list(samples.values()), design=OfflineFast, theme_toggle=False)

    with scratch_page(page):
        roots = {kind: next(iter(sample._models.values()))[0] for kind, sample in samples.items()}
    out = {}

    def look(model) -> dict:
        props = model.properties_with_values(include_defaults=False)
        # plain lists: Bokeh's own list of a model records its owners, and a list kept here would keep every model made from it
        kept = {k: list(v) if isinstance(v, list) else v for k, v in props.items() if k in _LOOK_PROPERTIES}
        kept["stylesheets"] = [s if isinstance(s, str) else ("url", s.url) for s in props.get("stylesheets", [])]
        return kept

    for kind, sample in samples.items():
        model = roots[kind]
        out[kind] = look(model)
        if kind == "card":
            header = model.children[0]
            out["card_header"] = look(header)
            out["card_title"] = look(header.children[0])
    for kind in ("card", "row", "column"):
        out[kind].pop("min_width", None)  # Panel derives it from the children
    return out


#: Panel's (private) Markdown helpers: what a Markdown pane renders, and its parser; read with a fallback.
_MARKDOWN_TRANSFORM, _MARKDOWN_PARSER = "_transform_object", "_get_parser"


def layout_sheets(layout: type) -> list:
    """The style sheets of a Panel layout class (``pn.Column``), for a bare Bokeh layout drawn as it is."""
    return list(getattr(layout, "_stylesheets", ()))  # Panel's (private): none if it moved


@functools.lru_cache(maxsize=512)  # bounded: a message's text can differ each time
def markdown_html(text: str) -> str:
    """Markdown as the (escaped) text of Panel's HTML model, as a Markdown pane renders it."""
    pane = pn.pane.Markdown(text)
    transform = getattr(pane, _MARKDOWN_TRANSFORM, None)  # cheaper than rendering the pane
    if transform is not None:
        return transform(text)["object"]
    return pane.get_root().text


class Message:
    """A model shown by its Markdown text, as a Markdown pane is: ``object`` (the Markdown) and ``visible``.

    Only a changed text is rendered (:meth:`render`) and sent.
    """

    def __init__(self, model, text: str = ""):
        self.model = model
        self._text = None
        self.object = text

    @staticmethod
    def render(text: str) -> str:
        """The model's ``text`` for a Markdown text (Panel's Markdown pane's HTML)."""
        return markdown_html(text)

    @property
    def object(self) -> str:
        return self._text

    @object.setter
    def object(self, text: str) -> None:
        if text != self._text:
            self._text = text
            self.model.text = self.render(text)

    @property
    def visible(self) -> bool:
        return self.model.visible

    @visible.setter
    def visible(self, value: bool) -> None:
        self.model.visible = value


@functools.cache
def _tooltip_html(text: str) -> str:
    parser = getattr(pn.pane.Markdown, _MARKDOWN_PARSER, None)
    if parser is None:
        return html.unescape(markdown_html(text))
    return parser("markdown-it", (), False).render(text)


def tooltip(text: str) -> Tooltip:
    """A help tooltip as Panel makes a widget's description: Markdown, and not synced back.

    BokehJS sets a shown tooltip's ``target`` to a DOM element; a synced
    tooltip would send that element to the server and fail the page.  A text
    without Markdown is the tooltip's content itself, not an HTML model (one
    model fewer to build and send for each of the sidebar's ~25 tooltips).
    """
    rendered = _tooltip_html(text)
    content = text if rendered.strip() == f"<p>{html.escape(text)}</p>" else DomHTML(html=rendered)
    return Tooltip(content=content, position="right", syncable=False,
                   stylesheets=[":host { white-space: initial; max-width: 300px; }"])


@contextmanager
def busy():
    """Panel's busy indicator (the header spinner) on while a bare model's callback runs, as for Panel's own widgets."""
    add, remove = getattr(pn_state, "_add_busy_event", None), getattr(pn_state, "_remove_busy_event", None)
    event = f"kit-{uuid.uuid4().hex}"
    if add is not None and remove is not None:
        add(event)
    try:
        yield
    finally:
        if add is not None and remove is not None:
            remove(event)


@copyable  # a prototype's copy (dashboard.controls.sidebar_models) has its own style-sheet models
class Kit:
    """Makes one document's sidebar models in the dashboard's look; they share its style-sheet models."""

    def __init__(self):
        self._sheets: dict[str, ImportedStyleSheet] = {}
        self._bound: list = []  # models given Python callbacks (see unbind)

    def unbind(self) -> None:
        """Drop the Python callbacks of this kit's models (when their session closes).

        The callbacks refer to the session's state; a closed document can outlive
        its session (Panel's process-wide busy-indicator task keeps the context of
        the session that first started it, and with it that document), and the
        state must not live on with it.
        """
        for model in self._bound:
            for callbacks in ("_callbacks", "_event_callbacks"):  # Bokeh's (private): no public call drops them all
                getattr(model, callbacks, {}).clear()
        self._bound.clear()

    # -- looks --------------------------------------------------------------------
    def _sheet(self, url: str) -> ImportedStyleSheet:
        sheet = self._sheets.get(url)
        if sheet is None:
            sheet = self._sheets[url] = ImportedStyleSheet(url=url)
        return sheet

    def patch_sheets(self, doc) -> None:
        """Point sheets made after the page was rendered at the server's files, as Panel did for the page."""
        dist_url = getattr(doc, "_template_variables", {}).get("dist_url")
        if dist_url:
            for sheet in self._sheets.values():
                patch_stylesheet(sheet, dist_url)

    def _props(self, kind: str, overrides: dict) -> dict:
        look = {k: list(v) if isinstance(v, list) else v for k, v in looks()[kind].items()}
        look["stylesheets"] = [s if isinstance(s, str) else self._sheet(s[1]) for s in look["stylesheets"]]
        extra = overrides.pop("css_classes", ())
        if extra:
            look["css_classes"] = [*look.get("css_classes", []), *extra]
        return {**look, **overrides}

    # -- models -------------------------------------------------------------------
    def slider(self, title: str, start: float, end: float, value: float, step: float, **props) -> Slider:
        return Slider(**self._props("slider", dict(title=title, start=start, end=end, value=value, step=step, **props)))

    def select(self, title: str, options: list[str], value: str, description: str | None = None, **props) -> CustomSelect:
        if description:
            props["description"] = tooltip(description)
        return CustomSelect(**self._props("select", dict(title=title, options=[(o, o) for o in options], value=value, **props)))

    def toggle(self, labels: list[str], active: int, description: str | None = None, **props) -> RadioButtonGroup:
        """A button group whose chosen button is filled and the others outlined (visible on a projector)."""
        if description:
            props["tooltip"] = tooltip(description)
        return RadioButtonGroup(**self._props("toggle", dict(labels=list(labels), active=active, **props)))

    def button(self, label: str, button_type: str = "default", **props) -> Button:
        return Button(**self._props("button", dict(label=label, button_type=button_type, **props)))

    def int_input(self, title: str, value: int, description: str | None = None, **props) -> Spinner:
        if description:
            props["description"] = tooltip(description)
        return Spinner(**self._props("int_input", dict(title=title, value=value, **props)))

    def markdown(self, text: str, **props) -> HTML:
        return HTML(**self._props("markdown", dict(text=markdown_html(text), **props)))

    def alert(self, text: str, **props) -> HTML:
        """Markdown in a red box, as Panel's ``Alert(alert_type="danger")`` draws it."""
        return HTML(**self._props("alert", dict(text=markdown_html(text), **props)))

    def help_icon(self, text: str, **props) -> TooltipIcon:
        """An (i) icon whose tooltip is ``text``, as Panel's ``TooltipIcon`` widget."""
        return TooltipIcon(**self._props("tooltip_icon", dict(description=tooltip(text), **props)))

    def with_help(self, widget, text: str) -> Row:
        """A widget with an (i) tooltip beside it (a slider has no description of its own)."""
        icon = self.help_icon(text, width=20, min_width=20, margin=(30, 0, 0, 0), align="center")
        return self.row([widget, icon])

    def row(self, children: list, **props) -> Row:
        """Models side by side, as Panel's ``Row`` draws them."""
        return Row(**self._props("row", dict(children=children, **props)))

    def column(self, children: list, **props) -> PanelColumn:
        """Models one under the other, as Panel's ``Column`` draws them (Panel's own Bokeh model of it)."""
        return PanelColumn(**self._props("column", dict(children=children, **props)))

    def as_panes(self, models: list) -> list:
        """Give Bokeh models (figures, buttons) the style sheets Panel's Bokeh pane gives the model it shows.

        They can then sit in a bare Bokeh layout, in one Panel pane, as if each had its own:
        a Panel pane costs ~0.8 ms of every new session to make.
        """
        pane_sheets = self._props("bokeh_pane", {})["stylesheets"]
        for model in models:
            model.stylesheets = [*pane_sheets, *model.stylesheets]
        return models

    def grid(self, children: list, ncols: int, **props) -> GridBox:
        """Bokeh models (figures) in ``ncols`` equal columns, drawn as Panel's GridBox of Bokeh panes draws them.

        One pane for the grid instead of one per figure (the time tab has nine figures).
        """
        self.as_panes(children)
        cells = [(child, index // ncols, index % ncols, 1, 1) for index, child in enumerate(children)]
        # as Panel's GridBox: a dimension in which every child stretches is shared equally
        equal = [f"equal-{dim}" for dim in ("width", "height")
                 if all((child.sizing_mode or "").endswith(("_both", f"_{dim}")) for child in children)]
        look = self._props("gridbox", dict(children=cells, **props))
        return GridBox(**{**look, "css_classes": equal})

    def card(self, title: str, children: list, collapsed: bool = False) -> Card:
        title_html = HTML(**self._props("card_title", dict(text=html.escape(f"<h3>{html.escape(title)}</h3>"))))
        header = Row(**self._props("card_header", dict(children=[title_html])))
        return Card(**self._props("card", dict(children=[header, *children], collapsed=collapsed, name=title)))

    # -- callbacks ----------------------------------------------------------------
    @staticmethod
    def run(fn: Callable[[], None]) -> None:
        """Run a widget's callback as Panel runs its own: the page's document current, its busy indicator on."""
        doc = pn_state.curdoc
        with busy():
            if doc is None:
                fn()
            else:
                with set_curdoc(doc):
                    fn()

    def on_value(self, model, attr: str, apply: Callable, merge_ms: int = 0) -> None:
        """Call ``apply(new)`` when ``model.attr`` changes; in a served page, changes ``merge_ms`` apart are merged.

        A change after a quiet spell is applied at once.  A slider's drag sends a change per
        step, and more queue while one is applied (the solve holds the server): those that
        come within ``merge_ms`` of the last applied change wait that long and are applied
        as one, the last value (:class:`Merge`).
        """
        merge = Merge(lambda value: self.run(lambda: apply(value)), merge_ms,
                      lambda fn, ms: model.document.add_timeout_callback(fn, ms)) if merge_ms else None

        def changed(_attr, _old, new):
            doc = model.document
            if doc is None or doc.session_context is None:  # not in a served page (being built, or no server)
                apply(new)
            elif merge is None:
                self.run(lambda: apply(new))
            else:
                merge(new)

        model.on_change(attr, changed)
        self._bound.append(model)

    def on_click(self, button: Button, fn: Callable[[], None]) -> None:
        """Call ``fn()`` when ``button`` is clicked, as Panel runs a button's callback (:meth:`run`)."""
        button.on_event("button_click", lambda _event: self.run(fn))
        self._bound.append(button)


_NOTHING = object()


class Merge:
    """Apply values at once after a quiet spell, else merge them into one later apply (the last value).

    ``merge(value)`` applies ``value`` now if the last apply ended ``wait_ms`` ago or more;
    otherwise it keeps ``value`` and, once, asks ``schedule(fn, ms)`` to apply the kept
    value when ``wait_ms`` have passed since the last apply ended.  ``clock()`` gives ms.
    """

    def __init__(self, apply: Callable, wait_ms: float, schedule: Callable, clock: Callable[[], float] | None = None):
        self.apply, self.wait_ms, self.schedule = apply, wait_ms, schedule
        self.clock = clock if clock is not None else lambda: time.monotonic() * 1e3
        self._ended = -float("inf")  # when the last apply ended
        self._kept = _NOTHING  # the value a scheduled apply will take

    def __call__(self, value) -> None:
        scheduled = self._kept is not _NOTHING
        self._kept = value
        if scheduled:
            return
        left = self._ended + self.wait_ms - self.clock()
        if left <= 0:
            self._flush()
        else:
            self.schedule(self._flush, left)

    def _flush(self) -> None:
        value, self._kept = self._kept, _NOTHING
        try:
            self.apply(value)
        finally:
            self._ended = self.clock()


