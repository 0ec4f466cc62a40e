"""A Monte Carlo written from the Dask workers: the client's memory, the wall time, the dataset read back.

    .venv/bin/python benchmarks/bench_study_dataset.py                  # 200,000 designs x 2 variants, 2 workers
    .venv/bin/python benchmarks/bench_study_dataset.py --designs 20000

The same study (16 plausible ranges, both variants, five metrics, chunks of
2000) runs twice on one 2-worker ``LocalCluster``: gathered on the client
(``run_study``), then with ``out=`` (each worker writes its chunks as Parquet,
the client reads back only the metric columns for the summary).  For each:
the wall time and the client's peak resident memory above its level before the
run (sampled every 20 ms from /proc), then the dataset read back whole with
``pandas.read_parquet``.  Prints measured numbers only; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import pandas as pd  # noqa: E402

from model import Study, StudyParameter, run_study  # noqa: E402

PARAMETERS = ("m_ch", "I_ch", "m_w2", "m_w3", "k_Ls", "c_Ls", "c_piv", "k_s2", "k_s3", "c_s2", "c_s3",
              "k_t2", "k_t3", "c_t2", "c_t3", "l_Ls")
PAGE = resource.getpagesize()


def rss() -> int:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * PAGE


class PeakMemory:
    """The largest resident memory of this process while the block runs, above its level at the start."""

    def __enter__(self):
        self.start = self.peak = rss()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()
        return self

    def _watch(self):
        while not self._stop.wait(0.02):
            self.peak = max(self.peak, rss())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, rss())

    @property
    def above_start_mb(self) -> float:
        return (self.peak - self.start) / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--designs", type=int, default=200_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    study = Study([StudyParameter(n) for n in PARAMETERS], method="monte_carlo", samples=args.designs, seed=2,
                  metrics=("a_w", "road_stress", "rear_wear", "dlc_max", "lsc_dynamic"))
    out = tempfile.mkdtemp(prefix="tandem-study-")
    print(f"machine: {os.cpu_count()} cores; Monte Carlo of {args.designs:,} designs x 2 variants on {args.workers} workers")
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        run_study(Study([StudyParameter("m_ch", n=2)], variants=("9dof",)), client=client)  # the workers load the kernels
        for label, kwargs in (("gathered on the client", {}), ("written by the workers (out=)", {"out": out})):
            with PeakMemory() as memory:
                t0 = time.perf_counter()
                done = run_study(study, client=client, progress=lambda *_: None, **kwargs)
                wall = time.perf_counter() - t0
            p = done.summary.set_index("metric")["p_b_better"]
            print(f"   {label}: {wall:.1f} s ({2 * args.designs / wall:,.0f} evaluations/s); client peak memory "
                  f"+{memory.above_start_mb:.0f} MB; the client keeps {done.results.memory_usage(deep=True).sum() / 2**20:.0f} MB; "
                  f"P(9dof better) a_w {p['a_w']:.3f}, road stress {p['road_stress']:.3f}")
    size = sum(os.path.getsize(os.path.join(out, f)) for f in os.listdir(out)) / 2**20
    with PeakMemory() as memory:
        t0 = time.perf_counter()
        table = pd.read_parquet(out)
        read = time.perf_counter() - t0
    print(f"   dataset: {len(os.listdir(out)) - 1} part files, {size:.0f} MB on disk; pandas.read_parquet: {len(table):,} rows x "
          f"{table.shape[1]} columns in {read:.1f} s, +{memory.above_start_mb:.0f} MB")
    shutil.rmtree(out)


if __name__ == "__main__":
    main()
