"""The traces CSV over plain HTTP (dashboard/exports.py): written to the served directory, fetched by the browser."""

from __future__ import annotations

import os
import time

import panel as pn

from dashboard.app import App
from dashboard.exports import ENV, MAX_AGE_S, export_dir
from dashboard.views.export import CSV_LABEL, ExportView, traces_csv


def test_without_a_served_directory_the_csv_goes_over_the_websocket(monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    assert export_dir() is None
    view = ExportView(state=App().state)
    assert isinstance(view.csv_download, pn.widgets.FileDownload) and view.exports is None


def test_csv_is_written_to_the_served_directory_and_deleted_with_the_session(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV, str(tmp_path))
    stale = tmp_path / "tandem-ride-old.csv"
    stale.write_text("old")
    os.utime(stale, (time.time() - 2 * MAX_AGE_S,) * 2)
    keep = tmp_path / "tandem-ride-recent.csv"  # another session's file
    keep.write_text("recent")
    app = App()
    view = ExportView(state=app.state)
    assert isinstance(view.csv_download, pn.widgets.Button)
    view.csv_download.clicks += 1  # without a server document the click writes at once
    url = view.carrier.tags[0]
    name = url.removeprefix("exports/")
    assert url.startswith("exports/tandem-ride-") and len(name) > 30  # an unguessable name
    assert (tmp_path / name).read_bytes() == traces_csv(app.state.result)
    assert view.csv_download.name == CSV_LABEL and not view.csv_download.disabled
    assert not stale.exists() and keep.exists()
    # a second export replaces the first; closing the session deletes it
    view.csv_download.clicks += 1
    second = view.carrier.tags[0].removeprefix("exports/")
    assert second != name and not (tmp_path / name).exists() and (tmp_path / second).exists()
    view.exports.clear()
    assert not (tmp_path / second).exists() and keep.exists()


def test_a_missing_directory_falls_back_to_the_websocket(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV, str(tmp_path / "absent"))
    assert export_dir() is None


def test_when_closed_calls_back_weakly_on_a_served_session(tmp_path):
    """The hook both the export and the study view use: it runs on close, and keeps nothing alive."""
    import gc
    import weakref

    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from dashboard.exports import SessionExports
    from dashboard.lifecycle import when_closed

    class Context:  # what a served document has; a bare one has none
        pass

    context = Context()
    doc = Document()
    doc._session_context = lambda: context
    exports = SessionExports(tmp_path)
    exports.write("a,b\n")
    gone = SessionExports(tmp_path)
    with set_curdoc(doc):
        when_closed(exports, "clear")
        when_closed(gone, "clear")
    gone_ref = weakref.ref(gone)
    del gone
    gc.collect()
    assert gone_ref() is None  # the hook held it weakly
    for callback in list(doc.callbacks._session_destroyed_callbacks):
        callback(context)
    assert exports.files == [] and not list(tmp_path.iterdir())
    with set_curdoc(Document()):
        when_closed(exports, "clear")  # no session: nothing registered, no error
