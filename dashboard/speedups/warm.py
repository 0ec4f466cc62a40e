"""Speed-up ``warm``: one page built into a scratch document before the first session, then ``gc.freeze()``.

What every session reuses is then made once, before any session pays for it: the
prototypes, the default settings' solve, the compiled kernels, the memos.  The
scratch page is dropped from Panel's process-wide registries (:func:`dashboard.kit.forget`,
which reads them by their private names), and everything alive is frozen: a session
allocates ~10^5 objects, enough to start full collections that would re-scan every
imported module's objects.  :func:`dashboard.lifecycle.prepare_process` runs it.
"""

from __future__ import annotations

from panel.io.state import state as pn_state

from ..kit import REGISTRIES

__all__ = ["install", "uninstall"]

#: Panel's registries a scratch page is dropped from (dashboard.kit.forget): all must be there.
_REGISTRIES = REGISTRIES


def install(name: str = "warm") -> None:
    missing = [registry for registry in _REGISTRIES if not hasattr(pn_state, registry)]
    if missing:
        raise AttributeError(f"Panel's state has no {', '.join(missing)}: a scratch page could not be dropped")


def uninstall(name: str = "warm") -> None:
    pass
