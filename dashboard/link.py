"""A configuration is a link: the session's settings in the page URL's query, and back.

The query holds only what differs from the defaults, one readable key per
setting or truck parameter (``?variant_a=9dof-paper&speed=12&k_Ls=500000&tab=comfort``),
so a teacher can share the state a class should open, and a reload keeps it.
"""

from __future__ import annotations

from collections.abc import Mapping
from urllib.parse import urlencode

from model import PARAMETER_SPECS

from .after_change import AfterChange
from .state import SETTINGS, SessionState

__all__ = ["TAB_KEYS", "query_from_state", "settings_from_query", "LinkSync"]

#: Tab titles by their key in the link.
TAB_KEYS = {"time": "Time response", "tires": "Tire loads", "frequency": "Frequency response",
            "comfort": "Ride comfort & loads", "modes": "Modes", "nonlinear": "Nonlinear", "study": "Design study",
            "equations": "Equations", "files": "Export / files"}
_PARAMETERS = {spec.name for spec in PARAMETER_SPECS}
assert not _PARAMETERS & (set(SETTINGS) | {"preset", "tab"}), "a truck parameter shares a name with a setting"


def _text(value) -> str:
    return f"{value:.10g}" if isinstance(value, float) else str(value)


def query_from_state(state: SessionState, tab: str | None = None) -> dict[str, str]:
    """The query of a state: the settings and parameters that differ from the defaults, and the open tab."""
    settings = state.settings(changed_only=True)
    query = {name: _text(value) for name, value in settings.items() if name != "parameters"}
    query.update({name: _text(value) for name, value in settings["parameters"].items()})
    if tab and tab != "time":
        query["tab"] = tab
    return query


def settings_from_query(query: Mapping[str, object]) -> tuple[dict, str | None]:
    """The :meth:`SessionState.apply_settings` form of a link's query, and its tab key.

    Values may be str, bytes, or lists of them (as ``pn.state.session_args`` gives
    them: the last one counts).  Unknown keys raise ValueError naming them.
    """
    settings: dict = {}
    parameters: dict = {}
    tab = None
    for key, raw in query.items():
        value = raw[-1] if isinstance(raw, (list, tuple)) else raw
        value = value.decode() if isinstance(value, bytes) else str(value)
        if key == "tab":
            if value not in TAB_KEYS:
                raise ValueError(f"tab must be one of {', '.join(TAB_KEYS)}; got {value!r}")
            tab = value
        elif key in _PARAMETERS:
            try:
                parameters[key] = float(value)
            except ValueError:
                raise ValueError(f"{key} must be a number; got {value!r}") from None
        elif key in SETTINGS or key == "preset":
            settings[key] = value
        else:
            raise ValueError(f"unknown key {key!r} in the link")
    if parameters:
        settings["parameters"] = parameters
    return settings, tab


class LinkSync:
    """Keeps the page URL in step with one session's state and open tab, and restores both from it.

    Parameters
    ----------
    state : SessionState
    tabs : panel.Tabs
    keys : sequence of str
        The link key of each tab, in tab order (keys of :data:`TAB_KEYS`).
    location : panel.io.location.Location or None
        The session's ``pn.state.location`` (None outside a server session: nothing to sync).
    query : mapping
        The query the page was opened with (``pn.state.session_args``).
    """

    def __init__(self, state: SessionState, tabs, keys, location, query: Mapping[str, object]):
        self.state, self.tabs, self.location = state, tabs, location
        self._write_soon = AfterChange(self._write)
        self.keys = list(keys)
        query = {k: v for k, v in query.items() if not k.startswith("bokeh-")}
        if query:
            try:
                settings, tab = settings_from_query(query)
                if settings:
                    state.apply_settings(settings)
                if tab is not None:
                    tabs.active = self.keys.index(tab)
            except (ValueError, TypeError) as err:
                state.error = f"Link rejected (opened with the defaults instead): {err}"
        state.param.watch(self.write, ["values", "preset", *SETTINGS])
        tabs.param.watch(self.write, "active")

    @property
    def tab(self) -> str:
        return self.keys[self.tabs.active] if 0 <= self.tabs.active < len(self.keys) else self.keys[0]

    @property
    def search(self) -> str:
        """The query string of the current state (with its '?', or '' for the defaults)."""
        query = query_from_state(self.state, self.tab)
        return "?" + urlencode(query) if query else ""

    def write(self, *_) -> None:
        """Put the current configuration in the page URL (no reload), after the change's plots (on a server)."""
        if self.location is not None:
            self._write_soon()

    def _write(self) -> None:
        if self.location.search != self.search:
            self.location.search = self.search
