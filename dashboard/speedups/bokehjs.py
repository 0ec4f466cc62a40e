"""Four BokehJS 3.9 repaint costs, fixed by a script of the page run before its document is built.

A slider update changes ~20 traces in ~10 plots, and BokehJS then did far more than
draw them (measured with Chromium's profiler on the served page):

- **Legends rebuilt.**  A legend re-renders its items (new DOM, a new swatch canvas
  each, then a style recalculation) whenever any model reachable from them changes:
  ``on_transitive_change(items, ..., {recursive: true})``.  From an item, that is its
  renderers, their data sources and, through the sources' callbacks (the browser's
  y-range fit), every trace and range of the page: each update rebuilt every legend
  several times, ~80 ms of a key press's repaint.  A legend shows its items and their
  renderers' state (label, visibility, glyph), so here it follows those models only;
  its swatches are repainted with the plot as before.
- **Unchanged style sheets rewritten.**  Each repaint wrote every plot's inline
  ``<style>`` again, mostly with the text it held; each write invalidated the page's
  styles, and the plots' visuals then read CSS variables (``getComputedStyle``), one
  forced style recalculation each.  An unchanged text is no longer written.
- **Renderers placed through style sheets.**  Every renderer is also an element, placed
  over what it draws by rewriting a ``<style>`` of its own at each paint; a line's box
  is its data's extent, so every changed trace rewrote one, and the next plot's visuals
  recalculated the page's styles again.  A renderer drawn in a plot's frame (not in a
  side panel) is placed by its element's inline style instead (the same box), which
  invalidates that element alone.
- **CSS variables looked up for every visual.**  Every line, fill and text property a
  plot paints is first looked up as a CSS variable (``--bk-line-color``, ...) on its
  view's element, ``getComputedStyle(el).getPropertyValue``: ~2,900 look-ups per update,
  ~1,350 of them distinct, each forcing the style recalculation a DOM change before it
  left.  No style sheet of Bokeh, Panel or this dashboard defines a ``--bk-`` variable
  (``tests/test_page_resources.py``, and the served page in ``tests/browser``), so
  every look-up found nothing: it now finds nothing at once, and the models' values
  apply as before.  Measured in one page, updates alternated with and without it: the
  repaint ~10-16 ms shorter (57-75 → 47-59 ms).

Each fix first checks that what it replaces is there, and otherwise leaves BokehJS as it
is (a console debug message): a newer BokehJS loses the speed, not the page.
``tests/browser`` checks that each acts.  The script is added to every served page's
scripts by :mod:`dashboard.speedups.page`.
"""

from __future__ import annotations

__all__ = ["PAGE_JS"]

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
