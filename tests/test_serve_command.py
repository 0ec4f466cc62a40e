"""``tandem-ride serve`` (dashboard/cli.py): stopping it stops the server, with no server left behind."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return True
    except OSError:
        return False


@pytest.mark.skipif(os.name != "posix", reason="SIGTERM and exec are POSIX")
def test_a_terminated_serve_leaves_no_server_behind(tmp_path):
    port = _free_port()
    code = f"from dashboard.cli import main; raise SystemExit(main(['serve', '--port', '{port}', '--exports', r'{tmp_path}']))"
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while not _listening(port):
            assert proc.poll() is None, "tandem-ride serve exited before it listened"
            assert time.time() < deadline, "tandem-ride serve did not listen within 60 s"
            time.sleep(0.2)
        proc.send_signal(signal.SIGTERM)  # what a service manager sends
        proc.wait(timeout=15)
        deadline = time.time() + 10
        while _listening(port) and time.time() < deadline:
            time.sleep(0.2)
        assert not _listening(port), "the panel server outlived tandem-ride serve"
    finally:
        if proc.poll() is None:
            proc.kill()
