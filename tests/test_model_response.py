"""Physics tests of the time and frequency responses.

References are independent of the solver under test: energy balance, the
second-order equations integrated by scipy.integrate.solve_ivp, the
state-space system stepped by scipy.signal.lsim, direct complex solves and
the paper's Fig 6 decoupling argument.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from scipy import signal
from scipy.integrate import solve_ivp

from model import Bump, TruckParameters, axle_positions, build_model, simulate, time_grid

VARIANTS = ("8dof", "9dof-paper", "9dof", "10dof")
DAMPERS = ("c_s1", "c_s2", "c_s3", "c_Ls", "c_piv", "c_p", "c_t1", "c_t2", "c_t3", "c_c1", "c_c2", "c_seat")
NO_DAMPING = {c: 0.0 for c in DAMPERS}
TIRE_DAMPING = dict(c_t1=1500.0, c_t2=2000.0, c_t3=2500.0)
SPEED = 5.0  # m/s, the CLI's default speed for "the default bump"


def params_for(variant: str, **changes) -> TruckParameters:
    """Default T810 set; 10dof gets m_Ls = 50 kg (it needs a pivot mass)."""
    if variant == "10dof":
        changes.setdefault("m_Ls", 50.0)
    return TruckParameters(**changes)


def _wheel_index(m, i):
    return m.dofs.index(f"z_w{i + 1}")


def _q_qdot(m, r):
    """Displacements and velocities from the states x = [q, q̇ − M⁻¹C_u u]."""
    n = len(m.dofs)
    q = r.x[:, :n]
    qd = r.x[:, n:] + r.u @ np.linalg.solve(m.M, m.C_u).T
    return q, qd


def _energy(M, K, q, qd):
    return 0.5 * np.einsum("ki,ij,kj->k", qd, M, qd) + 0.5 * np.einsum("ki,ij,kj->k", q, K, q)


def _trapz_cum(y, dt):
    return np.r_[0.0, np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)]


def _random_state(m, seed=0):
    n = len(m.dofs)
    rng = np.random.default_rng(seed)
    return np.r_[rng.normal(scale=0.01, size=n), rng.normal(scale=0.1, size=n)]


# ---------------------------------------------------------------------------
# energy
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_free_response_conserves_energy_without_damping(variant):
    """All dampers zero: ½q̇ᵀMq̇ + ½qᵀKq stays constant along a free response (x0 given, u = 0)."""
    m = build_model(params_for(variant, **NO_DAMPING), variant)
    assert not np.any(m.C)
    t = time_grid(5.0, 1e-3)
    r = simulate(m, t, np.zeros((t.size, 3)), x0=_random_state(m))
    q, qd = _q_qdot(m, r)
    E = _energy(m.M, m.K, q, qd)
    assert np.max(np.abs(E - E[0])) <= 1e-9 * E[0]
    assert np.std(q[:, 0]) > 1e-3  # it really moved


@pytest.mark.parametrize("variant", VARIANTS)
def test_free_response_energy_decay_equals_dissipated_work(variant):
    """With damping, E(0) − E(t) = ∫ q̇ᵀCq̇ dt (trapezoid on a 0.1 ms grid, error bounded by Richardson)."""
    m = build_model(params_for(variant, c_piv=400.0, **TIRE_DAMPING), variant)
    dt = 1e-4
    t = time_grid(3.0, dt)
    r = simulate(m, t, np.zeros((t.size, 3)), x0=_random_state(m, 1))
    q, qd = _q_qdot(m, r)
    E = _energy(m.M, m.K, q, qd)
    P = np.einsum("ki,ij,kj->k", qd, m.C, qd)
    W = _trapz_cum(P, dt)
    W2 = _trapz_cum(P[::2], 2 * dt)  # same rule at twice the step
    assert np.all(np.diff(E) <= 1e-12 * E[0])  # a passive system never gains energy
    assert E[-1] < 0.5 * E[0]  # and the dampers really worked
    # trapezoid error ≈ (W − W2)/3 (Richardson, O(dt²)). The error oscillates in sign, so bound it at
    # each time by twice the largest estimate so far, plus round-off.
    idx = np.arange(0, t.size, 2)
    est = np.maximum.accumulate(np.abs(W[idx] - W2) / 3)
    resid = np.abs((E[0] - E[idx]) - W[idx])
    assert np.all(resid <= 2 * est + 1e-10 * E[0]), (resid.max(), est.max())
    # and the extrapolated integral closes the balance much better than the estimate itself
    W_rich = W[idx] + (W[idx] - W2) / 3
    assert np.max(np.abs((E[0] - E[idx]) - W_rich)) <= 0.1 * est.max() + 1e-10 * E[0]


def _bump_energy_residual(m, dt, duration=4.0):
    """Residual of Δ(½q̇ᵀMq̇ + ½qᵀK_sq) − ∫(Σ F_t·ż_w − q̇ᵀC_sq̇)dt over a bump, and the energy scale.

    The tires are written here, not read from the model: F_t = k_t(u − z_w) + c_t(u̇ − ż_w) on each
    wheel, and q̇ = x₂ + M⁻¹C_u u is recovered with a C_u built by hand (c_t on the wheel rows).
    ``simulate`` holds u linear between samples, so u̇ is each interval's (u_{k+1} − u_k)/dt and the
    tire power jumps at the samples: the trapezoid runs per interval with that interval's u̇.
    """
    p = m.parameters
    v = p.values()
    t = time_grid(duration, dt)
    u = Bump(start=0.5 * SPEED).inputs(t, SPEED, axle_positions(p))
    r = simulate(m, t, u)
    n = len(m.dofs)
    wheels = [_wheel_index(m, i) for i in range(3)]
    k_t = np.array([v[f"k_t{i + 1}"] for i in range(3)])
    c_t = np.array([v[f"c_t{i + 1}"] for i in range(3)])
    C_u = np.zeros((n, 3))
    C_u[wheels, [0, 1, 2]] = c_t
    q = r.x[:, :n]
    qd = r.x[:, n:] + u @ np.linalg.solve(m.M, C_u).T
    K_s, C_s = m.K.copy(), m.C.copy()
    K_s[wheels, wheels] -= k_t  # the truck without its tires
    C_s[wheels, wheels] -= c_t
    u_rate = np.diff(u, axis=0) / dt  # (N-1, 3), constant on each interval

    def net_power(k, rate):  # at samples k, with the interval's road rate
        z_w, zd_w = q[k][:, wheels], qd[k][:, wheels]
        F = k_t * (u[k] - z_w) + c_t * (rate - zd_w)  # tire force on the wheel, up
        return np.sum(F * zd_w, axis=1) - np.einsum("ki,ij,kj->k", qd[k], C_s, qd[k])

    k = np.arange(t.size - 1)
    work = np.r_[0.0, np.cumsum(0.5 * dt * (net_power(k, u_rate) + net_power(k + 1, u_rate)))]
    E = _energy(m.M, K_s, q, qd)
    return t, (E - E[0]) - work, E, _energy(m.M, m.K, q, qd)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("damping", ["none", "truck", "truck+tires"])
def test_bump_energy_change_equals_tire_work(variant, damping):
    """Over a bump: Δ(½q̇ᵀMq̇ + ½qᵀK_sq) = ∫Σ F_t·ż_w dt − ∫q̇ᵀC_sq̇ dt, with K_s, C_s the truck without its
    tires and F_t = k_t(u − z_w) + c_t(u̇ − ż_w) written by hand (so a wrong K_u or C_u breaks it)."""
    changes = {"none": NO_DAMPING, "truck": {"c_t1": 0.0, "c_t2": 0.0, "c_t3": 0.0}, "truck+tires": TIRE_DAMPING}
    p = params_for(variant, **changes[damping])
    assert (p.c_t1 > 0) == (damping == "truck+tires")
    m = build_model(p, variant)
    dt = 2.5e-4
    t, res1, E, E_all = _bump_energy_residual(m, dt)
    _, res2, _, _ = _bump_energy_residual(m, dt / 2)
    scale = E.max()
    assert scale > 10.0  # the bump really put energy in (J)
    r1, r2 = np.max(np.abs(res1)), np.max(np.abs(res2))
    print(f"\n{variant} damping={damping}: max balance residual {r1:.3g} J (dt) → {r2:.3g} J (dt/2), energy scale {scale:.4g} J")
    # the residual is the O(dt²) error of the trapezoid rule: small, and shrinking ~4x per halving
    assert r2 < 2.5e-6 * scale  # measured ≤ 1.1e-6 (9dof, truck damping)
    assert r2 < r1 / 3
    if damping == "none":
        # no dissipation: once the road is flat again, the energy with the tire springs stays constant
        after = t > 0.5 + (p.s_3 + Bump().length) / SPEED
        assert np.ptp(E_all[after]) <= 1e-9 * scale


# ---------------------------------------------------------------------------
# agreement with solve_ivp (second-order equations) and with lsim
# ---------------------------------------------------------------------------
def _trapezoid_road(t, start_idx, height=0.05, ramp_n=100, plateau_n=150):
    """A trapezoidal bump per axle (start sample given), piecewise linear with every corner on a sample."""
    corners = []
    cols = []
    for k in start_idx:
        bp = t[[k, k + ramp_n, k + ramp_n + plateau_n, k + 2 * ramp_n + plateau_n]]
        corners.extend(bp)
        cols.append(np.interp(t, bp, [0.0, height, height, 0.0]))
    return np.column_stack(cols), np.unique(corners)


def _solve_ivp_reference(m, t, u, corners):
    """Integrate M q̈ + C q̇ + K q = K_u u + C_u u̇ segment by segment (u linear, u̇ constant on each)."""
    n = len(m.dofs)
    Mi = np.linalg.inv(m.M)
    jac = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ m.K, -Mi @ m.C]])
    edges = np.unique(np.r_[0, np.searchsorted(t, corners), t.size - 1])
    y = np.zeros(2 * n)
    Y = np.empty((t.size, 2 * n))
    Y[0] = y
    for ia, ib in zip(edges[:-1], edges[1:]):
        a, b = t[ia], t[ib]
        ua, ub = u[ia], u[ib]
        ud = (ub - ua) / (b - a)

        # q̈ = M⁻¹(K_u u + C_u u̇ − C q̇ − K q), with u = ua + ud·(t − a) on this segment
        f0 = np.r_[np.zeros(n), Mi @ (m.K_u @ ua + m.C_u @ ud)]
        f1 = np.r_[np.zeros(n), Mi @ (m.K_u @ ud)]

        def rhs(tt, yy, f0=f0, f1=f1, a=a):
            return jac @ yy + f0 + f1 * (tt - a)

        # Radau: DOP853 at the same tolerance loses ~1e-6 on the stiff 10dof pivot-link velocity
        sol = solve_ivp(rhs, (a, b), y, method="Radau", jac=jac, rtol=1e-10, atol=1e-14, t_eval=t[ia + 1 : ib + 1])
        assert sol.success
        Y[ia + 1 : ib + 1] = sol.y.T
        y = sol.y[:, -1]
    return Y


def _exact_outputs(m, Y, u, ud):
    """Accelerations and tire forces from the equations of motion with the exact road rate."""
    n = len(m.dofs)
    v = m.parameters.values()
    Mi = np.linalg.inv(m.M)
    q, qd = Y[:, :n], Y[:, n:]
    qdd = (u @ m.K_u.T + ud @ m.C_u.T - qd @ m.C.T - q @ m.K.T) @ Mi.T
    F = np.column_stack(
        [v[f"k_t{i + 1}"] * (u[:, i] - q[:, _wheel_index(m, i)]) + v[f"c_t{i + 1}"] * (ud[:, i] - qd[:, _wheel_index(m, i)]) for i in range(3)]
    )
    return qdd, F


def _rel_err(a, b):
    """Max deviation of each column relative to that column's peak."""
    return np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("tire_damping", [False, True])
def test_simulate_matches_solve_ivp(variant, tire_damping):
    """simulate equals the second-order equations integrated by Radau (rtol 1e-10) for a trapezoid bump, accelerations and tire forces included."""
    p = params_for(variant, **(TIRE_DAMPING if tire_damping else {}))
    m = build_model(p, variant)
    n = len(m.dofs)
    dt = 2e-3
    t = time_grid(2.2, dt)
    # axles 2, 3 meet it s_2/v ≈ 0.708 s and s_3/v ≈ 0.948 s later (5 m/s), rounded to the grid
    u, corners = _trapezoid_road(t, [50, 50 + 354, 50 + 474])
    Y = _solve_ivp_reference(m, t, u, corners)
    r = simulate(m, t, u)
    q, qd = _q_qdot(m, r)
    # rtol 1e-10 per step, ~10³ steps: 1e-8 of the peak is a safe global bound
    assert np.max(_rel_err(q, Y[:, :n])) < 1e-8
    assert np.max(_rel_err(qd, Y[:, n:])) < 1e-8
    # the named outputs: displacements, velocities
    for i, name in enumerate(m.dofs):
        np.testing.assert_allclose(r[name], Y[:, i], rtol=0, atol=1e-8 * np.abs(Y[:, i]).max())
        np.testing.assert_allclose(r["v_" + name], Y[:, n + i], rtol=0, atol=1e-8 * np.abs(Y[:, n + i]).max())
    # accelerations and tire forces where u̇ is single-valued (not at a ramp corner)
    ud = np.gradient(u, t, axis=0)  # exact away from corners: u is linear on both sides
    away = np.ones(t.size, bool)
    for c in corners:
        away[np.abs(t - c) < 0.5 * dt] = False
    away[[0, -1]] = False
    qdd, F = _exact_outputs(m, Y, u, ud)
    for i, name in enumerate(m.dofs):
        a = r["a_" + name]
        np.testing.assert_allclose(a[away], qdd[away, i], rtol=0, atol=1e-7 * np.abs(qdd[:, i]).max(), err_msg=name)
    for i in range(3):
        np.testing.assert_allclose(r[f"F_t{i + 1}"][away], F[away, i], rtol=0, atol=1e-7 * np.abs(F[:, i]).max())


def _bump_rate(t, bump, speed, positions, start_time):
    """Analytic du/dt of the half-cosine bump under each axle."""
    L, P, h = bump.ramp_length, bump.plateau_length, bump.height
    out = []
    for s in positions:
        x = speed * (t - start_time) - s
        up = (x > 0) & (x < L)
        down = (x > L + P) & (x < 2 * L + P)
        d = np.zeros_like(t)
        d[up] = h * np.pi / (2 * L) * np.sin(np.pi * x[up] / L)
        d[down] = -h * np.pi / (2 * L) * np.sin(np.pi * (2 * L + P - x[down]) / L)
        out.append(speed * d)
    return np.column_stack(out)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("tire_damping", [False, True])
def test_simulate_matches_lsim(variant, tire_damping):
    """simulate equals scipy.signal.lsim (interp=True, same A, B) to 1e-9 of the peak for the paper's bump."""
    p = params_for(variant, **(TIRE_DAMPING if tire_damping else {}))
    m = build_model(p, variant)
    n = len(m.dofs)
    dt = 1e-3
    t = time_grid(6.0, dt)
    bump = Bump()
    u = replace(bump, start=0.5 * SPEED).inputs(t, SPEED, axle_positions(p))
    sys = signal.StateSpace(m.A, m.B, np.eye(2 * n), np.zeros((2 * n, 3)))
    _, _, x_ref = signal.lsim(sys, u, t, X0=np.zeros(2 * n), interp=True)
    r = simulate(m, t, u)
    err = _rel_err(r.x, x_ref)
    assert np.max(err) < 1e-9, err
    if tire_damping:
        # accelerations and tire forces carry the road rate (E u̇). The solver takes u̇ by central
        # differences of the samples: error ≤ dt²/6·|u'''| on the ramps and ≤ dt/4·[u''] next to a
        # ramp corner, where u'' jumps by v²·h·π²/(2L²).
        Mi = np.linalg.inv(m.M)
        q = x_ref[:, :n]
        qd = x_ref[:, n:] + u @ (Mi @ m.C_u).T
        ud = _bump_rate(t, bump, SPEED, axle_positions(p), 0.5)
        qdd, F = _exact_outputs(m, np.c_[q, qd], u, ud)
        L, h = bump.ramp_length, bump.height
        du_bound = SPEED**2 * h * np.pi**2 / (2 * L**2) * dt / 4 + dt**2 / 6 * SPEED**3 * h * np.pi**3 / (2 * L**3)
        for i, name in enumerate(m.dofs):
            bound = np.abs(Mi @ m.C_u)[i].sum() * du_bound + 1e-9 * np.abs(qdd[:, i]).max()
            assert np.max(np.abs(r["a_" + name] - qdd[:, i])) <= bound, name
        for i in range(3):
            # F_t = k(u − z_w) + c(u̇ − ż_w): the states agree to 1e-9, so only c_t·Δu̇ remains
            bound = p.values()[f"c_t{i + 1}"] * du_bound + 1e-9 * np.abs(F[:, i]).max()
            assert np.max(np.abs(r[f"F_t{i + 1}"] - F[:, i])) <= bound, i


# ---------------------------------------------------------------------------
# the paper's Fig 6 and the coupled tandem
# ---------------------------------------------------------------------------
UPPER = ("z_ch", "th_ch", "z_c", "th_c", "z_s")


def _split_response(variant, speed=SPEED, duration=25.0, **changes):
    """Responses to the full bump, to u1 alone and to u2, u3 alone."""
    p = params_for(variant, **changes)
    m = build_model(p, variant)
    t = time_grid(duration, 1e-3)
    u = Bump(start=speed).inputs(t, speed, axle_positions(p))
    u1, u23 = u.copy(), u.copy()
    u1[:, 1:] = 0.0
    u23[:, 0] = 0.0
    return simulate(m, t, u), simulate(m, t, u1), simulate(m, t, u23)


def _peak(y):
    return float(np.max(np.abs(y)))


def test_paper_tandem_rear_excitations_leave_upper_body_untouched():
    """Paper Fig 6 (9dof-paper): u2, u3 alone leave chassis, cabin and seat at rest (to round-off); superposition holds."""
    full, r1, r23 = _split_response("9dof-paper")
    for name in UPPER + ("a_z_s", "a_z_ch"):
        assert _peak(r23[name]) <= 1e-9 * _peak(r1[name]), name
        np.testing.assert_allclose(full[name], r1[name] + r23[name], rtol=0, atol=1e-12 * _peak(full[name]))
    # while the tandem wheels do respond to them
    assert _peak(r23["z_w2"]) > 0.5 * Bump().height


def test_independent_axles_rear_excitations_clearly_visible():
    """8dof: u2, u3 alone move chassis, cabin and seat by more than 10 % of the response to u1."""
    full, r1, r23 = _split_response("8dof")
    for name in ("z_ch", "th_ch", "z_c", "th_c", "z_s"):
        assert _peak(r23[name]) > 0.1 * _peak(r1[name]), name
        np.testing.assert_allclose(full[name], r1[name] + r23[name], rtol=0, atol=1e-12 * _peak(full[name]))


def test_coupled_tandem_rear_excitations_reach_chassis():
    """9dof (beam pivoted on the chassis): the rear excitations reach the chassis; its bounce is of the same order as 8dof's (not halved)."""
    rows = {}
    for variant in ("8dof", "9dof-paper", "9dof"):
        full, r1, r23 = _split_response(variant)
        rows[variant] = {name: (_peak(full[name]), _peak(r1[name]), _peak(r23[name])) for name in ("z_ch", "th_ch", "z_c", "z_s", "a_z_s")}
    print("\npeak |response| to the default bump (0.1 m, 1 m ramps, 1 m plateau, 5 m/s): full / u1 only / u2,u3 only")
    for variant, d in rows.items():
        for name, (a, b, c) in d.items():
            print(f"  {variant:<10} {name:<6} {a:10.4g} {b:10.4g} {c:10.4g}")
    ratio = rows["9dof"]["z_ch"][0] / rows["8dof"]["z_ch"][0]
    print(f"  peak chassis bounce 9dof / 8dof = {ratio:.3f}")
    for name in ("z_ch", "th_ch"):
        assert rows["9dof"][name][2] > 0.1 * rows["9dof"][name][1], name
        assert rows["9dof"][name][2] > 1e6 * rows["9dof-paper"][name][2], name
    # robust across speeds (and leaf rates): the coupled beam neither halves nor doubles the chassis bounce
    print("  speed [m/s]  peak z_ch 8dof   9dof    ratio")
    for speed in (2.0, 5.0, 10.0, 20.0):
        z8 = _peak(_split_response("8dof", speed, 15.0)[0]["z_ch"])
        z9 = _peak(_split_response("9dof", speed, 15.0)[0]["z_ch"])
        print(f"  {speed:8.1f}   {z8:10.4g} {z9:10.4g}  {z9 / z8:6.3f}")
        assert 0.5 < z9 / z8 < 2.0
    # the rear tandem reaches the seat too (the paper's 9dof-paper shows no seat response to it)
    assert rows["9dof"]["z_s"][2] > 0.03 * rows["9dof"]["z_s"][1]


# ---------------------------------------------------------------------------
# 10dof → 9dof with a stiff pivot link
# ---------------------------------------------------------------------------
K_P = (1e7, 1e9, 1e11)


def test_10dof_modes_converge_to_9dof():
    """10dof with k_p = 1e7 → 1e9 → 1e11 (m_Ls = 50 kg): its 9 lowest modes converge monotonically to the 9dof modes."""
    ref = build_model(TruckParameters(m_Ls=50.0), "9dof").modes()
    errs_f, errs_u = [], []
    for k_p in K_P:
        md = build_model(TruckParameters(m_Ls=50.0, k_p=k_p), "10dof").modes()
        assert md.frequency_hz.size == 10
        errs_f.append(np.max(np.abs(md.frequency_hz[:9] / ref.frequency_hz - 1)))
        errs_u.append(np.max(np.abs(md.undamped_frequency_hz[:9] / ref.undamped_frequency_hz - 1)))
        assert md.frequency_hz[9] > 3 * ref.frequency_hz.max()  # the link mode lies far above
    print("\n10dof vs 9dof mode frequency error:", ["%.2e" % e for e in errs_f], "undamped:", ["%.2e" % e for e in errs_u])
    assert errs_f[0] > errs_f[1] > errs_f[2] and errs_u[0] > errs_u[1] > errs_u[2]
    assert errs_f[-1] < 1e-5 and errs_u[-1] < 1e-5


def test_10dof_bump_response_converges_to_9dof():
    """10dof bump responses (z_ch, th_ch, z_s, z_w2, F_t2) converge monotonically to 9dof as k_p grows."""
    p9 = TruckParameters(m_Ls=50.0)
    t = time_grid(10.0, 1e-3)
    u = Bump(start=SPEED).inputs(t, SPEED, axle_positions(p9))
    ref = simulate(build_model(p9, "9dof"), t, u)
    names = ("z_ch", "th_ch", "z_s", "z_w2", "F_t2", "a_z_s")
    errs = []
    for k_p in K_P:
        r = simulate(build_model(p9.updated(k_p=k_p), "10dof"), t, u)
        errs.append([_peak(r[n] - ref[n]) / _peak(ref[n]) for n in names])
    errs = np.array(errs)
    print("\n10dof vs 9dof bump response error (rows k_p = 1e7, 1e9, 1e11):", names)
    print(np.array2string(errs, precision=2))
    assert np.all(errs[0] > errs[1]) and np.all(errs[1] > errs[2])
    assert np.all(errs[-1] < 1e-4)


def test_stiff_link_exact_discretization_is_stable():
    """k_p = 1e11 at dt = 1 ms (link mode far above Nyquist): max|eig Φ| ≤ 1, finite bump response, energy never grows."""
    p = TruckParameters(m_Ls=50.0, k_p=1e11)
    m = build_model(p, "10dof")
    dt = 1e-3
    f_link = m.modes().frequency_hz.max()
    assert f_link > 10 * 0.5 / dt  # far above the 500 Hz Nyquist frequency
    Phi, G0, G1 = m.discretize(dt)
    # independent check of Φ = expm(A dt) and of the stability of the recursion
    np.testing.assert_allclose(Phi, scipy.linalg.expm(m.A * dt), rtol=0, atol=1e-9)
    assert np.max(np.abs(np.linalg.eigvals(Phi))) <= 1.0
    # step response steady state: (Φ − I)x + (Γ0 + Γ1)u = 0 gives the static solution K q = K_u u
    x_ss = np.linalg.solve(np.eye(Phi.shape[0]) - Phi, (G0 + G1) @ np.ones(3))
    n = len(m.dofs)
    np.testing.assert_allclose(x_ss[:n], np.linalg.solve(m.K, m.K_u @ np.ones(3)), rtol=1e-6, atol=1e-6)

    t = time_grid(25.0, dt)
    u = Bump(start=SPEED).inputs(t, SPEED, axle_positions(p))
    r = simulate(m, t, u)
    assert np.all(np.isfinite(r.x))
    z = r["z_ch"]
    assert _peak(z[t > 20]) < 1e-3 * _peak(z)  # decays, no growth
    # free response from a pivot-link displacement (the undersampled mode itself): energy is non-increasing
    x0 = np.zeros(2 * n)
    x0[m.dofs.index("z_b")] = 1e-4
    t5 = time_grid(5.0, dt)
    rf = simulate(m, t5, np.zeros((t5.size, 3)), x0=x0)
    q, qd = _q_qdot(m, rf)
    E = _energy(m.M, m.K, q, qd)
    assert np.all(np.isfinite(E)) and np.all(np.diff(E) <= 1e-9 * E[0])
    assert E[-1] < 1e-3 * E[0]


# ---------------------------------------------------------------------------
# frequency response
# ---------------------------------------------------------------------------
F_FEW = np.array([0.37, 1.3, 2.9, 8.0, 41.0])


@pytest.mark.parametrize("variant", VARIANTS)
def test_frequency_response_equals_direct_solve(variant):
    """H(jω) = C(jωI − A)⁻¹B + D + jωE at a few frequencies, solved directly (tire damping on, so E ≠ 0)."""
    m = build_model(params_for(variant, **TIRE_DAMPING), variant)
    fr = m.frequency_response(F_FEW)
    out = m.outputs
    assert fr.outputs == out.names
    assert np.any(out.E)
    I = np.eye(m.A.shape[0])
    for k, f in enumerate(F_FEW):
        s = 2j * np.pi * f
        H = out.C @ np.linalg.solve(s * I - m.A, m.B) + out.D + s * out.E
        np.testing.assert_allclose(fr.H[k], H, rtol=1e-8, atol=1e-10 * np.abs(H).max())


@pytest.mark.parametrize("variant", VARIANTS)
def test_frequency_response_equals_receptance_of_second_order_form(variant):
    """Displacements, velocities, accelerations and tire forces equal (K − ω²M + jωC)⁻¹(K_u + jωC_u) and its consequences."""
    p = params_for(variant, **TIRE_DAMPING)
    v = p.values()
    m = build_model(p, variant)
    names = list(m.dofs) + ["v_" + d for d in m.dofs] + ["a_" + d for d in m.dofs] + ["F_t1", "F_t2", "F_t3"]
    fr = m.frequency_response(F_FEW, outputs=names)
    n = len(m.dofs)
    for k, f in enumerate(F_FEW):
        w = 2 * np.pi * f
        Q = np.linalg.solve(m.K - w * w * m.M + 1j * w * m.C, m.K_u + 1j * w * m.C_u)  # (n, 3)
        F = np.array([(v[f"k_t{i + 1}"] + 1j * w * v[f"c_t{i + 1}"]) * (np.eye(3)[i] - Q[_wheel_index(m, i)]) for i in range(3)])
        expected = np.vstack([Q, 1j * w * Q, -w * w * Q, F])
        scale = np.abs(expected).max(axis=1, keepdims=True)
        np.testing.assert_allclose(fr.H[k], expected, rtol=0, atol=1e-8 * scale.max())
        for row in range(expected.shape[0]):
            assert np.max(np.abs(fr.H[k, row] - expected[row])) <= 1e-7 * scale[row, 0] + 1e-14, names[row]
    assert fr.H.shape == (F_FEW.size, len(names), 3) and n > 0


@pytest.mark.parametrize("variant", ["8dof", "9dof", "10dof"])
def test_low_frequency_truck_follows_slow_road(variant):
    """At low frequency the combined response of every vertical DOF tends to 1 and of every pitch to 0."""
    m = build_model(params_for(variant), variant)
    errs = []
    for f in (1e-2, 1e-3, 1e-4):
        fr = m.frequency_response([f], speed=SPEED)
        z = [fr.combined[0, fr.outputs.index(d)] for d in m.dofs if d.startswith("z_")]
        th = [fr.combined[0, fr.outputs.index(d)] for d in m.dofs if d.startswith("th_")]
        errs.append(max(np.max(np.abs(np.array(z) - 1)), np.max(np.abs(th))))
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 1e-3


@pytest.mark.parametrize("variant", VARIANTS)
def test_combined_response_is_delayed_sum(variant):
    """Combined response = Σ_i H_i·exp(−jω s_i/v) with s = (0, s_2, s_3); magnitude/phase helpers agree."""
    p = params_for(variant)
    m = build_model(p, variant)
    f = np.linspace(0.2, 20.0, 50)
    speed = 7.5
    fr = m.frequency_response(f, outputs=["z_ch", "th_ch", "a_z_s", "F_t2"], speed=speed)
    s = np.array([0.0, p.s_2, p.s_3])
    w = 2 * np.pi * f
    expected = np.einsum("for,fr->fo", fr.H, np.exp(-1j * w[:, None] * s[None, :] / speed))
    np.testing.assert_allclose(fr.combined, expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(fr.magnitude("a_z_s"), np.abs(expected[:, 2]), rtol=1e-12)
    np.testing.assert_allclose(fr.magnitude("z_ch", 2), np.abs(fr.H[:, 0, 1]), rtol=1e-12)
    ph = fr.phase_deg("F_t2", unwrap=False)
    np.testing.assert_allclose(np.exp(1j * np.radians(ph)), expected[:, 3] / np.abs(expected[:, 3]), atol=1e-9)


@pytest.mark.parametrize("variant", VARIANTS)
def test_thousand_frequencies_at_once_equal_the_receptance_at_each(variant):
    """1,000 frequencies in one call: every DOF's H_i equals (K − ω²M + jωC)⁻¹(K_u + jωC_u) solved at that
    frequency alone (tire damping on), and the combined response is their delayed sum."""
    p = params_for(variant, **TIRE_DAMPING)
    m = build_model(p, variant)
    f = np.logspace(-1, 2, 1000)
    fr = m.frequency_response(f, speed=SPEED)
    assert fr.H.shape == (1000, len(m.outputs.names), 3)
    rows = [fr.outputs.index(d) for d in m.dofs]
    for k in range(0, f.size, 37):
        w = 2 * np.pi * f[k]
        Q = np.linalg.solve(m.K - w * w * m.M + 1j * w * m.C, m.K_u + 1j * w * m.C_u)
        np.testing.assert_allclose(fr.H[k, rows], Q, rtol=0, atol=1e-11 * np.abs(Q).max())
        delays = np.exp(-1j * w * np.array([0.0, p.s_2, p.s_3]) / SPEED)
        np.testing.assert_allclose(fr.combined[k, rows], Q @ delays, rtol=0, atol=1e-11 * np.abs(Q).max())


def test_a_speed_change_reuses_the_models_transfer_and_only_delays_the_axles():
    """H(s) is formed once per model and grid (read-only); the combined response at each speed is still
    Σ H_i·exp(−jω τ_i) with that speed's delays, as a fresh model gives it."""
    from model.frequency import axle_delays

    f = np.array([0.7, 1.9, 4.3, 11.0])
    m = build_model(TruckParameters(), "9dof")
    slow, fast = m.frequency_response(f, ["z_ch", "a_z_s"], speed=5.0), m.frequency_response(f, ["z_ch", "a_z_s"], speed=15.0)
    assert fast.H is slow.H and not slow.H.flags.writeable
    fresh = build_model(TruckParameters(), "9dof").frequency_response(f, ["z_ch", "a_z_s"], speed=15.0)
    np.testing.assert_allclose(fast.combined, fresh.combined, rtol=1e-12)
    s = 2j * np.pi * f
    expected = np.einsum("for,fr->fo", fresh.H, np.exp(-s[:, None] * axle_delays(m, 15.0)[None, :]))
    np.testing.assert_allclose(fast.combined, expected, rtol=1e-12)
    assert not np.allclose(slow.combined, fast.combined)
    other = m.frequency_response(f, ["z_ch", "F_t2"], speed=5.0)  # other outputs: their own H
    np.testing.assert_allclose(other.response("z_ch", 1), slow.response("z_ch", 1), rtol=1e-12)
