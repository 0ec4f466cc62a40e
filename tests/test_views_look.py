"""Headless tests of the views' look: side colours, legends outside the data, the 2× PNG action, the Equations tab.

Side A is drawn in blues (solid), side B in reds (dashed) in every plot; legends name the
side's variant and follow the result; no legend sits in a plot's centre; every figure has
the PNG export action; the Equations tab shows both sides' matrices with the model's numbers.
"""

from __future__ import annotations

import colorsys
import re

import numpy as np
import pytest
from bokeh.models import CustomAction, GlyphRenderer, Legend

from dashboard.app import App
from dashboard.views import equations as eq
from dashboard.views.palette import SLOT_COLORS, SLOT_SHADES, slot_color
from dashboard.views.style import PNG_DESCRIPTION, PNG_SCALE, add_png_export, make_figure
from dashboard.views.time_response import PLOTS
from model import TruckParameters, build_model


@pytest.fixture
def app():
    a = App()
    a.template()
    return a


def show(app, name: str):
    """Bring a tab on screen (building its view) and return the view."""
    if hasattr(app, "show"):
        app.show(name)
        return getattr(app, name)
    view = getattr(app, name)
    app.tabs.active = app.tab_views.index(view)
    return view


def hue(colour: str) -> float:
    r, g, b = (int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return colorsys.rgb_to_hsv(r, g, b)[0] * 360


def is_blue(colour: str) -> bool:
    return 190 <= hue(colour) <= 240


def is_red(colour: str) -> bool:
    h = hue(colour)
    return h <= 15 or h >= 345


def colour_of(renderer) -> str:
    glyph = renderer.glyph
    return glyph.line_color if hasattr(glyph, "line_width") and not hasattr(glyph, "fill_color") else glyph.fill_color


def side_renderers(fig) -> dict[str, list]:
    """A's and B's renderers of a figure, by the slot their name starts with."""
    out = {"A": [], "B": []}
    for r in fig.renderers:
        if isinstance(r, GlyphRenderer) and r.name and r.name.split(" ")[0] in out:
            out[r.name.split(" ")[0]].append(r)
    return out


def legends_of(fig) -> list[Legend]:
    return [m for place in ("above", "below", "left", "right", "center") for m in getattr(fig, place) if isinstance(m, Legend)]


def labels_of(fig) -> list[str]:
    return [item.label["value"] for legend in legends_of(fig) for item in legend.items]


def all_figures(app) -> dict[str, list]:
    views = {name: show(app, name) for name in ("time_response", "tire_loads", "frequency", "hysteresis", "comfort")}
    comfort = views["comfort"]
    return {
        "comfort": [comfort.weighted, comfort.tires, comfort.sweep_aw, comfort.sweep_dlc],
        "time_response": views["time_response"].figures,
        "tire_loads": views["tire_loads"].figures,
        "frequency": [views["frequency"].magnitude, views["frequency"].phase],
        "hysteresis": [views["hysteresis"].leaf, views["hysteresis"].pivot],
    }


# -- colours ---------------------------------------------------------------------------------------
def test_palette_shades_are_blue_for_a_and_red_for_b():
    assert is_blue(SLOT_COLORS["A"]) and is_red(SLOT_COLORS["B"])
    for slot, test in (("A", is_blue), ("B", is_red)):
        shades = SLOT_SHADES[slot]
        assert len(set(shades)) == 3 and all(test(c) for c in shades), shades
        # distinct in lightness, dark to light
        values = [colorsys.rgb_to_hls(*(int(c[i:i + 2], 16) / 255 for i in (1, 3, 5)))[1] for c in shades]
        assert values == sorted(values) and min(np.diff(values)) > 0.1, values
    assert slot_color("A", 0, 1) == SLOT_COLORS["A"] and len({slot_color("B", i, 3) for i in range(3)}) == 3


def test_a_and_b_lines_differ_in_every_plot(app):
    """In every figure with both sides, A's lines are blues and solid, B's reds and dashed: no colour shared."""
    app.state.apply_comparison("8dof vs 9dof (nonlinear)")  # the Nonlinear tab draws a side
    checked = 0
    for view, figures in all_figures(app).items():
        for fig in figures:
            sides = side_renderers(fig)
            if not (sides["A"] or sides["B"]):
                continue
            colours = {slot: {colour_of(r) for r in rs} for slot, rs in sides.items()}
            assert not colours["A"] & colours["B"], (view, fig.title.text, colours)
            assert all(is_blue(c) for c in colours["A"]) and all(is_red(c) for c in colours["B"]), (view, fig.title.text, colours)
            for r in sides["A"]:
                assert r.glyph.line_dash == [], (view, r.name)  # solid
            for r in sides["B"]:
                assert r.glyph.line_dash == [6], (view, r.name)  # dashed
            checked += 1
    assert checked >= 12


def test_several_outputs_per_side_in_shades(app):
    """The wheels plot: three blues for A, three reds for B, one per wheel."""
    view = show(app, "time_response")
    fig = view.figures[[title for title, _ in PLOTS].index("Wheels z_w1, z_w2, z_w3")]
    sides = side_renderers(fig)
    for slot, test in (("A", is_blue), ("B", is_red)):
        colours = [colour_of(r) for r in sides[slot]]
        assert len(colours) == 3 and len(set(colours)) == 3 and all(test(c) for c in colours), colours
        assert colours == list(SLOT_SHADES[slot])


def test_frequency_groups_draw_three_shades_per_side(app):
    """The tire-force group: F_t1..F_t3 of each side, each the model's |H|, in three shades of the side's colour."""
    view = show(app, "frequency")
    view.output = "F_t"
    m = build_model(TruckParameters(), "9dof")
    fr = m.frequency_response(eq_frequencies(), ["F_t1", "F_t2", "F_t3"], speed=5.0)
    for index, out in enumerate(("F_t1", "F_t2", "F_t3")):
        np.testing.assert_allclose(view.lines[("B", index)].data["mag"], fr.magnitude(out, "combined", db=True), rtol=1e-4, atol=1e-4)
        for slot in ("A", "B"):
            for r in view.renderers[(slot, index)]:
                assert r.glyph.line_color == SLOT_SHADES[slot][index]
    labels = [item.label["value"] for item in view.legend.items]
    assert labels == [f"{slot} {v}: F_t{i}" for i in (1, 2, 3) for slot, v in (("A", "8dof"), ("B", "9dof"))]
    view.output = "a_z_s"  # back to one output: one line a side in the side's colour, the others emptied
    assert [item.label["value"] for item in view.legend.items] == ["A 8dof: a_z_s", "B 9dof: a_z_s"]
    assert view.renderers[("A", 0)][0].glyph.line_color == SLOT_COLORS["A"]
    assert len(view.lines[("A", 1)].data["x"]) == 0


def test_contact_strip_bars_in_side_colours(app):
    strip = show(app, "time_response").strip
    sides = side_renderers(strip.figure)  # no names with a slot: the strip's renderers are "contact ..."
    assert not sides["A"] and not sides["B"]
    for (slot, kind), item in strip.items.items():
        for r in item.renderers:
            assert (is_blue if slot == "A" else is_red)(r.glyph.fill_color), (slot, kind)
            # both sides' renderers of a kind draw one source, through their side's filter
            assert r.data_source is strip.sources[kind] or r.name.startswith("legend")


# -- legends ----------------------------------------------------------------------------------------
def test_legends_outside_and_name_the_sides(app):
    """No legend in any plot's centre; every legend item of a side names the side's variant."""
    figures = all_figures(app)
    figures["contact strip"] = [app.time_response.strip.figure]
    app.state.apply_comparison("9dof: linear vs nonlinear")
    n = 0
    for view, figs in figures.items():
        for fig in figs:
            assert not [m for m in fig.center if isinstance(m, Legend)], (view, fig.title.text)
            for legend in legends_of(fig):
                assert legend.click_policy == "hide"
                n += 1
    assert n >= 15
    result = app.state.result
    names = {"A": f"A {result.a.label}", "B": f"B {result.b.label}"}
    assert names == {"A": "A 9dof", "B": "B 9dof nonlinear"}
    for view, figs in figures.items():
        show(app, "time_response" if view == "contact strip" else view)  # a hidden view redraws when shown
        for fig in figs:
            labels = labels_of(fig)
            # the phase plot has none: the magnitude plot's legend above it hides both curves of a line
            assert labels or fig is app.frequency.phase, (view, fig.title.text)
            for label in labels:
                if label.startswith(("A ", "B ")):
                    assert label.startswith(names[label[0]] + (":" if label[0] == "A" else "")), (view, label)
    # a legend row per output, A beside B, in the time plots
    assert labels_of(app.time_response.figures[0]) == ["A 9dof: z_ch", "B 9dof nonlinear: z_ch"]


def test_legend_labels_follow_the_sides_without_new_figures(app):
    view = show(app, "time_response")
    figure, legend = view.figures[0], view.legends[0]
    assert labels_of(figure) == ["A 8dof: z_ch", "B 9dof: z_ch"]
    app.state.apply_comparison("8dof vs 9dof (nonlinear)")
    assert view.figures[0] is figure and view.legends[0] is legend
    assert labels_of(figure) == ["A 8dof nonlinear: z_ch", "B 9dof nonlinear: z_ch"]
    app.state.quantity = "acceleration"
    assert labels_of(figure) == ["A 8dof nonlinear: a_z_ch", "B 9dof nonlinear: a_z_ch"]
    tires = show(app, "tire_loads")
    assert labels_of(tires.figures[1]) == ["A 8dof nonlinear: F_t2", "B 9dof nonlinear: F_t2"]
    strip = labels_of(view.strip.figure)
    assert "A 8dof nonlinear: lift-off" in strip and "B 9dof nonlinear: bump-stop contact" in strip
    assert not any("linear tire pull" in label for label in strip)  # nonlinear sides cannot pull


def test_hysteresis_colours_follow_the_side_shown(app):
    view = show(app, "hysteresis")
    app.state.apply_comparison("8dof vs 9dof (nonlinear)")
    view.side = "B"
    b = {r.name: r.glyph.line_color for r in view.leaf.renderers if r.name != "origin"}
    assert all(is_red(c) for c in b.values()) and labels_of(view.leaf)[0].startswith("B 9dof nonlinear: leaf 2")
    view.side = "A"
    a = {r.name: r.glyph.line_color for r in view.leaf.renderers if r.name != "origin"}
    assert all(is_blue(c) for c in a.values()) and labels_of(view.leaf)[0].startswith("A 8dof nonlinear: leaf 2")
    assert a["leaf 2 total"] != a["leaf 3 total"]  # axles 2 and 3 in two shades


# -- PNG export -------------------------------------------------------------------------------------
def test_every_figure_has_the_2x_png_action(app):
    figures = [f for figs in all_figures(app).values() for f in figs] + [app.time_response.strip.figure]
    for fig in figures:
        actions = [t for t in fig.tools if isinstance(t, CustomAction) and t.description == PNG_DESCRIPTION]
        assert len(actions) == 1, fig.title.text
        callback = actions[0].callback
        assert callback.args["figure"] is fig and callback.args["scale"] == PNG_SCALE == 2
        assert "export(" in callback.code and "devicePixelRatio" in callback.code
        assert actions[0].icon.startswith("data:image/svg+xml;base64,")


def test_add_png_export_is_idempotent_and_works_on_any_figure():
    from bokeh.plotting import figure

    fig = figure(tools="pan")
    action = add_png_export(fig)
    assert add_png_export(fig) is action and sum(isinstance(t, CustomAction) for t in fig.tools) == 1
    assert add_png_export(make_figure("x", "y")) is not None


# -- equations ----------------------------------------------------------------------------------------
def eq_frequencies():
    from dashboard.state import FREQUENCIES_HZ

    return FREQUENCIES_HZ


def _group_end(text: str, start: int) -> int:
    """Index after the brace group opening at text[start] == '{'."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return i + 1
    raise ValueError("unbalanced")


def _drop_groups(text: str, command: str) -> str:
    while (i := text.find(command + "{")) >= 0:
        text = text[:i] + text[_group_end(text, i + len(command)):]
    return text


def _unwrap(text: str, command: str) -> str:
    while (i := text.find(command + "{")) >= 0:
        j = _group_end(text, i + len(command))
        text = text[:i] + text[i + len(command) + 1:j - 1] + text[j:]
    return text


def parse_matrices(tex: str) -> list[np.ndarray]:
    r"""Every bracketed matrix body (\left[\begin{array}..\end{array}\right]) of a side's text, as numbers."""
    out = []
    for match in re.finditer(r"\\left\[\\begin\{array\}\{r+\}", tex):
        body = tex[match.end():tex.index(r"\end{array}\right]", match.end())]
        body = _unwrap(_drop_groups(body.replace(eq._STRUT, ""), r"\hphantom"), r"\mathllap")
        rows = []
        for row in body.split(r"\\"):
            cells = []
            for cell in row.split("&"):
                cell = cell.strip()
                if cell == r"\cdot":
                    cells.append(0.0)
                elif "10^" in cell:
                    mantissa, exponent = re.fullmatch(r"(-?[\d.]+)\{\\cdot\}10\^\{(-?\d+)\}", cell).groups()
                    cells.append(float(mantissa) * 10.0 ** int(exponent))
                else:
                    cells.append(float(cell))
            rows.append(cells)
        out.append(np.array(rows))
    return out


def test_format_entry_four_significant_digits():
    assert eq.format_entry(0) == r"\cdot"
    assert eq.format_entry(1160.0) == "1160"
    assert eq.format_entry(19142.296) == "19140"
    assert eq.format_entry(-0.16) == "-0.16"
    assert eq.format_entry(163.825) == "163.8"
    assert eq.format_entry(120982.4) == r"1.21{\cdot}10^{5}"
    assert eq.format_entry(2.5e-4) == r"2.5{\cdot}10^{-4}"


def test_equations_show_both_sides_matrices_with_units(app):
    """Two columns, A and B, each headed by its label and description, with M, C, K, K_u, C_u of its model."""
    app.state.apply_comparison("9dof: linear vs nonlinear")
    app.state.variant_a = "8dof"
    view = show(app, "equations")
    assert not hasattr(view, "toggle") and not hasattr(view, "which")  # the old single-side toggle is gone
    assert view.intro.renderer == "mathjax" and all(pane.renderer == "mathjax" for pane in view.cells.values())
    # the grid pairs A's and B's heading, then each matrix: A left, B right
    assert list(view.cells) == [(slot, cell) for cell in eq.CELLS for slot in ("A", "B")]
    assert r"M\,\ddot{q} + C\,\dot{q} + K\,q = K_u\,u + C_u\,\dot{u}" in view.intro.object
    assert "DOFs q = [z_ch, th_ch, z_c, th_c, z_s, z_w1, z_w2, z_w3, th_b]" in view.dofs.object
    p = TruckParameters()
    for slot, label, variant in (("A", "8dof", "8dof"), ("B", "9dof nonlinear", "9dof")):
        text = view.side_text(slot)
        model = build_model(p, variant)
        assert f"<h3>{label}: {model.description}</h3>" in text and f"Side {slot}" in text
        matrices = parse_matrices(text)
        assert len(matrices) == 5
        for shown, (attr, scale) in zip(matrices, (("M", 1.0), ("C", 1e3), ("K", 1e3), ("K_u", 1e3), ("C_u", 1e3))):
            expected = getattr(model, attr) / scale
            assert shown.shape == expected.shape, attr
            np.testing.assert_allclose(shown, expected, rtol=5e-4, atol=0, err_msg=f"{slot} {attr}")
            np.testing.assert_array_equal(view.matrices[slot][attr][0], expected)
        n = len(model.dofs)
        assert text.count(r"\theta_{\mathrm{ch}}") >= 4 and text.count("z_{\\mathrm{w1}}") >= 4  # row and column labels
        # units: the mass matrix in kg and kg·m², the others in kN units
        assert "entries in kg (z–z) · kg·m² (θ–θ)" in text
        assert "kN/m (z–z)" in text and "kN·m/rad (θ–θ)" in text and "kN/rad (z row, θ column)" in text
        assert "kN·s/m (z–z)" in text and "kN·m·s/rad (θ–θ)" in text
        assert "entries in kN/m (z rows)" in text and "entries in kN·s/m (z rows)" in text
        assert f"{n} DOFs" in text
    assert "Nonlinear side" in view.side_text("B") and "Nonlinear side" not in view.side_text("A")
    # spot checks of single entries against the model
    m9 = build_model(p, "9dof")
    assert f"{eq.format_entry(m9.M[1, 1])}" == "19000" and "1100" in view.side_text("B")
    assert eq.format_entry(m9.K[0, 0] / 1e3) == "1160" and "1160" in view.side_text("B")


def test_equations_follow_the_sides(app):
    view = show(app, "equations")
    before = dict(view.cells)
    app.state.variant_b = "9dof-paper"
    assert view.cells == before and "<h3>9dof-paper: " in view.side_text("B")  # the panes are kept, their text changes
    assert parse_matrices(view.side_text("B"))[0].shape == (9, 9)
    np.testing.assert_allclose(parse_matrices(view.side_text("B"))[2], build_model(TruckParameters(), "9dof-paper").K / 1e3,
                               rtol=5e-4)
