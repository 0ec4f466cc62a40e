"""Friction on a random road by Gaussian closure (model/closure.py, random_road_response(friction=True)).

The references are independent of the closure's code:
- the second-order equations Z(ω)·Q = (K_u + jωC_u)·e^(−jωτ) with
  Z = −ω²M + jωC + K + Σ_j r_j r_jᵀ·c_e·jω/(jω − k_e) (EQUIVALENT.md), solved
  directly at every point of a dense grid, checks that the coefficients
  returned are the closure's fixed point and that the outputs are those of
  that equivalent model;
- the analytic limits: no friction is the linear model; a friction element
  that hardly slides is a spring of rate F_f/β;
- the time domain: simulate_nonlinear with friction only, several seeds;
- the batch (Study) path against the single-model path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from model import (
    RandomRoad,
    TruckParameters,
    axle_positions,
    build_model,
    random_road_response,
    ride_comfort,
    simulate_nonlinear,
    time_grid,
)
from model.batch import DesignBatch, design_values
from model.batch_spectral import batch_road_sigma
from model.closure import EquivalentSystem, FrictionClosureError, solve_closure
from model.roughness import ISO8608_N_MAX, ISO8608_N_MIN, road_psd


def params_for(variant: str, **changes) -> TruckParameters:
    if variant == "10dof":
        changes.setdefault("m_Ls", 100.0)
    return TruckParameters(**changes)


def direct_statistics(model, friction, road_class, speed, n_grid=60_000):
    """σ_δ̇ and E[G·δ̇] of each friction element, and r.m.s. F_t1..3, a_z_s, from Z(ω) solved point by point."""
    f = np.geomspace(speed * ISO8608_N_MIN, speed * ISO8608_N_MAX, n_grid)
    w = 2 * np.pi * f
    rows = [e for e in model.matrices.nonlinear if e.kind == "friction"]
    R = np.array([e.row for e in rows])
    D = friction.c_e[None, :] * 1j * w[:, None] / (1j * w[:, None] - friction.k_e[None, :])
    Z = -(w**2)[:, None, None] * model.M + 1j * w[:, None, None] * model.C + model.K
    Z = Z + np.einsum("jn,fj,jm->fnm", R, D, R)
    tau = axle_positions(model.values) / speed
    U = np.exp(-1j * w[:, None] * tau[None, :])  # (n_f, 3): one profile, axle i delayed by τ_i
    rhs = np.einsum("nr,fr->fn", model.matrices.K_u, U) + 1j * w[:, None] * np.einsum("nr,fr->fn", model.matrices.C_u, U)
    Q = np.linalg.solve(Z, rhs[..., None])[..., 0]
    delta = Q @ R.T
    rate = 1j * w[:, None] * delta
    G = D * delta
    psd = road_psd(road_class, f / speed) / speed
    integrate = lambda y: np.trapezoid(y * psd, f)
    sigma = np.sqrt(integrate(np.abs(rate.T) ** 2))
    cross = integrate(np.real(G * np.conj(rate)).T)
    tires = []
    for axle, (J, k, c) in enumerate(model.matrices.tires):
        zw = Q @ J
        tires.append(math.sqrt(integrate(np.abs(k * (U[:, axle] - zw) + c * 1j * w * (U[:, axle] - zw)) ** 2)))
    seat = model.dofs.index("z_s")
    a_seat = math.sqrt(integrate(np.abs(w**2 * Q[:, seat]) ** 2))
    return sigma, cross, np.array(tires), a_seat


@pytest.mark.parametrize("variant, road_class, speed", [("9dof", "C", 10.0), ("8dof", "D", 5.0), ("10dof", "C", 15.0)])
def test_coefficients_are_the_closure_fixed_point_of_the_equivalent_model(variant, road_class, speed):
    model = build_model(params_for(variant), variant)
    r = random_road_response(model, road_class, speed, friction=True)
    fr = r.friction
    sigma, cross, tires, a_seat = direct_statistics(model, fr, road_class, speed)
    force = np.array([e.values[0] for e in model.matrices.nonlinear if e.kind == "friction"])
    beta = np.array([e.values[1] for e in model.matrices.nonlinear if e.kind == "friction"])
    k_expected = -math.sqrt(2 / math.pi) * sigma / beta
    c_expected = (force - math.sqrt(2 / math.pi) * cross / sigma) / beta
    # seen 1e-6 .. 1.1e-5: the quadratures of the two grids
    np.testing.assert_allclose(fr.k_e, k_expected, rtol=3e-5)
    np.testing.assert_allclose(fr.c_e, c_expected, rtol=3e-5)
    np.testing.assert_allclose(fr.rate_rms, sigma, rtol=3e-5)
    np.testing.assert_allclose(r.tire_rms, tires, rtol=3e-5)
    np.testing.assert_allclose(r.rms["a_z_s"], a_seat, rtol=3e-5)
    assert 5 <= fr.iterations <= 40
    assert np.all(fr.k_e < 0) and np.all(fr.c_e > 0)
    # between the two regimes: pre-sliding spring F/β and sliding, whose closure limit is F/(2β)
    assert np.all((fr.c_e < force / beta) & (fr.c_e > 0.5 * force / beta))


@pytest.mark.parametrize("variant", ["8dof", "9dof-paper", "9dof", "10dof"])
def test_without_friction_force_the_closure_is_the_linear_model(variant):
    model = build_model(params_for(variant, F_f=0.0, T_piv=0.0), variant)
    linear = random_road_response(model, "C", 12.0)
    closed = random_road_response(model, "C", 12.0, friction=True)
    for name in linear.rms:
        assert closed.rms[name] == pytest.approx(linear.rms[name], rel=1e-12)
    assert closed.a_w == pytest.approx(linear.a_w, rel=1e-12)
    assert closed.friction.iterations == 0 and np.all(closed.friction.c_e == 0)


def test_friction_that_hardly_slides_is_a_spring_of_rate_F_over_beta():
    # k_e = −√(2/π)·σ_δ̇/β → 0 for a long transition β on a smooth road: the Maxwell element
    # c_e·jω/(jω − k_e) is then the spring c_e = F/β wherever |k_e| ≪ ω (here 0.2 1/s, the band's ω ≥ 0.35)
    force, beta = 2000.0, 0.1
    with_friction = build_model(TruckParameters(F_f=force, beta_f=beta), "8dof")
    base = TruckParameters()
    stiffer = build_model(TruckParameters(k_s2=base.k_s2 + force / beta, k_s3=base.k_s3 + force / beta), "8dof")
    closed = random_road_response(with_friction, "A", 5.0, friction=True)
    spring = random_road_response(stiffer, "A", 5.0)
    assert closed.friction.c_e == pytest.approx(np.full(2, force / beta), rel=2e-4)  # seen 7e-5
    assert np.abs(closed.friction.k_e).max() < 0.25
    for name in ("F_t2", "F_t3", "a_z_s", "z_ch"):  # seen 3e-5 .. 1.3e-4
        assert closed.rms[name] == pytest.approx(spring.rms[name], rel=4e-4)


def time_domain_rms(model, road_class, speed, seeds, duration, settle=5.0):
    """r.m.s. of F_t1..3 and a_w of simulate_nonlinear with friction only, per seed."""
    positions = axle_positions(model.values)
    t = time_grid(duration + settle, 1e-3)
    rows = []
    for seed in seeds:
        road = RandomRoad(road_class, seed, (duration + settle) * speed + 100.0)
        r = simulate_nonlinear(model, t, road.inputs(t, speed, positions), friction=True, bump_stops=False, lift_off=False)
        kept = t >= settle
        loads = r.outputs(["F_t1", "F_t2", "F_t3"])[kept]
        rows.append([*np.sqrt(np.mean(loads**2, axis=0)), ride_comfort(t, r["a_z_s"], settle_time=settle).a_w])
    return np.array(rows)


@pytest.mark.parametrize("variant, road_class, speed", [("9dof", "C", 10.0), ("8dof", "C", 10.0)])
def test_closure_matches_the_nonlinear_time_domain(variant, road_class, speed):
    model = build_model(TruckParameters(), variant)
    runs = time_domain_rms(model, road_class, speed, seeds=(1, 2, 3), duration=150.0)
    truth = runs.mean(axis=0)
    closed = random_road_response(model, road_class, speed, friction=True)
    linear = random_road_response(model, road_class, speed)
    predicted = np.array([*closed.tire_rms, closed.a_w])
    error = predicted / truth - 1
    # seen: tires −1.4 .. +0.9 %, a_w +0.4 .. +0.5 %; the seeds' standard error is 0.1–0.8 %
    assert np.all(np.abs(error) < 0.04), error
    # and the plain linear model is far off on the rear tires (seen +9 .. +49 %), which the closure corrects
    rear_linear = np.array(linear.tire_rms[1:]) / truth[1:3] - 1
    assert np.all(rear_linear > 0.06) and np.all(np.abs(error[1:3]) < 0.25 * rear_linear)


def test_batch_closure_equals_the_single_model_path():
    rng = np.random.default_rng(7)
    designs = {"F_f": rng.uniform(1000, 3500, 5), "T_piv": rng.uniform(100, 400, 5), "k_Ls": rng.uniform(5e5, 1.5e6, 5)}
    values = design_values(designs)
    batch = DesignBatch(values, "9dof")
    closure = solve_closure(batch, "D", 15.0, ISO8608_N_MIN, ISO8608_N_MAX, 2000)
    spectra = batch_road_sigma(EquivalentSystem(batch, closure), "D", [15.0], ISO8608_N_MIN, ISO8608_N_MAX, 2000)
    assert not closure.failed and not spectra.reason
    for d in range(5):
        model = build_model(TruckParameters(**{k: float(v[d]) for k, v in designs.items()}), "9dof")
        single = random_road_response(model, "D", 15.0, friction=True)
        np.testing.assert_allclose(closure.c_e[d], single.friction.c_e, rtol=1e-12)
        np.testing.assert_allclose(spectra.rms("F_t3")[d, 0], single.rms["F_t3"], rtol=1e-9)
        np.testing.assert_allclose(spectra.rms("Wk·a_z_s")[d, 0], single.a_w, rtol=1e-9)


def test_a_closure_that_does_not_converge_is_an_error_naming_the_element(monkeypatch):
    from model import closure

    monkeypatch.setattr(closure, "CLOSURE_MAX_ITERATIONS", 3)
    with pytest.raises(FrictionClosureError, match=r"did not converge in 3 iterations: (G_f2|G_f3|T_piv)"):
        random_road_response(build_model(), "C", 10.0, friction=True)
    with pytest.raises(ValueError, match="did not converge"):  # a ValueError, as every refused input
        random_road_response(build_model(), "C", 10.0, friction=True)


def test_friction_v_max_is_the_speed_search_of_one_closure_per_speed():
    from model import design_metrics, max_safe_speed

    speeds = [5.0, 10.0, 15.0, 20.0, 25.0]
    found = design_metrics({"c_piv": [0.0, 5000.0]}, "9dof", metrics=["v_max"], limit_speeds=speeds, model="friction")
    linear = design_metrics({"c_piv": [0.0, 5000.0]}, "9dof", metrics=["v_max"], limit_speeds=speeds)
    for d, c_piv in enumerate((0.0, 5000.0)):
        model = build_model(TruckParameters(c_piv=c_piv), "9dof")
        each = [random_road_response(model, "C", v, friction=True) for v in speeds]
        expected = max_safe_speed(np.array(speeds), np.array([r.a_w for r in each]), np.array([1 - 3 * r.dlc.max() for r in each]), 0.63)
        assert found["v_max"][d] == pytest.approx(expected.speed, rel=1e-9)
        assert found["v_max"][d] != pytest.approx(linear["v_max"][d], rel=1e-3)  # friction moves the limit


def test_friction_damps_a_mode_the_linear_model_leaves_undamped():
    # no beam damping at all: the linear walk is undamped and its random-road variance infinite
    undamped = dict(c_piv=0.0, c_Ls=0.0, c_t2=0.0, c_t3=0.0, F_f=0.0)
    with pytest.raises(ValueError, match="undamped"):
        random_road_response(build_model(TruckParameters(**undamped, T_piv=0.0), "9dof"), "C", 10.0)
    with pytest.raises(ValueError, match="with friction keeps an undamped mode"):
        random_road_response(build_model(TruckParameters(**undamped, T_piv=0.0), "9dof"), "C", 10.0, friction=True)
    damped = random_road_response(build_model(TruckParameters(**undamped, T_piv=100.0), "9dof"), "C", 10.0, friction=True)
    assert np.isfinite(damped.tire_rms).all() and damped.friction.c_e[2] > 0  # the pivot's friction alone damps it
