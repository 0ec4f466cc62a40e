"""The equations of motion, typeset, and the matrices of both compared sides side by side.

Typeset with MathJax through BokehJS's own bundle (``bokeh-mathjax.min.js``, served by
``panel serve`` from its static files, SVG output with the glyphs as paths): nothing is
fetched from a CDN and no web font is needed, so it renders offline.  The app loads it
with ``pn.extension(..., "mathjax")``.

Each matrix is a LaTeX bmatrix with its DOF names beside its rows and above its columns,
four significant digits per entry, zeros shown as a centred dot.  M is in kg units, the
others in kN units (÷ 1000), so the entries stay short; the unit of each block is written
under the matrix's name.
"""

from __future__ import annotations

import html

import numpy as np
import panel as pn

from .base import TabView
from .style import SLOT_COLORS

#: (attribute, name, what it multiplies, display scale, scale prefix) of each matrix shown.
MATRICES = (
    ("M", "M", r"\ddot q", 1.0, ""),
    ("C", "C", r"\dot q", 1e3, "k"),
    ("K", "K", "q", 1e3, "k"),
    ("K_u", "K_u", "u", 1e3, "k"),
    ("C_u", "C_u", r"\dot u", 1e3, "k"),
)
TITLES = {"M": "mass", "C": "damping", "K": "stiffness", "K_u": "road height input", "C_u": "road rate input"}
#: Unit of an entry by (kind of its row, kind of its column): z rows are forces (N), th rows moments (N·m),
#: z columns in m (per s or s² as the matrix multiplies q̇ or q̈), th columns in rad, road columns in m.
#: M in kg units; the others with the prefix of their display scale (kN).
UNITS = {
    "M": {("z", "z"): "kg", ("z", "th"): "kg·m", ("th", "z"): "kg·m", ("th", "th"): "kg·m²"},
    "C": {("z", "z"): "N·s/m", ("z", "th"): "N·s/rad", ("th", "z"): "N·s", ("th", "th"): "N·m·s/rad"},
    "K": {("z", "z"): "N/m", ("z", "th"): "N/rad", ("th", "z"): "N", ("th", "th"): "N·m/rad"},
    "K_u": {("z", "u"): "N/m", ("th", "u"): "N"},
    "C_u": {("z", "u"): "N·s/m", ("th", "u"): "N·s"},
}
BLOCK_NAMES = {("z", "z"): "z–z", ("z", "th"): "z row, θ column", ("th", "z"): "θ row, z column", ("th", "th"): "θ–θ",
               ("z", "u"): "z rows", ("th", "u"): "θ rows"}
ROAD = ("u1", "u2", "u3")

INTRO = r"""
<p style="margin:4px 0">Equations of motion of each side, with u the road heights under axles 1..3:</p>
$$M\,\ddot{q} + C\,\dot{q} + K\,q = K_u\,u + C_u\,\dot{u}$$
<p style="margin:4px 0">Every matrix is assembled from an element list (rigid bodies, point-to-point spring-dampers, the
pivot damper, the tires) through the energies</p>
$$T = \tfrac12\, m\,(J\dot q)^2,\qquad V = \tfrac12\, k\,\big((J_a - J_b)\,q\big)^2,\qquad D = \tfrac12\, c\,\big((J_a - J_b)\,\dot q\big)^2,$$
<p style="margin:4px 0">so M, C and K are symmetric by construction. States</p>
$$x = \begin{bmatrix} q \\ \dot q - M^{-1} C_u\,u \end{bmatrix}:$$
<p style="margin:4px 0">the road rate never drives the states, so the first-order-hold discretization is exact for
piecewise-linear road input.</p>
"""

NOTES = """
**How the coupled beam differs from the paper.** The paper's 9-DOF model (`9dof-paper`) holds the beam pivot
fixed in space: the tandem is cut off from the chassis, which then rests on axle 1 alone (a zero-frequency
pitch mode) and cannot feel the rear axles at all. `9dof` pivots the beam on the chassis at s_p = (s_2+s_3)/2:
the beam ends move z_ch(s_p) ± l_Ls·th_b, so the leaf-spring forces reach the chassis and the beam pitch
th_b still equalizes the two rear axles. `10dof` puts the pivot on its own mass on a stiff link k_p, c_p and
tends to `9dof` as k_p grows.

**Printed typos corrected (not transcribed):** eq 1 k_C1 on both cabin mounts; eq 2 chassis moment of the
cabin-mount forces with the cabin's lever arms l4/l5 (the mount positions on the chassis are right); eq 4 c_C2
multiplying a displacement; eq 5 damping sign; x_chC1 = x_ch + y1·φ_C should use φ_ch; eq 1c sign of the k_C1
term; eqs 7c/8c k_f/x_imp for k_t/x_inp; eqs 1c/2c omit the tandem from the chassis (kept on purpose in
`9dof-paper`); the beam is called massless yet has inertia I_Ls.
"""

#: Inside the MathJax panes' shadow roots: the typeset SVG shrinks to its column instead of overflowing.
STYLESHEET = """
mjx-container[display="true"] { display: block; text-align: center; margin: 2px 0 8px 0; overflow-x: auto; overflow-y: hidden; }
mjx-container[display="true"] svg { max-width: 100%; height: auto; }
.side { border-top: 4px solid var(--side-color); padding-top: 4px; }
.side .slot { color: var(--side-color); font-weight: 600; font-size: 10pt; }
.side h3 { margin: 2px 0 4px 0; font-size: 12pt; }
.cell h4 { margin: 10px 0 0 0; font-size: 10.5pt; }
.cell .tag { color: white; background: var(--side-color); border-radius: 3px; padding: 0 4px; font-size: 9pt; }
.units, .note, .dofs { font-size: 9pt; color: #444; margin: 1px 0; }
.matrix { font-size: 14px; }
"""


def kind(name: str) -> str:
    """"th" for a rotation DOF (rad), "z" for a translation (m), "u" for a road input."""
    if name in ROAD:
        return "u"
    return "th" if name.startswith("th") else "z"


def format_entry(v: float) -> str:
    r"""A matrix entry in TeX with 4 significant digits: ``1160``, ``-0.16``, ``19140``, ``1.21\cdot10^{5}``; 0 is ``\cdot``."""
    if v == 0 or not np.isfinite(v):
        return r"\cdot" if v == 0 else r"\text{?}"
    mantissa, exponent = f"{v:.3e}".split("e")
    exponent = int(exponent)
    if -3 <= exponent < 5:
        return np.format_float_positional(float(f"{v:.3e}"), trim="-")
    return f"{mantissa.rstrip('0').rstrip('.')}{{\\cdot}}10^{{{exponent}}}"


def dof_tex(name: str) -> str:
    r"""A DOF or road input name in TeX: th_ch → \theta_{\mathrm{ch}}, z_w1 → z_{\mathrm{w1}}, u2 → u_{2}."""
    if name in ROAD:
        return f"u_{{{name[1:]}}}"
    head, _, sub = name.partition("_")
    symbol = r"\theta" if head == "th" else head
    return f"{symbol}_{{\\mathrm{{{sub}}}}}" if sub else symbol


_STRUT = r"\Rule{0em}{0.9em}{0.4em}"  # one row height for the labels and the numbers, so their rows line up


def matrix_tex(A: np.ndarray, rows, cols) -> str:
    r"""A bracketed matrix of ``A`` (already scaled) with ``rows`` to its left and ``cols`` above it.

    MathJax has no \bordermatrix: the column labels are an array of their own above the
    bracket.  Both arrays' columns are right-aligned and as wide as the phantom of the whole
    column (label and entries) put in their first row, and the labels are set off by the
    phantom of the bracket, so every label stands over its column.
    """
    cells = [[format_entry(v) for v in row] for row in np.asarray(A, dtype=float)]
    labels = [r"{\color{gray}" + dof_tex(c) + "}" for c in cols]
    width = [r"\hphantom{\begin{array}{r}" + r"\\".join([labels[j]] + [row[j] for row in cells]) + r"\end{array}}"
             for j in range(len(cols))]
    spec = "r" * len(cols)
    header = " & ".join(width[j] + r"\mathllap{" + labels[j] + "}" for j in range(len(cols)))
    body = r" \\ ".join(_STRUT + " & ".join((width[j] + r"\mathllap{" + v + "}") if i == 0 else v for j, v in enumerate(row))
                        for i, row in enumerate(cells))
    row_labels = r" \\ ".join(_STRUT + dof_tex(r) for r in rows)
    tall = r"\vphantom{\begin{array}{r}" + r"\\".join(_STRUT for _ in rows) + r"\end{array}}"
    return (r"\begin{array}{rl} & \hphantom{\left[" + tall + r"\right.}\begin{array}{" + spec + "}" + header + r"\end{array} \\ "
            r"\begin{array}{r}" + row_labels + r"\end{array} & \left[\begin{array}{" + spec + "}" + body
            + r"\end{array}\right] \end{array}")


def units_text(name: str, A: np.ndarray, rows, cols, prefix: str) -> str:
    """The unit of each block of a matrix that has nonzero entries, e.g. "kg (z–z) · kg·m² (θ–θ)"."""
    parts = []
    for block, unit in UNITS[name].items():
        present = any(A[i, j] != 0 for i, r in enumerate(rows) for j, c in enumerate(cols) if (kind(r), kind(c)) == block)
        if present:
            parts.append(f"{prefix}{unit} ({BLOCK_NAMES[block]})")
    return " · ".join(parts) if parts else "all zero"


#: The cells of a side's column, top to bottom: its heading, then one per matrix (A's and B's side by side per row).
CELLS = ("head",) + tuple(name for _, name, *_ in MATRICES)


def side_html(slot: str, vr) -> tuple[dict[str, str], dict]:
    """One side's column: heading (its label and description), then M, C, K, K_u, C_u typeset.

    Returns {cell: text for its MathJax pane} (cells :data:`CELLS`) and {matrix name: (shown array, unit prefix)}.
    """
    m = vr.model
    dofs = list(m.dofs)
    colour = SLOT_COLORS[slot]
    wrap = f"<div class='side' style='--side-color:{colour}'>{{}}</div>"
    head = (f"<div class='slot'>Side {slot} ({'blue, solid' if slot == 'A' else 'red, dashed'} in the plots)</div>"
            f"<h3>{html.escape(vr.label)}: {html.escape(m.description)}</h3>"
            f"<p class='dofs'>{len(dofs)} DOFs: {html.escape(', '.join(dofs))}</p>")
    if vr.nonlinear:
        head += ("<p class='note'>Nonlinear side: these are its linear matrices; friction, bump stops and lift-off act "
                 "as element forces Q = −Rᵀ·F on top of them.</p>")
    cells = {"head": wrap.format(head)}
    shown = {}
    for attr, name, times, scale, prefix in MATRICES:
        A = np.asarray(getattr(m, attr), dtype=float) / scale
        cols = ROAD if attr in ("K_u", "C_u") else dofs
        shown[name] = (A, prefix)
        cells[name] = (
            f"<div class='cell' style='--side-color:{colour}'>"
            f"<h4><span class='tag'>{slot}</span> {html.escape(name)} ({TITLES[name]}, multiplies \\({times}\\))"
            f"{'' if scale == 1 else ', in kN units'}</h4>"
            f"<p class='units'>entries in {html.escape(units_text(name, A, dofs, cols, prefix))}</p>"
            f"<div class='matrix'>$${matrix_tex(A, dofs, cols)}$$</div></div>")
    return cells, shown


class EquationsView(TabView):
    """The equations typeset and M, C, K, K_u, C_u of both sides in two columns, A's and B's matrix side by side."""

    def __init__(self, **params):
        super().__init__(**params)
        self.intro = pn.pane.LaTeX(INTRO, renderer="mathjax", stylesheets=[STYLESHEET], sizing_mode="stretch_width")
        self.dofs = pn.pane.HTML("", sizing_mode="stretch_width", margin=(0, 10))
        #: (slot, cell) -> MathJax pane; the grid's rows pair A's and B's heading, then each matrix
        self.cells = {(slot, cell): pn.pane.LaTeX("", renderer="mathjax", stylesheets=[STYLESHEET], sizing_mode="stretch_width",
                                                  min_width=0, margin=(0, 10))
                      for cell in CELLS for slot in ("A", "B")}
        #: per slot: {matrix name: (array as shown, unit prefix)} of the result shown
        self.matrices: dict[str, dict] = {}
        self.notes = pn.pane.Markdown(NOTES, sizing_mode="stretch_width")
        self.state.param.watch(self.schedule, ["result"])
        self.schedule()

    def side_text(self, slot: str) -> str:
        """All the text of a side's column (heading and matrices), in order."""
        return "".join(self.cells[(slot, cell)].object for cell in CELLS)

    def _update(self, *_):
        result = self.state.result
        if result is None:
            return
        sides = (("A", result.a), ("B", result.b))
        union = list(dict.fromkeys(d for _, vr in sides for d in vr.model.dofs))
        only = [f"{slot} ({vr.label}) has no {', '.join(d for d in union if d not in vr.model.dofs)}"
                for slot, vr in sides if any(d not in vr.model.dofs for d in union)]
        with pn.io.hold():
            self.dofs.object = (
                f"<p>DOFs q = [{html.escape(', '.join(union))}]{html.escape(' (' + '; '.join(only) + ')') if only else ''}: "
                "z in m (up), th = θ in rad (nose-up), s rearward from the front axle. Row i of a matrix is the "
                "equation of DOF i: a force in N for a z row, a moment in N·m for a θ row; column j multiplies DOF j "
                "(or road input u_j in m). So an entry's unit is the row's N or N·m per the column's unit, e.g. M "
                "in kg (z–z) and kg·m² (θ–θ), K in N/m, N/rad, N and N·m/rad.</p>")
            for slot, vr in sides:
                texts, shown = side_html(slot, vr)
                self.matrices[slot] = shown
                for cell, text in texts.items():
                    pane = self.cells[(slot, cell)]
                    if pane.object != text:  # a slider move that leaves a matrix as it was retypesets nothing
                        pane.object = text

    def __panel__(self):
        return pn.Column(self.intro, self.dofs, pn.GridBox(*self.cells.values(), ncols=2, sizing_mode="stretch_width"),
                         self.notes, sizing_mode="stretch_width")
