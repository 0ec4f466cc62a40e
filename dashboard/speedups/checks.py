"""Speed-up ``document_checks``: no per-session document validation or error diagnostics (Bokeh 3.9).

Bokeh validates each new document (~10 % of a session's server CPU) and checks the
signature of every ``on_change`` callback Panel registers (its "expensive error
diagnostics", ~7 %).  Every session builds the same kind of page, and
``tests/test_classroom.py`` validates the whole page with every tab built, so a
served process skips both.  Without this speed-up Bokeh's defaults hold.
"""

from __future__ import annotations

from bokeh.settings import settings as bokeh_settings

__all__ = ["install", "uninstall"]

_SETTINGS = ("perform_document_validation", "perform_error_diagnostics")


def install(name: str = "document_checks") -> None:
    settings = [getattr(bokeh_settings, setting) for setting in _SETTINGS]  # a missing one raises before any is set
    for setting in settings:
        setting.set_value(False)


def uninstall(name: str = "document_checks") -> None:
    for setting in _SETTINGS:
        getattr(bokeh_settings, setting).unset_value()
