"""Real-browser tests of classroom use: projector layout, shared links, typed-in values, copy link.

The page is driven through its real controls; see test_dashboard_browser.py for the helpers.
"""

from __future__ import annotations

import json
import re
from urllib.parse import parse_qs, urlparse

import pytest
from playwright.sync_api import Page, expect

from model import GROUPS

from test_dashboard_browser import (
    TIMEOUT_MS, PageWatch, assert_clean_log, checksum, open_dashboard, press_slider, slider, wait_for_new_checksum,
    wait_server_idle,
)

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]

#: Where a figure is on screen (CSS px): the Bokeh view's element box.
BOX_JS = """(name) => {
  const d = Bokeh.documents[0];
  const model = name === 'side view' ? d.get_model_by_name(name)
              : [...d.all_models].find(m => Array.isArray(m.renderers) && m.renderers.some(r => r.name === name));
  const view = model && Bokeh.index.find_one(model);
  if (!view) return null;
  const r = view.el.getBoundingClientRect();
  return {top: r.top, bottom: r.bottom, left: r.left, right: r.right};
}"""


@pytest.fixture
def projector_page(browser, browser_context_args, server):
    """The dashboard open and idle in a 1280x720 window (a classroom projector), with its page-error watch."""
    context = browser.new_context(**{**browser_context_args, "viewport": {"width": 1280, "height": 720}})
    try:
        page = context.new_page()
        watch = PageWatch(page)
        open_dashboard(page, server.url)
        wait_server_idle(page)
        yield page
        watch.check()
    finally:
        context.close()


def test_projector_shows_side_view_and_plots_together(projector_page):
    """At 1280x720 the side view stays on screen while the plots scroll under it."""
    page = projector_page
    side = page.evaluate(BOX_JS, "side view")
    assert side["top"] >= 0 and side["bottom"] <= 720 * 0.6, f"the side view takes too much of the screen: {side}"
    # scroll the plots until the wheels plot (row 3 of the time tab) is in view, as a user scrolls to it
    page.evaluate("""() => { const d = Bokeh.documents[0];
      const fig = [...d.all_models].find(m => Array.isArray(m.renderers) && m.renderers.some(r => r.name === 'A z_w1'));
      Bokeh.index.find_one(fig).el.scrollIntoView({block: 'end'}); }""")
    page.wait_for_timeout(300)
    wheels = page.evaluate(BOX_JS, "A z_w1")
    side_after = page.evaluate(BOX_JS, "side view")
    assert wheels["top"] >= side_after["bottom"] - 1 and wheels["bottom"] <= 720, (wheels, side_after)
    assert 0 <= side_after["top"] and side_after["bottom"] <= 720, f"the side view scrolled away: {side_after}"


def test_link_restores_state_and_reload_keeps_it(page: Page, server):
    watch = PageWatch(page)
    open_dashboard(page, server.url + "?variant_a=9dof-paper&speed=7.5&k_Ls=450000")
    wait_server_idle(page)
    expect(slider(page, "k_Ls").locator(".bk-slider-title")).to_have_text("k_Ls [N/m]: 450k")
    expect(slider(page, "speed v").locator(".bk-slider-title")).to_have_text(re.compile(r"^speed v \[m/s\]: 7\.50?$"))
    expect(page.get_by_role("button", name="A: 9dof-paper", exact=True)).to_be_visible()
    # a change goes into the URL; a reload keeps it
    before = checksum(page, "B z_ch")
    press_slider(page, "k_Ls", "ArrowRight", 2)
    wait_for_new_checksum(page, "B z_ch", before)
    wait_server_idle(page)
    page.wait_for_function("() => window.location.search.includes('k_Ls=452000')", timeout=TIMEOUT_MS)
    query = parse_qs(urlparse(page.url).query)
    assert query["variant_a"] == ["9dof-paper"] and query["speed"] == ["7.5"]
    page.reload()
    page.wait_for_function("() => window.Bokeh && Bokeh.documents[0] && Bokeh.documents[0].get_model_by_name('B z_ch')",
                           timeout=TIMEOUT_MS)
    expect(slider(page, "k_Ls").locator(".bk-slider-title")).to_have_text("k_Ls [N/m]: 452k")
    # the open tab is part of the link
    page.locator(".bk-tab", has_text=re.compile("^Modes$")).click()
    page.wait_for_function("() => window.location.search.includes('tab=modes')", timeout=TIMEOUT_MS)
    watch.check()
    assert_clean_log(server)


def test_copy_link_button_copies_the_url(browser, browser_context_args, server):
    context = browser.new_context(**browser_context_args)
    context.grant_permissions(["clipboard-read", "clipboard-write"])
    try:
        page = context.new_page()
        watch = PageWatch(page)
        open_dashboard(page, server.url + "?speed=9")
        wait_server_idle(page)
        button = page.get_by_role("button", name="Copy link to this configuration")
        button.click()
        expect(page.get_by_role("button", name="Link copied")).to_be_visible()
        copied = page.evaluate("() => navigator.clipboard.readText()")
        assert copied == page.url and "speed=9" in copied
        watch.check()
    finally:
        context.close()


def test_typed_seed_out_of_range_says_what_is_allowed(page: Page, server):
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    box = page.locator(".bk-input-group", has_text="random seed").locator("input")
    expect(box).to_have_count(1)
    box.scroll_into_view_if_needed()
    for bad in ("99999", "-5"):
        box.fill(bad)
        box.press("Enter")
        expect(page.locator(".alert-danger")).to_contain_text("[0, 10000]")
        expect(page.locator(".notyf__toast").filter(has_text="random seed").first).to_be_visible()
        expect(box).to_have_value("1")  # back to the seed in use
    box.fill("42")
    box.press("Enter")
    expect(page.locator(".alert-danger")).to_be_hidden()
    watch.check()
    assert_clean_log(server)


def test_csv_export_of_a_long_run(page: Page, server):
    """120 s at 1 ms: the CSV holds all 120,001 rows of both sides, fetched over HTTP (the time is printed, not asserted)."""
    import time

    watch = PageWatch(page)
    page.goto(server.url + "?duration=120&dt=0.001&tab=files")
    button = page.get_by_text("Download time traces (CSV)")
    expect(button).to_be_visible(timeout=TIMEOUT_MS)
    wait_server_idle(page)
    started = time.perf_counter()
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        button.click()
    path = info.value.path()
    seconds = time.perf_counter() - started
    assert "/exports/tandem-ride-" in info.value.url  # plain HTTP from the served directory, not the websocket
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().rstrip("\n").split(",")
        rows = sum(1 for _ in fh)
    print(f"\n[browser] CSV of {rows:,} rows x {len(header)} columns downloaded in {seconds:.2f} s (the issue asks for <= 1 s)")
    assert rows == 120_001 and header[0] == "t [s]" and "9dof:z_ch [m]" in header and "8dof:z_ch [m]" in header
    watch.check()
    assert_clean_log(server)


#: Whether the sidebar card titled ``group`` is closed (a sidebar card's model is named by its title).
CARD_CLOSED_JS = "(group) => [...Bokeh.documents[0].all_models].some(m => m.name === group && m.collapsed === true)"


def test_the_open_sidebar_fits_its_width(projector_page):
    """With every card open, at 1280x720, no control sticks out of the sidebar (it never scrolls sideways)."""
    page = projector_page
    for group in GROUPS:  # the closed ones: a click on an open card's header would close it
        if page.evaluate(CARD_CLOSED_JS, group):
            # one card at a time, the page idle: a card filled while the next is clicked shifts the headers under the pointer
            page.locator(".card-header", has_text=group).first.click()
            page.wait_for_function(f"(group) => !({CARD_CLOSED_JS})(group)", arg=group, timeout=TIMEOUT_MS)
            wait_server_idle(page)
    expect(slider(page, "k_t3")).to_have_count(1)  # the last card's rows are in
    page.wait_for_timeout(300)
    width, client = page.evaluate("() => { const e = document.querySelector('#sidebar'); return [e.scrollWidth, e.clientWidth]; }")
    assert width <= client, f"the sidebar's content is {width} px wide in {client} px"


def test_a_closed_parameter_card_opens_with_working_sliders(page: Page, server):
    watch = PageWatch(page)
    open_dashboard(page, server.url)
    wait_server_idle(page)
    expect(slider(page, "k_t3")).to_have_count(0)  # a closed card renders nothing
    page.locator(".card-header", has_text="Tires").first.click()
    expect(slider(page, "k_t3")).to_have_count(1)
    before = checksum(page, "B z_w3")
    press_slider(page, "k_t3", "ArrowRight", 3)
    wait_for_new_checksum(page, "B z_w3", before)
    watch.check()
    assert_clean_log(server)


#: Makes the page's websocket ask for the session of a token (``%`` a JSON string) instead of its own.
OUTLIVED_JS = """(() => {
  const token = %s, Native = window.WebSocket;
  window.WebSocket = function (url, protocols) { return new Native(url, [protocols[0], token]); };
  Object.assign(window.WebSocket, Native);
  window.WebSocket.prototype = Native.prototype;
})()"""
#: The URL of every style sheet the page's document names.
SHEET_URLS_JS = """() => [...Bokeh.documents[0].all_models].filter((m) => m.type === 'ImportedStyleSheet').map((m) => m.url)"""


def test_a_page_that_outlived_its_session_gets_a_whole_page_from_this_server(page: Page, server):
    """A page that connects after its session's unused lifetime (a slow laptop on a crowded classroom network), or
    whose websocket reaches another process of ``--num-procs``, finds no session, and Bokeh builds one for its websocket
    with no page rendered.  That page too is styled from this server (it named Panel's CDN: an offline classroom got a
    page without Panel's styles and 13 failed requests), and opens the link's configuration."""
    from bokeh.util.token import generate_jwt_token, generate_session_id

    session_id = generate_session_id()
    # a session the server has never built, as one it has discarded; Bokeh's token carries the page's query
    token = generate_jwt_token(session_id, extra_payload={"arguments": {"speed": [b"7.5"], "variant_a": [b"9dof-paper"]}})

    # the page's websocket asks for that session (BokehJS sends its token as the second subprotocol)
    page.add_init_script(OUTLIVED_JS % json.dumps(token))
    watch = PageWatch(page)
    open_dashboard(page, server.url + "?speed=7.5&variant_a=9dof-paper")
    wait_server_idle(page)
    assert f"session {session_id} built again for its websocket" in server.log_text()
    urls = page.evaluate(SHEET_URLS_JS)
    assert urls and not [u for u in urls if urlparse(u).scheme in ("http", "https")], [u for u in urls if "//" in u][:5]
    expect(slider(page, "speed v").locator(".bk-slider-title")).to_have_text(re.compile(r"^speed v \[m/s\]: 7\.50?$"))
    expect(page.get_by_role("button", name="A: 9dof-paper", exact=True)).to_be_visible()
    a0 = checksum(page, "A z_ch")
    press_slider(page, "bump height", "ArrowRight", 2)  # and it works as any page
    wait_for_new_checksum(page, "A z_ch", a0)
    page.locator(".bk-tab", has_text=re.compile("^Modes$")).click()  # a tab built now names the server's files too
    wait_server_idle(page)
    urls = page.evaluate(SHEET_URLS_JS)
    assert not [u for u in urls if urlparse(u).scheme in ("http", "https")], [u for u in urls if "//" in u][:5]
    watch.check()
