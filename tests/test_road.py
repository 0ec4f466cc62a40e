"""The road objects: one placement rule (axle 1 at x = v·t, axle i at v·t − s_i) for every kind."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from model import Bump, DistanceRoad, ProfileRoad, RandomRoad, Road, TimeRoad, TruckParameters, axle_positions, load_road_csv
from model.roughness import iso8608_profile

POSITIONS = axle_positions(TruckParameters())


def _distance_roads():
    x = np.linspace(-5.0, 60.0, 400)
    return {
        "bump": Bump(0.1, 1.0, 1.0, start=6.0),
        "random": RandomRoad("D", seed=3, length=200.0),
        "profile": ProfileRoad(x, 0.03 * np.sin(x / 2.0) + 0.01 * np.cos(x / 0.7)),
    }


@pytest.mark.parametrize("kind", ["bump", "random", "profile"])
def test_distance_roads_follow_one_placement_rule(kind):
    """u_i(t) = height_at(v·t − s_i) for every distance road, so axle i sees axle 1's road s_i/v later."""
    road = _distance_roads()[kind]
    assert isinstance(road, DistanceRoad) and isinstance(road, Road)
    v = 6.0
    t = np.linspace(0.0, 8.0, 4001)
    u = road.inputs(t, v, POSITIONS)
    assert u.shape == (t.size, 3)
    for i, s in enumerate(POSITIONS):
        np.testing.assert_allclose(u[:, i], road.height_at(v * t - s), rtol=0, atol=1e-15)
        # the same road s_i/v later (an independent statement of the delay)
        later = road.inputs(t + s / v, v, POSITIONS)[:, i]
        np.testing.assert_allclose(later, u[:, 0], rtol=0, atol=1e-12)


def test_bump_start_and_shape():
    """Axle 1 meets a bump at t = start/v and leaves it length/v later; its height reaches `height`."""
    bump = Bump(0.12, 0.8, 1.5, start=4.0)
    v = 5.0
    t = np.linspace(0, 4, 40001)
    u1 = bump.inputs(t, v, POSITIONS)[:, 0]
    on = t[u1 > 0]
    assert on[0] == pytest.approx(4.0 / v, abs=2e-4)
    assert on[-1] == pytest.approx((4.0 + bump.length) / v, abs=2e-4)
    assert u1.max() == pytest.approx(0.12, rel=1e-9)
    assert bump.extent == (4.0, 4.0 + 0.8 * 2 + 1.5)
    # half-cosine ramp: mid-ramp height is exactly half the plateau
    assert bump.height_at(4.4) == pytest.approx(0.06, rel=1e-12)


def test_random_road_is_one_road_at_every_speed():
    """The same seed and length give the same profile whatever the speed; it is iso8608_profile shifted to `start`."""
    road = RandomRoad("C", seed=11, length=300.0, start=-20.0)
    s, z = iso8608_profile("C", 300.0, 0.05, seed=11)
    x, zr = road.profile
    np.testing.assert_allclose(x, s - 20.0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(zr, z)
    for v in (3.0, 12.0):
        t = np.linspace(0.0, 10.0, 2001)
        u = road.inputs(t, v, POSITIONS)
        np.testing.assert_allclose(u[:, 0], np.interp(v * t, s - 20.0, z), rtol=0, atol=1e-15)
    assert dataclasses.replace(road, seed=12).height_at(5.0) != road.height_at(5.0)


def test_random_road_refuses_to_run_off_its_profile():
    """A run longer than the profile raises ValueError naming `length`, not a silent flat road."""
    road = RandomRoad("C", seed=1, length=100.0)
    t = np.linspace(0.0, 10.0, 101)
    road.inputs(t, 8.0, POSITIONS)  # 80 m: fits in -20..80 m
    with pytest.raises(ValueError, match="length"):
        road.inputs(t, 20.0, POSITIONS)  # 200 m
    with pytest.raises(ValueError, match="dx"):
        RandomRoad("C", dx=0.2)  # Nyquist 2.5 < 2.83 cycles/m
    with pytest.raises(ValueError, match="road_class"):
        RandomRoad("Z")


def test_time_road_is_speed_independent():
    """A time-history road interpolates its samples and has no profile."""
    road = TimeRoad([0.0, 1.0, 2.0], [[0, 0, 0], [0.1, 0.05, 0.0], [0, 0, 0.02]])
    assert not isinstance(road, DistanceRoad)
    t = np.linspace(0, 2, 21)
    np.testing.assert_array_equal(road.inputs(t, 3.0, POSITIONS), road.inputs(t, 30.0, POSITIONS))
    np.testing.assert_allclose(road.inputs(t)[:, 1], np.interp(t, [0, 1, 2], [0, 0.05, 0]), rtol=0, atol=1e-15)


def test_csv_gives_the_matching_road_kind():
    """A 2-column CSV is a ProfileRoad, a 4-column CSV a TimeRoad."""
    assert isinstance(load_road_csv(b"distance,height\n0,0\n1,0.1\n2,0\n"), ProfileRoad)
    assert isinstance(load_road_csv(b"t,u1,u2,u3\n0,0,0,0\n1,0.1,0,0\n"), TimeRoad)


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: Bump(height=2.0), "bump height"),
        (lambda: Bump(ramp_length=0.0), "ramp_length"),
        (lambda: Bump(plateau_length=-1.0), "plateau_length"),
        (lambda: ProfileRoad([0.0, 1.0, 1.0], [0.0, 0.1, 0.2]), "increasing"),
        (lambda: ProfileRoad([0.0, 1.0], [0.0, np.nan]), "finite"),
        (lambda: TimeRoad([0.0, 1.0], [[0, 0, 0]]), "shape"),
        (lambda: Bump().inputs(np.linspace(0, 1, 5), -3.0, POSITIONS), "speed"),
        (lambda: Bump().inputs(np.linspace(0, 1, 5), 3.0, [0.0, 1.0]), "positions"),
    ],
)
def test_bad_roads_name_the_argument(make, name):
    """Every bad road argument raises ValueError naming it."""
    with pytest.raises(ValueError, match=name):
        make()


def test_speed_message_states_the_range():
    """The one validation layer words a rejected value the same way everywhere: name, range, unit, value."""
    with pytest.raises(ValueError, match=r"speed must be in \(0, 100\] m/s; got -3"):
        Bump().inputs(np.linspace(0, 1, 5), -3, POSITIONS)


def test_random_road_response_takes_the_road_object():
    """random_road_response(model, RandomRoad) equals the same class and band given as values."""
    from model import build_model, random_road_response

    m = build_model(TruckParameters(), "8dof")
    road = RandomRoad("D", seed=5, n_min=0.02, n_max=2.0)
    a = random_road_response(m, road, 12.0)
    b = random_road_response(m, "D", 12.0, n_min=0.02, n_max=2.0)
    assert a.a_w == b.a_w and np.array_equal(a.dlc, b.dlc)
    with pytest.raises(ValueError, match="n_min"):
        random_road_response(m, road, 12.0, n_min=0.05)
