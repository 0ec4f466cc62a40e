"""No silent skips: a run with a skipped or xfailed test fails, unless the skip is listed here with its reason.

`make test` (and so `.ci/run`) runs the whole suite; a test that quietly skips on a machine
without some tool would let its check lapse there.  List a skip only when it cannot apply to
the platform at all, with the reason the test itself gives.

Loaded by ``tests/conftest.py``; ``tests/test_skip_policy.py`` runs it on a scratch suite.
"""

from __future__ import annotations

from fnmatch import fnmatchcase

import pytest

#: node-id pattern → the skip reason it must give
ALLOWED_SKIPS: dict[str, str] = {
    "tests/test_serve_command.py::*": "SIGTERM and exec are POSIX",
}

_skipped: list[tuple[str, str]] = []  # (node id, reason) of every skip this run


def _reason(report: pytest.TestReport) -> str:
    if hasattr(report, "wasxfail"):
        return f"xfail: {report.wasxfail}"
    longrepr = report.longrepr
    return str(longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else longrepr)


def allowed(nodeid: str, reason: str, listed: dict[str, str] = ALLOWED_SKIPS) -> bool:
    """True when ``nodeid`` matches a listed pattern and its skip gives that pattern's reason."""
    return any(fnmatchcase(nodeid, pattern) and want in reason for pattern, want in listed.items())


def pytest_configure(config: pytest.Config) -> None:
    _skipped.clear()


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    if report.skipped:
        _skipped.append((report.nodeid, _reason(report)))


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if hasattr(session.config, "workerinput"):  # an xdist worker: the controller sees every report and decides
        return
    bad = [(nodeid, reason) for nodeid, reason in _skipped if not allowed(nodeid, reason)]
    if not bad:
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    lines = [f"\n{len(bad)} test(s) skipped without being listed in tests/skip_policy.py (ALLOWED_SKIPS):"]
    lines += [f"  {nodeid}: {reason}" for nodeid, reason in bad]
    if reporter is not None:
        reporter.write_line("\n".join(lines), red=True, bold=True)
    if session.exitstatus == pytest.ExitCode.OK:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
