"""Physics tests of simulate_nonlinear: friction, bump stops and tire lift-off (NONLINEAR.md).

The references are independent of the kernel under test:
- the equations of motion M q̈ + C q̇ + K q = K_u u + C_u u̇ − Σ Jᵀ·F with
  the element laws written out here (rows built by hand from the geometry),
  integrated by scipy's LSODA at tight tolerance;
- the closed-form Dahl hysteresis loop;
- an energy balance over a whole run;
- a free wheel in flight falling at g;
- the linear solver ``simulate`` where the nonlinear elements are neutral.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from model import (
    Bump,
    RandomRoad,
    TruckParameters,
    axle_positions,
    build_model,
    simulate,
    simulate_nonlinear,
    time_grid,
)

VARIANTS = ("8dof", "9dof-paper", "9dof", "10dof")
G_ACC = 9.81  # m/s²
FRICTION, STOP, CONTACT = 0, 1, 2
_KIND = {"friction": FRICTION, "stop": STOP, "contact": CONTACT}
_FLAG = {"friction": "friction", "stop": "bump_stops", "contact": "lift_off"}


def params_for(variant: str, **changes) -> TruckParameters:
    """Default T810 set; 10dof gets m_Ls = 100 kg (it needs a pivot mass)."""
    if variant == "10dof":
        changes.setdefault("m_Ls", 100.0)
    return TruckParameters(**changes)


# ---------------------------------------------------------------------------
# the independent reference: element rows by hand, equations of motion by LSODA
# ---------------------------------------------------------------------------
def hand_rows(m) -> list[tuple[str, str, np.ndarray, tuple[float, ...], int]]:
    """(kind, output, row J, values, road) of every nonlinear element, from the geometry (MODEL.md, NONLINEAR.md).

    The force F of each acts as Q = −Jᵀ·F. Friction: J = upper end − lower end
    (the spring extension); stop: J = wheel − chassis point above it (the
    wheel's rise); contact: J = −wheel (Q = +F on the wheel, the correction
    that stops the tire pulling).
    """
    v, dofs = m.values, m.dofs
    n = len(dofs)

    def e(name):
        out = np.zeros(n)
        out[dofs.index(name)] = 1.0
        return out

    def chassis(s):  # the chassis point at s moves z_ch + (s_ch − s)·th_ch
        return e("z_ch") + (v["s_ch"] - s) * e("th_ch")

    s_axle = (0.0, v["s_2"], v["s_3"])
    rows = []
    for i in (1, 2, 3):
        rows.append(("contact", f"contact{i}", -e(f"z_w{i}"), (v[f"k_t{i}"], v[f"c_t{i}"]), i - 1))
    for i in (1, 2, 3):
        rows.append(("stop", f"F_bs{i}", e(f"z_w{i}") - chassis(s_axle[i - 1]), (v["k_bs"], v["gap_c"], v["gap_r"]), -1))
    leaf = (v["F_f"], v["beta_f"])
    if m.variant == "8dof":
        rows.append(("friction", "G_f2", chassis(v["s_2"]) - e("z_w2"), leaf, -1))
        rows.append(("friction", "G_f3", chassis(v["s_3"]) - e("z_w3"), leaf, -1))
    else:
        s_p, l_Ls = 0.5 * (v["s_2"] + v["s_3"]), 0.5 * (v["s_3"] - v["s_2"])
        if m.variant == "9dof-paper":  # pivot on the ground, pin fixed to the ground
            pivot, angle = np.zeros(n), np.zeros(n)
        elif m.variant == "9dof":  # pivot on the chassis at s_p
            pivot, angle = chassis(s_p), e("th_ch")
        else:  # 10dof: the pivot body z_b, pin on the chassis
            pivot, angle = e("z_b"), e("th_ch")
        rows.append(("friction", "G_f2", pivot + l_Ls * e("th_b") - e("z_w2"), leaf, -1))
        rows.append(("friction", "G_f3", pivot - l_Ls * e("th_b") - e("z_w3"), leaf, -1))
        rows.append(("friction", "T_piv", e("th_b") - angle, (v["T_piv"], v["th_piv"]), -1))
    return rows


def static_tire_loads(m) -> np.ndarray:
    """Static tire loads K q = f_g; 9dof-paper uses the coupled 9dof statics (NONLINEAR.md §4)."""
    src = build_model(m.parameters, "9dof") if m.variant == "9dof-paper" else m
    q = np.linalg.solve(src.K, src.matrices.gravity_force)
    return np.array([-k * (J @ q) for J, k, _ in src.matrices.tires])


@numba.njit(cache=True)
def _road_at(tt, t0, dt, u, slope, bump, uu, ud):  # pragma: no cover - compiled
    """Road heights and rates: linear between the samples u, or the exact half-cosine bump if ``bump`` is given."""
    if bump.size:
        h, L, P, start, speed = bump[0], bump[1], bump[2], bump[3], bump[4]
        length = 2.0 * L + P
        for j in range(3):
            x = speed * tt - bump[5 + j] - start
            if x <= 0.0 or x >= length:
                uu[j], ud[j] = 0.0, 0.0
            elif x < L:
                uu[j] = 0.5 * h * (1.0 - math.cos(math.pi * x / L))
                ud[j] = 0.5 * h * math.pi / L * math.sin(math.pi * x / L) * speed
            elif x <= L + P:
                uu[j], ud[j] = h, 0.0
            else:
                y = length - x
                uu[j] = 0.5 * h * (1.0 - math.cos(math.pi * y / L))
                ud[j] = -0.5 * h * math.pi / L * math.sin(math.pi * y / L) * speed
        return
    N = u.shape[0]
    k = int((tt - t0) / dt)
    k = min(max(k, 0), N - 2)
    tau = tt - (t0 + k * dt)
    for j in range(3):
        uu[j] = u[k, j] + tau * slope[k, j]
        ud[j] = slope[k, j]


@numba.njit(cache=True)
def _rhs(tt, y, t0, dt, u, slope, bump, MiK, MiC, MiKu, MiCu, R, MiRT, kind, par, road, static):  # pragma: no cover - compiled
    """ẏ for y = [q, w, G (friction forces), E (their dissipated energy)], w = q̇ − M⁻¹C_u u.

    With w the linear part has no road rate: ẇ = M⁻¹(−K q − C q̇ + K_u u − Rᵀ f).
    Element laws (NONLINEAR.md): friction dG/dt = (F·δ̇ − G·|δ̇|)/β, dissipation
    rate G²|δ̇|/F; stop k(d − gap_c) above gap_c, k(d + gap_r) below −gap_r;
    contact max(0, −(F_static + k(u − z_w) + c(u̇ − ż_w))).
    """
    n, ne = MiK.shape[0], R.shape[0]
    uu, ud = np.empty(3), np.empty(3)
    _road_at(tt, t0, dt, u, slope, bump, uu, ud)
    q, w = y[:n], y[n : 2 * n]
    qd = w.copy()
    for i in range(n):
        for j in range(3):
            qd[i] += MiCu[i, j] * uu[j]
    nf = 0
    for c in range(ne):
        if kind[c] == 0:
            nf += 1
    out = np.zeros(y.size)
    f = np.zeros(ne)
    jf = 0
    for c in range(ne):
        s, v = 0.0, 0.0
        for i in range(n):
            s += R[c, i] * q[i]
            v += R[c, i] * qd[i]
        if kind[c] == 0:
            G, F, beta = y[2 * n + jf], par[c, 0], par[c, 1]
            f[c] = G
            out[2 * n + jf] = (F * v - G * abs(v)) / beta
            out[2 * n + nf + jf] = G * G * abs(v) / F if F > 0.0 else 0.0
            jf += 1
        elif kind[c] == 1:
            if s > par[c, 1]:
                f[c] = par[c, 0] * (s - par[c, 1])
            elif s < -par[c, 2]:
                f[c] = par[c, 0] * (s + par[c, 2])
        else:  # s = −z_w, v = −ż_w
            total = static[c] + par[c, 0] * (uu[road[c]] + s) + par[c, 1] * (ud[road[c]] + v)
            if total < 0.0:
                f[c] = -total
    for i in range(n):
        out[i] = qd[i]
        acc = 0.0
        for j in range(n):
            acc += -MiK[i, j] * q[j] - MiC[i, j] * qd[j]
        for j in range(3):
            acc += MiKu[i, j] * uu[j]
        for c in range(ne):
            acc -= MiRT[i, c] * f[c]
        out[n + i] = acc
    return out


class Reference:
    """The equations of motion with the nonlinear elements, integrated by LSODA (rtol 1e-10, max_step ≤ dt).

    Outputs at the sample times follow the project's output rules: the road
    rate at a sample (tire damping in F_t and the accelerations) is
    ``np.gradient(u, t)``; F_t is the dynamic tire force, with the lift-off
    correction when lift-off is on.
    """

    def __init__(self, m, t, u, friction=True, bump_stops=True, lift_off=True, bump=None, max_step=None, rtol=1e-10,
                 method="LSODA"):
        flags = {"friction": friction, "bump_stops": bump_stops, "lift_off": lift_off}
        self.m, self.t, self.u = m, t, u
        self.rows = [r for r in hand_rows(m) if flags[_FLAG[r[0]]]]
        self.lift_off = lift_off
        self.static = static_tire_loads(m)
        n = m.n_dof
        Mi = np.linalg.inv(m.M)
        R = np.array([r[2] for r in self.rows]).reshape(len(self.rows), n)
        kind = np.array([_KIND[r[0]] for r in self.rows], dtype=np.int64)
        par = np.zeros((len(self.rows), 3))
        for j, r in enumerate(self.rows):
            par[j, : len(r[3])] = r[3]
        road = np.array([max(r[4], 0) for r in self.rows], dtype=np.int64)
        static = np.array([self.static[r[4]] if r[0] == "contact" else 0.0 for r in self.rows])
        dt = float(t[1] - t[0])
        slope = np.diff(u, axis=0) / dt
        bump_arr = np.zeros(0) if bump is None else np.array(bump, dtype=float)
        self.Mi, self.R, self.kind, self.par = Mi, R, kind, par
        args = (float(t[0]), dt, np.ascontiguousarray(u), np.ascontiguousarray(slope), bump_arr,
                Mi @ m.K, Mi @ m.C, Mi @ m.K_u, Mi @ m.C_u, R, np.ascontiguousarray(Mi @ R.T), kind, par, road, static)
        self.nf = int(np.sum(kind == FRICTION))
        y0 = np.zeros(2 * n + 2 * self.nf)
        sol = solve_ivp(_rhs, (t[0], t[-1]), y0, method=method, rtol=rtol, atol=1e-12,
                        max_step=dt if max_step is None else max_step, t_eval=t, args=args)
        assert sol.success, sol.message
        Y = sol.y.T
        self.q = Y[:, :n]
        self.qd = Y[:, n : 2 * n] + u @ (Mi @ m.C_u).T
        self.G = Y[:, 2 * n : 2 * n + self.nf]
        self.E = Y[:, 2 * n + self.nf :]

    def outputs(self) -> dict[str, np.ndarray]:
        m, t, u, q, qd = self.m, self.t, self.u, self.q, self.qd
        v = m.values
        ud = np.gradient(u, t, axis=0)
        out = {}
        for i, dof in enumerate(m.dofs):
            out[dof], out["v_" + dof] = q[:, i], qd[:, i]
        f = np.zeros((t.size, len(self.rows)))
        jf = 0
        for c, (kind, name, J, vals, road) in enumerate(self.rows):
            s = q @ J
            if kind == "friction":
                f[:, c] = self.G[:, jf]
                out[name] = self.G[:, jf]
                out["E_" + name.rsplit("_", 1)[-1]] = self.E[:, jf]
                jf += 1
            elif kind == "stop":
                k_bs, gc, gr = vals
                f[:, c] = np.where(s > gc, k_bs * (s - gc), np.where(s < -gr, k_bs * (s + gr), 0.0))
                out[name] = f[:, c]
            else:
                k, c_t = vals
                total = self.static[road] + k * (u[:, road] + s) + c_t * (ud[:, road] + qd @ J)
                f[:, c] = np.maximum(0.0, -total)
                out[name] = (total >= 0.0).astype(float)
        for i in (1, 2, 3):
            w = m.dofs.index(f"z_w{i}")
            F = v[f"k_t{i}"] * (u[:, i - 1] - q[:, w]) + v[f"c_t{i}"] * (ud[:, i - 1] - qd[:, w])
            out[f"F_t{i}"] = np.maximum(F, -self.static[i - 1]) if self.lift_off else F
        qdd = (u @ m.K_u.T + ud @ m.C_u.T - qd @ m.C.T - q @ m.K.T - f @ self.R) @ self.Mi.T
        for i, dof in enumerate(m.dofs):
            out["a_" + dof] = qdd[:, i]
        return out


def rel_errors(r, ref: dict, names) -> dict[str, tuple[float, float]]:
    """Max |project − reference| / reference peak per output, and the time of that maximum."""
    out = {}
    for name in names:
        a, b = r[name], ref[name]
        d = np.abs(a - b)
        peak = np.abs(b).max()
        k = int(np.argmax(d))
        out[name] = (d[k] / peak if peak > 0 else d[k], float(r.t[k]))
    return out


def compared_outputs(m):
    names = ["z_ch", "th_ch", "z_s", "z_w1", "z_w2", "z_w3", "v_z_w1", "v_z_w2", "v_z_w3",
             "F_bs1", "F_bs2", "F_bs3", "F_t1", "F_t2", "F_t3", "G_f2", "G_f3", "a_z_s"]
    if "th_b" in m.dofs:
        names += ["th_b", "T_piv"]
    return names


def _q_qdot(m, r):
    """Displacements and velocities from the states x = [q, q̇ − M⁻¹C_u u]."""
    n = m.n_dof
    return r.x[:, :n], r.x[:, n:] + r.u @ np.linalg.solve(m.M, m.C_u).T


def _trapz_cum(y, dt):
    return np.r_[0.0, np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)]


def _bump_run(m, speed, height, duration, dt=1e-3):
    t = time_grid(duration, dt)
    u = Bump(height, 0.5, 0.5, speed * 1.0).inputs(t, speed, axle_positions(m.values))
    return t, u


# ---------------------------------------------------------------------------
# the element rows
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_element_rows_match_the_geometry(variant):
    """model.matrices.nonlinear holds exactly the hand-built rows and values (the reference relies on these)."""
    m = build_model(params_for(variant), variant)
    mine = {r[1]: r for r in hand_rows(m)}
    theirs = {e.output: e for e in m.matrices.nonlinear}
    assert set(mine) == set(theirs)
    for name, (kind, _, J, values, road) in mine.items():
        e = theirs[name]
        assert e.kind == kind, name
        np.testing.assert_allclose(e.row, J, rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(e.values, values, rtol=1e-15, err_msg=name)
        if kind == "contact":
            assert e.road == road
    r = simulate_nonlinear(m, *_bump_run(m, 5.0, 0.01, 0.01))
    np.testing.assert_allclose(r.static, static_tire_loads(m), rtol=1e-12)


# ---------------------------------------------------------------------------
# 1. agreement with the reference solve
# ---------------------------------------------------------------------------
def _scenario(name, m):
    pos = axle_positions(m.values)
    if name == "bump-5":  # the default bump at 5 m/s: stops engage, the front tire briefly lifts
        t = time_grid(25.0, 1e-3)
        return t, Bump(0.1, 0.5, 0.5, 5.0).inputs(t, 5.0, pos)
    if name == "bump-15":  # 0.25 m at 15 m/s: tires leave the road, stops engage hard
        t = time_grid(4.0, 1e-3)  # axle 3 is past the bump at 1.4 s; 2.6 s of landings and settling
        return t, Bump(0.25, 0.5, 0.5, 15.0).inputs(t, 15.0, pos)
    if name == "iso-D":  # ISO class D at 15 m/s: the rear tires hop, the pivot reverses every 50-100 ms
        t = time_grid(20.0, 1e-3)
        return t, RandomRoad("D", seed=1).inputs(t, 15.0, pos)
    raise AssertionError(name)


@pytest.mark.parametrize(
    "variant, scenario",
    [("9dof", "bump-5"), ("9dof", "bump-15"), ("9dof", "iso-D"),
     ("8dof", "bump-5"), ("8dof", "bump-15"), ("10dof", "bump-15"), ("9dof-paper", "bump-5")],
)
def test_matches_reference_solve(variant, scenario):
    """Every compared output agrees with the LSODA solve of the nonlinear equations to ≤ 1e-3 of its peak."""
    m = build_model(params_for(variant), variant)
    t, u = _scenario(scenario, m)
    r = simulate_nonlinear(m, t, u, friction=True, bump_stops=True, lift_off=True)
    ref = Reference(m, t, u).outputs()
    if scenario == "bump-15":  # the events really happen
        assert min(r[f"contact{i}"].min() for i in (1, 2, 3)) == 0.0
        assert max(np.abs(r[f"F_bs{i}"]).max() for i in (1, 2, 3)) > 0.0
    errs = rel_errors(r, ref, compared_outputs(m))
    print(f"\n{variant} {scenario}: " + ", ".join(f"{k} {e:.2e}@{tk:.3f}s" for k, (e, tk) in errs.items()))
    bad = {k: v for k, v in errs.items() if v[0] > 1e-3}
    assert not bad, bad
    # the contact indicator differs at most at a sample next to a change
    for i in (1, 2, 3):
        assert np.sum(r[f"contact{i}"] != ref[f"contact{i}"]) <= np.sum(np.diff(ref[f"contact{i}"]) != 0) + 2
    # and the dissipated friction energy
    for name in ("E_f2", "E_f3") + (("E_piv",) if "th_b" in m.dofs else ()):
        assert abs(r[name][-1] - ref[name][-1]) <= 2e-5 * ref[name][-1], name  # seen: 6e-6


# ---------------------------------------------------------------------------
# 2. convergence order
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("tires", ["default", "undamped"])
def test_convergence_order(tires):
    """Against a fine solve on the exact (smooth) bump, the error falls at least as dt^1.5 from 4 ms to 0.5 ms.

    The default bump at 5 m/s (stops engage, tire 1 lifts off), with the
    default tire damping and with c_t = 0.
    """
    changes = {} if tires == "default" else dict(c_t1=0.0, c_t2=0.0, c_t3=0.0)
    m = build_model(params_for("9dof", **changes), "9dof")
    v, h, duration = 5.0, 0.1, 4.0
    pos = axle_positions(m.values)
    t_ref = time_grid(duration, 4e-3)
    ref = Reference(m, t_ref, np.zeros((t_ref.size, 3)), bump=(h, 0.5, 0.5, v * 1.0, v, *pos), max_step=1e-3, rtol=1e-11)
    cols = [m.dofs.index(n) for n in ("z_ch", "th_ch", "z_s", "z_w1", "z_w2", "z_w3", "th_b")]
    scale = np.abs(ref.q[:, cols]).max(axis=0)
    errors = []
    for dt in (4e-3, 2e-3, 1e-3, 5e-4):
        t = time_grid(duration, dt)
        r = simulate_nonlinear(m, t, Bump(h, 0.5, 0.5, v * 1.0).inputs(t, v, pos))
        assert min(r["contact1"]) == 0.0 and np.abs(r["F_bs1"]).max() > 0  # the events happen
        q = r.x[:: int(round(4e-3 / dt)), : m.n_dof]
        errors.append(np.max(np.abs(q - ref.q)[:, cols] / scale))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    print(f"\n{tires} tires: errors {['%.3g' % e for e in errors]}, observed orders {['%.2f' % o for o in orders]}")
    assert min(orders) >= 1.5, (errors, orders)


# ---------------------------------------------------------------------------
# 3. equivalence with simulate
# ---------------------------------------------------------------------------
def _assert_same_as_linear(m, t, u, r):
    lin = simulate(m, t, u)
    for name in m.outputs.names:
        a, b = r[name], lin[name]
        peak = np.abs(b).max()
        assert np.max(np.abs(a - b)) <= 1e-9 * peak + 1e-300, (name, np.max(np.abs(a - b)), peak)


@pytest.mark.parametrize("variant", VARIANTS)
def test_flags_off_equals_simulate(variant):
    m = build_model(params_for(variant), variant)
    t, u = _bump_run(m, 15.0, 0.25, 2.0)  # harsh enough that the nonlinear model would differ
    r = simulate_nonlinear(m, t, u, friction=False, bump_stops=False, lift_off=False)
    _assert_same_as_linear(m, t, u, r)
    for name in ("G_f2", "G_f3", "F_bs1", "F_bs2", "F_bs3", "E_f"):
        assert not np.any(r[name]), name
    on = simulate_nonlinear(m, t, u)
    assert np.max(np.abs(on["z_w1"] - r["z_w1"])) > 1e-3 * np.abs(r["z_w1"]).max()


@pytest.mark.parametrize("variant", VARIANTS)
def test_neutral_parameters_equal_simulate(variant):
    m = build_model(params_for(variant, F_f=0.0, T_piv=0.0, gap_c=1.0, gap_r=1.0), variant)
    t, u = _bump_run(m, 5.0, 0.02, 3.0)
    r = simulate_nonlinear(m, t, u, friction=True, bump_stops=True, lift_off=True)
    for i in (1, 2, 3):  # the road is gentle: the tires never leave it
        assert np.all(r[f"contact{i}"] == 1.0)
    _assert_same_as_linear(m, t, u, r)


# ---------------------------------------------------------------------------
# 4. the friction hysteresis loop
# ---------------------------------------------------------------------------
def dahl_loop_area(F, beta, X):
    """Area of the steady Dahl loop for deflection between −X and X.

    dG/dδ = (F·sgn δ̇ − G)/β. Loading branch from (−X, −G_X):
    G(δ) = F − (F + G_X)·exp(−(δ + X)/β); closing the loop at δ = X gives
    G_X = F·tanh(X/β), so ∫_{−X}^{X} G dδ = 2FX − 2Fβ·tanh(X/β) and the
    unloading branch is its mirror image: area = 4FX − 4Fβ·tanh(X/β).
    """
    return 4.0 * F * X - 4.0 * F * beta * math.tanh(X / beta)


@pytest.mark.parametrize("X_over_beta", [0.2, 1.0, 3.0, 30.0, 1000.0])
def test_dahl_loop_area_closed_form(X_over_beta):
    """Integrating the Dahl law along δ = X sin ωt to a periodic state gives the closed-form loop."""
    F, beta, w = 2000.0, 0.003, 2 * np.pi
    X = X_over_beta * beta

    def rhs(t, y):
        d = X * w * np.cos(w * t)
        G = y[0]
        return [(F * d - G * abs(d)) / beta, G * d]

    # G(0) is forgotten by a factor exp(−2X/β) per half cycle: small loops need many cycles
    cycles = 8 + int(10 / X_over_beta)
    sol = solve_ivp(rhs, (0.0, cycles), [0.0, 0.0], method="LSODA", rtol=1e-12, atol=1e-9, dense_output=True)
    G_start, W_start = sol.sol(cycles - 1)
    G_end, W_end = sol.sol(cycles)
    assert abs(G_end - G_start) <= 1e-6 * F  # periodic
    area = W_end - W_start
    exact = dahl_loop_area(F, beta, X)
    assert area == pytest.approx(exact, rel=1e-6)
    assert exact <= 4 * F * X
    if X_over_beta >= 1000:
        assert exact == pytest.approx(4 * F * X, rel=1.01e-3)  # Coulomb limit: 4FX(1 − β/X)


def test_model_friction_dissipation_per_cycle_equals_loop_area():
    """8dof on a sinusoidal shaker road: E_f2 over one steady cycle equals the loop area for the measured amplitude."""
    p = params_for("8dof")
    m = build_model(p, "8dof")
    dt = 1e-3
    t = time_grid(12.0, dt)
    u = np.repeat((0.01 * np.sin(2 * np.pi * 2.0 * t))[:, None], 3, axis=1)
    r = simulate_nonlinear(m, t, u, friction=True, bump_stops=False, lift_off=False)
    d, E = r["d_s2"], r["E_f2"]
    late = np.flatnonzero(t > 8.0)
    peaks = [k for k in late[1:-1] if d[k] >= d[k - 1] and d[k] > d[k + 1]]
    k0, k1 = peaks[-2], peaks[-1]
    X = 0.5 * (0.5 * (d[k0] + d[k1]) - d[k0:k1].min())
    assert X > 2 * p.beta_f  # a real loop, not pre-sliding
    area = dahl_loop_area(p.F_f, p.beta_f, X)
    print(f"\nX = {X * 1e3:.3f} mm: E_f2 per cycle {E[k1] - E[k0]:.3f} J, loop area {area:.3f} J")
    assert E[k1] - E[k0] == pytest.approx(area, rel=5e-4)


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
def test_friction_energy_is_loop_work_minus_stored(variant):
    """E(t) = ∫G dδ − [G²β/(2F)] along the run, for every friction element (δ from the outputs)."""
    m = build_model(params_for(variant), variant)
    v = m.values
    t, u = _bump_run(m, 15.0, 0.25, 3.0, dt=2.5e-4)
    r = simulate_nonlinear(m, t, u)
    if variant == "8dof":
        pairs = [("G_f2", "E_f2", r["d_s2"], v["F_f"], v["beta_f"]),
                 ("G_f3", "E_f3", r["d_s3"], v["F_f"], v["beta_f"])]
    else:
        pairs = [("G_f2", "E_f2", r["d_Ls2"], v["F_f"], v["beta_f"]), ("G_f3", "E_f3", r["d_Ls3"], v["F_f"], v["beta_f"]),
                 ("T_piv", "E_piv", r["th_b"] - r["th_ch"], v["T_piv"], v["th_piv"])]
    total = np.zeros(t.size)
    for g, e, delta, F, beta in pairs:
        G = r[g]
        work = np.r_[0.0, np.cumsum(0.5 * (G[1:] + G[:-1]) * np.diff(delta))]
        stored = G**2 * beta / (2 * F)
        expect = work - (stored - stored[0])
        assert np.all(np.diff(r[e]) >= -1e-9 * r[e][-1])  # dissipation never decreases
        assert r[e][-1] > 0
        assert np.max(np.abs(r[e] - expect)) <= 2e-3 * r[e][-1], (e, np.max(np.abs(r[e] - expect)), r[e][-1])
        assert abs(r.dissipated(g) - expect[-1]) <= 2e-3 * expect[-1]
        total += r[e]
    np.testing.assert_allclose(r["E_f"], total, rtol=1e-12, atol=1e-9)
    with pytest.raises(ValueError, match="no friction element 'F_bs1'"):
        r.dissipated("F_bs1")


# ---------------------------------------------------------------------------
# 5. energy balance
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_energy_balance_over_a_bump(variant):
    """Road work ∫Σ F_t·u̇ dt = Δ(stored) + viscous dissipation + E_f, with friction and stops on (lift-off off)."""
    m = build_model(params_for(variant), variant)
    v = m.values
    dt = 2.5e-4
    t, u = _bump_run(m, 5.0, 0.1, 4.0, dt=dt)
    r = simulate_nonlinear(m, t, u, friction=True, bump_stops=True, lift_off=False)
    assert max(np.abs(r[f"F_bs{i}"]).max() for i in (1, 2, 3)) > 0  # the stops take part
    q, qd = _q_qdot(m, r)
    ud = np.diff(u, axis=0) / dt  # the road is linear between samples: u̇ is constant on each step
    K_s, C_s = m.K.copy(), m.C.copy()
    road_power = np.zeros((t.size - 1, 2))  # ∫ over a step = (value at start, at end) · dt, trapezoid
    tire_diss = np.zeros((t.size - 1, 2))
    tire_energy = np.zeros(t.size)
    for i in range(3):
        w = m.dofs.index(f"z_w{i + 1}")
        k, c = v[f"k_t{i + 1}"], v[f"c_t{i + 1}"]
        K_s[w, w] -= k
        C_s[w, w] -= c
        for end, sl in ((0, slice(None, -1)), (1, slice(1, None))):
            rel = ud[:, i] - qd[sl, w]
            F = k * (u[sl, i] - q[sl, w]) + c * rel
            road_power[:, end] += F * ud[:, i]
            tire_diss[:, end] += c * rel**2
        tire_energy += 0.5 * k * (q[:, w] - u[:, i]) ** 2
    stored = 0.5 * np.einsum("ki,ij,kj->k", qd, m.M, qd) + 0.5 * np.einsum("ki,ij,kj->k", q, K_s, q) + tire_energy
    for e in m.matrices.nonlinear:
        if e.kind == "stop":
            k_bs, gc, gr = e.values
            d = q @ e.row
            stored += 0.5 * k_bs * (np.maximum(d - gc, 0.0) ** 2 + np.minimum(d + gr, 0.0) ** 2)
        elif e.kind == "friction" and e.values[0] > 0:
            stored += r[e.output] ** 2 * e.values[1] / (2 * e.values[0])
    viscous = _trapz_cum(np.einsum("ki,ij,kj->k", qd, C_s, qd), dt) + np.r_[0.0, np.cumsum(tire_diss.mean(axis=1) * dt)]
    road_work = np.r_[0.0, np.cumsum(road_power.mean(axis=1) * dt)]
    resid = road_work - (stored - stored[0]) - viscous - r["E_f"]
    scale = np.abs(road_work).max()
    print(f"\n{variant}: road work peak {scale:.4g} J, E_f {r['E_f'][-1]:.4g} J, residual {np.abs(resid).max():.3g} J")
    assert r["E_f"][-1] > 0.01 * scale
    assert np.max(np.abs(resid)) <= 1e-3 * scale


# ---------------------------------------------------------------------------
# 6. tire contact
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_tire_never_pulls_and_landing_is_continuous(variant):
    m = build_model(params_for(variant), variant)
    dt = 1e-3
    t, u = _bump_run(m, 15.0, 0.25, 4.0, dt=dt)
    r = simulate_nonlinear(m, t, u)
    static = static_tire_loads(m)
    lifted = 0
    for i in (1, 2, 3):
        total = static[i - 1] + r[f"F_t{i}"]
        assert total.min() >= -1e-9 * static[i - 1]
        c = r[f"contact{i}"]
        assert set(np.unique(c)) <= {0.0, 1.0}
        np.testing.assert_allclose(total[c == 0], 0.0, atol=1e-9 * static[i - 1])  # in flight the force is zero
        assert np.all(total[c == 1] >= 0)
        lifted += int(np.sum(c == 0))
        # no jump in z_w or v_z_w across contact changes: each step agrees with the trapezoid of its rates
        z, vz, a = r[f"z_w{i}"], r[f"v_z_w{i}"], r[f"a_z_w{i}"]
        for k in np.flatnonzero(np.diff(c) != 0):
            for kk in range(max(k - 1, 0), min(k + 2, t.size - 1)):
                assert abs(z[kk + 1] - z[kk] - 0.5 * (vz[kk] + vz[kk + 1]) * dt) <= 1e-5 * np.abs(vz).max() * dt * 100
                assert abs(vz[kk + 1] - vz[kk] - 0.5 * (a[kk] + a[kk + 1]) * dt) <= 0.05 * np.abs(a).max() * dt
    assert lifted > 20


def test_free_wheel_falls_at_g():
    """A wheel hung on an almost-nothing suspension (k_s3 = 1 N/m, no damper, no friction, far stops)
    flies ballistically: in flight z_w3 is a parabola with z̈ = −g."""
    p = params_for("8dof", k_s3=1.0, c_s3=0.0, F_f=0.0, gap_c=1.0, gap_r=1.0)
    m = build_model(p, "8dof")
    dt = 1e-3
    t, u = _bump_run(m, 15.0, 0.05, 3.0, dt=dt)
    r = simulate_nonlinear(m, t, u)
    c = r["contact3"]
    flight = np.flatnonzero(c == 0)
    assert flight.size >= 20
    # the longest flight
    runs = np.split(flight, np.flatnonzero(np.diff(flight) != 1) + 1)
    run = max(runs, key=len)
    assert run.size >= 20
    inner = run[3:-3]
    tt, z = t[inner], r["z_w3"][inner]
    curvature = 2 * np.polyfit(tt - tt.mean(), z, 2)[0]
    print(f"\nflight of {run.size} samples, z̈_w3 = {curvature:.5f} m/s²")
    assert curvature == pytest.approx(-G_ACC, rel=1e-3)
    assert np.max(np.abs(r["F_t3"][run] + static_tire_loads(m)[2])) <= 1e-9 * static_tire_loads(m)[2]
    # the wheel really flew above the road
    assert np.all(r["z_w3"][inner] > u[inner, 2])


# ---------------------------------------------------------------------------
# 7. bump stops
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_bump_stop_force_law(variant):
    m = build_model(params_for(variant), variant)
    v = m.values
    t, u = _bump_run(m, 15.0, 0.25, 4.0)
    r = simulate_nonlinear(m, t, u)
    k_bs, gc, gr = v["k_bs"], v["gap_c"], v["gap_r"]
    engaged = {"c": 0, "r": 0}
    for i in (1, 2, 3):
        d = r[f"z_w{i}"] - r[f"z_ch_a{i}"]
        F = r[f"F_bs{i}"]
        free = (d <= gc) & (d >= -gr)
        assert np.all(F[free] == 0.0)
        comp, reb = d > gc, d < -gr
        assert np.all(F[comp] > 0) and np.all(F[reb] < 0)
        expect = np.where(comp, k_bs * (d - gc), np.where(reb, k_bs * (d + gr), 0.0))
        np.testing.assert_allclose(F, expect, rtol=0, atol=1e-6 * max(np.abs(F).max(), 1.0))
        engaged["c"] += int(comp.sum())
        engaged["r"] += int(reb.sum())
    assert engaged["c"] > 0 and engaged["r"] > 0


# ---------------------------------------------------------------------------
# 8. bad input, no NaN
# ---------------------------------------------------------------------------
def _bad_inputs(t, u):
    t_nonuniform = t.copy()
    t_nonuniform[5] += 0.3 * (t[1] - t[0])
    u_nan, u_inf = u.copy(), u.copy()
    u_nan[7, 1] = np.nan
    u_inf[3, 2] = np.inf
    t_nan = t.copy()
    t_nan[4] = np.nan
    return [
        (t_nonuniform, u), (t[::-1], u), (t_nan, u), (t[:1], u[:1]), (t.reshape(-1, 1), u),
        (t, u[:, :2]), (t, u[:-1]), (t, u.T), (t, u[:, 0]), (t, u_nan), (t, u_inf),
    ]


@pytest.mark.parametrize("case", range(11))
def test_bad_input_raises_like_simulate(case):
    m = build_model(params_for("9dof"), "9dof")
    t, u = _bump_run(m, 5.0, 0.1, 0.1)
    bt, bu = _bad_inputs(t, u)[case]
    with pytest.raises(ValueError) as linear:
        simulate(m, bt, bu)
    with pytest.raises(ValueError) as nonlinear:
        simulate_nonlinear(m, bt, bu)
    assert str(nonlinear.value) == str(linear.value)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("dt", [1e-3, 1e-2])
def test_a_brutal_bump_launches_the_truck_and_it_lands(variant, dt):
    """A 0.5 m bump at 25 m/s: every output stays finite at 1 ms and at 10 ms, every wheel leaves the road and
    all are back on it at the end.  While all three are off, gravity is the only outside force (bump stops
    and friction act inside), so the vertical momentum Σm·v falls by exactly W·Δt over the flight."""
    m = build_model(params_for(variant), variant)
    t, u = _bump_run(m, 25.0, 0.5, 12.0, dt=dt)
    r = simulate_nonlinear(m, t, u)
    assert np.all(np.isfinite(r.outputs(list(r)))) and np.all(np.isfinite(r.x))
    contact = np.stack([r[f"contact{i}"] for i in (1, 2, 3)], axis=1)
    assert np.all(contact.min(axis=0) == 0.0)  # each wheel lifts off
    assert np.all(contact[t > 10.0] == 1.0)  # and the truck has landed
    if variant == "9dof-paper":
        return  # its beam pivot is fixed to the ground, which holds the beam up in the air too
    airborne = np.flatnonzero(contact.max(axis=1) == 0.0)
    flights = np.split(airborne, np.flatnonzero(np.diff(airborne) != 1) + 1)
    first, last = max(flights, key=len)[[0, -1]]
    assert t[last] - t[first] > 0.3
    qd = np.stack([r[f"v_{d}"] for d in m.dofs], axis=1)
    momentum = qd @ m.matrices.gravity_force / -9.81  # Σ m·J·q̇ of the translational masses (f_g = −Σ m·g·J), up
    loss = momentum[first] - momentum[last]
    # measured: ≤ 4e-7 at 1 ms, ≤ 6e-4 at 10 ms (almost all of it in the steps next to take-off and landing)
    assert loss == pytest.approx(m.matrices.total_weight * (t[last] - t[first]), rel=1e-6 if dt < 2e-3 else 1.5e-3)


def test_membership_of_outputs():
    """`name in result` answers for every output name and is False for others (the Mapping contract)."""
    m = build_model(params_for("8dof"), "8dof")
    t = time_grid(1.0, 1e-3)
    r = simulate_nonlinear(m, t, np.zeros((t.size, 3)))
    assert all(name in r for name in r)
    assert "G_f2" in r and "contact3" in r and "z_ch" in r
    assert "T_piv" not in r and "E_piv" not in r and "nonsense" not in r  # 8dof has no beam pivot
    assert "G_f2" not in simulate(m, t, np.zeros((t.size, 3)))
