"""Plausible parameter ranges: the rules every range obeys, every corner design builds, docs/model.md holds them.

The rules are checked against each spec's own ``bounds``, ``lower_open`` and
``default`` (the allowed table), never against the ranges' own numbers.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from model import PARAMETER_SPECS, TruckParameters, build_model
from model.parameters import PLAUSIBLE, ParameterSpec, check_values, plausible_ranges, readme_table

PARAMETER_PAGE = Path(__file__).resolve().parents[1] / "docs" / "model.md"
DEFAULTS = {spec.name: spec.default for spec in PARAMETER_SPECS}
LOWS = {spec.name: spec.plausible[0] for spec in PARAMETER_SPECS}
HIGHS = {spec.name: spec.plausible[1] for spec in PARAMETER_SPECS}
VARIANTS = ("8dof", "9dof")


def corner_designs() -> list[tuple[str, dict[str, float]]]:
    """All lows, all highs, and each parameter at its low and at its high with the others at their defaults."""
    designs = [("all lows", dict(LOWS)), ("all highs", dict(HIGHS))]
    for spec in PARAMETER_SPECS:
        lo, hi = spec.plausible
        designs.append((f"{spec.name} low", {**DEFAULTS, spec.name: lo}))
        designs.append((f"{spec.name} high", {**DEFAULTS, spec.name: hi}))
    return designs


@pytest.mark.parametrize("spec", PARAMETER_SPECS, ids=lambda s: s.name)
def test_every_spec_has_a_valid_plausible_range(spec: ParameterSpec):
    """lo < hi, lo <= default <= hi, inside the allowed bounds (strictly above an open lower bound), with a reason."""
    assert spec.plausible is not None
    lo, hi = spec.plausible
    low, high = spec.bounds
    assert math.isfinite(lo) and math.isfinite(hi)
    assert lo < hi
    assert lo <= spec.default <= hi
    assert (lo > low) if spec.lower_open else (lo >= low)
    assert hi <= high
    # one sentence, saying why
    assert len(spec.plausible_why) > 20 and spec.plausible_why.endswith(".")
    assert not re.search(r"\. [A-Z]", spec.plausible_why)  # no second sentence ("et al. 1980" is fine)


def test_beam_mass_may_start_at_zero():
    """m_Ls (default 0, closed lower bound) spans the massless beam up to a heavy spring pack."""
    spec = next(s for s in PARAMETER_SPECS if s.name == "m_Ls")
    assert not spec.lower_open and spec.plausible == (0.0, 300.0)


def test_plausible_text_uses_the_interval_number_format():
    spec = next(s for s in PARAMETER_SPECS if s.name == "k_s2")
    lo, hi = spec.plausible
    assert spec.plausible_text() == f"{lo:g} .. {hi:g} N/m"
    assert next(s for s in PARAMETER_SPECS if s.name == "k_p").plausible_text() == "2e+07 .. 2e+08 N/m"


def test_a_bad_range_is_refused_when_the_spec_is_made():
    args = ("k", 1.0, "N/m", "k", "a stiffness", "G", (0.0, 10.0))
    for bad in ((0.0, 2.0), (2.0, 3.0), (0.5, 11.0), (1.0, 1.0)):  # at the open bound, default outside, beyond, empty
        with pytest.raises(ValueError, match="plausible range"):
            ParameterSpec(*args, lower_open=True, plausible=bad)
    assert ParameterSpec(*args, lower_open=True, plausible=(0.5, 2.0)).plausible_text() == "0.5 .. 2 N/m"


def test_plausible_geometry_never_meets_the_cross_checks():
    """Over the whole plausible box axle 3 stays behind axle 2, axle 2 behind axle 1, the cab mounts apart."""
    s2, s3 = PLAUSIBLE["s_2"][:2], PLAUSIBLE["s_3"][:2]
    assert s3[0] > s2[1] and s2[0] > 0
    cm1, cm2 = PLAUSIBLE["s_cm1"][:2], PLAUSIBLE["s_cm2"][:2]
    assert cm2[0] - cm1[1] >= 1e-3 or cm1[0] - cm2[1] >= 1e-3
    # the beam half-length study the ranges allow: 0.45 .. 0.8 m
    assert (s3[0] - s2[1]) / 2 == pytest.approx(0.45) and (s3[1] - s2[0]) / 2 == pytest.approx(0.8)


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_corner_design_builds(variant: str):
    """Each corner of the plausible box passes the cross checks and gives a model with finite, stable modes."""
    for label, values in corner_designs():
        check_values(values, variant)  # the cross checks never forbid a plausible corner
        m = build_model(TruckParameters(**values), variant)
        assert np.all(np.isfinite(m.K)) and np.all(np.isfinite(m.M)), label
        w2 = scipy.linalg.eigh(m.K, m.M, eigvals_only=True)
        assert np.all(w2 > 0), label  # both variants carry the chassis on all three axles: no rigid mode
        assert np.all(m.eigen.values.real < 0), label  # damped everywhere inside the box


def test_plausible_ranges_returns_the_specs_ranges():
    ranges = plausible_ranges()
    assert list(ranges) == [spec.name for spec in PARAMETER_SPECS]
    assert ranges == {spec.name: spec.plausible for spec in PARAMETER_SPECS}
    some = plausible_ranges(("s_3", "s_2"))
    assert list(some) == ["s_3", "s_2"] and some == {"s_3": (LOWS["s_3"], HIGHS["s_3"]), "s_2": (LOWS["s_2"], HIGHS["s_2"])}
    with pytest.raises(ValueError, match="unknown truck parameter"):
        plausible_ranges(["k_nope"])


def _page_rows() -> list[list[str]]:
    """The cells of the parameter table of docs/model.md (the section "Parameters: the Tatra T810 ...")."""
    text = PARAMETER_PAGE.read_text(encoding="utf-8")
    section = text.split("## Parameters: the Tatra T810, one side, loaded (estimates)", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in line.strip().strip("|").split(" | ")] for line in lines]


def test_the_parameter_page_holds_the_generated_table():
    text = PARAMETER_PAGE.read_text(encoding="utf-8")
    assert readme_table() in text, "docs/model.md parameter table is stale: paste model.parameters.readme_table()"


def test_the_parameter_pages_plausible_column_matches_the_specs():
    """Read independently of readme_table: each row's plausible cell is the spec's range in the interval format."""
    rows = _page_rows()
    header = rows[0]
    assert header == ["name", "value", "unit", "paper", "meaning", "allowed", "plausible", "why plausible"]
    body = rows[2:]
    assert [re.sub("`", "", r[0]) for r in body] == [spec.name for spec in PARAMETER_SPECS]
    for row, spec in zip(body, PARAMETER_SPECS):
        lo, hi = spec.plausible
        assert row[5] == spec.range_text() and row[6] == f"{lo:g} .. {hi:g} {spec.unit}", spec.name
        assert row[7] == spec.plausible_why
        assert float(row[1]) == spec.default
