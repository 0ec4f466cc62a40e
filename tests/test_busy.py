"""With the speed-up busy (dashboard.speedups.busy), a busy event turns the spinner of its own session only, not
every open session's; without it, Panel's own process-wide busy state holds."""

from __future__ import annotations

import gc
import weakref

import pytest
from bokeh.document import Document
from panel.widgets import LoadingSpinner
from panel.io.state import set_curdoc, state as pn_state

from dashboard import speedups
from dashboard.speedups import busy

pytestmark = pytest.mark.xdist_group("bokeh_patches")  # the speed-ups are process-wide


def _sessions(n: int = 2):
    docs = [Document() for _ in range(n)]
    spinners = [LoadingSpinner() for _ in range(n)]
    for doc, spinner in zip(docs, spinners):
        pn_state.sync_busy(spinner)  # as a template registers its spinner with Panel
        busy.attach(doc, spinner)
    return docs, spinners


@pytest.fixture
def two_sessions():
    with speedups.only(["busy"]):
        docs, spinners = _sessions()
        yield docs, spinners
    for spinner in spinners:
        if spinner in pn_state._indicators:
            pn_state._indicators.remove(spinner)


def test_without_the_speed_up_every_sessions_spinner_turns_as_in_panel():
    with speedups.only([]):
        (doc_a, _), spinners = _sessions()
        try:
            with set_curdoc(doc_a):
                pn_state._add_busy_event("a-1")
            assert all(spinner.value for spinner in spinners) and pn_state.busy
            pn_state._remove_busy_event("a-1")
            assert not any(spinner.value for spinner in spinners)
        finally:
            for spinner in spinners:
                pn_state._indicators.remove(spinner)


def test_an_event_turns_only_its_sessions_spinner(two_sessions):
    (doc_a, doc_b), (spin_a, spin_b) = two_sessions
    assert spin_a not in pn_state._indicators and spin_b not in pn_state._indicators
    with set_curdoc(doc_a):
        pn_state._add_busy_event("a-1")
        pn_state._add_busy_event("a-2")  # two overlapping events of one session
    assert spin_a.value and not spin_b.value and not pn_state.busy
    pn_state._remove_busy_event("a-1")
    assert spin_a.value, "the spinner stopped while one of its session's events still ran"
    pn_state._remove_busy_event("a-2")
    assert not spin_a.value and not spin_b.value


def test_an_event_of_no_attached_session_is_panels_own(two_sessions):
    _, (spin_a, spin_b) = two_sessions
    with set_curdoc(Document()):
        pn_state._add_busy_event("other")
    assert pn_state.busy and not spin_a.value and not spin_b.value
    pn_state._remove_busy_event("other")
    assert not pn_state.busy


def test_an_attached_session_is_not_kept_alive():
    with speedups.only(["busy"]):
        doc = Document()
        busy.attach(doc, LoadingSpinner())
        ref = weakref.ref(doc)
        del doc
        gc.collect()
        assert ref() is None
