"""The skip policy (tests/skip_policy.py): an unlisted skip or xfail fails the run; a listed one with its reason does not."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from skip_policy import ALLOWED_SKIPS, allowed

SUITE = '''
import pytest

def test_passes():
    assert True

@pytest.mark.skipif({skip}, reason="{reason}")
def test_maybe_skipped():
    assert True
'''


def _run(tmp_path: Path, skip: bool, reason: str = "no tool here", xfail: bool = False, listed: str = "",
         workers: int = 0) -> subprocess.CompletedProcess:
    body = SUITE.format(skip=skip, reason=reason)
    if xfail:
        body += '\n@pytest.mark.xfail(reason="known bug")\ndef test_known():\n    assert False\n'
    (tmp_path / "tests").mkdir(exist_ok=True)
    (tmp_path / "tests" / "test_scratch.py").write_text(body)
    conftest = "from skip_policy import pytest_configure, pytest_runtest_logreport, pytest_sessionfinish  # noqa: F401\n"
    if listed:
        conftest += f"import skip_policy\nskip_policy.ALLOWED_SKIPS['tests/test_scratch.py::test_maybe_*'] = {listed!r}\n"
    (tmp_path / "tests" / "conftest.py").write_text(conftest)
    (tmp_path / "pytest.ini").write_text("[pytest]\n")
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", str(workers), "tests"], cwd=tmp_path, capture_output=True,
                          text=True, env={**os.environ, "PYTHONPATH": str(Path(__file__).parent)}, timeout=120)


def test_a_run_without_skips_passes(tmp_path):
    run = _run(tmp_path, skip=False)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "2 passed" in run.stdout


@pytest.mark.parametrize("xfail, workers", [(False, 0), (True, 0), (False, 2)])  # 2: as `make test` runs (xdist)
def test_an_unlisted_skip_or_xfail_fails_the_run_and_is_named(tmp_path, xfail, workers):
    run = _run(tmp_path, skip=not xfail, xfail=xfail, workers=workers)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "skipped without being listed in tests/skip_policy.py" in run.stdout
    name = "test_known: xfail: known bug" if xfail else "test_maybe_skipped: Skipped: no tool here"
    assert f"tests/test_scratch.py::{name}" in run.stdout


@pytest.mark.parametrize("reason, code", [("no tool here", 0), ("another reason", 1)])
def test_a_listed_skip_passes_only_with_its_reason(tmp_path, reason, code):
    run = _run(tmp_path, skip=True, reason=reason, listed="no tool here")
    assert run.returncode == code, run.stdout + run.stderr
    assert "1 passed, 1 skipped" in run.stdout


def test_a_listed_skip_needs_its_pattern_and_its_reason():
    listed = {"tests/test_scratch.py::test_maybe_*": "no tool here"}
    assert allowed("tests/test_scratch.py::test_maybe_skipped", "Skipped: no tool here", listed)
    assert not allowed("tests/test_scratch.py::test_maybe_skipped", "Skipped: another reason", listed)
    assert not allowed("tests/test_other.py::test_maybe_skipped", "Skipped: no tool here", listed)
    # the only listed skip is the platform one
    assert list(ALLOWED_SKIPS.values()) == ["SIGTERM and exec are POSIX"]
