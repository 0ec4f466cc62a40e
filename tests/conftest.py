"""Shared test helpers."""

from __future__ import annotations

from contextlib import contextmanager

import pytest


@contextmanager
def _whole_page():
    """The whole page in one Bokeh document, inside it as the current document: ``with whole_page() as (doc, app)``.

    Every tab is built and the sidebar is added again with every card open, so each kind of
    model a session can hold is in the document.
    """
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from dashboard.app import TABS, App

    doc = Document()
    with set_curdoc(doc):
        app = App()
        for _, attr, _ in TABS:
            app.view(attr)
        app.template().server_doc(doc)
        controls = app.controls.__panel__()
        for title in app.controls.cards:
            app.controls.open(title)
        doc.add_root(controls.get_root(doc))
        yield doc, app


@pytest.fixture
def whole_page():
    return _whole_page
