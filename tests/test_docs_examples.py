"""The code a newcomer copies first runs as printed: the README's API tour and every Python block of Getting started."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks(path: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), re.S | re.M)


def test_the_readme_api_tour_runs():
    (tour,) = [b for b in _python_blocks(ROOT / "README.md") if "from model import" in b]
    namespace: dict = {}
    exec(compile(tour, "README.md", "exec"), namespace)
    assert set(namespace["r"].to_dataframe()["variant"]) == {"9dof"}
    assert namespace["rn"]["contact2"].min() in (0.0, 1.0)


def test_getting_started_runs_block_by_block():
    blocks = _python_blocks(ROOT / "docs" / "getting-started.md")
    assert len(blocks) >= 4
    namespace: dict = {}
    for i, block in enumerate(blocks):  # later blocks use the names of earlier ones, as in a notebook
        try:
            exec(compile(block, f"getting-started.md, block {i + 1}", "exec"), namespace)
        except Exception as err:  # pragma: no cover - the message says which block
            pytest.fail(f"block {i + 1} of docs/getting-started.md fails: {err!r}\n{block}")
    assert set(namespace["runs"]["variant"]) == {"8dof", "9dof"}
