"""Real-browser fixtures: a `panel serve` of the dashboard and Debian's Chromium.

Playwright never downloads a browser here: the launch fixture points it at
/usr/bin/chromium (installed by `make test` when missing).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from playwright.sync_api import expect

ROOT = Path(__file__).resolve().parents[2]
# Playwright's 5 s default for an expectation: a tab's first build or a solve can take longer when
# the other test worker loads both cores of a slow CI machine (waits end as soon as the page is there)
expect.set_options(timeout=15_000)
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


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


class Server:
    def __init__(self, url: str, log: Path, proc: subprocess.Popen):
        self.url, self.log, self.proc = url, log, proc

    def log_text(self) -> str:
        return self.log.read_text(errors="replace")


def _serve(tmp_path_factory, env: dict[str, str]):
    """``panel serve`` of the dashboard as `make run` serves it, with ``env`` added to its environment."""
    port = _free_port()
    log = tmp_path_factory.mktemp("server") / "panel.log"
    exports = tmp_path_factory.mktemp("exports")  # served as `make run` serves it (dashboard/exports.py)
    fh = open(log, "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "panel", "serve", str(ROOT / "dashboard" / "app.py"), "--address", "127.0.0.1",
         "--port", str(port), f"--allow-websocket-origin=127.0.0.1:{port}", "--static-dirs", f"exports={exports}"],
        cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT, env={**os.environ, "TANDEM_RIDE_EXPORTS": str(exports), **env},
    )
    url = f"http://127.0.0.1:{port}/app"
    # First wait for the port (cheap), then one warm-up GET with a long timeout. Every GET of /app builds a
    # whole session (2-4 s), so polling it with a short timeout only piles up abandoned sessions.
    deadline = time.time() + 60
    while True:
        if proc.poll() is not None:
            pytest.fail("panel serve exited:\n" + log.read_text())
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                break
        except OSError:
            if time.time() > deadline:
                proc.terminate()
                pytest.fail("panel serve did not listen within 60 s:\n" + log.read_text())
            time.sleep(0.1)
    try:
        with urllib.request.urlopen(url, timeout=max(5.0, deadline - time.time())) as resp:
            if resp.status != 200:
                raise OSError(f"HTTP {resp.status}")
    except OSError as err:
        proc.terminate()
        pytest.fail(f"panel serve did not serve {url} ({err}):\n" + log.read_text())
    yield Server(url, log, proc)
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
    fh.close()


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    """The dashboard served with every speed-up (dashboard/speedups), as `make run` serves it."""
    yield from _serve(tmp_path_factory, {"TANDEM_RIDE_SPEEDUPS": "1"})


@pytest.fixture(scope="session")
def server_without_speedups(tmp_path_factory):
    """The dashboard served on the frameworks' own code only (``TANDEM_RIDE_SPEEDUPS=0``)."""
    yield from _serve(tmp_path_factory, {"TANDEM_RIDE_SPEEDUPS": "0"})
