"""Speed-up ``document_checks``: no per-session document validation or error diagnostics (Bokeh 3.9).

Bokeh validates each new document (~10 % of a session's server CPU) and checks the
signature of every ``on_change`` callback Panel registers (its "expensive error
diagnostics", ~7 %; a setting from Bokeh 3.9.1 on).  Every session builds the same kind of page, and
``tests/test_classroom.py`` validates the whole page with every tab built, so a
served process skips both.  Without this speed-up Bokeh's defaults hold.
"""

from __future__ import annotations

from bokeh.settings import settings as bokeh_settings

__all__ = ["install", "uninstall"]

#: Bokeh's settings this turns off: the first is required, the second is there from Bokeh 3.9.1 on (before it
#: the callback signatures are always checked, and nothing can be turned off).
_SETTINGS = ("perform_document_validation",)
_OPTIONAL = ("perform_error_diagnostics",)
_SET: list[str] = []


def install(name: str = "document_checks") -> None:
    names = [*_SETTINGS, *(setting for setting in _OPTIONAL if hasattr(bokeh_settings, setting))]
    settings = [getattr(bokeh_settings, setting) for setting in names]  # a missing one raises before any is set
    for setting_name, setting in zip(names, settings):
        setting.set_value(False)
        _SET.append(setting_name)


def uninstall(name: str = "document_checks") -> None:
    while _SET:
        getattr(bokeh_settings, _SET.pop()).unset_value()
