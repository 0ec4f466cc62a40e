"""Real-browser tests of the served dashboard (Playwright + Debian's Chromium).

The tests run on the session-scoped ``panel serve`` of tests/browser/conftest.py.
Tests that change a session's inputs open their own page (their own Panel
session); the play / tabs / rejected-input tests leave the state as they found
it and share one page (``shared``), which also serves as the untouched session
of the two-session test.  Pages are read through the
public BokehJS document (``Bokeh.documents[0]``, models by name) and driven
through the real UI: keyboard on the slider handles, clicks on the Player and
the tabs, a real ``<select>``.

Run: ``.venv/bin/python -m pytest -q -p no:cacheprovider tests/browser -s``
(``-s`` shows the measured page-ready time and slider latency).
"""

from __future__ import annotations

import os
import re
import tempfile
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest
from playwright.sync_api import Page, expect

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]

ROOT = Path(__file__).resolve().parents[2]
# `make screenshot` refreshes the README's picture; a plain test run writes beside the test log
SCREENSHOT = Path(os.environ.get("SCREENSHOT_PATH", str(Path(tempfile.gettempdir()) / "tandem-ride-screenshot.png")))
LOCAL_HOSTS = {"127.0.0.1", "localhost", "::1", "[::1]"}
TIMEOUT_MS = 30_000
#: A tab's first opening builds its views: seconds when the other test worker loads both cores.
FIRST_BUILD_MS = 20_000

#: Figures on the first tab ("Time response": 7 DOF plots + the road plot) plus the schematic.
FIRST_TAB_FIGURES = 8 + 1

# -- JavaScript read through the public BokehJS document ----------------------------------
READY_JS = """() => {
  const d = window.Bokeh && Bokeh.documents && Bokeh.documents[0];
  if (!d || !d.is_idle || d.get_model_by_name('B z_ch') == null || d.get_model_by_name('A z_ch') == null) return false;
  if (window.__ready_ms === undefined) window.__ready_ms = performance.now();
  return true;
}"""

CHECKSUM_JS = """(name) => {
  const r = Bokeh.documents[0].get_model_by_name(name);
  const y = r.data_source.data.y;
  let s = 0;
  for (let i = 0; i < y.length; i++) s += y[i] * y[i];
  return [y.length, s];
}"""

#: Arms a probe: the time of the first keydown and of the first change of a renderer's data (rAF polling).
PROBE_JS = """(name) => {
  const src = Bokeh.documents[0].get_model_by_name(name).data_source;
  const sum = () => { const y = src.data.y; let s = 0; for (let i = 0; i < y.length; i++) s += y[i] * y[i]; return y.length + ':' + s; };
  const probe = {base: sum(), t_input: null, t_change: null};
  window.__probe = probe;
  document.addEventListener('keydown', () => { if (probe.t_input === null) probe.t_input = performance.now(); }, {capture: true});
  const tick = () => {
    if (sum() !== probe.base) { probe.t_change = performance.now(); return; }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}"""

#: The schematic's glyph sources (no names in dashboard/views/schematic/): found by their columns and part names.
SCHEMATIC_JS = """() => {
  const d = Bokeh.documents[0];
  let bodies = null, wheels = null, label = null;
  for (const m of d.all_models) {
    const data = m.data;
    if (data && data.vi !== undefined && Array.isArray(data.name)) {
      if (data.ys !== undefined && data.name.includes('chassis')) bodies = m;
      if (data.r !== undefined && data.name.some(n => n.startsWith('wheel'))) wheels = m;
    }
    if (typeof m.text === 'string' && /^(t = |phase |no result)/.test(m.text) && 'x_units' in m) label = m;
  }
  if (!bodies || !wheels || !label) return null;
  const ys = [];
  for (const row of bodies.data.ys) for (const v of row) ys.push(v);
  for (const v of wheels.data.y) ys.push(v);
  return {ys: ys, label: label.text};
}"""

#: Per visible Bokeh figure: its canvases' size and whether any pixel was drawn.
FIGURES_DRAWN_JS = """(figs) => figs.map(f => {
  const canvases = [];
  const walk = (root) => { for (const el of root.querySelectorAll('*')) {
    if (el.tagName === 'CANVAS') canvases.push(el);
    if (el.shadowRoot) walk(el.shadowRoot);
  } };
  walk(f.shadowRoot || f);
  let drawn = 0, w = 0, h = 0;
  for (const c of canvases) {
    w = Math.max(w, c.width); h = Math.max(h, c.height);
    if (!c.width || !c.height) continue;
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    for (let i = 3; i < px.length; i += 4 * 7) { if (px[i] !== 0) { drawn++; if (drawn > 50) break; } }
  }
  return {canvases: canvases.length, w: w, h: h, drawn: drawn};
})"""


# -- helpers ---------------------------------------------------------------------------------
class PageWatch:
    """Collects page errors, console errors and failed requests of one page."""

    def __init__(self, page: Page):
        self.page_errors: list[str] = []
        self.console_errors: list[tuple[str, str]] = []  # (text, url)
        self.failed_requests: list[tuple[str, str]] = []  # (url, failure)
        self.range_warnings: list[str] = []  # BokehJS: a plot drawn with no data and automatic ranges
        self.requests: list[str] = []  # every URL the page asked for
        page.on("request", lambda req: self.requests.append(req.url))
        page.on("response", lambda resp: resp.status >= 400 and self.failed_requests.append((resp.url, f"HTTP {resp.status}")))
        page.on("pageerror", lambda exc: self.page_errors.append(str(exc)))
        page.on("console", self._console)
        page.on("requestfailed", lambda req: self.failed_requests.append((req.url, req.failure or "")))

    def _console(self, msg) -> None:
        if msg.type == "error":
            self.console_errors.append((msg.text, (msg.location or {}).get("url", "")))
        elif msg.type == "warning" and "could not set initial ranges" in msg.text:
            self.range_warnings.append(msg.text)

    @staticmethod
    def is_local(url: str) -> bool:
        return urlparse(url).hostname in LOCAL_HOSTS or urlparse(url).scheme in ("blob", "data")

    def check(self) -> None:
        """No page error, no failed request (the page must work offline: no web fonts, no CDN), a clean console."""
        assert not self.page_errors, f"JavaScript errors on the page: {self.page_errors}"
        assert not self.failed_requests, f"failed requests (the page must need no internet): {self.failed_requests}"
        assert not self.console_errors, f"console errors: {self.console_errors}"
        assert not self.range_warnings, f"{len(self.range_warnings)} console warnings 'could not set initial ranges'"


def start_dashboard(page: Page, url: str) -> float:
    """Start navigating to the dashboard; returns the start time (perf_counter)."""
    started = time.perf_counter()
    page.goto(url, wait_until="commit")
    return started


def wait_dashboard(page: Page, started: float) -> float:
    """Wait until the Bokeh document holds the plots and is idle; returns the wall time since ``started`` (s)."""
    page.wait_for_function(READY_JS, timeout=TIMEOUT_MS)
    return time.perf_counter() - started


def open_dashboard(page: Page, url: str) -> float:
    """Open the dashboard and wait until the Bokeh document holds the plots; returns the wall time (s)."""
    return wait_dashboard(page, start_dashboard(page, url))


def wait_server_idle(page: Page) -> None:
    """Wait until the template's busy indicator (the header spinner) is off: the server sent everything."""
    expect(page.locator(".loader.spin")).to_have_count(0, timeout=TIMEOUT_MS)


def checksum(page: Page, name: str) -> tuple[int, float]:
    n, s = page.evaluate(CHECKSUM_JS, name)
    return int(n), float(s)


def slider(page: Page, label_start: str):
    """The Panel FloatSlider whose label starts with ``label_start``."""
    title = page.locator(".bk-slider-title", has_text=re.compile("^" + re.escape(label_start)))
    return page.locator(".bk-Slider").filter(has=title)


def wait_for_new_checksum(page: Page, name: str, old: tuple[int, float], timeout_ms: int = TIMEOUT_MS) -> None:
    page.wait_for_function(
        """([name, n, s]) => { const r = Bokeh.documents[0].get_model_by_name(name); const y = r.data_source.data.y;
             let t = 0; for (let i = 0; i < y.length; i++) t += y[i] * y[i]; return y.length !== n || t !== s; }""",
        arg=[name, old[0], old[1]], timeout=timeout_ms)


def press_slider(page: Page, label_start: str, key: str = "ArrowRight", times: int = 3) -> str:
    """Move a sidebar slider with the keyboard on its handle; returns the label before."""
    sl = slider(page, label_start)
    expect(sl).to_have_count(1)
    title = sl.locator(".bk-slider-title")
    before = title.inner_text()
    handle = sl.locator(".noUi-handle")
    handle.scroll_into_view_if_needed()
    handle.focus()
    for _ in range(times):
        handle.press(key)
    return before


def slider_resolves_and_play_animates(page: Page) -> None:
    """On the Time response tab: a k_Ls key press re-solves side B's traces, and Play moves the side view's time."""
    b0 = checksum(page, "B z_ch")
    press_slider(page, "k_Ls", times=2)
    wait_for_new_checksum(page, "B z_ch", b0)
    wait_server_idle(page)
    before = page.evaluate(SCHEMATIC_JS)
    page.get_by_role("button", name="▶ Play", exact=True).click()
    deadline = time.time() + TIMEOUT_MS / 1e3
    while time.time() < deadline and page.evaluate(SCHEMATIC_JS)["label"] == before["label"]:
        page.wait_for_timeout(100)
    assert page.evaluate(SCHEMATIC_JS)["label"] != before["label"], "Play did not move the side view's time"
    page.get_by_role("button", name="⏸ Pause", exact=True).click()


def visible_figures(page: Page) -> list[dict]:
    return page.locator(".bk-Figure:visible").evaluate_all(FIGURES_DRAWN_JS)


#: A page closed (reloaded, tab closed) while the server was writing to it: tornado logs it, nothing is wrong.
# a message to a page that has just closed: Tornado's or Panel's writer meets the closed socket (benign)
_CLOSED_SOCKET = re.compile(r"Task exception was never retrieved\nfuture: <Task finished name='[^']*' "
                            r"coro=<(?:WebSocketProtocol13\.write_message|_dispatch_msgs)\b.*?"
                            r"tornado\.websocket\.WebSocketClosedError\n", re.S)


def assert_clean_log(server) -> None:
    log = _CLOSED_SOCKET.sub("", server.log_text())
    assert "Traceback" not in log, "Python traceback in the panel serve log:\n" + log[-4000:]
    assert "ERROR" not in log, "ERROR in the panel serve log:\n" + log[-4000:]


@pytest.fixture(scope="module")
def shared(browser, browser_context_args, server):
    """One dashboard page shared by the tests that leave its state as they found it (saves page loads)."""
    context = browser.new_context(**browser_context_args)
    page = context.new_page()
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    yield page, watch
    context.close()


def wait_plots_drawn(page: Page, minimum: int = FIRST_TAB_FIGURES) -> list[dict]:
    """Wait until at least ``minimum`` visible figures have drawn canvases."""
    deadline = time.time() + TIMEOUT_MS / 1e3
    figs: list[dict] = []
    while time.time() < deadline:
        figs = visible_figures(page)
        if sum(1 for f in figs if f["canvases"] and f["w"] > 0 and f["drawn"] > 0) >= minimum:
            return figs
        page.wait_for_timeout(100)
    return figs


# -- tests -------------------------------------------------------------------------------------
def test_page_renders_without_errors(page: Page, server):
    watch = PageWatch(page)
    wall = open_dashboard(page, server.url)
    ready_ms = page.evaluate("() => window.__ready_ms")
    print(f"\n[browser] page interactive (Bokeh document with all models, idle): {ready_ms / 1e3:.2f} s after "
          f"navigation start (performance.now), {wall:.2f} s wall clock from page.goto; the issue asks for <= 8 s")

    figs = wait_plots_drawn(page)
    drawn = [f for f in figs if f["canvases"] and f["w"] > 0 and f["drawn"] > 0]
    assert len(drawn) >= FIRST_TAB_FIGURES, f"only {len(drawn)} of the visible figures drew anything: {figs}"
    # Playwright's CSS pierces the open shadow roots of the Bokeh views
    assert page.locator(".bk-Figure:visible canvas").count() >= FIRST_TAB_FIGURES
    assert checksum(page, "B z_ch")[0] > 0 and checksum(page, "A z_ch")[0] > 0, "the time traces are empty"

    page.wait_for_timeout(300)  # late console messages
    watch.check()
    assert_clean_log(server)


def test_screenshot(page: Page, server):
    """Full-page screenshot for the README: sidebar, schematic and every plot of the first tab.

    The template scrolls its sidebar and main area inside a fixed-height body, so the
    viewport is made as tall as their content (1600 px wide) before the shot.
    """
    open_dashboard(page, server.url)
    wait_plots_drawn(page)
    content = page.evaluate("""() => {
      const h = (sel) => { const e = document.querySelector(sel); return e ? e.getBoundingClientRect().top + e.scrollHeight : 0; };
      return Math.ceil(Math.max(h('#main'), h('#sidebar'), document.body.scrollHeight));
    }""")
    page.set_viewport_size({"width": 1600, "height": int(min(max(content, 1000), 3200))})
    page.wait_for_timeout(300)  # re-layout after the resize
    wait_server_idle(page)
    figs = wait_plots_drawn(page)
    assert sum(1 for f in figs if f["drawn"] > 0) >= FIRST_TAB_FIGURES, figs
    page.wait_for_timeout(500)  # let the last frame settle
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    # a 1600 x ~3000 px capture can take long while the other test worker loads both cores
    page.screenshot(path=str(SCREENSHOT), full_page=True, timeout=120_000)
    assert SCREENSHOT.stat().st_size > 50_000
    print(f"\n[browser] screenshot ({page.viewport_size['width']}x{page.viewport_size['height']}) written to {SCREENSHOT}")


def slider_latency_ms(page: Page, label_start: str, key: str, times: int, renderer: str = "B z_ch") -> float:
    """Press ``key`` ``times`` on a slider; ms from the first keydown to the first change of ``renderer``'s data."""
    old = checksum(page, renderer)
    page.evaluate(PROBE_JS, renderer)
    press_slider(page, label_start, key, times)
    wait_for_new_checksum(page, renderer, old)
    page.wait_for_function("() => window.__probe.t_change !== null", timeout=TIMEOUT_MS)
    probe = page.evaluate("() => window.__probe")
    assert probe["t_input"] is not None, probe
    return probe["t_change"] - probe["t_input"]


#: Per time plot (found by its renderers' names): its y range and the extent of its lines' data (y = 0 included).
Y_FIT_JS = """() => {
  const d = Bokeh.documents[0], out = [];
  for (const m of d.all_models) {
    if (!m.renderers || !m.y_range || !m.renderers.some((r) => /^[AB] /.test(r.name || ''))) continue;
    let lo = 0, hi = 0;
    for (const r of m.renderers) {
      const y = r.data_source && r.data_source.data.y;
      if (y) for (const v of y) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    out.push({title: m.title ? m.title.text : '', start: m.y_range.start, end: m.y_range.end, lo: lo, hi: hi});
  }
  return out;
}"""


def test_time_plots_refit_their_y_range_to_new_data(page: Page, server):
    """A 50 % higher bump: every time plot's y range (fitted in the browser) covers its new data, tightly."""
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    old = checksum(page, "A z_ch")
    press_slider(page, "bump height", "ArrowRight", 10)  # 0.100 -> 0.150 m
    wait_for_new_checksum(page, "A z_ch", old)
    wait_server_idle(page)
    page.wait_for_timeout(200)
    fits = page.evaluate(Y_FIT_JS)
    assert len(fits) >= 7, fits
    for f in fits:
        span = f["hi"] - f["lo"]
        assert f["start"] <= f["lo"] and f["end"] >= f["hi"], f  # nothing drawn outside the plot
        if span > 0:
            assert f["end"] - f["start"] <= 1.2 * span, f  # and not a stale, wider range
    watch.check()


#: Counts the writes of a <style> element's text during an update, and those that rewrite the text it holds.
STYLE_WRITES_JS = """() => {
  window.__style_writes = {all: 0, same: 0, renderers: 0};
  const text = Object.getOwnPropertyDescriptor(Node.prototype, 'textContent');
  Object.defineProperty(Node.prototype, 'textContent', {configurable: true, get() { return text.get.call(this); },
    set(v) { if (this.tagName === 'STYLE') {
               window.__style_writes.all++;
               if (text.get.call(this) === v) window.__style_writes.same++;
               const host = this.getRootNode().host;
               if (host && host.classList.contains('bk-GlyphRenderer')) window.__style_writes.renderers++;
             }
             text.set.call(this, v); }});
}"""

#: The time plots' legend and line views (found by their renderers' names A .../B ...): ``mark`` tags every legend
#: item's element; then each legend reports its labels, how many of its item elements carry the tag, and each line
#: where its element is placed (inline) against its view's box, and whether its own position style sheet holds text.
LEGENDS_JS = """(mark) => {
  const d = Bokeh.documents[0], out = {fixes: null, legends: [], lines: []};
  const proto = (path, name) => Bokeh.require(path)[name].prototype;
  out.fixes = [proto('models/annotations/legend', 'LegendView')._follows_items_only === true,
               proto('core/dom', 'InlineStyleSheet')._writes_changes_only === true,
               proto('models/renderers/renderer', 'RendererView')._placed_inline === true,
               proto('core/visuals/visual', 'VisualProperties')._reads_no_css_variables === true];
  for (const m of d.all_models) {
    if (!m.toolbar || !Array.isArray(m.renderers) || !m.renderers.some((r) => /^[AB] /.test(r.name || ''))) continue;
    const view = Bokeh.index.find_one(m);
    for (const v of view.renderer_views.values()) {
      if (Array.isArray(v.entries)) {
        if (mark) v.entries.forEach((e) => { e.el.dataset.mark = '1'; });
        out.legends.push({labels: v.entries.map((e) => e.label_el.textContent),
                          kept: v.entries.filter((e) => e.el.dataset.mark === '1').length,
                          hidden: v.entries.map((e) => e.item.renderers.every((r) => !r.visible))});
      } else if (/^[AB] /.test(v.model.name || '') && v.bbox && v.bbox.is_valid) {
        const s = v.el.style;
        out.lines.push({name: v.model.name, position: s.position, placed: [s.left, s.top, s.width, s.height].map(parseFloat),
                        box: [v.bbox.left, v.bbox.top, v.bbox.width, v.bbox.height], sheet: v.position.el.textContent.trim()});
      }
    }
  }
  return out;
}"""
#: Every style of the served page, in the document and in every shadow root (sheets' rules and inline styles): how
#: many, and those naming a --bk- CSS variable.
PAGE_STYLES_JS = """() => {
  const texts = [];
  const read = (root) => {
    for (const sheet of [...root.styleSheets, ...(root.adoptedStyleSheets || [])]) {
      try { for (const rule of sheet.cssRules) texts.push(rule.cssText); } catch (err) { texts.push(`unread ${sheet.href}`); }
    }
    for (const el of root.querySelectorAll('*')) {
      if (el.getAttribute('style')) texts.push(el.getAttribute('style'));
      if (el.shadowRoot) read(el.shadowRoot);
    }
  };
  read(document);
  return {texts: texts.length, bk: texts.filter((t) => t.includes('--bk-') || t.startsWith('unread')).slice(0, 5)};
}"""
#: A click on the first item of the chassis-bounce legend, as a user's (the legend listens to pointerdown).
LEGEND_CLICK_JS = """() => {
  const d = Bokeh.documents[0], r = d.get_model_by_name('A z_ch');
  const fig = [...d.all_models].find((m) => m.toolbar && Array.isArray(m.renderers) && m.renderers.includes(r));
  const legend = [...Bokeh.index.find_one(fig).renderer_views.values()].find((v) => Array.isArray(v.entries));
  legend.entries[0].el.dispatchEvent(new PointerEvent('pointerdown', {bubbles: true}));
  return r.visible;
}"""


def test_an_update_repaints_without_rebuilding_legends_or_rewriting_styles(page: Page, server):
    """BokehJS's repaint rebuilt every legend when any trace changed, rewrote each plot's <style> with the text it held,
    placed each line's element through a <style> of its own (each a style recalculation) and looked every visual
    property up as a CSS variable: the page's script (dashboard.speedups.bokehjs) keeps a legend's items unless they
    change, writes no unchanged style, places a line by its inline style and looks up no CSS variable (no style of
    the page defines one).  The legends still follow their items: renamed with the variant, and a click still hides a line."""
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    first = page.evaluate(LEGENDS_JS, True)
    assert first["fixes"] == [True, True, True, True], first["fixes"]
    styles = page.evaluate(PAGE_STYLES_JS)
    assert styles["texts"] > 100 and styles["bk"] == [], styles  # so a --bk- CSS variable look-up finds nothing
    assert len(first["legends"]) == 7 and all(legend["kept"] == len(legend["labels"]) > 0 for legend in first["legends"])
    page.evaluate(STYLE_WRITES_JS)
    old = checksum(page, "A z_ch")
    press_slider(page, "bump height", "ArrowRight", 2)
    wait_for_new_checksum(page, "A z_ch", old)
    wait_server_idle(page)
    page.wait_for_timeout(300)  # the repaints
    writes = page.evaluate("() => window.__style_writes")
    assert writes["same"] == 0 and writes["renderers"] == 0, writes
    after = page.evaluate(LEGENDS_JS, False)
    assert [legend["kept"] for legend in after["legends"]] == [len(legend["labels"]) for legend in first["legends"]], \
        "a legend rebuilt its items for new data"
    assert len(after["lines"]) >= 14, after["lines"]
    for line in after["lines"]:
        assert line["position"] == "absolute" and line["placed"] == pytest.approx(line["box"], abs=1e-3), line
        assert line["sheet"] == "", line
    # a new variant renames the items: the legends rebuild them, with the new names
    page.locator(".bk-panel-models-widgets-CustomSelect").filter(has_text="variant B").locator("select").select_option("8dof")
    wait_server_idle(page)
    page.wait_for_timeout(300)
    renamed = page.evaluate(LEGENDS_JS, False)
    assert renamed["legends"][0]["labels"] != first["legends"][0]["labels"], renamed["legends"][0]
    assert any("8dof" in label for label in renamed["legends"][0]["labels"] if label.startswith("B")), renamed["legends"][0]
    assert renamed["legends"][0]["kept"] == 0
    # a click on an item hides its line, and another shows it again
    assert page.evaluate(LEGEND_CLICK_JS) is False
    assert page.evaluate(LEGENDS_JS, False)["legends"][0]["hidden"][0] is True
    assert page.evaluate(LEGEND_CLICK_JS) is True
    watch.check()


def test_slider_changes_plots(page: Page, server):
    watch = PageWatch(page)
    received: list[int] = []  # bytes of every websocket frame the page receives
    page.on("websocket", lambda ws: ws.on("framereceived", lambda payload: received.append(len(payload))))
    open_dashboard(page, server.url)
    wait_server_idle(page)
    a0, b0 = checksum(page, "A z_ch"), checksum(page, "B z_ch")
    title = slider(page, "k_Ls").locator(".bk-slider-title")
    expect(title).to_have_text("k_Ls [N/m]: 400k")

    received.clear()
    first = slider_latency_ms(page, "k_Ls", "ArrowRight", 1)
    expect(title).to_have_text("k_Ls [N/m]: 401k")  # one step of 1,000 N/m
    wait_server_idle(page)
    update_bytes = sum(received)
    print(f"\n[browser] one slider update sent {update_bytes / 1e3:.0f} KB to the page (goal <= 120 KB; this test fails above 300 KB)")
    assert 0 < update_bytes <= 300_000, f"one update sent {update_bytes} bytes: traces must travel decimated"
    b1 = checksum(page, "B z_ch")
    again = slider_latency_ms(page, "k_Ls", "ArrowRight", 2)
    expect(title).to_have_text("k_Ls [N/m]: 403k")
    wait_server_idle(page)
    print(f"\n[browser] k_Ls slider, key press -> first change of the 'B z_ch' data in the browser: "
          f"{first:.0f} ms for the page's first change, {again:.0f} ms for a later one (to the painted plot, median of many: "
          f"benchmarks/bench_browser.py)")

    b3 = checksum(page, "B z_ch")
    assert b0 != b1 != b3 and b3 != b0, "B z_ch (9dof, uses k_Ls) did not follow the slider"
    assert b3[0] > 0
    assert checksum(page, "A z_ch") == a0, "A z_ch (8dof, has no k_Ls) changed"
    watch.check()
    assert_clean_log(server)


def test_play_animates_schematic(page: Page, server):
    """Play runs in the browser: the drawing and time move, the server hears nothing while it plays."""
    watch = PageWatch(page)
    sent: list[float] = []  # every websocket frame the page sends to the server
    page.on("websocket", lambda ws: ws.on("framesent", lambda payload: sent.append(time.perf_counter())))
    open_dashboard(page, server.url)
    wait_server_idle(page)
    first = page.evaluate(SCHEMATIC_JS)
    assert first is not None, "schematic sources or time label not found in the Bokeh document"
    assert re.fullmatch(r"t = \d+\.\d\d s", first["label"]), first["label"]
    page.get_by_role("button", name="▶ Play", exact=True).click()
    page.wait_for_timeout(500)  # the click itself is one message
    silent_from = len(sent)
    page.wait_for_timeout(1000)
    one = page.evaluate(SCHEMATIC_JS)
    # a second read while still playing: poll (up to 3 s) until the drawing has moved on from the first read
    two, deadline = one, time.time() + 3
    while time.time() < deadline and (two["ys"] == one["ys"] or two["label"] == one["label"]):
        page.wait_for_timeout(100)
        two = page.evaluate(SCHEMATIC_JS)
    while_playing = len(sent) - silent_from
    page.get_by_role("button", name="⏸ Pause", exact=True).click()
    assert one["label"] != first["label"], f"time label did not move: {one['label']}"
    assert two["label"] != one["label"], f"time label stopped while playing: {one['label']} -> {two['label']}"
    assert two["ys"] != one["ys"], "schematic y coordinates did not change while playing"
    assert re.fullmatch(r"t = \d+\.\d\d s", two["label"]), two["label"]
    assert while_playing == 0, f"the page sent {while_playing} messages to the server while the animation played"
    # paused: the frame stays put; the step buttons move one frame
    page.wait_for_timeout(200)
    paused = page.evaluate(SCHEMATIC_JS)
    page.wait_for_timeout(400)
    assert page.evaluate(SCHEMATIC_JS) == paused, "the schematic kept moving after pause"
    page.get_by_role("button", name="▶|", exact=True).click()
    page.wait_for_timeout(200)
    stepped = page.evaluate(SCHEMATIC_JS)
    assert stepped["label"] != paused["label"] and stepped["ys"] != paused["ys"]
    page.get_by_role("button", name="◀", exact=True).click()
    page.wait_for_timeout(200)
    assert page.evaluate(SCHEMATIC_JS)["label"] == paused["label"]
    watch.check()
    assert_clean_log(server)


#: The side view's figure (named in SchematicView): its title, axis labels, and the title strip's drawn pixels.
SIDE_VIEW_JS = """() => {
  const d = Bokeh.documents[0], fig = d.get_model_by_name('side view');
  const view = fig && Bokeh.index.find_one(fig);
  if (!view) return null;
  const canvas = view.canvas_view.primary.canvas, ctx = canvas.getContext('2d');
  const r = canvas.width / canvas.getBoundingClientRect().width;  // device pixels per CSS pixel
  const strip = ctx.getImageData(0, 0, canvas.width, Math.round(28 * r)).data;  // the title line
  let dark = 0;
  for (let i = 0; i < strip.length; i += 4) { if (strip[i + 3] > 0 && strip[i] < 120) dark++; }
  const axes = fig.below.concat(fig.left).map(a => [a.axis_label, a.visible]);
  return {title: fig.title.text, dark: dark, axes: axes};
}"""


def test_side_view_survives_every_variant_pair(page: Page, server):
    """The side view redraws (title, axes, no page error) after switching to every variant pair and to A and B."""
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    press_slider(page, "m_Ls", times=5)  # a pivot-body mass: 10dof becomes valid
    wait_server_idle(page)
    select = lambda slot: page.locator(".bk-panel-models-widgets-CustomSelect").filter(has_text=f"variant {slot}").locator("select")  # noqa: E731
    variants = ("8dof", "9dof-paper", "9dof", "10dof")
    for a in variants:
        select("A").select_option(a)
        for b in variants:
            select("B").select_option(b)
            wait_server_idle(page)
            for slot, variant in (("A", a), ("B", b)):
                page.get_by_role("button", name=f"{slot}: {variant}", exact=True).click()
                page.wait_for_function("(v) => { const f = Bokeh.documents[0].get_model_by_name('side view');"
                                       " return f.title.text.startsWith(v + ':'); }", arg=variant, timeout=TIMEOUT_MS)
                page.wait_for_timeout(50)  # one repaint
                side = page.evaluate(SIDE_VIEW_JS)
                assert side["dark"] > 50, f"side view title not drawn after {slot}: {variant} (A {a}, B {b}): {side}"
                assert all(label and visible for label, visible in side["axes"]), side
                assert not watch.page_errors, f"page error after {slot}: {variant} (A {a}, B {b}): {watch.page_errors}"
    watch.check()
    assert_clean_log(server)


def test_tabs_switch(shared, server):
    page, watch = shared
    tab = lambda name: page.locator(".bk-tab", has_text=name)  # noqa: E731

    tab("Frequency response").click()
    expect(page.get_by_text("Faint vertical lines")).to_be_visible(timeout=FIRST_BUILD_MS)
    figs = wait_plots_drawn(page, minimum=3)  # schematic + magnitude + phase
    heights = sorted(f["h"] for f in figs if f["drawn"] > 0)
    assert len(heights) == 3, f"visible figures on the frequency tab: {figs}"
    assert any(abs(h - 300) <= 2 for h in heights) and any(abs(h - 240) <= 2 for h in heights), heights

    tab("Ride comfort & loads").click()
    # the ISO 2631 table of this run, then the speed sweep (it follows on the next tick)
    expect(page.get_by_text("ISO 2631 class")).to_be_visible(timeout=FIRST_BUILD_MS)
    expect(page.get_by_text(re.compile("Highest acceptable speed")).first).to_be_visible(timeout=FIRST_BUILD_MS)
    figs = wait_plots_drawn(page, minimum=5)  # schematic + weighted seat + tire forces + two sweep plots
    assert len([f for f in figs if f["drawn"] > 0]) >= 5, f"visible figures on the comfort tab: {figs}"

    tab("Modes").click()
    table = page.locator(".tabulator")
    expect(table).to_be_visible(timeout=FIRST_BUILD_MS)
    expect(table).to_contain_text("Hz")
    expect(table).to_contain_text("chassis pitch")

    tab("Equations").click()
    expect(page.get_by_text("DOFs q = [")).to_be_visible(timeout=FIRST_BUILD_MS)
    expect(page.get_by_role("heading", name=re.compile(r"^9dof: "))).to_be_visible()

    tab("Time response").click()
    assert len([f for f in wait_plots_drawn(page) if f["drawn"] > 0]) >= FIRST_TAB_FIGURES
    watch.check()
    assert_clean_log(server)


def test_rejected_input_shows_message_and_keeps_plots(shared, server):
    page, watch = shared
    wait_server_idle(page)
    b0 = checksum(page, "B z_ch")
    select = page.locator(".bk-panel-models-widgets-CustomSelect").filter(has_text="variant B").locator("select")
    expect(select).to_have_count(1)
    alert = page.locator(".alert-danger")
    expect(alert).to_be_hidden()

    select.select_option("10dof")  # m_Ls = 0 kg by default: the model rejects 10dof
    expect(alert).to_be_visible()
    expect(alert).to_contain_text("m_Ls")
    expect(alert).to_contain_text("Not applied")
    # and where the user is looking, whatever the scroll position: a notification
    expect(page.locator(".notyf__toast").filter(has_text="m_Ls")).to_be_visible()
    wait_server_idle(page)
    assert checksum(page, "B z_ch") == b0, "the plots did not keep the last valid result"

    select.select_option("9dof")
    expect(alert).to_be_hidden()
    wait_server_idle(page)
    assert checksum(page, "B z_ch") == b0
    watch.check()
    assert_clean_log(server)


def test_two_sessions_are_independent(shared, browser, browser_context_args, server):
    """The shared page is one session; a second page in its own context is another."""
    p1, w1 = shared
    context = browser.new_context(**browser_context_args)
    try:
        p2 = context.new_page()
        w2 = PageWatch(p2)
        open_dashboard(p2, server.url)
        wait_server_idle(p1)
        wait_server_idle(p2)
        b1, b2 = checksum(p1, "B z_ch"), checksum(p2, "B z_ch")
        assert b1 == b2, "two fresh sessions with the same inputs should show the same result"
        expect(slider(p1, "k_Ls").locator(".bk-slider-title")).to_have_text("k_Ls [N/m]: 400k")

        press_slider(p2, "k_Ls", "ArrowLeft", 2)
        wait_for_new_checksum(p2, "B z_ch", b2)
        expect(slider(p2, "k_Ls").locator(".bk-slider-title")).to_have_text("k_Ls [N/m]: 398k")
        wait_server_idle(p2)
        wait_server_idle(p1)
        assert checksum(p2, "B z_ch") != b2
        assert checksum(p1, "B z_ch") == b1, "moving k_Ls in one session changed the other session's plot"
        expect(slider(p1, "k_Ls").locator(".bk-slider-title")).to_have_text("k_Ls [N/m]: 400k")
        w1.check()
        w2.check()
    finally:
        context.close()
    assert_clean_log(server)


def data_length(page: Page, name: str, column: str = "x") -> int:
    return int(page.evaluate("([n, c]) => { const r = Bokeh.documents[0].get_model_by_name(n); return r ? r.data_source.data[c].length : -1; }",
                             [name, column]))


def test_nonlinear_controls(page: Page, server):
    """Every nonlinear control, clicked in the page: model switches, one-click comparisons, the Nonlinear tab
    (switch button, side, method) and the time-domain sweep; no page error, no server traceback."""
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    tab = lambda name: page.locator(".bk-tab", has_text=re.compile("^" + re.escape(name) + "$"))  # noqa: E731
    button = lambda name: page.get_by_role("button", name=name, exact=True)  # noqa: E731

    # the Nonlinear tab with two linear sides explains itself and offers the switch
    tab("Nonlinear").click()
    expect(page.get_by_text("Neither side uses the nonlinear model")).to_be_visible()
    button("Switch B to nonlinear").click()
    expect(page.get_by_text("Equivalent linearization (statistical)")).to_be_visible(timeout=TIMEOUT_MS)  # first nonlinear solve: JIT
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('leaf 2 total').data_source.data.x.length > 100",
                           timeout=TIMEOUT_MS)
    assert data_length(page, "leaf 2 total") > 100 and data_length(page, "pivot total") > 100
    button("harmonic").click()
    expect(page.get_by_text("Equivalent linearization (harmonic)")).to_be_visible()

    # model A beside its variant selector
    models = button("nonlinear")  # the model switches of A and B, in that order
    expect(models).to_have_count(2)
    models.nth(0).click()
    side_a = button("A (8dof nonlinear)")
    expect(side_a).to_be_visible(timeout=TIMEOUT_MS)
    side_a.click()
    expect(page.get_by_text(re.compile(r"^A: 8dof nonlinear, the run shown"))).to_be_visible(timeout=TIMEOUT_MS)
    assert data_length(page, "pivot total") == 0  # 8dof has no beam
    button("energy").click()
    expect(page.get_by_text("Equivalent linearization (energy)")).to_be_visible()

    # the one-click comparisons set both sides
    select = lambda slot: page.locator(".bk-panel-models-widgets-CustomSelect").filter(has_text=f"variant {slot}").locator("select")  # noqa: E731
    for name, expected in (("9dof: linear vs nonlinear", ("9dof", "9dof")), ("8dof vs 9dof (linear)", ("8dof", "9dof")),
                           ("8dof vs 9dof (nonlinear)", ("8dof", "9dof"))):
        button(name).click()
        expect(select("A")).to_have_value(expected[0])
        expect(select("B")).to_have_value(expected[1])
        wait_server_idle(page)
    expect(page.get_by_text(re.compile(r"^A: 8dof nonlinear, the run shown"))).to_be_visible(timeout=TIMEOUT_MS)  # side A kept

    # the time response's strip marks the nonlinear lift-off (8dof axle 3) and bump-stop contact (9dof)
    tab("Time response").click()
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('contact liftoff').data_source.data.left.length > 0",
                           timeout=TIMEOUT_MS)
    assert data_length(page, "contact stop", "left") > 0 and data_length(page, "contact pulls", "left") == 0

    # the time-domain nonlinear sweep runs only when asked
    tab("Ride comfort & loads").click()
    expect(page.get_by_text(re.compile("Highest acceptable speed")).first).to_be_visible(timeout=FIRST_BUILD_MS)
    checkbox = page.get_by_role("checkbox")  # the only one on this tab: "time-domain nonlinear sweep"
    expect(page.get_by_text("time-domain nonlinear sweep", exact=True)).to_be_visible()
    expect(checkbox).to_have_count(1)
    checkbox.check()
    expect(page.get_by_text(re.compile("^Press Run time-domain sweep"))).to_be_visible()
    button("Run time-domain sweep").click()
    expect(page.get_by_text(re.compile("Computed in"))).to_be_visible(timeout=30000)
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('time-domain B aw').data_source.data.x.length === 8",
                           timeout=TIMEOUT_MS)
    checkbox.uncheck()
    page.wait_for_function("() => !Bokeh.documents[0].get_model_by_name('time-domain B aw').visible", timeout=TIMEOUT_MS)
    wait_server_idle(page)
    page.wait_for_timeout(300)  # late console messages
    watch.check()
    assert_clean_log(server)


#: Per tab, what shows that it was built and drawn: how many figures (with the side view) drew, or what is visible.
TAB_SIGNS = {"Time response": FIRST_TAB_FIGURES, "Tire loads": 2, "Frequency response": 3, "Ride comfort & loads": 5,
             "Modes": lambda page: page.locator(".tabulator").filter(has_text="chassis pitch"),
             "Nonlinear": lambda page: page.get_by_role("button", name="Switch B to nonlinear"),
             "Design study": lambda page: page.get_by_role("button", name="Run", exact=True),
             "Equations": lambda page: page.get_by_text("DOFs q = [").first,
             "Export / files": lambda page: page.get_by_role("button", name=re.compile("Download parameters"))}


@pytest.mark.parametrize("served", ["server", "server_without_speedups"])
def test_every_tab_a_slider_play_and_the_ab_toggle_work_with_and_without_speedups(page: Page, request, served):
    """The main tour on both runtime paths: the speed-ups (dashboard/speedups) on, and the frameworks' own code only
    (TANDEM_RIDE_SPEEDUPS=0).  Every tab opens and draws, a slider re-solves, Play animates, A/B switches the side
    view, and no page error, failed request or server traceback appears after any click."""
    from dashboard.app import TABS
    from dashboard.link import TAB_KEYS

    server = request.getfixturevalue(served)
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    assert list(TAB_SIGNS) == [TAB_KEYS[key] for key, _, _ in TABS]
    for title, sign in TAB_SIGNS.items():
        page.locator(".bk-tab", has_text=title).click()
        if isinstance(sign, int):
            drawn = [f for f in wait_plots_drawn(page, minimum=sign) if f["drawn"] > 0]
            assert len(drawn) >= sign, f"{title}: {len(drawn)} figures drew"
        else:
            expect(sign(page)).to_be_visible(timeout=FIRST_BUILD_MS)
        wait_server_idle(page)
        assert not watch.page_errors, f"page error after opening {title}: {watch.page_errors}"
    page.locator(".bk-tab", has_text="Time response").click()
    slider_resolves_and_play_animates(page)
    for slot, variant in (("A", "8dof"), ("B", "9dof")):
        page.get_by_role("button", name=f"{slot}: {variant}", exact=True).click()
        page.wait_for_function("(v) => Bokeh.documents[0].get_model_by_name('side view').title.text.startsWith(v + ':')",
                               arg=variant, timeout=TIMEOUT_MS)
    page.wait_for_timeout(300)  # late console messages
    watch.check()
    assert_clean_log(server)
    assert "skipped" not in server.log_text(), "a speed-up was skipped on the locked versions:\n" + server.log_text()[-2000:]
