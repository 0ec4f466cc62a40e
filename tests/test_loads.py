"""Tests of model.loads: static axle loads, dynamic load statistics and lift-off.

Reference values are computed independently here: hand statics of a rigid
chassis, closed forms for sinusoidal loads.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from model import TruckParameters, build_model, simulate
from model.loads import StaticLoads, static_axle_loads, tire_load_report, tire_loads_from_signals
from model.road import Bump, axle_positions, time_grid

G = 9.81


def _cabin_on_chassis(p: TruckParameters) -> list[tuple[float, float]]:
    """Downward loads (N, position) on the chassis: its weight and the two cabin-mount reactions."""
    w_c, w_s = p.m_c * G, p.m_s * G
    span = p.s_cm2 - p.s_cm1
    r2 = (w_c * (p.s_c - p.s_cm1) + w_s * (p.s_seat - p.s_cm1)) / span  # moments about mount 1
    r1 = w_c + w_s - r2
    return [(p.m_ch * G, p.s_ch), (r1, p.s_cm1), (r2, p.s_cm2)]


def _hand_8dof(p: TruckParameters) -> np.ndarray:
    """Rigid chassis on three suspension+tire series springs (statically indeterminate).

    The chassis point at s_i sinks d_i = a + b·s_i; the suspension carries
    R_i = k_eff_i (d_i − m_wi g / k_ti) (the tire also carries the wheel);
    force and moment balance fix a and b.
    """
    loads = _cabin_on_chassis(p)
    P = sum(w for w, _ in loads)
    M = sum(w * s for w, s in loads)
    s = np.array([0.0, p.s_2, p.s_3])
    k_s = np.array([p.k_s1, p.k_s2, p.k_s3])
    k_t = np.array([p.k_t1, p.k_t2, p.k_t3])
    m_w = np.array([p.m_w1, p.m_w2, p.m_w3])
    k = 1.0 / (1.0 / k_s + 1.0 / k_t)
    off = m_w * G / k_t
    # Σ k(a + b s − off) = P ;  Σ k(a + b s − off) s = M
    A = np.array([[k.sum(), (k * s).sum()], [(k * s).sum(), (k * s * s).sum()]])
    rhs = np.array([P + (k * off).sum(), M + (k * off * s).sum()])
    a, b = np.linalg.solve(A, rhs)
    R = k * (a + b * s - off)
    return R + m_w * G


def _hand_beam(p: TruckParameters) -> np.ndarray:
    """Chassis on two supports (front axle, bogie pivot): statically determinate.

    The frictionless pivot makes the two leaf-spring forces equal (beam
    moment balance about its mid-point); the beam mass m_Ls sits at the pivot.
    """
    loads = _cabin_on_chassis(p)
    P = sum(w for w, _ in loads)
    M = sum(w * s for w, s in loads)
    s_p = 0.5 * (p.s_2 + p.s_3)
    R_p = M / s_p
    R_1 = P - R_p
    rear = 0.5 * (R_p + p.m_Ls * G)
    return np.array([R_1 + p.m_w1 * G, rear + p.m_w2 * G, rear + p.m_w3 * G])


def _weight(p: TruckParameters, variant: str) -> float:
    masses = p.m_ch + p.m_c + p.m_s + p.m_w1 + p.m_w2 + p.m_w3
    if variant in ("9dof", "10dof"):
        masses += p.m_Ls
    return masses * G


@pytest.mark.parametrize("variant", ["8dof", "9dof", "9dof-paper", "10dof"])
def test_static_loads_sum_to_total_weight(variant):
    p = TruckParameters(m_Ls=120.0)
    st = static_axle_loads(build_model(p, variant))
    assert isinstance(st, StaticLoads)
    assert st.forces.shape == (3,) and np.all(st.forces > 0)
    expected = _weight(p, "9dof" if variant == "9dof-paper" else variant)
    assert st.total_weight == pytest.approx(expected, rel=1e-12)
    assert st.forces.sum() == pytest.approx(expected, rel=1e-9)
    assert st.variant == variant
    if variant == "9dof-paper":
        assert st.source_variant == "9dof"
        assert "9dof-paper" in st.note and "9dof" in st.note
    else:
        assert st.source_variant == variant and st.note == ""


def test_9dof_paper_uses_coupled_statics():
    p = TruckParameters(s_ch=2.3, m_w3=600.0)
    paper = static_axle_loads(build_model(p, "9dof-paper"))
    coupled = static_axle_loads(build_model(p, "9dof"))
    np.testing.assert_allclose(paper.forces, coupled.forces, rtol=1e-12)


@pytest.mark.parametrize("variant", ["9dof", "10dof"])
def test_walking_beam_shares_rear_load_equally(variant):
    p = TruckParameters(m_Ls=80.0)
    F = static_axle_loads(build_model(p, variant)).forces
    assert F[1] == pytest.approx(F[2], rel=1e-9)
    np.testing.assert_allclose(F, _hand_beam(p), rtol=1e-9)
    # unequal wheel masses: the leaf springs still carry equal loads, the tires differ by the wheel weights
    p2 = TruckParameters(m_Ls=80.0, m_w2=500.0, m_w3=650.0, s_ch=2.1, k_Ls=7e5)
    F2 = static_axle_loads(build_model(p2, variant)).forces
    assert F2[1] - F2[2] == pytest.approx((500.0 - 650.0) * G, rel=1e-7)
    np.testing.assert_allclose(F2, _hand_beam(p2), rtol=1e-9)


def test_8dof_matches_rigid_beam_on_series_springs():
    p = TruckParameters()
    F = static_axle_loads(build_model(p, "8dof")).forces
    np.testing.assert_allclose(F, _hand_8dof(p), rtol=1e-9)
    assert abs(F[1] - F[2]) > 0.1 * F[1]  # independent axles do not share equally
    # a deliberately asymmetric set
    p2 = TruckParameters(k_s2=3e5, k_s3=5e5, m_w2=600.0, k_t3=1.2e6, s_ch=2.2, s_c=0.3, s_seat=0.6)
    np.testing.assert_allclose(static_axle_loads(build_model(p2, "8dof")).forces, _hand_8dof(p2), rtol=1e-9)


# ---------------------------------------------------------------------------
# dynamic statistics on synthetic signals
# ---------------------------------------------------------------------------


def _sine_record(amplitudes, static, f0=2.0, periods=20, per_period=4000, signs=(1, 1, 1)):
    t = np.arange(periods * per_period + 1) / (per_period * f0)
    F = np.column_stack([s * a * np.sin(2 * np.pi * f0 * t) for a, s in zip(amplitudes, signs)])
    return t, F


def test_sinusoid_closed_forms():
    S = np.array([30e3, 20e3, 25e3])
    A = np.array([10e3, 30e3, 24e3])  # only axle 2 exceeds its static load
    f0 = 2.0
    t, F = _sine_record(A, S, f0=f0)
    rep = tire_loads_from_signals(t, F, S)
    np.testing.assert_allclose(rep.dynamic_rms, A / math.sqrt(2), rtol=1e-4)
    np.testing.assert_allclose(rep.dlc, A / (math.sqrt(2) * S), rtol=1e-4)
    np.testing.assert_allclose(rep.dynamic_max, A, rtol=1e-6)
    np.testing.assert_allclose(rep.dynamic_min, -A, rtol=1e-6)
    np.testing.assert_allclose(rep.total_min, S - A, rtol=1e-6)
    np.testing.assert_allclose(rep.total_max, S + A, rtol=1e-6)
    assert rep.worst_dlc == pytest.approx(A[1] / (math.sqrt(2) * S[1]), rel=1e-4)

    frac = math.acos(S[1] / A[1]) / math.pi
    assert rep.liftoff_fraction[1] == pytest.approx(frac, rel=1e-5)
    assert rep.liftoff_fraction[0] == 0 and rep.liftoff_fraction[2] == 0
    assert rep.any_liftoff_fraction == pytest.approx(frac, rel=1e-5)
    # intervals: sin(2π f t) <= −S/A, i.e. 2π f t in [π + asin(S/A), 2π − asin(S/A)] each period
    iv = rep.liftoff_intervals[1]
    assert len(iv) == 20 and rep.liftoff_intervals[0] == () and rep.liftoff_intervals[2] == ()
    asin = math.asin(S[1] / A[1])
    for k, (a, b) in enumerate(iv):
        assert a == pytest.approx((math.pi + asin) / (2 * math.pi * f0) + k / f0, abs=1e-7)
        assert b == pytest.approx((2 * math.pi - asin) / (2 * math.pi * f0) + k / f0, abs=1e-7)
    assert not rep.valid
    assert "axle 2" in rep.message and "validity" in rep.message


def test_imbalance_definitions():
    S = np.array([30e3, 26e3, 20e3])
    A = 3e3
    t, F = _sine_record([0.0, A, A], S, signs=(1, 1, -1))  # F2 − F3 = 2A sin
    rep = tire_loads_from_signals(t, F, S)
    s_bar = 0.5 * (S[1] + S[2])
    assert rep.imbalance_static == pytest.approx((S[1] - S[2]) / s_bar)
    assert rep.imbalance_dynamic_rms == pytest.approx(math.sqrt(2) * A / s_bar, rel=1e-4)
    assert rep.imbalance_rms == pytest.approx(math.sqrt((S[1] - S[2]) ** 2 + 2 * A**2) / s_bar, rel=1e-4)
    assert rep.imbalance_peak == pytest.approx((S[1] - S[2] + 2 * A) / s_bar, rel=1e-6)
    assert rep.valid and "All tires stay on the ground" in rep.message


def test_any_liftoff_merges_axles():
    S = np.array([20e3, 20e3, 20e3])
    A = 40e3
    frac = math.acos(0.5) / math.pi  # 1/3 of each period per tire
    # axles 2 and 3 in phase: the same instants, counted once
    t, F = _sine_record([0.0, A, A], S)
    assert tire_loads_from_signals(t, F, S).any_liftoff_fraction == pytest.approx(frac, rel=1e-5)
    # in anti-phase: disjoint instants, fractions add up
    t, F = _sine_record([0.0, A, A], S, signs=(1, 1, -1))
    rep = tire_loads_from_signals(t, F, S)
    assert rep.any_liftoff_fraction == pytest.approx(2 * frac, rel=1e-5)
    assert "axles 2, 3" in rep.message


def test_liftoff_at_record_edges():
    t = np.linspace(0.0, 1.0, 11)
    S = np.array([1.0, 1.0, 1.0])
    F = np.zeros((11, 3))
    F[:3, 0] = -2.0  # off from the start: total −1 at samples 0..2, +1 from sample 3 on
    F[-2:, 1] = -1.0  # exactly 0 at the last two samples
    rep = tire_loads_from_signals(t, F, S)
    (a, b), = rep.liftoff_intervals[0]
    assert a == 0.0 and b == pytest.approx(0.25)  # crossing halfway between 0.2 and 0.3
    (a, b), = rep.liftoff_intervals[1]
    assert a == pytest.approx(0.9) and b == 1.0
    assert rep.liftoff_fraction[0] == pytest.approx(0.25)


def test_quiet_record_has_no_nan():
    t = np.linspace(0, 1, 101)
    rep = tire_loads_from_signals(t, np.zeros((101, 3)), [1e4, 1e4, 1e4])
    for value in (rep.dynamic_rms, rep.dlc, rep.liftoff_fraction):
        assert np.all(value == 0)
    assert rep.imbalance_dynamic_rms == 0 and rep.imbalance_peak == 0
    assert rep.valid


def test_bad_input():
    t = np.linspace(0, 1, 11)
    F = np.zeros((11, 3))
    with pytest.raises(ValueError, match="static"):
        tire_loads_from_signals(t, F, [1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="static"):
        tire_loads_from_signals(t, F, [1.0, 1.0])
    with pytest.raises(ValueError, match="dynamic"):
        tire_loads_from_signals(t, F[:, :2], [1.0, 1.0, 1.0])
    F_nan = F.copy()
    F_nan[3, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        tire_loads_from_signals(t, F_nan, [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="t must"):
        tire_loads_from_signals(t[::-1], F, [1.0, 1.0, 1.0])


# ---------------------------------------------------------------------------
# real simulations
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
def test_big_bump_lifts_a_tire_small_bump_does_not(variant):
    p = TruckParameters()
    m = build_model(p, variant)
    pos = axle_positions(p)
    t = time_grid(6.0, 0.002)

    small = simulate(m, t, Bump(0.01, 1.0, 1.0, start=5.0).inputs(t, 5.0, pos))
    rep = tire_load_report(small)
    assert rep.valid and np.all(rep.total_min > 0) and rep.any_liftoff_fraction == 0
    np.testing.assert_allclose(rep.static, static_axle_loads(m).forces)
    np.testing.assert_allclose(rep.dynamic_rms[1], np.sqrt(np.mean(small["F_t2"] ** 2)), rtol=1e-12)

    big = simulate(m, t, Bump(0.10, 0.4, 0.4, start=15.0).inputs(t, 15.0, pos))
    rep = tire_load_report(big, static_axle_loads(m))
    assert not rep.valid and rep.any_liftoff_fraction > 0
    assert "validity" in rep.message
    # the first lift-off comes after axle 1 reaches the bump, on an axle whose total load went <= 0
    first = min(iv[0][0] for iv in rep.liftoff_intervals if iv)
    assert first > 1.0
    for i in range(3):
        assert bool(rep.liftoff_intervals[i]) == bool(rep.total_min[i] <= 0)


def test_report_for_9dof_paper_uses_coupled_statics():
    p = TruckParameters()
    m = build_model(p, "9dof-paper")
    t = time_grid(3.0, 0.004)
    r = simulate(m, t, Bump(0.01, 1.0, 1.0, start=5.0).inputs(t, 5.0, axle_positions(p)))
    rep = tire_load_report(r)
    np.testing.assert_allclose(rep.static, static_axle_loads(build_model(p, "9dof")).forces)
