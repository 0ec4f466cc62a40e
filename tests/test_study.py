"""Design studies (model.study): designs, analyses against independent computations, Dask, the CLI."""

from __future__ import annotations

import math
import os

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from model import TruckParameters, build_model, simulate
from model.road import axle_positions, time_grid
from model.stochastic import random_road_response
from model.parameters import PARAMETER_SPECS, SPECS_BY_NAME
from model import Study, StudyParameter, evaluate_designs, load_study, pareto_front, run_study

# every mass, inertia, stiffness and damping: a_w, DLC and the frequencies are homogeneous of degree 0 in them
SCALED = [s.name for s in PARAMETER_SPECS if s.unit in ("kg", "kg·m²", "N/m", "N·s/m", "N·m·s/rad") and s.name not in ("m_Ls", "k_p", "c_p", "c_piv", "k_bs")]


def test_grid_designs_are_the_full_factorial_of_the_ranges():
    study = Study([StudyParameter("l_Ls", 0.5, 0.7, n=3), StudyParameter("c_piv", n=4)], variants=("9dof",))
    designs = study.designs()
    lo, hi = SPECS_BY_NAME["c_piv"].plausible
    assert len(designs) == 12
    np.testing.assert_allclose(np.unique(designs["l_Ls"]), [0.5, 0.6, 0.7])
    np.testing.assert_allclose(np.unique(designs["c_piv"]), np.linspace(lo, hi, 4))
    # parameter 1 is the slow index (a map reshapes to (n1, n2))
    np.testing.assert_allclose(designs["l_Ls"].to_numpy().reshape(3, 4)[:, 0], [0.5, 0.6, 0.7])


def test_beam_length_moves_the_rear_axles_about_the_pivot():
    """l_Ls puts axles 2 and 3 at s_p ∓ l_Ls: each row's a_w is that truck's, as random_road_response gives it."""
    study = Study([StudyParameter("l_Ls", 0.5, 0.7, n=3)], variants=("9dof",), metrics=("a_w", "dlc2"))
    results = run_study(study).results
    p = TruckParameters()
    for l_Ls, a_w, dlc2 in zip(results["l_Ls"], results["a_w"], results["dlc2"]):
        m = build_model(TruckParameters(s_2=p.s_p - l_Ls, s_3=p.s_p + l_Ls), "9dof")
        single = random_road_response(m, study.road_class, study.speed)
        assert a_w == pytest.approx(single.a_w, rel=1e-12)  # the same band grid: to round-off (2e-15)
        assert dlc2 == pytest.approx(single.dlc[1], rel=1e-12)
    assert np.ptp(results["a_w"]) > 1e-3 * results["a_w"].mean()  # the length really matters


def test_elasticities_sum_to_zero_for_scale_free_metrics():
    """Scaling every mass, stiffness and damping by λ leaves accelerations and DLC unchanged (Euler: Σ ε = 0),
    and scales the tire forces by λ; frequencies depend on k/m only."""
    study = Study([StudyParameter(n) for n in SCALED], method="local", variants=("8dof", "9dof"),
                  metrics=("a_w", "dlc_max", "f_bounce", "liftoff_margin"), rel_step=1e-4)
    table = run_study(study).summary
    for (variant, metric), rows in table.groupby(["variant", "metric"]):
        total = rows["elasticity"].sum()
        scale = rows["elasticity"].abs().sum()
        assert abs(total) < 1e-5 * max(scale, 1.0), (variant, metric, total, scale)
    # a parameter the 8dof does not have has no effect on it
    study = Study([StudyParameter("k_Ls"), StudyParameter("m_ch")], method="local", variants=("8dof",), metrics=("a_w",))
    rows = run_study(study).summary.set_index("parameter")
    assert rows.loc["k_Ls", "elasticity"] == 0.0 and rows.loc["m_ch", "elasticity"] != 0.0


def test_zero_default_parameter_gets_a_range_sensitivity():
    study = Study([StudyParameter("c_piv")], method="local", variants=("9dof",), metrics=("dlc2",))
    row = run_study(study).summary.iloc[0]
    assert row["kind"] == "per range" and np.isnan(row["elasticity"]) and row["per_range"] < 0  # pivot damping lowers DLC


def test_sobol_indices_find_the_only_parameter_that_matters():
    """8dof: k_Ls and c_piv (beam only) cannot matter; m_ch carries all the variance of a_w."""
    study = Study([StudyParameter("k_Ls"), StudyParameter("c_piv"), StudyParameter("m_ch")], method="sobol",
                  variants=("8dof",), metrics=("a_w",), samples=256)
    table = run_study(study).summary.set_index("parameter")
    assert table.loc["k_Ls", "ST"] == 0.0 and table.loc["c_piv", "ST"] == 0.0
    assert table.loc["m_ch", "S1"] == pytest.approx(1.0, abs=0.05)
    assert table.loc["m_ch", "ST"] == pytest.approx(1.0, abs=0.05)
    assert (table["S1_conf"] >= 0).all()


def test_monte_carlo_summary_is_the_direct_count():
    study = Study([StudyParameter("m_ch"), StudyParameter("c_piv"), StudyParameter("k_t2")], method="monte_carlo",
                  metrics=("a_w", "liftoff_margin"), samples=200, seed=3)
    done = run_study(study)
    a = done.results[done.results.variant == "8dof"].set_index("design")
    b = done.results[done.results.variant == "9dof"].set_index("design")
    row = done.summary.set_index("metric").loc["a_w"]
    assert row["p_b_better"] == np.mean(b["a_w"] < a["a_w"])
    assert row["B-A mean"] == pytest.approx(np.mean(b["a_w"] - a["a_w"]), rel=1e-12)
    assert row["B-A p95"] == pytest.approx(np.percentile(b["a_w"] - a["a_w"], 95), rel=1e-12)
    row = done.summary.set_index("metric").loc["liftoff_margin"]
    assert row["p_b_better"] == np.mean(b["liftoff_margin"] > a["liftoff_margin"])  # larger margin is better
    # the same designs for both variants, drawn from the plausible ranges
    pd.testing.assert_frame_equal(a[["m_ch", "c_piv", "k_t2"]], b[["m_ch", "c_piv", "k_t2"]])
    lo, hi = SPECS_BY_NAME["k_t2"].plausible
    assert a["k_t2"].between(lo, hi).all()


def _dominated(x, y, i):
    better_eq = (x <= x[i]) & (y <= y[i])
    strictly = (x < x[i]) | (y < y[i])
    return bool(np.any(better_eq & strictly))


def test_pareto_front_equals_brute_force_dominance():
    rng = np.random.default_rng(0)
    x, y = rng.integers(0, 12, 300).astype(float), rng.integers(0, 12, 300).astype(float)  # many ties
    y[5] = np.nan
    mask = pareto_front(x, y)
    ok = np.isfinite(x) & np.isfinite(y)
    expected = np.array([ok[i] and not _dominated(x[ok], y[ok], list(np.flatnonzero(ok)).index(i)) if ok[i] else False for i in range(x.size)])
    np.testing.assert_array_equal(mask, expected)
    # maximizing y is minimizing −y
    np.testing.assert_array_equal(pareto_front(x, y, "min", "max"), pareto_front(x, -y))


def test_study_runs_identically_on_a_dask_cluster(tmp_path):
    import distributed

    study = Study([StudyParameter("l_Ls", n=6), StudyParameter("c_piv", n=5)], variants=("8dof", "9dof"),
                  metrics=("a_w", "road_stress", "f_walk"))
    local = run_study(study, chunk_size=7).results
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = evaluate_designs(study.designs(), study, chunk_size=4, client=client)
        written = run_study(study, client=client, chunk_size=4, out=str(tmp_path / "run"), progress=lambda *_: None)
        workers = set(client.run(os.getpid).values())
    pd.testing.assert_frame_equal(local, remote, check_exact=False, rtol=1e-12)
    assert remote.attrs["study"] == study.check().to_dict()
    # the workers wrote the dataset: 8 part files, read back whole by pandas
    assert len(list((tmp_path / "run").glob("part-*.parquet"))) == 8 and os.getpid() not in workers
    back = pd.read_parquet(tmp_path / "run").sort_values(["variant", "design"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(back, local, check_exact=False, rtol=1e-12)
    pd.testing.assert_frame_equal(written.results, local, check_exact=False, rtol=1e-12, check_dtype=False)


def test_cancel_stops_between_chunks():
    calls = []
    study = Study([StudyParameter("m_ch", n=50)], variants=("9dof",), metrics=("a_w",))
    out = evaluate_designs(study.designs(), study, chunk_size=10, progress=lambda k, n: calls.append((k, n)),
                           cancelled=lambda: len(calls) >= 2)
    assert out.attrs["cancelled"] and len(out) == 20 and calls == [(1, 5), (2, 5)]


def test_cancel_before_the_first_chunk_gives_an_empty_table():
    study = Study([StudyParameter("m_ch", n=5)], variants=("9dof",), metrics=("a_w",))
    out = evaluate_designs(study.designs(), study, cancelled=lambda: True)
    assert out.attrs["cancelled"] and len(out) == 0 and {"design", "variant", "m_ch", "a_w", "error"} <= set(out.columns)


def test_elasticity_of_a_metric_that_is_zero_at_the_base_is_nan():
    study = Study([StudyParameter("m_ch")], method="local", variants=("8dof",), metrics=("road_friendly", "a_w"))
    table = run_study(study).summary.set_index("metric")
    assert table.loc["road_friendly", "metric_value"] == 0.0 and np.isnan(table.loc["road_friendly", "elasticity"])
    assert np.isfinite(table.loc["a_w", "elasticity"])


def test_bad_studies_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="unknown study parameter 'k_LS'"):
        Study([StudyParameter("k_LS")]).check()
    with pytest.raises(ValueError, match="k_Ls: the range must be finite with low < high"):
        Study([StudyParameter("k_Ls", 5e5, 4e5)]).check()
    with pytest.raises(ValueError, match="method must be one of"):
        Study([StudyParameter("k_Ls")], method="optimize").check()
    with pytest.raises(ValueError, match="monte_carlo compares two variants"):
        Study([StudyParameter("k_Ls")], method="monte_carlo", variants=("9dof",)).check()
    with pytest.raises(ValueError, match="vary either l_Ls or s_2/s_3"):
        Study([StudyParameter("l_Ls"), StudyParameter("s_3")]).check()
    with pytest.raises(ValueError, match="samples must be an integer"):
        Study([StudyParameter("k_Ls")], method="pareto", samples=0).check()
    # a range no design of which the model can build is refused before any design is evaluated
    with pytest.raises(ValueError, match=r"k_Ls: the range -1 \.\. 1 .* at -1: k_Ls must be in \(0, "):
        run_study(Study([StudyParameter("k_Ls", -1.0, 1.0, n=2)], variants=("9dof",)))


@pytest.mark.parametrize(("changes", "message"), [
    ({"speed": -3}, r"speed must be in \(0, 100\] m/s; got -3"),
    ({"parameters": [StudyParameter("m_ch", -5, 100)]}, r"m_ch: the range -5 \.\. 100 .* m_ch must be in \(0, 100000\] kg"),
    ({"parameters": [StudyParameter("l_Ls", 0.5, 5.0)]}, r"l_Ls: the range .* at 5: s_2 must be in"),
    ({"parameters": [StudyParameter("m_Ls", 0.0, 50.0)], "variants": ("9dof", "10dof")}, r"m_Ls must be > 0 kg for 10dof"),
    ({"variants": ("8dof", "11dof")}, r"unknown variant\(s\) \['11dof'\]"),
    ({"road_class": "Z"}, r"road_class must be one of 'A'..'H'"),
    ({"n_min": 2.0, "n_max": 1.0}, r"n_max must be in \(2, inf\) cycles/m"),
    ({"duration_h": 0.0}, r"duration_h must be in \(0, inf\) h"),
    ({"limit_speeds": (10.0, 5.0)}, r"limit_speeds must be strictly increasing"),
    ({"limit_speeds": (10.0,)}, r"limit_speeds must be at least two speeds"),
    ({"metrics": ("v_max",)}, r"v_max needs limit_speeds"),
    ({"bump": {"speed": 0.0}}, r"bump speed must be in \(0, 100\] m/s"),
    ({"bump": {"hieght": 0.1}}, r"unknown bump setting\(s\) \['hieght'\]"),
    ({"model": "quasi-linear"}, r"model must be one of linear, friction, nonlinear; got 'quasi-linear'"),
    ({"model": "nonlinear", "metrics": ("v_max",), "limit_speeds": (5.0, 10.0)}, r"v_max is not offered with model='nonlinear'"),
    ({"model": "nonlinear", "seeds": 0}, r"seeds must be an integer in \[1, 64\]"),
    ({"model": "nonlinear", "duration_s": 5.0}, r"duration_s must be in \[10, 3600\] s"),
    ({"model": "nonlinear", "n_max": math.inf}, r"n_max must be finite with model='nonlinear'"),
])
def test_check_refuses_what_would_become_rows_of_nan(changes, message):
    """Each of these passed check() once and failed design by design in run_study (rows of NaN with a reason)."""
    study = Study(**{"parameters": [StudyParameter("l_Ls", n=2)], **changes})
    with pytest.raises(ValueError, match=message):
        study.check()


def test_check_accepts_the_edges_of_what_the_model_builds():
    """The ends of a range may touch the allowed bounds (m_Ls = 0 is fine without 10dof; l_Ls up to s_2 > 0)."""
    Study([StudyParameter("m_Ls", 0.0, 50.0)], variants=("8dof", "9dof")).check()
    Study([StudyParameter("l_Ls", 0.2, 2.0)], speed=100.0, limit_speeds=(5.0, 10.0), metrics=("a_w", "v_max")).check()


def test_cli_writes_parquet_and_csv_with_provenance(tmp_path, capsys):
    from model import cli

    spec = tmp_path / "spec.toml"
    spec.write_text('method = "pareto"\nvariants = ["8dof", "9dof"]\nmetrics = ["a_w", "road_stress"]\nsamples = 30\n'
                    '[road]\nclass = "D"\nspeed = 12.0\n[parameters.l_Ls]\n[parameters.c_piv]\nhigh = 5000.0\n')
    out = tmp_path / "r.parquet"
    run = subprocess.run([sys.executable, "-m", "model", "study", str(spec), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    table = pd.read_parquet(out)
    assert len(table) == 60 and table["on_front"].any()
    assert table.attrs["study"]["road_class"] == "D" and table.attrs["study"]["parameters"][1]["high"] == 5000.0
    assert table.attrs["version"]
    assert load_study(str(spec)).speed == 12.0
    csv = tmp_path / "r.csv"
    run = subprocess.run([sys.executable, "-m", "model", "study", str(spec), "--out", str(csv)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    pd.testing.assert_frame_equal(pd.read_csv(csv, keep_default_na=False, na_values=[""]).drop(columns="error"),
                                  table.drop(columns="error"), check_dtype=False, rtol=1e-12)
    assert json.loads((tmp_path / "r.json").read_text())["study"]["method"] == "pareto"
    # a directory: the dataset, and a second run resumes it (nothing left to write)
    folder = tmp_path / "dataset"
    for written in ("chunks written 1, already there 0", "chunks written 0, already there 1"):
        assert cli.main(["study", str(spec), "--out", str(folder)]) == 0  # in this process: the command is the same
        assert written in capsys.readouterr().out
    pd.testing.assert_frame_equal(pd.read_parquet(folder).sort_values(["variant", "design"]).reset_index(drop=True),
                                  table.drop(columns="on_front"), check_dtype=False, rtol=1e-12)
    spec.write_text('method = "grid"\n[parameters.k_Ls]\nlow = 7\nhigh = 1\n')
    run = subprocess.run([sys.executable, "-m", "model", "study", str(spec), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 2 and "k_Ls: the range must be finite with low < high" in run.stderr


def test_a_measured_road_is_a_design_condition(tmp_path):
    """Study(road=...): the profile metrics of every design and variant are those of that truck simulated along the road;
    the road survives to_dict, from_dict and a TOML file's [road] file; without it the metrics are refused."""
    from pathlib import Path

    from model import load_crg

    path = Path(__file__).parent / "data" / "belgian_block_track.krbi.crg"
    road = load_crg(path)
    metrics = ("profile_seat_peak", "profile_min_load")
    study = Study([StudyParameter("k_Ls", 3e5, 7e5, n=3)], metrics=metrics, speed=4.0, road=road)
    table = run_study(study).results
    for variant in ("8dof", "9dof"):
        rows = table[table["variant"] == variant]
        for k_Ls, seat_peak, min_load in zip(rows["k_Ls"], rows["profile_seat_peak"], rows["profile_min_load"]):
            # the same drive, by hand: axle 1 meets the profile's start 0.5 s in, on level road at its
            # first height, and the run ends 3 s after axle 3 leaves it; simulate one truck along it
            m = build_model(TruckParameters(k_Ls=k_Ls), variant)
            s_i = axle_positions(m.parameters)
            start, end = road.extent
            t = time_grid(0.5 + (end - start + s_i[2]) / 4.0 + 3.0, 0.002)
            u = road.height_at(start - 4.0 * 0.5 + 4.0 * t[:, None] - s_i[None, :]) - road.height_at(start)
            r = simulate(m, t, u)
            static = m.static_equilibrium().tire_forces
            loads = np.stack([static[i] + r[f"F_t{i + 1}"] for i in range(3)], axis=1) / static
            assert seat_peak == pytest.approx(np.max(np.abs(r["a_z_s"])), rel=1e-11)  # measured 3e-13
            assert min_load == pytest.approx(loads.min(), rel=1e-11)
    assert np.ptp(table["profile_seat_peak"]) > 0.01 * table["profile_seat_peak"].mean()  # k_Ls matters
    again = Study.from_dict(study.check().to_dict()).check()
    assert np.array_equal(again.road.x, road.x) and np.array_equal(again.road.z, road.z)
    toml = tmp_path / "study.toml"
    toml.write_text(f'metrics = ["profile_seat_peak"]\n[parameters.k_Ls]\nlow = 3e5\nhigh = 7e5\nn = 2\n'
                    f'[road]\nspeed = 4.0\nfile = "{path.as_posix()}"\n')
    assert np.array_equal(load_study(toml).road.z, road.z)
    with pytest.raises(ValueError, match=r"measured-road metric\(s\) \['profile_seat_peak'\] need a road"):
        Study([StudyParameter("k_Ls")], metrics=("profile_seat_peak",)).check()
    with pytest.raises(ValueError, match="not found"):
        Study([StudyParameter("k_Ls")], metrics=("profile_seat_peak",), road=str(tmp_path / "none.crg")).check()
