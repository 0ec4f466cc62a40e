"""Shared test helpers."""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

import pytest

from skip_policy import pytest_configure, pytest_runtest_logreport, pytest_sessionfinish  # noqa: F401 (hooks)

# Playwright never downloads a browser here: every test that takes `page` drives Debian's Chromium
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args):
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: run `make test` (it installs Debian's chromium) or `apt-get install chromium`")
    return {
        **browser_type_launch_args,
        "executable_path": CHROMIUM,
        "args": ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"],
    }


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args):
    return {**browser_context_args, "viewport": {"width": 1600, "height": 1000}}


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
