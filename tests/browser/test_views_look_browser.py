"""Real-browser tests of the views' look: the toolbar's 2× PNG export and the typeset Equations tab, offline.

Run: ``.venv/bin/python -m pytest -q -p no:cacheprovider tests/browser/test_views_look_browser.py``
(on the session's ``panel serve`` of tests/browser/conftest.py).
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import pytest
from playwright.sync_api import Page, expect

from test_dashboard_browser import TIMEOUT_MS, assert_clean_log, wait_server_idle
from test_dashboard_browser import PageWatch as Watch
from test_dashboard_browser import open_dashboard as _open_dashboard


def open_dashboard(page: Page, url: str) -> None:
    _open_dashboard(page, url)
    wait_server_idle(page)

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]

PNG_TITLE = "Save PNG (2×)"

#: The figure drawing a named renderer: its CSS size, and the devicePixelRatio and legend swatch canvases' width.
FIGURE_JS = """(name) => {
  const d = Bokeh.documents[0], r = d.get_model_by_name(name);
  let found = null;
  for (const m of d.all_models) if (m.toolbar != null && Array.isArray(m.renderers) && m.renderers.includes(r)) found = m;
  const view = Bokeh.index.find_one(found);
  const box = view.el.getBoundingClientRect();
  const swatches = [];
  for (const v of view.renderer_views.values()) {
    if (typeof v._paint_glyphs === 'function') for (const e of v.entries) swatches.push(e.glyph.canvas.width);
  }
  return {css: [box.width, box.height], bbox: [view.bbox.width, view.bbox.height], title: found.title.text,
          dpr: window.devicePixelRatio, swatches: swatches};
}"""

#: The PNG action's toolbar button in the figure drawing a named renderer (searched through the shadow roots).
BUTTON_JS = """([name, title]) => {
  const d = Bokeh.documents[0], r = d.get_model_by_name(name);
  let found = null;
  for (const m of d.all_models) if (m.toolbar != null && Array.isArray(m.renderers) && m.renderers.includes(r)) found = m;
  const view = Bokeh.index.find_one(found);
  const hits = [];
  const walk = (root) => { for (const el of root.querySelectorAll('*')) {
    if (el.getAttribute && el.getAttribute('title') === title) hits.push(el);
    if (el.shadowRoot) walk(el.shadowRoot);
  } };
  walk(view.el.shadowRoot || view.el);
  return hits.length === 1 ? hits[0] : null;
}"""


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", head
    return struct.unpack(">II", head[16:24])


def export_png(page: Page, renderer: str, tmp_path: Path) -> tuple[dict, tuple[int, int], str]:
    """Click the PNG action of the figure drawing ``renderer``; (figure info, PNG size, file name)."""
    info = page.evaluate(FIGURE_JS, renderer)
    button = page.evaluate_handle(BUTTON_JS, [renderer, PNG_TITLE]).as_element()
    assert button is not None, f"no single '{PNG_TITLE}' button in the toolbar of {info['title']!r}"
    assert button.is_visible(), f"the PNG action of {info['title']!r} is hidden in the toolbar's overflow menu"
    with page.expect_download(timeout=TIMEOUT_MS) as download:
        button.click()
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    return info, png_size(path), download.value.suggested_filename


def test_png_export_is_twice_the_css_size(page: Page, server, tmp_path):
    """The toolbar action downloads a PNG of 2 × the figure's CSS size on a 1× screen, and leaves the page as it was."""
    watch = Watch(page)
    open_dashboard(page, server.url)
    for renderer in ("A z_ch", "A z_w1"):  # a one-row legend and a three-row one
        info, (width, height), name = export_png(page, renderer, tmp_path)
        assert info["dpr"] == 1
        css_w, css_h = info["css"]
        assert abs(width - 2 * css_w) <= 1 and abs(height - 2 * css_h) <= 1, (info, width, height)
        assert name.endswith("@2x.png") and name.startswith("tandem-ride-"), name
        print(f"\n[browser] {info['title']!r}: CSS {css_w:g}×{css_h:g} px → PNG {width}×{height} ({name})")
        after = page.evaluate(FIGURE_JS, renderer)
        assert after["dpr"] == 1, "devicePixelRatio was not restored after the export"
        assert after["swatches"] and all(w == 22 for w in after["swatches"]), f"legend swatches left at 2×: {after}"
    watch.check()


def test_png_export_is_2x_on_a_hidpi_screen_too(browser, browser_context_args, server, tmp_path):
    """On a 2× screen the PNG is still 2 × the CSS size (not 4×): the scale is the action's, not the screen's."""
    context = browser.new_context(**{**browser_context_args, "device_scale_factor": 2, "accept_downloads": True})
    try:
        page = context.new_page()
        watch = Watch(page)
        open_dashboard(page, server.url)
        info, (width, height), _ = export_png(page, "B z_ch", tmp_path)
        assert info["dpr"] == 2
        assert abs(width - 2 * info["css"][0]) <= 1 and abs(height - 2 * info["css"][1]) <= 1, (info, width, height)
        assert page.evaluate("() => window.devicePixelRatio") == 2
        watch.check()
    finally:
        context.close()


#: Typeset math in the page (through the open shadow roots): MathJax SVG containers, their sizes and any errors.
MATH_JS = """() => {
  const out = {containers: 0, display: 0, widths: [], errors: 0, overflow: []};
  const walk = (root) => { for (const el of root.querySelectorAll('*')) {
    if (el.tagName.toLowerCase() === 'mjx-container') {
      out.containers++;
      const svg = el.querySelector('svg');
      if (el.getAttribute('display') === 'true' && svg) {
        out.display++;
        const w = svg.getBoundingClientRect().width, host = el.getBoundingClientRect().width;
        out.widths.push(w);
        if (w > host + 1) out.overflow.push([w, host]);
      }
      out.errors += el.querySelectorAll('[data-mml-node="merror"]').length;
    }
    if (el.shadowRoot) walk(el.shadowRoot);
  } };
  walk(document);
  return out;
}"""


def test_equations_typeset_offline(page: Page, server):
    """The Equations tab typesets the equation of motion and both sides' matrices with no request off the machine."""
    watch = Watch(page)
    open_dashboard(page, server.url)
    page.locator(".bk-tab", has_text=re.compile("^Equations$")).click()
    # intro (3 displayed formulas) + 5 matrices a side
    page.wait_for_function(f"() => ({MATH_JS})().display >= 13", timeout=TIMEOUT_MS)
    page.wait_for_timeout(300)
    math = page.evaluate(MATH_JS)
    assert math["errors"] == 0, f"MathJax could not typeset {math['errors']} formula(s)"
    assert math["display"] >= 13 and all(w > 20 for w in math["widths"]), math
    assert not math["overflow"], f"typeset matrices wider than their column: {math['overflow']}"
    expect(page.get_by_role("heading", name=re.compile(r"^8dof: "))).to_be_visible()
    expect(page.get_by_role("heading", name=re.compile(r"^9dof: "))).to_be_visible()
    expect(page.get_by_text("Side A (blue, solid in the plots)")).to_be_visible()
    expect(page.get_by_text("Side B (red, dashed in the plots)")).to_be_visible()
    # the two columns side by side: B's heading right of A's, at the same height
    a = page.get_by_role("heading", name=re.compile(r"^8dof: ")).bounding_box()
    b = page.get_by_role("heading", name=re.compile(r"^9dof: ")).bounding_box()
    assert b["x"] > a["x"] + a["width"] - 1 and abs(b["y"] - a["y"]) < 2, (a, b)
    # offline: MathJax is BokehJS's own bundle from the dashboard's server; nothing is fetched from elsewhere
    assert any("bokeh-mathjax" in url and watch.is_local(url) for url in watch.requests), watch.requests
    remote = sorted({url for url in watch.requests if not watch.is_local(url)})
    assert not remote, f"requests off the machine: {remote}"
    watch.check()
    assert_clean_log(server)
