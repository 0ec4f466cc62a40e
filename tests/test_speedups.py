"""The speed-ups' fence (dashboard.speedups): picked by TANDEM_RIDE_SPEEDUPS, checked against the verified
framework versions, and each one's result the frameworks' own."""

from __future__ import annotations

import logging

import pytest

from dashboard import speedups

pytestmark = pytest.mark.xdist_group("bokeh_patches")  # the speed-ups are process-wide

ALL = tuple(s.name for s in speedups.SPEEDUPS)


@pytest.mark.parametrize("value, expected", [
    ("", ALL), ("1", ALL), ("all", ALL), ("0", ()), ("off", ()), ("none", ()),
    ("busy,warm", ("busy", "warm")),
    ("-busy, -warm", tuple(name for name in ALL if name not in ("busy", "warm"))),
])
def test_the_environment_picks_the_speed_ups(value, expected):
    assert tuple(s.name for s in speedups.selected(value)) == expected


def test_an_unknown_name_is_said_and_ignored(caplog):
    with caplog.at_level(logging.WARNING, logger="dashboard.speedups"):
        picked = speedups.selected("busy,fast_everything")
    assert [s.name for s in picked] == ["busy"] and "fast_everything" in caplog.text


def test_a_version_outside_the_verified_minors_is_refused_by_name(monkeypatch):
    by_name = {s.name: s for s in speedups.SPEEDUPS}
    missing = speedups.SpeedUp("x", "checks", {"no-such-distribution": ("1.0",)}, "")
    assert missing.version_problem() == "no-such-distribution is not installed"
    monkeypatch.setattr(speedups, "_installed_version", lambda package: {"bokeh": "3.10.0", "panel": "1.9.6"}[package])
    assert by_name["bokeh_models"].version_problem() == "bokeh 3.10.0 is not among the verified 3.9"
    assert by_name["busy"].version_problem() is None  # Panel's only


def test_every_speed_up_installs_on_the_locked_versions_and_uninstalls_to_the_frameworks_own():
    """On the versions requirements/ locks, each installs; taken out, every replaced function is upstream's again."""
    import panel.io.document as panel_document
    import panel.io.server as panel_server
    from bokeh.core.has_props import HasProps
    from bokeh.core.serialization import Serializer
    from bokeh.server.views.ws import WSHandler
    from bokeh.settings import settings as bokeh_settings
    from panel.io.state import state as pn_state

    from dashboard import reuse

    def function(f):  # a bound method's function
        return getattr(f, "__func__", f)

    def upstream():
        return (HasProps.__init__, Serializer.encode, panel_server.bundle_resources, panel_document.dispatch_tornado,
                WSHandler.send_message, function(pn_state._add_busy_event), reuse._copier,
                bokeh_settings.perform_document_validation())

    with speedups.only([]):
        own = upstream()
        assert own[-1] is True and own[-2] is None  # Bokeh validates; prototypes build anew
        with speedups.only(ALL) as outcome:
            assert outcome == {name: "installed" for name in ALL}
            changed = upstream()
            assert all(a is not b for a, b in zip(own[:-1], changed[:-1])) and changed[-1] is False
        assert upstream() == own


def test_document_checks_turn_off_what_this_bokeh_has(monkeypatch):
    """Bokeh 3.9.0 has no error-diagnostics setting (3.9.1 added it): validation is still turned off, then back on."""
    from bokeh.settings import settings as bokeh_settings

    from dashboard.speedups import checks

    monkeypatch.setattr(checks, "_OPTIONAL", ("_not_in_this_bokeh",))
    with speedups.only([]):
        with speedups.only(["document_checks"]) as outcome:
            assert outcome == {"document_checks": "installed"}
            assert bokeh_settings.perform_document_validation() is False
            if hasattr(bokeh_settings, "perform_error_diagnostics"):  # Bokeh 3.9.1 on: not among those turned off here
                assert bokeh_settings.perform_error_diagnostics() is True
        assert bokeh_settings.perform_document_validation() is True
