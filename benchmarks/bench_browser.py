"""What a student feels in the browser: key press -> plot, opening a tab, the traces CSV, a study map.

Serves the dashboard with ``panel serve`` (as ``make run`` does, with the export
directory and Bokeh's 15 s session lifetime) and drives headless Debian Chromium
through Playwright (never ``playwright install``: /usr/bin/chromium).  Each measure
is repeated and its median printed against its goal:

- key press -> plot: one ArrowRight on the k_Ls slider handle (each press a new value,
  so a new solve), from the keydown to the frame after the one that painted the new
  "B z_ch" trace, one press at a time on an idle page.  The probe sees the new data in
  an animation frame's callbacks, before BokehJS's own, which paint the plots in that
  frame; the next frame's callbacks run after it is committed.  The time the data
  arrived, and one frame later still, are printed beside it;
- tab opening: from the click on a tab header to the last plot paint before the server
  is idle (the busy spinner going off, which Panel keeps on for 500 ms at least, is
  printed beside it);
- the CSV: 120 s at 1 ms (120,001 rows) from the click to the file saved by the browser;
- the Design study's default 40x40 map (3,200 evaluations): from the Run click to the "Done" status
  in the browser (sent right after the map's data).

    python benchmarks/bench_browser.py              # 21 key presses, each tab once, 3 maps, 3 CSV exports
    python benchmarks/bench_browser.py --presses 41 --csv 0 --maps 0
    python benchmarks/bench_browser.py --presses 21 --csv 0 --maps 0 --tabs 0 --app /tmp/old/dashboard/app.py  # A/B
    TANDEM_RIDE_SPEEDUPS=0 python benchmarks/bench_browser.py --presses 21 --csv 0 --maps 0 --tabs 0 --viewport 1280x720
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_serve import APP, PanelServer  # noqa: E402

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
GOAL_KEY_MS = 150.0
GOAL_CSV_S = 1.0
GOAL_TAB_MS = 1000.0  # not an issue goal: what a class would call instant enough for a tab
GOAL_MAP_S = 2.0  # the design-study issue: the 40x40 map within 2 s of Run
TABS = ("Tire loads", "Frequency response", "Ride comfort & loads", "Modes")

READY_JS = """() => { const d = window.Bokeh && Bokeh.documents && Bokeh.documents[0];
  return !!(d && d.is_idle && d.get_model_by_name('B z_ch')); }"""
IDLE_JS = "() => document.querySelectorAll('.loader.spin').length === 0"
#: keydown time, time the trace's data changed (seen in a frame BokehJS then paints), the next frame (painted)
#: and the one after it
PROBE_JS = """(name) => {
  const src = Bokeh.documents[0].get_model_by_name(name).data_source;
  const sum = () => { const y = src.data.y; let s = 0; for (let i = 0; i < y.length; i++) s += y[i] * y[i]; return s; };
  const probe = {base: sum(), t_input: null, t_change: null, t_paint: null, t_later: null};
  window.__probe = probe;
  document.addEventListener('keydown', () => { if (probe.t_input === null) probe.t_input = performance.now(); },
                            {capture: true, once: true});
  const tick = () => {
    if (probe.t_change === null && sum() !== probe.base) {
      probe.t_change = performance.now();
      requestAnimationFrame(() => {
        probe.t_paint = performance.now();
        requestAnimationFrame(() => { probe.t_later = performance.now(); });
      });
      return;
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}"""
#: (over Playwright's shadow-piercing locator) marks the figures there now; NEW_DRAWN_JS: an unmarked one drew
MARK_JS = "(els) => els.forEach((e) => { e.dataset.seen = '1'; })"
NEW_DRAWN_JS = """(els) => els.some((f) => {
  if (f.dataset.seen) return false;
  const canvases = [];
  const walk = (root) => { for (const el of root.querySelectorAll('*')) {
    if (el.tagName === 'CANVAS') canvases.push(el);
    if (el.shadowRoot) walk(el.shadowRoot);
  } };
  walk(f.shadowRoot || f);
  for (const c of canvases) {
    if (!c.width || !c.height) continue;
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let drawn = 0;
    for (let i = 3; i < px.length; i += 4 * 7) { if (px[i] !== 0 && ++drawn > 50) return true; }
  }
  return false;
})"""


def key_latencies(page, presses: int) -> tuple[list[float], list[float], list[float]]:
    handle = page.locator(".bk-Slider").filter(has=page.locator(".bk-slider-title", has_text="k_Ls")).locator(".noUi-handle")
    handle.scroll_into_view_if_needed()
    changed, painted, later = [], [], []
    for k in range(presses):
        page.evaluate(PROBE_JS, "B z_ch")
        handle.focus()
        handle.press("ArrowRight")
        # polled every 50 ms, not at every frame (Playwright's default): the wait must not load the page it times
        page.wait_for_function("() => window.__probe.t_later !== null", polling=50, timeout=30_000)
        probe = page.evaluate("() => window.__probe")
        changed.append(probe["t_change"] - probe["t_input"])
        painted.append(probe["t_paint"] - probe["t_input"])
        later.append(probe["t_later"] - probe["t_input"])
        page.wait_for_function(IDLE_JS, timeout=30_000)
        page.wait_for_timeout(150)
    return changed[1:], painted[1:], later[1:]  # the first press also warms the page's code paths


def tab(page, title: str):
    return page.locator(".bk-tab", has_text=re.compile("^" + re.escape(title) + "$"))


#: Records the time of the page's next mousedown (the click) and of every plot paint from now on (a figure's
#: ``_actual_paint``, patched once on BokehJS's PlotView)
PAINTS_JS = """() => {
  window.__paints = []; window.__t_click = null;
  document.addEventListener('mousedown', () => { window.__t_click = performance.now(); }, {capture: true, once: true});
  if (window.__paint_hooked) return;
  const proto = Bokeh.require('models/plots/plot_canvas').PlotView.prototype;
  const paint = proto._actual_paint;
  proto._actual_paint = function (...args) { const r = paint.apply(this, args); window.__paints.push(performance.now()); return r; };
  window.__paint_hooked = true;
}"""


def tab_open_ms(page, title: str) -> tuple[float, float, int]:
    """Click -> the tab's last plot paint before the server is done (ms), click -> the busy spinner off (ms; Panel
    keeps it on for 500 ms at least), and the plot paints between."""
    page.locator(".bk-Figure").evaluate_all(MARK_JS)
    page.evaluate(PAINTS_JS)
    t0 = time.perf_counter()
    tab(page, title).click()
    while not page.locator(".bk-Figure:visible").evaluate_all(NEW_DRAWN_JS):
        if time.perf_counter() - t0 > 60:
            raise TimeoutError(f"the {title} tab drew no plot in 60 s")
        page.wait_for_timeout(10)
    page.wait_for_function(IDLE_JS, timeout=60_000)
    page.wait_for_function(READY_JS, timeout=60_000)
    spinner_off = 1e3 * (time.perf_counter() - t0)
    clicked, paints = page.evaluate("() => [window.__t_click, window.__paints]")
    return max(paints) - clicked, spinner_off, len(paints)


#: Records every text the study's status line shows from now on (as tests/browser/test_study_browser.py does).
ARM_STATUS_JS = """() => {
  const m = [...Bokeh.documents[0].all_models]
    .find(m => Array.isArray(m.css_classes) && m.css_classes.includes('study-status'));
  window.__status = [];
  if (m && !window.__status_armed) { m.properties.text.change.connect(() => window.__status.push(m.text)); window.__status_armed = true; }
  return m != null;
}"""
DONE_JS = "() => window.__status.some(t => /Done: 3,200 evaluations/.test(t))"


def study_map_seconds(page, runs: int) -> list[float]:
    tab(page, "Design study").click()
    run = page.get_by_role("button", name="Run", exact=True)
    run.wait_for(timeout=60_000)
    page.wait_for_function(IDLE_JS, timeout=60_000)
    page.wait_for_timeout(500)  # the study threads load their compiled kernels when the tab is first built
    times = []
    for _ in range(runs):
        assert page.evaluate(ARM_STATUS_JS), "no study status line"
        t0 = time.perf_counter()
        run.click()
        page.wait_for_function(DONE_JS, polling=20, timeout=120_000)  # sent after the map's data
        times.append(time.perf_counter() - t0)
        page.wait_for_function(IDLE_JS, timeout=120_000)
    return times


def csv_seconds(page) -> float:
    button = page.get_by_text("Download time traces (CSV)")
    button.wait_for(timeout=60_000)
    with page.expect_download(timeout=120_000) as info:
        t0 = time.perf_counter()
        button.click()
    path = info.value.path()
    seconds = time.perf_counter() - t0
    rows = sum(1 for _ in open(path, "rb")) - 1
    assert rows == 120_001, rows
    return seconds


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presses", type=int, default=21)
    parser.add_argument("--csv", type=int, default=3, help="CSV exports (0: none)")
    parser.add_argument("--maps", type=int, default=3, help="Design study 40x40 maps (0: none)")
    parser.add_argument("--tabs", type=int, default=1, help="open each tab once (0: no tabs)")
    parser.add_argument("--app", default=str(APP), help="the app file to serve (default dashboard/app.py), e.g. an older commit's")
    parser.add_argument("--viewport", default="1600x1000", help="the page's size, WIDTHxHEIGHT (a projector: 1280x720)")
    args = parser.parse_args()
    width, height = (int(v) for v in args.viewport.lower().split("x"))
    exports = tempfile.mkdtemp(prefix="bench_browser_exports_")
    os.environ["TANDEM_RIDE_EXPORTS"] = exports  # inherited by the server
    # Bokeh's own session lifetime, as `make run` serves: a page's websocket may come seconds after its GET in a slow
    # hour, and a session discarded by then is built again for it (with a short lifetime the pages measured are
    # such rebuilt ones, without Panel's style sheets)
    server = PanelServer(app=Path(args.app), lifetime_ms=15_000, extra=("--static-dirs", f"exports={exports}"))
    rows = []
    try:
        server.wait_listening()
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True,
                                         args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
            page = browser.new_page(viewport={"width": width, "height": height}, accept_downloads=True)
            page.goto(server.url)
            page.wait_for_function(READY_JS, timeout=120_000)
            page.wait_for_function(IDLE_JS, timeout=60_000)
            changed, painted, later = key_latencies(page, args.presses)
            med = statistics.median(painted)
            rows.append(("key press -> plot painted (k_Ls)", f"median {med:.0f} ms, p90 {sorted(painted)[int(0.9 * (len(painted) - 1))]:.0f} ms "
                         f"(data in {statistics.median(changed):.0f}, one frame later {statistics.median(later):.0f}), n={len(painted)}",
                         f"<= {GOAL_KEY_MS:.0f} ms", med / GOAL_KEY_MS))
            for title in TABS if args.tabs else ():
                ms, spinner_ms, paints = tab_open_ms(page, title)
                rows.append((f"open the {title} tab (first time)", f"{ms:.0f} ms to its last paint ({paints} plot paints; "
                             f"spinner off at {spinner_ms:.0f})", f"<= {GOAL_TAB_MS:.0f} ms", ms / GOAL_TAB_MS))
            if args.maps:
                times = study_map_seconds(page, args.maps)
                med = statistics.median(times)
                rows.append(("Design study 40x40 map, Run -> done", f"median {med:.2f} s ({', '.join(f'{t:.2f}' for t in times)})",
                             f"<= {GOAL_MAP_S:.0f} s", med / GOAL_MAP_S))
            if args.csv:
                page.goto(server.url + "?duration=120&dt=0.001&tab=files")
                page.get_by_text("Download time traces (CSV)").wait_for(timeout=120_000)
                page.wait_for_function(IDLE_JS, timeout=60_000)
                times = [csv_seconds(page) for _ in range(args.csv)]
                med = statistics.median(times)
                rows.append(("traces CSV, 120,001 rows", f"median {med:.2f} s ({', '.join(f'{t:.2f}' for t in times)})",
                             f"<= {GOAL_CSV_S:.0f} s", med / GOAL_CSV_S))
            browser.close()
    finally:
        server.stop()
    print(f"headless Chromium at {width}x{height}, panel serve on one process, 2 cores, "
          f"TANDEM_RIDE_SPEEDUPS={os.environ.get('TANDEM_RIDE_SPEEDUPS', '(unset: all)')} (load average {os.getloadavg()[0]:.2f})")
    print(f"{'measure':38s} {'measured':58s} {'goal':10s} {'ratio':>6s}  verdict")
    for name, measured, goal, ratio in rows:
        print(f"{name:38s} {measured:58s} {goal:10s} {ratio:6.2f}  {'OK' if ratio <= 1 else 'MISSED'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
