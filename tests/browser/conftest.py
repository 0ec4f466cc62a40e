"""Real-browser fixtures: a `panel serve` of the dashboard and Debian's Chromium.

Playwright never downloads a browser here: the launch fixture (tests/conftest.py)
points it at /usr/bin/chromium (installed by `make test` when missing).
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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    def __init__(self, url: str, log: Path, proc: subprocess.Popen):
        self.url, self.log, self.proc = url, log, proc

    def log_text(self) -> str:
        return self.log.read_text(errors="replace")


def _serve(tmp_path_factory, env: dict[str, str], tandem_ride: Path | None = None):
    """The dashboard served as `make run` serves it, with ``env`` added to its environment.

    ``panel serve dashboard/app.py`` of this checkout, or with ``tandem_ride`` (an installed
    ``tandem-ride`` script) ``tandem-ride serve`` run from a folder outside the checkout.
    """
    port = _free_port()
    log = tmp_path_factory.mktemp("server") / "panel.log"
    exports = tmp_path_factory.mktemp("exports")  # served as `make run` serves it (dashboard/exports.py)
    fh = open(log, "w")
    if tandem_ride is None:
        command = [sys.executable, "-m", "panel", "serve", str(ROOT / "dashboard" / "app.py"), "--address", "127.0.0.1",
                   "--port", str(port), f"--allow-websocket-origin=127.0.0.1:{port}", "--static-dirs",
                   f"exports={exports}"]
        cwd, environment = ROOT, {**os.environ, "TANDEM_RIDE_EXPORTS": str(exports), **env}
    else:
        command = [str(tandem_ride), "serve", "--address", "127.0.0.1", "--port", str(port), "--exports", str(exports)]
        cwd, environment = tmp_path_factory.mktemp("elsewhere"), {**outside_checkout(os.environ), **env}
    proc = subprocess.Popen(command, cwd=cwd, stdout=fh, stderr=subprocess.STDOUT, env=environment)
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
        pytest.fail(f"the server did not serve {url} ({err}):\n" + log.read_text())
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


def outside_checkout(environ) -> dict[str, str]:
    """``environ`` without what would let a process find this checkout or this test run's virtual environment."""
    return {k: v for k, v in environ.items() if k not in {"PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "PYTHONSTARTUP"}}


@pytest.fixture(scope="session")
def installed_venv(tmp_path_factory) -> Path:
    """A new virtual environment with the package installed from the checkout, not editable.

    ``pip install`` of the checkout resolves the dependencies of pyproject.toml (as a user's
    install does, at the locked versions), so a dependency, a module or a data file that only the
    checkout provides fails what runs from here.
    """
    venv = tmp_path_factory.mktemp("venv") / "tandem-ride"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, env=outside_checkout(os.environ))
    python = venv / "bin" / "python"
    install = subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "--no-compile", "-c", str(ROOT / "requirements" / "run.txt"),
         str(ROOT)], capture_output=True, text=True, env=outside_checkout(os.environ), cwd=venv)
    if install.returncode:
        pytest.fail("pip install of the checkout failed:\n" + install.stdout[-3000:] + install.stderr[-3000:])
    where = subprocess.run([str(python), "-c", "import dashboard, model; print(dashboard.__file__); print(model.__file__)"],
                           capture_output=True, text=True, check=True, cwd=venv, env=outside_checkout(os.environ))
    for path in where.stdout.split():
        assert Path(path).resolve().is_relative_to(venv.resolve()), f"imported from outside the new venv: {path}"
    return venv


@pytest.fixture(scope="session")
def installed_server(tmp_path_factory, installed_venv):
    """``tandem-ride serve`` of :func:`installed_venv`'s package, run from a folder outside the checkout."""
    yield from _serve(tmp_path_factory, {"TANDEM_RIDE_SPEEDUPS": "1"}, tandem_ride=installed_venv / "bin" / "tandem-ride")
