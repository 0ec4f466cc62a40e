"""to_dataframe() of the results: time responses, speed sweeps and design studies as tidy pandas tables.

Every value is checked against the result it came from (exactly: the tables copy, they compute nothing),
and every column has its unit in ``attrs["units"]``.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pandas as pd
import pytest

from model import (
    METRICS, Bump, Study, StudyParameter, TruckParameters, VariantSweep, axle_positions, build_model,
    nonlinear_output_names, pareto_front, run_study, simulate, simulate_nonlinear, speed_sweep, time_grid,
)
from model.parameters import SPECS_BY_NAME
from model.study import DERIVED_PARAMETERS

P = TruckParameters()
SPEED = 5.0
T = time_grid(3.0, 0.002)
U = Bump(0.1, 1.0, 1.0, start=SPEED * 0.5).inputs(T, SPEED, axle_positions(P))


@pytest.fixture(scope="module")
def runs():
    return {v: simulate(build_model(P, v), T, U) for v in ("8dof", "9dof")}


def _numeric(frame: pd.DataFrame) -> list[str]:
    types = pd.api.types
    return [c for c in frame.columns if types.is_numeric_dtype(frame[c]) and not types.is_bool_dtype(frame[c])]


def _units_cover_every_column(frame: pd.DataFrame) -> None:
    units = frame.attrs["units"]
    assert list(units) == list(frame.columns)
    assert all(isinstance(u, str) for u in units.values())
    # a number without a unit would be a gap: dimensionless ones say "-" or "1"
    assert all(units[c] for c in _numeric(frame) if c != "design"), {c: units[c] for c in _numeric(frame)}


# ---------------------------------------------------------------------------
# SimulationResult / NonlinearResult
# ---------------------------------------------------------------------------


def test_simulation_frame_holds_the_results_arrays(runs):
    r = runs["9dof"]
    df = r.to_dataframe()
    assert len(df) == len(r.t)
    assert list(df.columns) == ["t", *list(r), "variant"]
    np.testing.assert_array_equal(df["t"].to_numpy(), r.t)
    for name in r:
        np.testing.assert_array_equal(df[name].to_numpy(), r[name], err_msg=name)
        assert df[name].dtype == r[name].dtype
    assert (df["variant"] == "9dof").all()
    units = df.attrs["units"]
    assert units["t"] == "s" and units["variant"] == ""
    assert {n: units[n] for n in r} == {n: r.units[n] for n in r}
    _units_cover_every_column(df)
    # a copy: changing the table leaves the result alone
    df.loc[0, "z_ch"] = 123.0
    assert r["z_ch"][0] != 123.0


def test_simulation_frame_selects_outputs_in_the_order_given(runs):
    r = runs["8dof"]
    df = r.to_dataframe(["F_t3", "z_ch", "F_t3"])
    assert list(df.columns) == ["t", "F_t3", "z_ch", "variant"]
    np.testing.assert_array_equal(df["F_t3"].to_numpy(), r["F_t3"])
    assert df.attrs["units"] == {"t": "s", "F_t3": "N", "z_ch": "m", "variant": ""}
    single = r.to_dataframe("a_z_s")
    assert list(single.columns) == ["t", "a_z_s", "variant"] and single.attrs["units"]["a_z_s"] == "m/s²"


def test_unknown_output_is_named_with_the_outputs_there_are(runs):
    r = runs["8dof"]
    with pytest.raises(ValueError, match="'th_b'") as err:  # the beam pitch: 9dof only
        r.to_dataframe(["z_ch", "th_b"])
    message = str(err.value)
    assert "8dof" in message and "z_ch" in message and "F_t2" in message  # what is allowed
    with pytest.raises(ValueError, match="'nope'"):
        r.to_dataframe("nope")


def test_two_variants_concatenate_into_one_long_table(runs):
    names = ["z_ch", "a_z_s", "F_t2"]
    df = pd.concat([r.to_dataframe(names) for r in runs.values()], ignore_index=True)
    assert len(df) == 2 * len(T)
    assert set(df["variant"]) == {"8dof", "9dof"}
    for v, r in runs.items():
        part = df[df["variant"] == v]
        np.testing.assert_array_equal(part["t"].to_numpy(), r.t)
        for name in names:
            np.testing.assert_array_equal(part[name].to_numpy(), r[name])
    # the same outputs give the same units, and pd.concat keeps them
    assert df.attrs["units"] == runs["8dof"].to_dataframe(names).attrs["units"]
    # every output: a 9dof-only output is missing (NaN) on the 8dof rows
    full = pd.concat([r.to_dataframe() for r in runs.values()], ignore_index=True)
    assert full.loc[full["variant"] == "8dof", "th_b"].isna().all()
    np.testing.assert_array_equal(full.loc[full["variant"] == "9dof", "th_b"].to_numpy(), runs["9dof"]["th_b"])


def test_hvplot_draws_one_curve_per_variant(runs):
    import holoviews as hv
    import hvplot.pandas  # noqa: F401 (registers .hvplot)

    df = pd.concat([r.to_dataframe(["z_ch"]) for r in runs.values()], ignore_index=True)
    plot = df.hvplot.line(x="t", y="z_ch", by="variant")
    assert isinstance(plot, hv.NdOverlay)
    assert [k[0] if isinstance(k, tuple) else k for k in plot.keys()] == ["8dof", "9dof"]
    for key, curve in plot.items():
        v = key[0] if isinstance(key, tuple) else key
        np.testing.assert_array_equal(curve.dimension_values("z_ch"), runs[v]["z_ch"])


def test_nonlinear_frame_has_the_extra_outputs_as_the_result_gives_them():
    t = time_grid(3.0, 0.001)
    u = Bump(0.15, 1.0, 1.0, start=10.0 * 0.5).inputs(t, 10.0, axle_positions(P))
    model = build_model(P, "9dof")
    r = simulate_nonlinear(model, t, u)
    df = r.to_dataframe()
    extra = nonlinear_output_names(model)
    assert list(df.columns) == ["t", *model.outputs.names, *extra, "variant"]
    assert len(df) == len(t)
    for name in r:
        np.testing.assert_array_equal(df[name].to_numpy(), r[name], err_msg=name)
        assert df[name].dtype == r[name].dtype, name  # the contact flags stay as the result gives them (0/1)
        assert df.attrs["units"][name] == r.units[name]
    for name, (unit, _) in extra.items():
        assert df.attrs["units"][name] == unit
    assert {df.attrs["units"][f"contact{i}"] for i in (1, 2, 3)} == {"1"}
    units = df.attrs["units"]
    assert units["F_bs2"] == "N" and units["T_piv"] == "N·m" and units["E_f"] == "J"
    # this bump throws a rear wheel: the flags are not all ones, and the forces are the element forces
    assert set(np.unique(df["contact3"])) == {0.0, 1.0}
    j = [e.output for e in r.elements].index("F_bs2")
    np.testing.assert_array_equal(df["F_bs2"].to_numpy(), r.forces[:, j])
    _units_cover_every_column(df)


# ---------------------------------------------------------------------------
# SpeedSweep / VariantSweep
# ---------------------------------------------------------------------------

SPEEDS = np.array([5.0, 10.0, 15.0, 20.0])


@pytest.fixture(scope="module")
def sweep():
    return speed_sweep(P, ("8dof", "9dof"), speeds=SPEEDS, road="C")


def test_sweep_frame_has_a_row_per_variant_and_speed_with_the_sweeps_values(sweep):
    df = sweep.to_dataframe()
    assert len(df) == len(sweep.variants) * SPEEDS.size
    assert list(df["variant"]) == [v for v in sweep.variants for _ in SPEEDS]
    for v in sweep.variants:
        s, part = sweep[v], df[df["variant"] == v]
        np.testing.assert_array_equal(part["speed"].to_numpy(), SPEEDS)
        for name in ("a_w", "a_wf", "vdv", "msdv", "worst_dlc", "imbalance_dynamic_rms", "tire_margin"):
            np.testing.assert_array_equal(part[name].to_numpy(), getattr(s, name), err_msg=name)
        for axle in (1, 2, 3):
            np.testing.assert_array_equal(part[f"dlc{axle}"].to_numpy(), s.dlc[:, axle - 1])
            np.testing.assert_array_equal(part[f"min_total_load{axle}"].to_numpy(), s.min_total_load[:, axle - 1])
        assert list(part["comfort"]) == list(s.comfort)
        for name in ("tires_on_ground", "comfort_ok"):
            assert part[name].dtype == bool
            np.testing.assert_array_equal(part[name].to_numpy(), getattr(s, name))
        for key, share in s.light_share.items():
            np.testing.assert_array_equal(part[f"light_share_{key}"].to_numpy(), share)
        # the variant's own table is its block of the sweep's
        pd.testing.assert_frame_equal(s.to_dataframe(), part.reset_index(drop=True))
    # scalar fields are not columns; a random-road sweep has no record duration
    for name in ("imbalance_static", "static", "limit", "light_modes", "record_duration"):
        assert not any(c.startswith(name) for c in df.columns), name
    assert df.attrs["kind"] == "random road" and df.attrs["comfort_threshold"] == sweep.comfort_threshold


def test_sweep_frame_units(sweep):
    df = sweep.to_dataframe()
    _units_cover_every_column(df)
    units = df.attrs["units"]
    assert units["speed"] == "m/s" and units["a_w"] == METRICS["a_w"].unit and units["vdv"] == METRICS["vdv"].unit
    assert units["msdv"] == METRICS["msdv"].unit and units["dlc2"] == "-" and units["min_total_load3"] == "N"
    assert units["variant"] == units["comfort"] == units["tires_on_ground"] == ""


def test_every_per_speed_array_of_a_variant_sweep_is_a_column(sweep):
    """A per-speed field added to VariantSweep later must reach the table (with a unit)."""
    s = sweep["9dof"]
    columns = s.to_dataframe().columns
    for f in fields(VariantSweep):
        value = getattr(s, f.name)
        if isinstance(value, np.ndarray) and value.shape[:1] == (SPEEDS.size,) and f.name != "speeds":
            assert any(c == f.name or c.rstrip("123") == f.name for c in columns), f.name


def test_profile_sweep_frame_has_the_record_duration():
    bump_sweep = speed_sweep(P, ("9dof",), speeds=[4.0, 8.0], road=Bump(0.1, 1.0, 1.0))
    df = bump_sweep.to_dataframe()
    s = bump_sweep["9dof"]
    np.testing.assert_array_equal(df["record_duration"].to_numpy(), s.record_duration)
    np.testing.assert_array_equal(df["a_w"].to_numpy(), s.a_w)
    assert df.attrs["units"]["record_duration"] == "s" and df.attrs["kind"] == "profile"


# ---------------------------------------------------------------------------
# StudyResult
# ---------------------------------------------------------------------------


def _unit(column: str) -> str:
    if column in METRICS:
        return METRICS[column].unit
    return DERIVED_PARAMETERS[column][0] if column in DERIVED_PARAMETERS else SPECS_BY_NAME[column].unit


def test_study_frame_has_a_row_per_design_and_variant_with_the_studys_numbers():
    study = Study([StudyParameter("l_Ls", 0.5, 0.7, n=3), StudyParameter("c_piv", n=2)], metrics=("a_w", "dlc_max"))
    done = run_study(study)
    df = done.to_dataframe()
    designs = study.designs()
    assert len(df) == len(designs) * len(study.variants)
    assert list(df.columns) == ["design", "variant", "l_Ls", "c_piv", "a_w", "dlc_max", "error"]
    for v in study.variants:
        part = df[df["variant"] == v]
        assert list(part["design"]) == list(designs.index)  # one row per design
        for p in ("l_Ls", "c_piv"):
            np.testing.assert_array_equal(part[p].to_numpy(), designs[p].to_numpy())
        for m in ("a_w", "dlc_max"):
            np.testing.assert_array_equal(part[m].to_numpy(), done.results.loc[done.results.variant == v, m].to_numpy())
    pd.testing.assert_frame_equal(df, done.results)  # same values, ...
    units = df.attrs["units"]
    numbers = ("l_Ls", "c_piv", "a_w", "dlc_max")
    assert {c: units[c] for c in numbers} == {c: _unit(c) for c in numbers}
    assert units["l_Ls"] == "m" and units["c_piv"] == "N·m·s/rad" and units["a_w"] == "m/s²"
    _units_cover_every_column(df)
    assert df.attrs["study"] == done.results.attrs["study"] and df.attrs["version"] == done.results.attrs["version"]
    # ... but a copy: the study's own table and attrs stay as they were
    df.loc[0, "a_w"] = -1.0
    assert done.results.loc[0, "a_w"] != -1.0 and "units" not in done.results.attrs


def test_pareto_study_frame_marks_the_front():
    study = Study([StudyParameter("l_Ls"), StudyParameter("c_piv")], method="pareto",
                  metrics=("a_w", "road_stress"), samples=40, seed=2)
    done = run_study(study)
    df = done.to_dataframe()
    assert df["on_front"].dtype == bool and df.attrs["units"]["on_front"] == ""
    assert df["on_front"].sum() == len(done.front)
    for v, part in df.groupby("variant", sort=False):
        mask = pareto_front(part["a_w"], part["road_stress"], METRICS["a_w"].sense, METRICS["road_stress"].sense)
        np.testing.assert_array_equal(part["on_front"].to_numpy(), mask)
    _units_cover_every_column(df)
