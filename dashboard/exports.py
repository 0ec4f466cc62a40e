"""Large downloads over plain HTTP instead of the session's websocket.

A ``FileDownload`` sends its file through the websocket as base64: 120,001 rows
of traces are about 40 MB of CSV, 53 MB encoded, and most of an export's time
goes into sending that.  When the server also serves a directory,

    TANDEM_RIDE_EXPORTS=/tmp/tandem-ride-exports panel serve dashboard/app.py \\
        --static-dirs exports=/tmp/tandem-ride-exports

(``make run`` does), the file is written there under a random name and the
browser fetches it from ``exports/<name>`` like any static file.  Without the
variable (``panel serve`` alone, a notebook) the view keeps the websocket
download.  A session's files are deleted when it closes; files older than
:data:`MAX_AGE_S` are deleted at the next export of any session (a server that
stopped without closing its sessions).
"""

from __future__ import annotations

import logging
import os
import secrets
import time
from pathlib import Path

__all__ = ["ENV", "ROUTE", "MAX_AGE_S", "export_dir", "SessionExports"]

log = logging.getLogger(__name__)

#: The environment variable naming the served directory.
ENV = "TANDEM_RIDE_EXPORTS"
#: Its route on the server (``--static-dirs exports=DIR``).
ROUTE = "exports"
#: Files older than this are stale, s.
MAX_AGE_S = 3600.0


def export_dir() -> Path | None:
    """The served export directory, or None when the server serves none (then use the websocket)."""
    value = os.environ.get(ENV, "").strip()
    if not value:
        return None
    path = Path(value)
    return path if path.is_dir() else None


class SessionExports:
    """The export files of one session: written under unguessable names, deleted with the session."""

    def __init__(self, directory: Path):
        self.directory = directory
        self.files: list[Path] = []

    def write(self, content: str | bytes, suffix: str = ".csv") -> str:
        """Write ``content`` (text is written as UTF-8) to a new file; returns its URL relative to the app's page
        (``exports/<name>``)."""
        self.clear()  # one export per session on disk at a time
        _remove_stale(self.directory)
        path = self.directory / f"tandem-ride-{secrets.token_urlsafe(16)}{suffix}"
        path.write_bytes(content.encode("utf-8") if isinstance(content, str) else content)
        self.files.append(path)
        return f"{ROUTE}/{path.name}"

    def clear(self) -> None:
        """Delete this session's files (called when it closes)."""
        for path in self.files:
            try:
                path.unlink(missing_ok=True)
            except OSError:  # pragma: no cover - a read-only or vanished directory
                log.debug("could not delete %s", path, exc_info=True)
        self.files = []


def _remove_stale(directory: Path) -> None:
    cutoff = time.time() - MAX_AGE_S
    for path in directory.glob("tandem-ride-*"):
        try:
            if path.stat().st_mtime < cutoff:
                path.unlink(missing_ok=True)
        except OSError:  # another session deleted it first
            pass
