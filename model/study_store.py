"""A study written from where it runs: each chunk's rows go to a Parquet dataset (a directory), resumable.

``run_study(study, out="runs/mc")`` evaluates the chunks with
:func:`write_chunk`: the process that evaluates a chunk (a Dask worker, or
this one) makes its designs (:meth:`model.Study.design_rows`) and writes
``part-NNNNNN.parquet`` itself, first to a temporary name and
then renamed, so a file that exists is complete.  The client gathers only each
chunk's row and error counts and, for a Pareto study, the chunk's
non-dominated rows; the analysis then reads back from the dataset just the
columns it needs.  ``_study.json`` holds the study, the chunk size and the
package version: a second run into the same directory resumes (the chunks
already written are skipped) and refuses a different study.

Read the whole table with ``pandas.read_parquet(out)``.

Pure numerics: pandas, pyarrow; Dask only when asked for.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from .metrics import METRICS
from .study import MAX_DESIGNS, Study, package_version
from .study_run import evaluate_chunk, map_chunks, pareto_front

__all__ = ["SPEC_FILE", "write_chunk", "evaluate_to_dataset", "read_dataset"]

#: The file in a study's directory that names the study it holds.
SPEC_FILE = "_study.json"  # "_": pandas and pyarrow skip it when they read the directory


def _part(out: Path, index: int) -> Path:
    return out / f"part-{index:06d}.parquet"


def _front_rows(frame: pd.DataFrame, study: Study) -> pd.DataFrame:
    """The chunk's non-dominated rows of each variant: the global front is among the union of these."""
    x, y = study.metrics[:2]
    keep = [group[pareto_front(group[x], group[y], METRICS[x].sense, METRICS[y].sense)] for _, group in frame.groupby("variant", sort=False)]
    return pd.concat(keep) if keep else frame.iloc[:0]


def write_chunk(rows: tuple[int, int], study: Study, index: int, out: str) -> dict:
    """Make designs ``rows`` (start, stop) of ``study``, evaluate them and write ``out/part-<index>.parquet``.

    A chunk already written is skipped (not even its designs are made).

    Parameters
    ----------
    rows : (int, int)
        The chunk's first design and one past its last.
    study : Study
        Checked.
    index : int
        The chunk's number.
    out : str
        The dataset directory.

    Returns
    -------
    dict
        ``rows``, ``errors``, ``skipped`` (bool) and, for a Pareto study, ``front`` (the chunk's candidate rows).
    """
    path = _part(Path(out), index)
    if path.exists():
        frame = pd.read_parquet(path) if study.method == "pareto" else None
        rows = pd.read_parquet(path, columns=["error"])["error"]
        return {"rows": len(rows), "errors": int((rows != "").sum()), "skipped": True,
                "front": _front_rows(frame, study) if frame is not None else None}
    frame = evaluate_chunk(study.design_rows(*rows), study).reset_index()
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # "." : never read as part of the dataset
    frame.to_parquet(temporary, index=False)
    os.replace(temporary, path)  # atomic: a part file that exists is whole
    return {"rows": len(frame), "errors": int((frame["error"] != "").sum()), "skipped": False,
            "front": _front_rows(frame, study) if study.method == "pareto" else None}


def _claim(out: Path, study: Study, chunk_size: int) -> None:
    """Write the spec file, or check that the directory holds this study at this chunk size (a resume)."""
    spec = {"study": study.to_dict(), "chunk_size": int(chunk_size)}
    target = out / SPEC_FILE
    if target.exists():
        held = json.loads(target.read_text())
        if held.get("study") != spec["study"] or held.get("chunk_size") != spec["chunk_size"]:
            raise ValueError(f"{out} holds another study (or another chunk size): resume only the same study, or choose "
                             "another directory")
        return
    if any(out.glob("part-*.parquet")):
        raise ValueError(f"{out} holds part files but no {SPEC_FILE}: not a study directory this run can resume")
    target.write_text(json.dumps({**spec, "version": package_version()}, indent=2))


def evaluate_to_dataset(study: Study, out: str, *, chunk_size: int = 2000, client=None, progress=None, cancelled=None) -> dict:
    """Evaluate the designs of ``study`` chunk by chunk into the dataset ``out``, here or on a Dask ``client``.

    Each chunk's designs are made where it runs (:meth:`Study.design_rows`).

    Returns
    -------
    dict
        ``chunks``, ``written``, ``skipped``, ``rows``, ``errors``, ``cancelled`` and, for a Pareto
        study, ``front_candidates`` (a DataFrame).
    """
    path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    _claim(path, study, chunk_size)
    count = study.design_count()
    if count > MAX_DESIGNS:
        raise ValueError(f"the study has {count} designs; at most {MAX_DESIGNS} are allowed")
    chunks = [(i, min(i + chunk_size, count)) for i in range(0, count, chunk_size)]
    task = functools.partial(write_chunk, out=str(path.resolve()))
    summaries, stopped = map_chunks(task, chunks, study, client=client, progress=progress, cancelled=cancelled, dask_bar=True)
    fronts = [s["front"] for s in summaries if s.get("front") is not None]
    return {
        "chunks": len(chunks), "written": sum(not s["skipped"] for s in summaries), "skipped": sum(s["skipped"] for s in summaries),
        "rows": sum(s["rows"] for s in summaries), "errors": sum(s["errors"] for s in summaries), "cancelled": stopped,
        "front_candidates": pd.concat(fronts) if fronts else None,
    }


def read_dataset(out: str, columns=None) -> pd.DataFrame:
    """The table of a study directory, rows by variant then design.

    With ``columns`` only those (and ``design``, ``variant``) are read, and the
    variant comes as a category: the compact read-back of an analysis.
    """
    if columns is None:
        frame = pd.read_parquet(out)
    else:
        import pyarrow.parquet as pq

        table = pq.read_table(out, columns=list(dict.fromkeys(["design", "variant", *columns])))
        frame = table.to_pandas(strings_to_categorical=True)
        del table
    study = Study.from_dict(json.loads((Path(out) / SPEC_FILE).read_text())["study"])
    rank = {v: i for i, v in enumerate(study.variants)}
    order = np.lexsort((frame["design"].to_numpy(), frame["variant"].map(rank).to_numpy(dtype=int)))
    return frame.iloc[order].reset_index(drop=True)
