"""Server-side latency of one slider change, headless, through the same callback the browser triggers.

One change re-solves both compared variants (time response, frequency response,
modes) and updates the views on screen (the schematic and the open tab; a
hidden tab redraws when it is opened: that cost is printed per tab too).  The
app is rendered into a Bokeh document first, so the updates pay the real
model-change cost.  The speed-ups are installed as a served process installs
them (``TANDEM_RIDE_SPEEDUPS``, default all).

    python benchmarks/bench_dashboard.py
    TANDEM_RIDE_SPEEDUPS=0 python benchmarks/bench_dashboard.py
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import panel as pn  # noqa: E402
from bokeh.document import Document  # noqa: E402

from dashboard import speedups  # noqa: E402
from dashboard.app import TAB_INDEX, TABS, App  # noqa: E402

GOAL_MS = 30.0
NONLINEAR_GOAL_MS = 60.0


def main(repeats: int = 40) -> None:
    pn.extension("tabulator")
    speedups.install()
    print(f"speed-ups installed: {', '.join(speedups.installed()) or 'none'}")
    app = App()
    doc = Document()
    template = app.template()
    template.server_doc(doc)  # a real document, as panel serve builds it
    slider = app.controls.widgets["k_Ls"]
    for i in range(5):  # warm-up (numba, caches)
        slider.value = 4.1e5 + i * 1e3
    times, solve = [], []
    for i in range(repeats):
        value = 4.5e5 + (i % 20) * 1e4 + i  # always a new value
        t0 = time.perf_counter()
        slider.value = value
        times.append(1e3 * (time.perf_counter() - t0))
        solve.append(app.state.result.compute_ms)
        assert app.state.error == "" and app.state.result.parameters["k_Ls"] == value
    med = statistics.median(times)
    print(f"slider change -> both variants solved + visible views updated: median {med:.1f} ms "
          f"(p90 {sorted(times)[int(0.9 * len(times))]:.1f} ms, n={repeats}); goal <= {GOAL_MS:.0f} ms "
          f"-> {'OK' if med <= GOAL_MS else 'MISSED'}")
    print(f"  of which model solve (2 variants, {app.state.result.t.size:,} samples each): median {statistics.median(solve):.1f} ms")
    # opening a tab after a change: its redraw (the comfort tab includes its speed sweep); each tab's view is
    # built first (a session builds it when the tab is first shown), so this times the redraw alone
    for _, attr, _ in TABS:
        app.view(attr)
    for index, view in enumerate(app.tab_views):
        if view is None or index == 0:
            continue
        samples = []
        for i in range(5):
            app.tabs.active = 0
            slider.value = 6e5 + index * 1e3 + i
            t0 = time.perf_counter()
            app.tabs.active = index
            samples.append(1e3 * (time.perf_counter() - t0))
        print(f"  opening tab {type(view).__name__:<18} after a change: median {statistics.median(samples):6.1f} ms")
    app.tabs.active = 0
    nonlinear_case(app, slider, repeats)


def nonlinear_case(app: App, slider, repeats: int) -> None:
    """The same slider change with both sides nonlinear (8dof nonlinear vs 9dof nonlinear)."""
    app.state.apply_comparison("8dof vs 9dof (nonlinear)")
    for i in range(3):  # warm-up of the nonlinear kernel
        slider.value = 4.2e5 + i * 1e3
    times, solve = [], []
    for i in range(repeats):
        value = 4.6e5 + (i % 20) * 1e4 + i
        t0 = time.perf_counter()
        slider.value = value
        times.append(1e3 * (time.perf_counter() - t0))
        solve.append(app.state.result.compute_ms)
        assert app.state.error == "" and app.state.result.b.nonlinear
    med = statistics.median(times)
    print(f"nonlinear sides (8dof nonlinear vs 9dof nonlinear, {app.state.result.t.size:,} samples each): slider change -> "
          f"solved + visible views updated: median {med:.1f} ms (p90 {sorted(times)[int(0.9 * len(times))]:.1f} ms); "
          f"goal <= {NONLINEAR_GOAL_MS:.0f} ms -> {'OK' if med <= NONLINEAR_GOAL_MS else 'MISSED'}")
    print(f"  of which model solve (state.result.compute_ms): median {statistics.median(solve):.1f} ms")
    index = TAB_INDEX["hysteresis"]
    samples = []
    for i in range(5):
        app.tabs.active = 0
        slider.value = 6.5e5 + i
        t0 = time.perf_counter()
        app.tabs.active = index
        samples.append(1e3 * (time.perf_counter() - t0))
    print(f"  opening tab HysteresisView (loops + equivalent linearization) after a change: median {statistics.median(samples):6.1f} ms")
    app.tabs.active = 0


if __name__ == "__main__":
    main()
