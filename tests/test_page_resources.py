"""The speed-up bokehjs_repaints (dashboard.speedups.bokehjs): a served page's resources are what Panel bundles for
it, then the dashboard's script; the script's CSS-variable fix is right only while no style defines one."""

from __future__ import annotations

import panel as pn
from bokeh.document import Document
from bokeh.resources import Resources
from panel.io.resources import bundle_resources
from panel.io.state import set_curdoc

from dashboard import speedups
from dashboard.speedups.bokehjs import PAGE_JS


def _fields(bundle, ours: bool = False) -> tuple:
    """The bundle's parts; ``ours``: a served page's, whose scripts end with the dashboard's (checked, then left out)."""
    js_raw = list(bundle.js_raw)
    if ours:
        assert js_raw[-1] == PAGE_JS and PAGE_JS not in js_raw[:-1], "the dashboard's script is not the page's last"
        js_raw = js_raw[:-1]
    return (bundle.js_files, js_raw, bundle.css_files, bundle.css_raw, bundle.hashes, bundle.js_modules,
            bundle.js_module_exports)


def test_a_served_pages_bundle_is_panels_then_the_dashboards_script():
    import panel.io.server as panel_server

    from dashboard.app import App

    doc = Document()
    resources = Resources(mode="server", root_url="/")
    with set_curdoc(doc):
        App().template().server_doc(doc)
        with speedups.only(["bokehjs_repaints"]):
            served = panel_server.bundle_resources  # as Panel's page rendering looks it up
            assert _fields(served(doc.roots, resources), ours=True) == _fields(bundle_resources(doc.roots, resources))
            with pn.config.set(css_files=["https://example.org/extra.css"]):  # Panel's settings, as in Panel's own
                assert _fields(served(doc.roots, resources), ours=True) == _fields(bundle_resources(doc.roots, resources))
        with speedups.only([]):
            assert panel_server.bundle_resources is bundle_resources
            assert PAGE_JS not in panel_server.bundle_resources(doc.roots, resources).js_raw


def test_no_style_of_the_page_defines_a_bokeh_css_variable(whole_page):
    """The page's script stops BokehJS looking every visual property up as a CSS variable (``--bk-line-color`` ...,
    dashboard.speedups.bokehjs): right only while no style the page loads defines one.  Every style of a page with all
    its tabs built and every parameter card open is read: its models' style sheets (their text, and Panel's CSS files they name), their inline
    styles and the page's own CSS files."""
    from pathlib import Path
    from urllib.parse import urlparse

    from bokeh.models import ImportedStyleSheet, InlineStyleSheet

    with whole_page() as (doc, _):
        bundle = bundle_resources(doc.roots, Resources(mode="server", root_url="/"))
    texts, files = [], {getattr(f, "url", f) for f in bundle.css_files}
    for model in doc.models:
        for sheet in getattr(model, "stylesheets", None) or ():
            if isinstance(sheet, ImportedStyleSheet):
                files.add(sheet.url)
            else:
                texts.append(sheet.css if isinstance(sheet, InlineStyleSheet) else str(sheet))
        styles = getattr(model, "styles", None) or {}
        texts.extend(f"{k}: {v}" for k, v in (styles if isinstance(styles, dict) else styles.properties_with_values()).items())
    dist = Path(pn.__file__).parent / "dist"
    for url in files:  # Panel's files, named on its CDN or on this server
        path = urlparse(str(url)).path
        local = path.split("extensions/panel/", 1)[1] if "extensions/panel/" in path else path.split("/dist/", 1)[1]
        texts.append((dist / local).read_text())
    assert len(files) >= 10 and len(texts) >= 100, (len(files), len(texts))
    assert not [t[:200] for t in texts if "--bk-" in t]
