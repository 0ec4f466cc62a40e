"""Speed-up ``bokehjs_repaints``: four BokehJS 3.9 repaint costs, fixed by a page script run before the document.

A slider update changes ~20 traces in ~10 plots; without this BokehJS also:

- **rebuilt every legend**: a legend re-renders its items whenever any model
  reachable from them changes (``on_transitive_change(items, ..., {recursive: true})``),
  which through the sources' callbacks is every trace and range of the page.  Here
  it follows its items and their renderers only (what it shows);
- **rewrote unchanged style sheets**: each repaint wrote every plot's inline
  ``<style>`` again, invalidating the page's styles; here an unchanged text is not written;
- **placed renderers through style sheets**: a renderer in a plot's frame is placed by
  its element's inline style instead (the same box), invalidating that element alone;
- **looked every visual property up as a CSS variable** (``--bk-line-color``, ...):
  ~2,900 ``getComputedStyle`` look-ups per update, each forcing a style recalculation.
  No style sheet of Bokeh, Panel or this dashboard defines a ``--bk-`` variable
  (``tests/test_page_resources.py``), so here the look-up finds nothing at once.

Each fix first checks that what it replaces is there, and otherwise leaves BokehJS as
it is (a console debug message): a newer BokehJS loses the speed, not the page.
``tests/browser`` checks that each acts.  The script is added to every served page's
scripts, after BokehJS's own and before the document's: Panel's page rendering looks
``panel.io.server.bundle_resources`` up for each page, and :func:`install` wraps it.
"""

from __future__ import annotations

import copy

import panel.io.server as panel_server

__all__ = ["PAGE_JS", "install", "page_bundle", "uninstall"]

#: ``fix(module, name, method, flag, make)``: ``name.prototype[method] = make(original)`` once, flagged ``flag``
#: (read by the browser tests); if the module, class or method is not there, BokehJS is left as it is.
_FIX_JS = """
const fix = (module, name, method, flag, make) => {
  try {
    const proto = Bokeh.require(module)[name].prototype;
    const original = proto[method];
    if (typeof original !== "function") { throw new Error(`no ${name}.${method}`); }
    if (!proto[flag]) { proto[method] = make(original); proto[flag] = true; }
  } catch (err) { console.debug(`tandem-ride: BokehJS ${name}.${method} left as it is`, err); }
};
"""

_LEGEND_JS = """
fix("models/annotations/legend", "LegendView", "on_transitive_change", "_follows_items_only", (follow) =>
  function (property, fn, options) {
    if (property !== this.model.properties.items) { return follow.call(this, property, fn, options); }
    // the items and the renderers they name; connected once each (a slot connected while its own
    // signal is emitted would be called again in that emit)
    let models = new Set();
    const slot = () => { track(); fn(); };
    const track = () => {
      const now = new Set(this.model.items.flatMap((item) => [item, ...item.renderers]));
      for (const model of models) { if (!now.has(model)) { this.disconnect(model.change, slot); } }
      for (const model of now) { if (!models.has(model)) { this.connect(model.change, slot); } }
      models = now;
    };
    track();
    this.on_change(property, slot);
  });
"""

_STYLES_JS = """
fix("core/dom", "InlineStyleSheet", "_update", "_writes_changes_only", () =>
  function (css) { if (this.el.textContent !== css) { this.el.textContent = css; } });
"""

_PLACES_JS = """
fix("models/renderers/renderer", "RendererView", "update_position", "_placed_inline", (place) =>
  function () {
    const { bbox } = this;
    if (this.panel != null || bbox == null || !bbox.is_valid) {  // Bokeh's own way (a side panel's, or hidden)
      if (this._inline_place) { this.el.style.cssText = ""; this._inline_place = false; }
      return place.call(this);
    }
    if (!this._inline_place) { this.position.replace(""); this._inline_place = true; }
    const { style } = this.el;
    style.position = "absolute";
    style.left = `${bbox.left}px`;
    style.top = `${bbox.top}px`;
    style.width = `${bbox.width}px`;
    style.height = `${bbox.height}px`;
  });
"""

_CSS_VARIABLES_JS = """
fix("core/visuals/visual", "VisualProperties", "_get_css_value", "_reads_no_css_variables", () =>
  function () { return ""; });  // what the look-up found: no style on the page defines a --bk- variable
"""

#: The page's script (after BokehJS's own, before the document is embedded): the four fixes.
PAGE_JS = "{" + _FIX_JS + _LEGEND_JS + _STYLES_JS + _PLACES_JS + _CSS_VARIABLES_JS + "}"  # a block: ``fix`` stays the script's own


#: The Panel function wrapped (looked up by name: a missing one raises before anything changes).
_PANEL_NAMES = ("bundle_resources",)
_PANEL: list = []  # Panel's own bundle_resources, while installed


def page_bundle(roots, resources, notebook: bool = False, reloading: bool = False, enable_mathjax="auto"):
    """Panel's ``bundle_resources``, with :data:`PAGE_JS` after BokehJS and its settings."""
    bundle = copy.copy(_PANEL[0](roots, resources, notebook=notebook, reloading=reloading, enable_mathjax=enable_mathjax))
    bundle.js_raw = [*bundle.js_raw, PAGE_JS]
    return bundle


def install(name: str = "bokehjs_repaints") -> None:
    if not _PANEL:
        (bundle,) = (getattr(panel_server, panel_name) for panel_name in _PANEL_NAMES)
        _PANEL.append(bundle)
        panel_server.bundle_resources = page_bundle


def uninstall(name: str = "bokehjs_repaints") -> None:
    if _PANEL:
        panel_server.bundle_resources = _PANEL.pop()
