"""Sessions share a solve of the same settings (dashboard.shared_solves): the same numbers, solved once."""

from __future__ import annotations

import numpy as np
import pytest

from dashboard.shared_solves import SOLVE_INPUTS, SharedSolves, shared_model, shared_parameters, shared_solves, solve_key
from dashboard.state import create_state
from model import TruckParameters, build_model


@pytest.fixture(autouse=True)
def _fresh_cache():
    shared_solves.clear()
    yield
    shared_solves.clear()


def _traces(result) -> dict:
    return {(label, name): np.array(vr.simulation[name]) for label, vr in result.variants.items() for name in vr.model.dofs}


def test_the_key_holds_every_setting_a_solve_depends_on():
    """recompute runs when one of these changes; each of them (and only the values besides) is in the key."""
    state = create_state()
    depends = {dep.name for dep in state.param.method_dependencies("recompute")}
    assert depends - {"values", "road_csv"} <= set(SOLVE_INPUTS)
    key = solve_key(state)
    for name in depends - {"values", "road_csv"}:
        assert getattr(state, name) in key
    assert tuple(sorted(state.values.items())) in key


def test_sessions_with_the_same_settings_share_one_solve_with_the_numbers_of_their_own():
    first = create_state()
    second = create_state()
    assert second.result is first.result  # solved once
    assert second.result.compute_ms == first.result.compute_ms > 0  # the solve's own time, not a lookup's
    shared = _traces(first.result)
    shared_solves.clear()
    own = create_state()  # solved afresh
    assert own.result is not first.result
    assert np.array_equal(own.result.t, first.result.t) and np.array_equal(own.result.u, first.result.u)
    mine = _traces(own.result)
    assert mine.keys() == shared.keys() and all(np.array_equal(mine[k], shared[k]) for k in mine)


def test_a_changed_setting_is_its_own_solve_and_then_shared_in_turn():
    first, second = create_state(), create_state()
    second.speed = first.speed + 3.0
    assert second.result is not first.result and second.result.speed == first.speed + 3.0
    third = create_state(speed=first.speed + 3.0)
    assert third.result is second.result
    values = dict(first.values)
    values["k_t1"] = values["k_t1"] * 1.1
    first.values = values
    assert first.result is not second.result and first.result is not third.result
    assert first.result.parameters["k_t1"] == pytest.approx(values["k_t1"])


def test_a_rejected_setting_is_not_kept_and_the_last_result_stays():
    state = create_state()
    before = state.result
    values = dict(state.values)
    values["s_3"] = values["s_2"] - 0.5  # the second rear axle ahead of the first: the model refuses it
    state.values = values
    assert state.error and state.result is before
    other = create_state()
    other.values = values
    assert other.error and other.result is before  # refused again, not looked up


def test_an_uploaded_road_file_is_solved_by_its_own_session():
    class Uploaded:  # any road object: it is its session's own
        pass

    state = create_state()
    state.road_csv = Uploaded()
    assert solve_key(state) is None
    solves = SharedSolves()
    calls = []
    for _ in range(2):
        solves.solve(None, lambda: calls.append(1) or type("R", (), {})())
    assert len(calls) == 2 and solves.hits == 0


def test_only_the_last_few_solves_are_kept():
    solves = SharedSolves(size=2)
    made = []

    def solve():
        made.append(object())

        class Result:
            compute_ms = 0.0
        return Result()

    a = solves.solve("a", solve)
    solves.solve("b", solve)
    assert solves.solve("a", solve) is a  # a hit, and now the most recent
    solves.solve("c", solve)  # evicts b, the least recently used
    assert solves.solve("a", solve) is a and len(made) == 3
    solves.solve("b", solve)
    assert len(made) == 4 and solves.hits == 2


def test_sessions_sharing_a_solve_share_its_side_view_frames():
    from dashboard.views.schematic import SchematicView

    first, second = create_state(), create_state()
    one, two = SchematicView(state=first), SchematicView(state=second)
    assert two.frames is one.frames and two.drawing is one.drawing  # made once, for the shared result
    second.speed = first.speed + 2.0
    assert two.frames is not one.frames and two.frames.speed == second.speed != one.frames.speed


def test_shared_model_is_one_object_per_design_and_equals_a_fresh_build():
    base, other = TruckParameters(), TruckParameters(k_Ls=1.5 * TruckParameters().k_Ls)
    first = shared_model(base, "9dof")
    assert shared_model(TruckParameters(), "9dof") is first  # equal values: the same model
    assert shared_model(other, "9dof") is not first and shared_model(base, "8dof") is not first
    fresh = build_model(base, "9dof")
    assert first.equivalent(fresh) and fresh.equivalent(first)
    np.testing.assert_array_equal(first.A, fresh.A)
    assert not shared_model(other, "9dof").equivalent(fresh)


def test_shared_parameters_are_validated_read_only_and_one_object_per_set_of_values():
    values = TruckParameters().values()
    shared = shared_parameters(values)
    assert shared_parameters(dict(reversed(list(values.items())))) is shared  # the same values: the same object
    assert shared.values() == values
    with pytest.raises(TypeError, match="k_t1"):
        shared.k_t1 = 2e6  # shared by every caller: read-only
    changed = shared.updated(k_t1=2e6)  # a copy can be changed
    changed.k_t1 = 2.5e6
    assert shared.k_t1 == values["k_t1"]
    assert shared_parameters(changed.values()) is not shared
    for _ in range(2):  # invalid values raise every time, with the constructor's message
        with pytest.raises(ValueError, match=r"k_t1 must be in"):
            shared_parameters({**values, "k_t1": -1.0})
