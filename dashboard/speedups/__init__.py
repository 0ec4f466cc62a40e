"""Optional speed-ups of the served dashboard: replacements of Bokeh, Panel and Tornado internals, fenced.

The dashboard is built with the frameworks' public API alone; every module here
only makes a served process cheaper, and none may make an import, a page or a
session fail. Each :class:`SpeedUp`:

- names the framework minor versions it was verified on (:attr:`SpeedUp.verified`),
  checked before its module is even imported;
- looks up every private name it needs before it changes anything, so that a
  missing one leaves the framework as it was;
- is skipped, outside its versions or when a look-up fails, with one warning line
  in the server log.

``TANDEM_RIDE_SPEEDUPS`` picks them: unset, ``1`` or ``all`` for every one; ``0``
(or ``off``, ``none``) for none; a comma list of names for those only, or of
``-name`` for all but those (``TANDEM_RIDE_SPEEDUPS=-busy,-warm``).  With none
installed, Bokeh validates every document as it does by default.

What each replaces upstream, and what would retire it, is in ``docs/upstream.md``.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import logging
import os
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterable, Iterator, Mapping

__all__ = ["ENV", "SPEEDUPS", "SpeedUp", "install", "installed", "only", "selected", "uninstall"]

log = logging.getLogger(__name__)

#: The environment variable that picks the speed-ups (see the module's docstring).
ENV = "TANDEM_RIDE_SPEEDUPS"

BOKEH_39 = {"bokeh": ("3.9",)}
PANEL_19 = {"panel": ("1.9",)}
TORNADO = {"tornado": ("6.6",), "bokeh": ("3.9",), "panel": ("1.9",)}


@dataclass(frozen=True)
class SpeedUp:
    """One speed-up: its module (with ``install()`` and ``uninstall()``) and the versions it was verified on."""

    name: str
    module: str  #: a module of this package
    verified: Mapping[str, tuple[str, ...]]  #: distribution -> the minor versions ("3.9") it was verified on
    does: str  #: one line: what it makes cheaper

    def version_problem(self) -> str | None:
        """Why this speed-up does not fit the installed frameworks, or None when it does."""
        for package, minors in self.verified.items():
            try:
                version = _installed_version(package)
            except importlib.metadata.PackageNotFoundError:
                return f"{package} is not installed"
            minor = ".".join(version.split(".")[:2])
            if minor not in minors:
                return f"{package} {version} is not among the verified {', '.join(minors)}"
        return None


def _installed_version(package: str) -> str:
    return importlib.metadata.version(package)


#: Every speed-up, in the order they are installed.
SPEEDUPS: tuple[SpeedUp, ...] = (
    SpeedUp("bokeh_models", "bokeh_models", BOKEH_39,
            "memoized property defaults, model construction and model-graph walks"),
    SpeedUp("bokeh_wire", "bokeh_wire", BOKEH_39,
            "serialization: set properties picked before they are read, plain values encoded directly"),
    SpeedUp("prototypes", "prototypes", BOKEH_39,
            "a view's models built once per process and copied for each session"),
    SpeedUp("document_checks", "checks", BOKEH_39,
            "no per-session document validation and error diagnostics (the suite validates the whole page)"),
    SpeedUp("bokehjs_repaints", "bokehjs", {**BOKEH_39, **PANEL_19},
            "four BokehJS repaint costs fixed by a page script (legends, style sheets, renderer places, CSS variables)"),
    SpeedUp("busy", "busy", PANEL_19,
            "each session's busy spinner shows its own work, not every session's"),
    SpeedUp("websocket_one_write", "websocket", TORNADO,
            "a message's websocket frames written in one go"),
    SpeedUp("warm", "warm", PANEL_19,
            "one page built before the first session (what all reuse made once), then the heap frozen"),
)
_BY_NAME = {speedup.name: speedup for speedup in SPEEDUPS}
_INSTALLED: dict[str, object] = {}  # name -> its module, while installed
_LOCK = threading.Lock()


def selected(value: str | None = None) -> tuple[SpeedUp, ...]:
    """The speed-ups ``value`` (default: the environment's ``TANDEM_RIDE_SPEEDUPS``) picks."""
    text = (os.environ.get(ENV, "") if value is None else value).strip().lower()
    if text in ("", "1", "all", "on", "true", "yes"):
        return SPEEDUPS
    if text in ("0", "none", "off", "false", "no"):
        return ()
    items = [item.strip() for item in text.split(",") if item.strip()]
    unknown = [item for item in items if item.lstrip("-") not in _BY_NAME]
    if unknown:
        log.warning("%s: no speed-up is named %s (known: %s)", ENV, ", ".join(unknown), ", ".join(_BY_NAME))
    dropped = {item[1:] for item in items if item.startswith("-")}
    kept = {item for item in items if not item.startswith("-")}
    return tuple(s for s in SPEEDUPS if (s.name in kept if kept else s.name not in dropped))


def install(speedups: Iterable[SpeedUp] | None = None) -> dict[str, str]:
    """Install ``speedups`` (default: :func:`selected`); each one's outcome by name: "installed" or why not.

    Never raises: a speed-up that does not fit is skipped with one warning line.
    """
    outcome = {}
    with _LOCK:
        for speedup in selected() if speedups is None else speedups:
            if speedup.name in _INSTALLED:
                outcome[speedup.name] = "installed"
                continue
            problem = speedup.version_problem()
            if problem is None:
                try:
                    module = importlib.import_module(f"{__name__}.{speedup.module}")
                    module.install(speedup.name)
                except Exception as err:  # noqa: BLE001 - a private name moved upstream: skip, never fail a page
                    problem = f"{type(err).__name__}: {err}"
                else:
                    _INSTALLED[speedup.name] = module
            if problem is None:
                outcome[speedup.name] = "installed"
            else:
                outcome[speedup.name] = problem
                log.warning("speed-up %s skipped (%s); the dashboard runs without it", speedup.name, problem)
    return outcome


def uninstall(names: Iterable[str] | None = None) -> None:
    """Restore the frameworks' own functions for ``names`` (default: every installed speed-up)."""
    with _LOCK:
        for name in [s.name for s in reversed(SPEEDUPS) if s.name in _INSTALLED and (names is None or s.name in names)]:
            _INSTALLED.pop(name).uninstall(name)


def installed() -> tuple[str, ...]:
    """The names of the speed-ups installed in this process, in install order."""
    return tuple(s.name for s in SPEEDUPS if s.name in _INSTALLED)


@contextmanager
def only(names: Iterable[str]) -> Iterator[dict[str, str]]:
    """``with only(names):`` runs a block with exactly those speed-ups installed (for comparisons), then restores."""
    before = installed()
    names = set(names)
    uninstall([name for name in before if name not in names])
    outcome = install([s for s in SPEEDUPS if s.name in names])
    try:
        yield outcome
    finally:
        uninstall([name for name in installed() if name not in before])
        install([s for s in SPEEDUPS if s.name in before])
