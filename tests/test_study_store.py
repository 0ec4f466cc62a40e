"""Studies written to a Parquet dataset as they run (model/study_store.py): the same table, resumable, refused when mixed."""

from __future__ import annotations

import pandas as pd
import pytest

from model import Study, StudyParameter, run_study


def grid_study(n=12):
    return Study([StudyParameter("m_ch", n=n)], variants=("8dof", "9dof"), metrics=("a_w", "dlc_max", "f_bounce"))


def test_a_dataset_run_holds_the_table_of_an_in_memory_run(tmp_path):
    study = grid_study()
    memory = run_study(study, chunk_size=5).results
    done = run_study(study, chunk_size=5, out=str(tmp_path))
    assert sorted(p.name for p in tmp_path.glob("part-*.parquet")) == [f"part-{i:06d}.parquet" for i in range(3)]
    assert done.results.attrs["dataset"]["written"] == 3 and done.results.attrs["dataset"]["skipped"] == 0
    back = pd.read_parquet(tmp_path).sort_values(["variant", "design"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(back, memory, check_dtype=False)
    pd.testing.assert_frame_equal(done.results, memory, check_dtype=False)


def test_an_interrupted_run_resumes_and_skips_the_chunks_written(tmp_path):
    study = grid_study(20)
    calls = []
    first = run_study(study, chunk_size=4, out=str(tmp_path), progress=lambda k, n: calls.append(k), cancelled=lambda: len(calls) >= 2)
    assert first.results.attrs["cancelled"] and len(list(tmp_path.glob("part-*.parquet"))) == 2
    before = {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("part-*.parquet")}
    second = run_study(study, chunk_size=4, out=str(tmp_path))
    assert second.results.attrs["dataset"] | {} == {**second.results.attrs["dataset"], "written": 3, "skipped": 2, "chunks": 5}
    assert all((tmp_path / name).stat().st_mtime_ns == t for name, t in before.items())  # not rewritten
    pd.testing.assert_frame_equal(second.results, run_study(study).results, check_dtype=False)


def test_a_directory_of_another_study_is_refused(tmp_path):
    run_study(grid_study(4), chunk_size=2, out=str(tmp_path))
    with pytest.raises(ValueError, match="holds another study"):
        run_study(grid_study(5), chunk_size=2, out=str(tmp_path))
    with pytest.raises(ValueError, match="holds another study"):
        run_study(grid_study(4), chunk_size=3, out=str(tmp_path))


@pytest.mark.parametrize("method", ["monte_carlo", "pareto"])
def test_the_analysis_reads_back_only_what_it_needs_and_agrees(tmp_path, method):
    study = Study([StudyParameter("k_Ls"), StudyParameter("c_piv")], method=method, samples=300, seed=3,
                  metrics=("a_w", "road_stress"))
    memory = run_study(study, chunk_size=64)
    written = run_study(study, chunk_size=64, out=str(tmp_path))
    if method == "monte_carlo":
        assert set(written.results.columns) == {"design", "variant", "a_w", "road_stress"}
        pd.testing.assert_frame_equal(written.summary, memory.summary)
    else:  # the front from the chunks' own fronts is the front of the whole table
        key = ["variant", "design"]
        pd.testing.assert_frame_equal(written.front.sort_values(key).reset_index(drop=True)[memory.front.columns],
                                      memory.front.sort_values(key).reset_index(drop=True), check_dtype=False)
        assert len(written.results) < len(memory.results)


@pytest.mark.parametrize("study", [
    Study([StudyParameter("l_Ls", n=7), StudyParameter("c_piv", n=5), StudyParameter("k_Ls", n=3)]),
    Study([StudyParameter("k_Ls"), StudyParameter("c_piv"), StudyParameter("m_ch")], method="monte_carlo", samples=500, seed=4),
    Study([StudyParameter("k_Ls"), StudyParameter("c_piv")], method="pareto", samples=300, metrics=("a_w", "road_stress")),
    Study([StudyParameter("k_Ls"), StudyParameter("c_piv")], method="sobol", samples=64),
    Study([StudyParameter("k_Ls"), StudyParameter("c_piv")], method="local"),
], ids=lambda s: s.method)
def test_design_rows_are_the_rows_of_the_whole_table(study):
    full = study.designs()
    assert study.design_count() == len(full)
    parts = pd.concat([study.design_rows(a, min(a + 37, len(full))) for a in range(0, len(full), 37)])
    pd.testing.assert_frame_equal(parts, full, check_index_type=False)
    with pytest.raises(ValueError, match="outside the study's"):
        study.design_rows(0, len(full) + 1)


def test_a_dataset_run_never_makes_the_whole_design_table(tmp_path, monkeypatch):
    study = Study([StudyParameter("k_Ls"), StudyParameter("c_piv")], method="monte_carlo", samples=90, metrics=("a_w",))
    expected = run_study(study, chunk_size=30).summary

    def refuse(self):
        raise AssertionError("the client made the whole design table")

    monkeypatch.setattr(Study, "designs", refuse)
    done = run_study(study, chunk_size=30, out=str(tmp_path))
    pd.testing.assert_frame_equal(done.summary, expected)
