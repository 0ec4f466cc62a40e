"""Headless tests of the schematic view: geometry, kinematic rows, frames, rebuilding.

No server.  The drawing is checked against the geometry
parameters and the assembler's kinematics; the frames against the simulation
they are sampled from; the browser callback, run in Chromium, against the Python
heights.
"""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np
import panel as pn
import param
import pytest

from dashboard.state import DEFAULT_VALUES, create_state
from dashboard.views.schematic import (
    ANIMATE_JS, FLAG_COLUMNS, FPS, GROUPS, MAX_FRAMES, MODE_AMPLITUDE, MODE_PHASES, N_ROAD_SAMPLES,
    PLAYER_INTERVAL_MS, STATE_COLORS, SchematicView, drawing, frame_times, glyph_capacity, glyph_data, mode_frames, result_drawing,
    pad_glyph_data, schematic_frames, time_frames
)
from model import (
    Bump, DistanceRoad, ProfileRoad, RandomRoad, TimeRoad, TruckParameters, axle_positions, build_model, simulate,
    simulate_nonlinear, time_grid
)
from model.loads import static_axle_loads
from model.variants import VARIANTS

VALUES = dict(DEFAULT_VALUES)
S_2, S_3, S_CH = VALUES["s_2"], VALUES["s_3"], VALUES["s_ch"]
L_LS = 0.5 * (S_3 - S_2)


@pytest.fixture(scope="module")
def state():
    return create_state()


def replaced(result, **changes):
    """A shallow copy of a result with some fields changed (a Result or a stand-in), without the original's caches."""
    out = copy.copy(result)
    out.extras = {}  # derived from the original's fields (e.g. its frames)
    for name, value in changes.items():
        setattr(out, name, value)
    return out


#: Simulation step of :func:`drive`: the frame times k/FPS lie on its grid, so
#: interpolating u at a frame time is exact and the road checks can be tight.
DRIVE_DT = 1.0 / (10 * FPS)


def drive(road, variant="9dof", speed=5.0, duration=3.0, dt=DRIVE_DT, nonlinear=False, labelled=None):
    """A result as the state builds it (the model driven with ``road.inputs``), any road kind and time step.

    Only the fields the schematic reads (dashboard.state.Result): parameters,
    t, u, variants (simulation, modes), order, speed, road, road_label.
    ``labelled`` (default: when nonlinear): keyed by side label, with
    ``label``/``nonlinear`` on the side, as the new Result; else by variant.
    """
    p = TruckParameters(m_Ls=100.0) if variant == "10dof" else TruckParameters()
    t = time_grid(duration, dt)
    u = road.inputs(t, speed, axle_positions(p))
    model = build_model(p, variant)
    sim = simulate_nonlinear(model, t, u) if nonlinear else simulate(model, t, u)
    vr = SimpleNamespace(variant=variant, model=model, simulation=sim, modes=model.modes())
    key = variant
    if nonlinear if labelled is None else labelled:
        key = f"{variant} nonlinear" if nonlinear else variant
        vr.label, vr.nonlinear = key, nonlinear
    return SimpleNamespace(parameters=p.values(), t=t, u=u, variants={key: vr}, order=(key, key),
                           speed=float(speed), road=road, road_label=type(road).__name__, extras={})


def rough(variant="9dof", nonlinear=True, **kw):
    """A run with lift-off and both stops: a 25 cm bump at 15 m/s."""
    return drive(Bump(0.25, 0.5, 0.5, start=3.0), variant, speed=15.0, nonlinear=nonlinear, **kw)


def _time_road():
    t = np.linspace(0.0, 3.0, 61)
    return TimeRoad(t, np.column_stack([0.05 * np.sin(3.0 * t), 0.04 * np.sin(2.0 * t + 1.0), 0.03 * np.cos(5.0 * t)]))


def _profile_road():
    x = np.linspace(-10.0, 25.0, 141)  # knots 0.25 m apart
    return ProfileRoad(x, 0.04 * np.sin(1.3 * x) + 0.02 * np.cos(3.1 * x))


#: Every road kind of model.road, as the dashboard may drive the model with it.
ROADS = {
    "bump": lambda: Bump(0.1, 1.0, 1.0, start=1.0),
    "random": lambda: RandomRoad("D", seed=3, length=60.0),
    "profile": _profile_road,
    "time": _time_road,
}


# -- static geometry ---------------------------------------------------------------
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_wheel_centres_at_minus_s(variant):
    d = drawing(TruckParameters(), variant)
    for i, s in enumerate((0.0, S_2, S_3), start=1):
        x, y = d.points(f"wheel {i}")
        assert x == pytest.approx([-s]) and y == pytest.approx([0.55])
        assert d.part(f"wheel {i}").radius == pytest.approx(0.55)
    x, y = d.points("road")
    assert np.all(y == 0.0)  # road at 0 at rest


def test_layout_of_the_bodies():
    d = drawing(VALUES, "9dof")
    x, y = d.points("chassis")
    assert sorted(set(np.round(-x, 9))) == pytest.approx([-1.3, S_3 + 1.3])
    assert sorted(set(y)) == pytest.approx([1.25, 1.55])
    x, y = d.points("cabin")
    assert sorted(set(np.round(-x, 9))) == pytest.approx([VALUES["s_cm1"] - 0.4, VALUES["s_cm2"] + 0.4])
    assert min(y) == pytest.approx(1.9) and max(y) == pytest.approx(3.3)
    x, y = d.points("seat")
    assert np.mean(-x) == pytest.approx(VALUES["s_seat"]) and min(y) == pytest.approx(2.3)
    colors = {p.name: p.color for p in d.parts if p.group == "bodies"}
    assert colors["seat"] != colors["cabin"] != colors["chassis"]
    styles = {g: s for g, _, s in GROUPS}
    assert styles["springs"]["line_color"] != styles["dampers"]["line_color"]
    # pivot on the chassis at s_p, between the beam ends
    x, y = d.points("beam pivot")
    assert np.mean(-x) == pytest.approx(0.5 * (S_2 + S_3))


def test_beam_only_for_variants_with_th_b():
    for name, spec in VARIANTS.items():
        d = drawing(VALUES, name)
        assert d.has("beam") == ("th_b" in spec.dofs), name
    x, y = drawing(VALUES, "9dof").points("beam")
    assert x == pytest.approx([-S_2, -S_3]) and y == pytest.approx([0.95, 0.95])


def test_independent_rear_springs_only_for_8dof():
    for name in VARIANTS:
        springs = drawing(VALUES, name).names("springs")
        independent = {"suspension 2: k_s2", "suspension 3: k_s3"} <= set(springs)
        leaf = {"leaf spring 2: k_Ls", "leaf spring 3: k_Ls"} <= set(springs)
        assert independent == (name == "8dof"), name
        assert leaf == (name != "8dof"), name
        assert "suspension 1: k_s1" in springs and "seat: k_seat" in springs


def test_dampers_drawn_only_where_damping():
    d = drawing({**VALUES, "c_t1": 0.0}, "9dof")
    assert "tire 1: k_t1" in d.names("tires")
    assert not any("c_t1" in n for n in d.names("dampers"))
    d = drawing({**VALUES, "c_t1": 500.0}, "9dof")
    assert any("c_t1" in n for n in d.names("dampers"))


def test_changing_s3_moves_wheel_3():
    d = drawing({**VALUES, "s_3": 5.0}, "9dof")
    assert d.points("wheel 3")[0] == pytest.approx([-5.0])
    assert d.points("beam")[0] == pytest.approx([-S_2, -5.0])
    assert d.points("wheel 2")[0] == pytest.approx([-S_2])


# -- kinematic rows ---------------------------------------------------------------------
@pytest.mark.parametrize("mag", [1.0, 3.0])
def test_chassis_bounce_row(mag):
    d = drawing(VALUES, "9dof")
    f = d.frame_vector(z_ch=0.1)
    for name in ("chassis", "pivot bracket", "beam pivot", "beam"):
        x, y = d.points(name, f, mag)
        assert y - d.points(name)[1] == pytest.approx(0.1 * mag), name
    for i in (1, 2, 3):
        assert d.points(f"wheel {i}", f, mag)[1] == pytest.approx([0.55])
    assert d.points("road", f, mag)[1] == pytest.approx(0.0)


def test_chassis_pitch_row():
    d = drawing(VALUES, "8dof")
    f = d.frame_vector(th_ch=0.01)
    x, y = d.points("chassis", f)
    assert y - d.points("chassis")[1] == pytest.approx((S_CH - (-x)) * 0.01)
    # the chassis end of suspension 3 moves like the chassis at s_3
    x, y = d.points("suspension 3: k_s3", f)
    assert y[-1] - d.points("suspension 3: k_s3")[1][-1] == pytest.approx((S_CH - S_3) * 0.01)


def test_beam_pitch_row_front_end_up():
    d = drawing(VALUES, "9dof")
    f = d.frame_vector(th_b=0.01)
    dy = d.points("beam", f)[1] - d.points("beam")[1]
    assert dy == pytest.approx([+L_LS * 0.01, -L_LS * 0.01])  # README conventions: the front end (wheel 2) moves +l_Ls·th_b
    assert d.points("beam pivot", f)[1] == pytest.approx(d.points("beam pivot")[1])
    assert d.points("chassis", f)[1] == pytest.approx(d.points("chassis")[1])


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_spring_ends_match_the_assembler(variant):
    """End rows of every drawn spring differ by the assembler's elongation row (same kinematics)."""
    p = TruckParameters(m_Ls=100.0) if variant == "10dof" else TruckParameters()
    d = drawing(p, variant)
    model = build_model(p, variant)
    n = d.n_dof
    checked = 0
    for label, row in model.matrices.deflections.items():
        name = next((nm for nm in d.names("springs") if nm.startswith(label + ":")), None)
        if name is None:
            continue
        idx = d.part(name).index
        diff = d.J[idx[-1], :n] - d.J[idx[0], :n]
        assert np.allclose(diff, row) or np.allclose(diff, -row), label
        checked += 1
    assert checked >= 5


def test_road_columns_move_only_the_road():
    d = drawing(VALUES, "8dof")
    f = d.frame_vector(u2=0.05)
    assert d.points("tire 2: k_t2", f)[1][0] == pytest.approx(0.05)  # contact end on the road
    assert d.points("wheel 2", f)[1] == pytest.approx([0.55])
    x, y = d.points("road", f)
    assert y[np.isclose(x, -S_2)] == pytest.approx([0.05])


# -- frames -------------------------------------------------------------------------------
def test_time_frames_follow_the_simulation(state):
    r = state.result
    name = r.order[1]
    d, fr = schematic_frames(r, name)
    sim = r.variants[name].simulation
    assert fr.values.dtype == np.float32 and np.all(np.isfinite(fr.values))
    assert fr.n == int(np.floor((sim.t[-1] - sim.t[0]) * FPS + 1e-9)) + 1 == 751
    assert fr.times == pytest.approx(np.arange(fr.n) / FPS)
    for k in (0, 37, 300, fr.n - 1):
        expected = [np.interp(fr.times[k], sim.t, sim[dof]) for dof in d.dofs]
        assert fr.values[k, : d.n_dof] == pytest.approx(expected, abs=1e-6, rel=1e-5)
        assert fr.values[k, d.n_dof : d.n_dof + 3] == pytest.approx(
            [np.interp(fr.times[k], r.t, r.u[:, i]) for i in range(3)], abs=1e-6)
    assert not fr.mode


def interpolation_bound(road, fr) -> float:
    """How far a straight line between profile points can be off the road: the largest midpoint deviation
    of the road itself over the profile's cells (exact for a locally quadratic road), times 1.5, plus float32."""
    x = fr.profile_x0 + fr.profile_dx * np.arange(fr.profile.size)
    h, mid = road.height_at(x), road.height_at(x[:-1] + 0.5 * fr.profile_dx)
    return 1.5 * float(np.max(np.abs(mid - 0.5 * (h[:-1] + h[1:])), initial=0.0)) + 1e-6


def test_road_samples_and_payload(state):
    r = state.result
    assert isinstance(r.road, DistanceRoad)  # the default road is the bump
    d, fr = schematic_frames(r, "9dof")
    assert d.road_s.size == N_ROAD_SAMPLES and d.n_cols == 9 + 3 + N_ROAD_SAMPLES
    assert set(axle_positions(r.parameters)) <= set(d.road_s)  # one sample under each axle
    k = int(np.argmax(fr.values[:, d.n_dof]))  # axle 1 on top of the bump
    road = fr.values[k, d.n_dof + 3 :]
    assert road == pytest.approx(r.road.height_at(r.speed * fr.times[k] - d.road_s), abs=interpolation_bound(r.road, fr))
    assert road.max() > 0.05
    # under each axle the drawn road is the input u_i
    x, y = d.points("road", fr.values[k].astype(float))
    for i, pos in enumerate((0.0, S_2, S_3)):
        assert np.interp(-pos, x[::-1], y[::-1]) == pytest.approx(fr.values[k, d.n_dof + i], abs=1e-4)
    assert fr.nbytes < 300_000, fr.nbytes  # 25 s run, the largest frame vector


def _road_heights(d, fr):
    """The drawn road polyline in every frame: x (vertices,) and heights (frames, vertices), magnification 1."""
    idx = d.part("road").index
    return d.x[idx], d.y0[idx][None, :] + fr.values.astype(float) @ d.J[idx].T


@pytest.mark.parametrize("kind", list(ROADS))
def test_drawn_road_under_each_axle_is_the_input(kind):
    """In every frame the drawn road under axle i is u_i, the input the model was driven with.

    For a distance road the drawn road comes from ``road.height_at`` (where
    model.road places the profile), the input from ``road.inputs``: if the two
    ever disagree about where the profile lies, or the schematic places its
    samples differently, this fails.  A time road is drawn through u1..u3.
    """
    road = ROADS[kind]()
    r = drive(road)
    d, fr = schematic_frames(r, "9dof")
    distance = isinstance(road, DistanceRoad)
    assert distance == (kind != "time")
    assert d.road_s.size == (N_ROAD_SAMPLES if distance else 0)
    assert fr.times == pytest.approx(frame_times(r.t)) and fr.n == 3 * FPS + 1

    x, y = _road_heights(d, fr)
    for i, s_i in enumerate(axle_positions(r.parameters)):
        under = np.flatnonzero(np.isclose(x, -s_i, rtol=0, atol=1e-12))
        assert under.size >= 1, f"no road vertex under axle {i + 1}"
        expected = np.interp(fr.times, r.t, r.u[:, i])
        assert np.ptp(expected) > 0.02, "the road must move under every axle for the check to mean anything"
        tolerance = interpolation_bound(road, fr) if distance else 1e-6  # distance roads: read from the sent profile
        for j in under:
            assert y[:, j] == pytest.approx(expected, abs=tolerance), f"{kind}: axle {i + 1}"
        # the tire's contact end sits on that road vertex
        contact = d.heights(fr.values[0].astype(float))[d.part(f"tire {i + 1}: k_t{i + 1}").index[0]]
        assert contact == pytest.approx(y[0, under[0]], abs=1e-6)


@pytest.mark.parametrize("kind", [k for k in ROADS if k != "time"])
def test_drawn_road_is_where_the_road_data_puts_it(kind):
    """Anchored in each road's own data, not in ``height_at``: axle i is at x = v·t − s_i.

    The test above compares two answers of model.road with each other; this
    one fails too if the whole profile moved (e.g. ``height_at`` shifted by a
    metre, the inputs with it).
    """
    road = ROADS[kind]()
    r = drive(road)
    d, fr = schematic_frames(r, "9dof")
    positions = axle_positions(r.parameters)
    x, y = _road_heights(d, fr)
    drawn = np.column_stack([y[:, np.flatnonzero(np.isclose(x, -s, rtol=0, atol=1e-12))[0]] for s in positions])
    x = r.speed * fr.times[:, None] - positions[None, :]  # where each axle is on the road
    if isinstance(road, Bump):
        lo, hi = road.extent
        top = (x >= lo + road.ramp_length + 1e-9) & (x <= hi - road.ramp_length - 1e-9)
        flat = (x <= lo - 1e-9) | (x >= hi + 1e-9)
        assert top.sum() >= 3 * 3 and flat.sum() >= 3 * 10
        assert drawn[top] == pytest.approx(road.height, abs=1e-6)
        assert drawn[flat] == pytest.approx(0.0, abs=1e-6)
    else:
        xs, zs = (road.x, road.z) if isinstance(road, ProfileRoad) else road.profile
        assert drawn == pytest.approx(np.interp(x, xs, zs), abs=1e-6)


def test_time_road_is_drawn_through_the_inputs():
    r = drive(_time_road(), duration=1.0)
    d = result_drawing(r, "9dof")
    assert d.road_s.size == 0 and d.n_cols == 12  # straight segments through u1..u3
    # a drawing with road samples needs a road with a profile in distance
    sampled = drawing(r.parameters, "9dof", road_samples=N_ROAD_SAMPLES)
    with pytest.raises(ValueError, match="no profile"):
        time_frames(r, "9dof", sampled)
    with pytest.raises(ValueError, match="road_samples"):
        drawing(r.parameters, "9dof", road_samples=3)


def test_long_run_is_strided(state):
    s = create_state(duration=60.0, dt=0.005)
    fr = time_frames(s.result, "8dof")
    assert fr.n == MAX_FRAMES and fr.times[0] == 0.0 and fr.times[-1] == pytest.approx(60.0)
    assert fr.dt == pytest.approx(60.0 / (MAX_FRAMES - 1))


def test_nan_never_reaches_the_frames(state):
    r = state.result
    u = r.u.copy()
    u[100:200, 1] = np.nan
    fr = time_frames(replaced(r, u=u), "9dof")
    assert np.all(np.isfinite(fr.values))
    d = result_drawing(r, "9dof")
    data = glyph_data(d, np.full(d.n_cols, np.nan), 3.0)
    assert all(np.all(np.isfinite(ys)) for ys in data["springs"]["ys"])


def _beam_walk(result, name="9dof"):
    labels = result.variants[name].modes.labels
    return next(i for i, lab in enumerate(labels) if "beam walk" in lab)


def test_mode_frames_one_cycle(state):
    r = state.result
    i = _beam_walk(r)
    d = result_drawing(r, "9dof", road=False)
    fr = mode_frames(r, "9dof", i, d)
    assert fr.mode and fr.n == MODE_PHASES and "beam walk" in fr.title and "Hz" in fr.title
    assert fr.times == pytest.approx(2 * np.pi * np.arange(MODE_PHASES) / MODE_PHASES)
    shape = r.variants["9dof"].modes.shapes[:, i]
    q = fr.values[:, : d.n_dof].astype(float)
    scale = np.max(np.abs(q)) / np.max(np.abs(shape))
    assert q == pytest.approx(scale * np.real(shape[None, :] * np.exp(1j * fr.times)[:, None]), abs=1e-5)
    # a closed cycle: frame N would be frame 0 again (cos/sin at 2π)
    assert np.real(shape * np.exp(2j * np.pi)) * scale == pytest.approx(q[0], abs=1e-5)
    moved = np.abs(q @ d.J[:, : d.n_dof].T).max()
    assert moved == pytest.approx(MODE_AMPLITUDE, rel=1e-4)
    th_b = fr.values[:, d.dofs.index("th_b")]
    assert np.ptp(th_b) > 0.01  # the beam pitches
    assert np.all(fr.values[:, d.n_dof :] == 0)  # flat road


# -- the view -------------------------------------------------------------------------------
def test_view_pushes_frames_and_player(state):
    v = SchematicView(state=state)
    assert v.drawing.variant == state.result.order[1]  # schematic_variant "B"
    assert v.player.end == v.frames.n - 1 and PLAYER_INTERVAL_MS <= 33
    # the play buttons run the frame slider in the browser: every one of them is bound to it
    root = pn.panel(v).get_root()
    clicks = [cb for m in root.references() for cb in m.js_event_callbacks.get("button_click", [])]
    assert len(clicks) == 3  # back, play, on
    assert all(cb.args["slider"] is v.player and "sync: false" in cb.code for cb in clicks)
    f = v.frames_source.data["f"]
    # per frame only the DOFs and u1..u3 travel; the road comes once, as a profile
    assert f.dtype == np.float32 and f.size == v.frames.n * (v.drawing.n_dof + 3)
    assert v.road_source.data["h"].size == v.frames.profile.size > 0
    assert v.meta_source.data["nframe"] == [v.frames.n] and v.meta_source.data["ncol"] == [v.drawing.n_cols]
    assert v.payload_bytes < 300_000
    # the pushed glyph heights are those of the current frame
    k = v.player.value
    ref = pad_glyph_data(glyph_data(v.drawing, v.frames.values[k].astype(float), state.magnification), glyph_capacity())
    for group, kind, _ in GROUPS:
        key = "y" if kind == "circle" else "ys"
        got, want = v.sources[group].data[key], ref[group][key]
        assert len(got) == len(want)
        if kind != "circle":
            for a, b in zip(got, want):
                assert np.allclose(a, b)


def test_view_rebuilds_on_parameter_change():
    s = create_state()
    v = SchematicView(state=s)
    assert v.drawing.points("wheel 3")[0] == pytest.approx([-S_3])
    s.set_value("s_3", 5.0)
    assert v.drawing.points("wheel 3")[0] == pytest.approx([-5.0])
    wheels = v.sources["wheels"].data
    assert wheels["x"][wheels["name"].index("wheel 3")] == pytest.approx(-5.0)
    assert max(v.box_source.data["x"]) - min(v.box_source.data["x"]) == pytest.approx(5.0 + 4.0)


def test_view_variant_toggle():
    s = create_state()
    v = SchematicView(state=s)
    drawn = lambda group: [n for n in v.sources[group].data["name"] if n]  # noqa: E731  (padding has no name)
    assert v.drawing.has("beam") and len(drawn("beam")) == 1
    assert v.toggle.labels == ["A: 8dof", "B: 9dof"] and v.toggle.active == 1  # B, the walking beam, is drawn
    v.toggle.active = 0  # a click on A
    assert s.schematic_variant == "A" and v.drawing.variant == "8dof"
    assert not v.drawing.has("beam") and len(drawn("beam")) == 0
    assert len(v.sources["beam"].data["xs"]) == 1  # the source keeps its length: BokehJS crashes on a shrinking one
    s.schematic_variant = "B"
    assert v.toggle.active == 1 and v.drawing.has("beam")


def test_view_mode_and_back():
    s = create_state()
    v = SchematicView(state=s)
    time_n, time_title = v.frames.n, v.figure.title.text
    i = _beam_walk(s.result)
    s.selected_mode = ("9dof", i)
    assert v.frames.mode and v.player.end == MODE_PHASES - 1
    assert "beam walk" in v.figure.title.text and v.meta_source.data["mode"] == [1]
    s.selected_mode = ("9dof", 99)  # not a mode: the time response, no crash
    assert not v.frames.mode
    s.selected_mode = ("9dof", i)
    s.selected_mode = None
    assert not v.frames.mode and v.frames.n == time_n and v.figure.title.text == time_title
    # a mode of the other variant is drawn as that variant; picking a variant returns to its time response
    s.selected_mode = ("8dof", 0)
    assert v.drawing.variant == "8dof" and v.frames.mode
    assert s.schematic_variant == "A" and v.toggle.active == 0  # the toggle shows what is drawn
    v.toggle.active = 1
    assert s.selected_mode is None and v.drawing.variant == "9dof" and not v.frames.mode
    # as the modes table sets them: both at once
    with param.parameterized.batch_call_watchers(s):
        s.schematic_variant = "A"
        s.selected_mode = ("8dof", 1)
    assert v.drawing.variant == "8dof" and v.frames.mode and "mode 2" in v.figure.title.text


def test_empty_when_no_result():
    s = create_state(variant_a="10dof")  # m_Ls = 0 is rejected for 10dof: no result
    assert s.result is None
    v = SchematicView(state=s)
    assert v.drawing is None and v.frames is None
    assert all(not any(src.data["name"]) for src in v.sources.values())  # only invisible padding
    assert v.player.end >= 1
    pn.panel(v).get_root()


def test_builds_a_bokeh_model():
    v = SchematicView(state=create_state())
    root = pn.panel(v).get_root()
    assert root is not None
    callbacks = [cb for m in root.references() for cb in getattr(m, "js_property_callbacks", {}).get("change:value", [])]
    assert len(callbacks) >= 2  # player and magnification slider
    assert all("frames" in cb.args and "player" in cb.args for cb in callbacks)


def test_callback_is_one_file_with_list_arguments():
    v = SchematicView(state=create_state())
    assert v.callback_args["multi"] == [v.sources[g] for g, kind, _ in GROUPS if kind != "circle"]
    assert v.callback_args["flat"] == [v.sources[g] for g, kind, _ in GROUPS if kind == "circle"]
    assert "for (const src of multi)" in ANIMATE_JS and "for (const src of flat)" in ANIMATE_JS


# the view's callback as BokehJS runs it: a function of its named args, each model with .data and .change.emit()
_RUN_CALLBACK = """([objs, names, body]) => {
    for (const o of Object.values(objs).flat()) { o.change = {emit() {}}; }
    new Function(...names, body)(...names.map((n) => objs[n]));
    return objs;
}"""


def run_js(page, v, k, mag):
    """Run the view's JS callback in Chromium for frame ``k`` (plain objects for the models): glyph data by group, label."""
    def data(src):
        return {key: val.tolist() if isinstance(val, np.ndarray) else [x.tolist() if isinstance(x, np.ndarray) else x for x in val]
                for key, val in src.data.items()}

    plain = {"player": {"value": k}, "slider": {"value": mag}, "label": {"text": ""}}
    objs = {name: plain[name] if name in plain else [{"data": data(s)} for s in value] if isinstance(value, list)
            else {"data": data(value)} for name, value in v.callback_args.items()}
    out = page.evaluate(_RUN_CALLBACK, [objs, list(objs), ANIMATE_JS])
    where = {id(src): (name, i) for name in ("multi", "flat") for i, src in enumerate(v.callback_args[name])}
    return {g: out[where[id(v.sources[g])][0]][where[id(v.sources[g])][1]]["data"] for g, _, _ in GROUPS}, out["label"]["text"]


def test_browser_callback_matches_python(state, page):
    """The JS heights equal the Python ones."""
    v = SchematicView(state=state)
    assert v.drawing.road_s.size == N_ROAD_SAMPLES  # the bump: road profile drawn
    k, mag = 52, 7.5
    got, label = run_js(page, v, k, mag)
    assert label == f"t = {k / FPS:.2f} s"
    ref = pad_glyph_data(glyph_data(v.drawing, v.frames.values[k].astype(float), mag), glyph_capacity())
    for group, kind, _ in GROUPS:
        key = "y" if kind == "circle" else "ys"
        assert len(got[group][key]) == len(ref[group][key])
        assert all(np.allclose(a, b, atol=1e-5) for a, b in zip(got[group][key], ref[group][key])), group


# -- flags: tire contact and bump stops (issue 8) ------------------------------------------
def _expected_flags(r, fr):
    """The flags from the result itself: its contact1..3, F_bs1..3 and F_t1..3 at the frame times (grid samples)."""
    sim = next(iter(r.variants.values())).simulation
    j = np.rint(fr.times / DRIVE_DT).astype(int)
    assert sim.t[j] == pytest.approx(fr.times, abs=1e-9)
    nonlinear = "contact1" in set(sim)  # (a linear result raises ValueError on an unknown name)
    at = {n: sim[n][j] for n in [f"{q}{i}" for q in ("contact", "F_bs", "F_t")[0 if nonlinear else 2:] for i in (1, 2, 3)]}
    static = static_axle_loads(sim.model).forces
    contact = [at[f"contact{i}"] if nonlinear else np.ones(fr.n) for i in (1, 2, 3)]
    pull = [np.zeros(fr.n) if nonlinear else (static[i - 1] + at[f"F_t{i}"] <= 0) for i in (1, 2, 3)]
    stop = [np.sign(at[f"F_bs{i}"]) if nonlinear else np.zeros(fr.n) for i in (1, 2, 3)]
    return np.column_stack(contact + pull + stop)


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("labelled", [True, False])
def test_flags_are_the_results_contact_and_stops(variant, labelled):
    r = rough(variant, labelled=labelled)  # keyed by side label (the new Result) or by variant (the old)
    assert ((key := r.order[0]) == f"{variant} nonlinear") == labelled
    d, fr = schematic_frames(r, key)
    assert d.variant == variant and fr.nonlinear and fr.title.startswith(key + ":")
    assert fr.flags.dtype == np.float32 and fr.flags.shape == (fr.n, len(FLAG_COLUMNS)) and np.all(np.isfinite(fr.flags))
    assert fr.flags == pytest.approx(_expected_flags(r, fr), abs=1e-9)
    # the run means something: every wheel leaves the road, both stops engage, and it all lands again
    assert np.all((fr.flags[:, :3] == 0).any(axis=0)) and fr.flags[-1, :3].tolist() == [1, 1, 1]
    assert (fr.flags[:, 6:] > 0).any() and (fr.flags[:, 6:] < 0).any()
    for i, s_i in enumerate(axle_positions(r.parameters), start=1):  # a block on the chassis above each axle, moving with it
        part, dy = d.part(f"bump stop {i}"), d.J[d.part(f"bump stop {i}").index] @ d.frame_vector(z_ch=1.0, th_ch=0.01)
        assert part.role == "stop" and part.axle == i and d.y0[part.index].min() > 1.1  # above the wheel's top at rest
        assert dy == pytest.approx(1.0 + 0.01 * (r.parameters["s_ch"] - s_i))


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("kind", list(ROADS))
def test_every_variant_and_road(variant, kind):
    for nonlinear in (False, True):
        r = drive(ROADS[kind](), variant, speed=10.0, nonlinear=nonlinear)
        d, fr = schematic_frames(r, r.order[1])
        assert np.all(np.isfinite(fr.values)) and np.all(np.isfinite(fr.flags)) and fr.nonlinear == nonlinear
        assert fr.flags == pytest.approx(_expected_flags(r, fr), abs=1e-9)
        k = int(np.argmin(fr.flags[:, :3].sum(axis=1)))
        data = glyph_data(d, fr.values[k].astype(float), 5.0, fr.flags[k])
        assert all(np.all(np.isfinite(a)) for g in data.values() for a in g.get("ys", [g.get("y")]))


def test_linear_run_is_always_in_contact():
    r = rough(nonlinear=False)
    d, fr = schematic_frames(r, "9dof")
    assert not fr.nonlinear and np.all(fr.flags[:, :3] == 1) and np.all(fr.flags[:, 6:] == 0)
    assert fr.flags == pytest.approx(_expected_flags(r, fr), abs=1e-9)
    assert fr.flags[:, 3:6].any()  # where the linear tire pulls on the road it is marked
    assert np.all(mode_frames(r, "9dof", 0).flags == [1, 1, 1, 0, 0, 0, 0, 0, 0])  # a mode: on the road, stops free


def test_browser_callback_shows_flight_and_stops(page):
    """In Chromium: a frame with a wheel in flight, one with each stop engaged, one where a linear tire pulls."""
    v = SchematicView(state=(s := create_state()))
    s.result = rough()
    assert v.frames.nonlinear and v.toggle.labels == ["A: 9dof nonlinear", "B: 9dof nonlinear"]
    assert v.flags_source.data["g"].size == v.frames.n * len(FLAG_COLUMNS) and v.payload_bytes < 300_000
    g = v.frames.flags
    frames = {"flight": int(np.flatnonzero(g[:, 0] == 0)[0]), "compression": int(np.flatnonzero(g[:, 6:].max(1) > 0)[0]),
              "rebound": int(np.flatnonzero(g[:, 6:].min(1) < 0)[0])}
    for what, k in frames.items():
        got, _ = run_js(page, v, k, 3.0)
        ref = pad_glyph_data(glyph_data(v.drawing, v.frames.values[k].astype(float), 3.0, g[k]), glyph_capacity())
        for group in ("wheels", "tires", "dampers", "stops"):
            col = "line" if group == "wheels" else "color"
            assert got[group][col] == ref[group][col] and np.allclose(got[group]["alpha"], ref[group]["alpha"]), (what, group)
        w, t, st = got["wheels"], got["tires"], got["stops"]
        for i in (1, 2, 3):
            off, stop = g[k, i - 1] == 0, g[k, i + 5]
            assert (w["line"][w["name"].index(f"wheel {i}")] == STATE_COLORS["flight"]) == off
            assert t["alpha"][t["name"].index(f"tire {i}: k_t{i}")] == (0.0 if off else 1.0)
            want = STATE_COLORS["compression"] if stop > 0 else STATE_COLORS["rebound"] if stop < 0 else STATE_COLORS["stop"]
            assert st["color"][st["name"].index(f"bump stop {i}")] == want
    s.result = rough(nonlinear=False)  # the linear run, keyed by variant: the tire pulls, in magenta
    k = int(np.flatnonzero(v.frames.flags[:, 3])[0])
    got, _ = run_js(page, v, k, 3.0)
    assert got["wheels"]["line"][got["wheels"]["name"].index("wheel 1")] == STATE_COLORS["pull"]
    assert got["tires"]["alpha"][got["tires"]["name"].index("tire 1: k_t1")] == 1.0


def test_glyph_sources_keep_their_length_across_variants():
    """Padded glyph data has the same length per group for every variant (BokehJS crashes when a source shrinks),
    and the padding is invisible and inert: no vertices, alpha 0, role 0 (no flag restyles it)."""
    from model import PARAMETER_SPECS, VARIANT_NAMES

    capacity = glyph_capacity()
    values = {spec.name: spec.default for spec in PARAMETER_SPECS}
    lengths = set()
    for variant in VARIANT_NAMES:
        raw = glyph_data(drawing(values, variant))
        padded = pad_glyph_data(raw, capacity)
        lengths.add(tuple((group, len(d["vi"])) for group, d in padded.items()))
        for group, d in padded.items():
            n = len(raw[group]["vi"])
            assert all(len(column) == capacity[group] for column in d.values()), (variant, group)
            assert list(d["name"][:n]) == list(raw[group]["name"])  # the real parts first, unchanged
            assert np.all(np.asarray(d["alpha"][n:]) == 0) and np.all(np.asarray(d["ro"][n:]) == 0)
            if "xs" in d:
                assert all(len(xs) == 0 for xs in d["xs"][n:])
            else:
                assert np.all(np.isnan(d["x"][n:]))
    assert len(lengths) == 1, lengths
    assert capacity["beam"] >= 1 and len(glyph_data(drawing(values, "8dof"))["beam"]["vi"]) == 0  # 8dof: no beam, padded


def test_a_slider_the_drawn_side_does_not_read_sends_nothing_and_frames_stay_true():
    """The side view draws side B (9dof): k_s2 (8dof's rear suspension only) leaves its solve and drawing as they
    are, so nothing is pushed; k_Ls (the walking beam) redraws.  Either way the frames shown are the result's."""
    from dashboard.views.schematic.frames import schematic_frames

    state = create_state()
    view = SchematicView(state=state)
    assert view.variant == state.result.order[1] == "9dof"
    pushes = view._pushes
    state.values = {**state.values, "k_s2": 1.3 * state.values["k_s2"]}
    assert view._pushes == pushes
    np.testing.assert_array_equal(view.frames.values, schematic_frames(state.result, view.variant)[1].values)
    before = view.frames.values.copy()
    state.values = {**state.values, "k_Ls": 1.3 * state.values["k_Ls"]}
    assert view._pushes == pushes + 1
    np.testing.assert_array_equal(view.frames.values, schematic_frames(state.result, view.variant)[1].values)
    assert not np.array_equal(view.frames.values, before)


def test_a_results_drawing_is_built_once_per_design_and_read_only():
    """A speed change draws with the same (shared) drawing; another design gets its own, equal to a fresh build."""
    slow, fast = drive(Bump(), speed=4.0, duration=1.0), drive(Bump(), speed=9.0, duration=1.0)
    shared = result_drawing(slow, "9dof")
    assert result_drawing(fast, "9dof") is shared
    from model.system import same_content

    fresh = drawing(slow.parameters, "9dof", road_samples=N_ROAD_SAMPLES)
    assert same_content(shared, fresh) and shared.y0.size > 100
    with pytest.raises(ValueError, match="read-only"):
        shared.y0[0] = 1.0
    moved = SimpleNamespace(**{**vars(slow), "parameters": {**slow.parameters, "s_3": slow.parameters["s_3"] + 0.3}})
    other = result_drawing(moved, "9dof")
    assert other is not shared and other.variant == shared.variant
    assert not np.array_equal(other.x, shared.x)  # the geometry is read from the design (the rear axle moved)
