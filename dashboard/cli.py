"""``tandem-ride``: the model's commands (:mod:`model.cli`) plus ``serve``, the dashboard from the installed package.

``tandem-ride serve [--port N] [--address A] [--num-procs N] [--no-speedups] [panel serve options]``
runs ``panel serve`` on the installed ``dashboard/app.py`` with what ``make run`` uses:
an exports directory served beside it (:mod:`dashboard.exports`) and the websocket
origins of the address.  ``--no-speedups`` sets ``TANDEM_RIDE_SPEEDUPS=0``
(:mod:`dashboard.speedups`).  Any other option goes to ``panel serve`` as it is
(``--unused-session-lifetime 30000``, ``--warm``).  On POSIX the process becomes
``panel serve`` (``os.execve``), so stopping it stops the server.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Sequence

from model import cli as model_cli

from . import exports, speedups

__all__ = ["main", "serve_command"]

APP = Path(__file__).resolve().parent / "app.py"


def _serve_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tandem-ride serve", description="Serve the dashboard (panel serve).")
    parser.add_argument("--port", type=int, default=5006)
    parser.add_argument("--address", default="127.0.0.1", help="the address to listen on (0.0.0.0: a classroom network)")
    parser.add_argument("--num-procs", type=int, default=1, help="server processes (0: one per core)")
    parser.add_argument("--exports", type=Path, default=Path(tempfile.gettempdir()) / "tandem-ride-exports",
                        help="directory the large downloads are served from")
    parser.add_argument("--allow-websocket-origin", action="append", default=[],
                        help="a further host[:port] the page may be opened as (repeatable)")
    parser.add_argument("--no-speedups", action="store_true", help="the frameworks' own code only (TANDEM_RIDE_SPEEDUPS=0)")
    return parser


def serve_command(argv: Sequence[str]) -> tuple[list[str], argparse.Namespace]:
    """The ``panel serve`` command line for ``tandem-ride serve`` arguments, and the parsed arguments."""
    args, panel_options = _serve_parser().parse_known_args(argv)
    origins = [f"127.0.0.1:{args.port}", f"localhost:{args.port}", *args.allow_websocket_origin]
    if args.address not in ("127.0.0.1", "localhost", "0.0.0.0", ""):
        origins.append(f"{args.address}:{args.port}")
    return [sys.executable, "-m", "panel", "serve", str(APP), "--address", args.address, "--port", str(args.port),
            "--num-procs", str(args.num_procs), "--static-dirs", f"{exports.ROUTE}={args.exports}",
            *(f"--allow-websocket-origin={origin}" for origin in origins), *panel_options], args


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``tandem-ride``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "serve":
        return model_cli.main(argv)
    command, args = serve_command(argv[1:])
    args.exports.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, exports.ENV: str(args.exports)}
    if args.no_speedups:
        env[speedups.ENV] = "0"
    print(f"Serving the dashboard at http://{args.address if args.address != '0.0.0.0' else '127.0.0.1'}:{args.port}/app",
          flush=True)
    if os.name == "posix":  # become panel serve: a signal to this process (a service manager's SIGTERM) reaches the server
        sys.stdout.flush()
        os.execve(command[0], command, env)
    try:  # elsewhere exec starts a new process and returns at once: wait for the server instead
        return subprocess.call(command, env=env)
    except KeyboardInterrupt:
        return 0
