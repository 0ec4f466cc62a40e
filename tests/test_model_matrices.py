"""Physics tests of the assembled matrices, the statics and the modes.

Every expected value is computed here, independently of the model code:
hand-written energies of the conventions (docs/model.md), closed-form quarter-car results, a rigid
beam on series springs solved by hand, and eigenvalues of the state matrix
recomputed with numpy.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg

from model import TruckParameters, build_model
from model.assembly import assemble
from model.elements import Dof, Ground, Mass, SpringDamper, Tire
from model.system import eigen_decomposition, state_space
from model.modal import modes as modal_modes

VARIANTS = ("8dof", "9dof-paper", "9dof", "10dof")
g = 9.81  # m/s², the value the model's gravity loads use (model.assembly.GRAVITY)


def params_for(variant: str, **changes) -> TruckParameters:
    """Default T810 set; 10dof needs a pivot mass, so it gets m_Ls = 50 kg."""
    if variant == "10dof":
        changes.setdefault("m_Ls", 50.0)
    return TruckParameters(**changes)


#: A deliberately "asymmetric" parameter set: every value differs from its
#: neighbours so that a swapped index or a wrong lever arm cannot cancel out.
ODD = dict(
    m_ch=5210.0, I_ch=17300.0, m_c=470.0, I_c=290.0, m_s=95.0,
    m_w1=510.0, m_w2=560.0, m_w3=605.0, m_Ls=63.0, I_Ls=18.0,
    k_s1=210e3, k_s2=380e3, k_s3=430e3, c_s1=9.5e3, c_s2=7.1e3, c_s3=8.7e3,
    k_Ls=415e3, c_Ls=3.3e3, c_piv=450.0, k_p=3.3e7, c_p=1.3e4,
    k_t1=1.05e6, k_t2=1.17e6, k_t3=1.23e6, c_t1=1.1e3, c_t2=1.4e3, c_t3=1.7e3,
    k_c1=77e3, k_c2=86e3, c_c1=3.7e3, c_c2=4.4e3, k_seat=11.5e3, c_seat=0.85e3,
    s_ch=2.45, s_2=3.50, s_3=4.82, s_c=0.12, s_cm1=-0.55, s_cm2=0.95, s_seat=0.33,
)


# ---------------------------------------------------------------------------
# hand-written energies (docs/model.md, "Conventions"), one function per variant
# ---------------------------------------------------------------------------
def _hand_energies(p: dict, variant: str):
    """Return functions T(q̇), V(q), D(q̇) with the road at rest (u = 0), and the gravity potential."""
    names = ["z_ch", "th_ch", "z_c", "th_c", "z_s", "z_w1", "z_w2", "z_w3"]
    if variant != "8dof":
        names.append("th_b")
    if variant == "10dof":
        names.append("z_b")
    ix = {n: i for i, n in enumerate(names)}
    s_p = 0.5 * (p["s_2"] + p["s_3"])
    l_Ls = 0.5 * (p["s_3"] - p["s_2"])

    def ch(q, s):  # chassis point at s
        return q[ix["z_ch"]] + (p["s_ch"] - s) * q[ix["th_ch"]]

    def cab(q, s):  # cabin point at s
        return q[ix["z_c"]] + (p["s_c"] - s) * q[ix["th_c"]]

    def pivot(q):
        if variant == "9dof-paper":
            return 0.0
        if variant == "9dof":
            return ch(q, s_p)
        return q[ix["z_b"]]

    def elongations(q):
        """(k name, c name, elongation) of every spring-damper and tire (road at 0)."""
        out = [
            ("k_s1", "c_s1", ch(q, 0.0) - q[ix["z_w1"]]),
            ("k_c1", "c_c1", ch(q, p["s_cm1"]) - cab(q, p["s_cm1"])),
            ("k_c2", "c_c2", ch(q, p["s_cm2"]) - cab(q, p["s_cm2"])),
            ("k_seat", "c_seat", cab(q, p["s_seat"]) - q[ix["z_s"]]),
            ("k_t1", "c_t1", q[ix["z_w1"]]),
            ("k_t2", "c_t2", q[ix["z_w2"]]),
            ("k_t3", "c_t3", q[ix["z_w3"]]),
        ]
        if variant == "8dof":
            out += [
                ("k_s2", "c_s2", ch(q, p["s_2"]) - q[ix["z_w2"]]),
                ("k_s3", "c_s3", ch(q, p["s_3"]) - q[ix["z_w3"]]),
            ]
        else:
            th_b = q[ix["th_b"]]
            out += [
                ("k_Ls", "c_Ls", pivot(q) + l_Ls * th_b - q[ix["z_w2"]]),  # front end carries wheel 2
                ("k_Ls", "c_Ls", pivot(q) - l_Ls * th_b - q[ix["z_w3"]]),
            ]
            pin_angle = 0.0 if variant == "9dof-paper" else q[ix["th_ch"]]
            out.append((None, "c_piv", th_b - pin_angle))
        if variant == "10dof":
            out.append(("k_p", "c_p", ch(q, s_p) - q[ix["z_b"]]))
        return out

    def T(qd):
        t = 0.5 * (p["m_ch"] * qd[ix["z_ch"]] ** 2 + p["I_ch"] * qd[ix["th_ch"]] ** 2
                   + p["m_c"] * qd[ix["z_c"]] ** 2 + p["I_c"] * qd[ix["th_c"]] ** 2
                   + p["m_s"] * qd[ix["z_s"]] ** 2
                   + p["m_w1"] * qd[ix["z_w1"]] ** 2 + p["m_w2"] * qd[ix["z_w2"]] ** 2
                   + p["m_w3"] * qd[ix["z_w3"]] ** 2)
        if variant != "8dof":
            t += 0.5 * p["I_Ls"] * qd[ix["th_b"]] ** 2
        if variant == "9dof":
            t += 0.5 * p["m_Ls"] * ch(qd, s_p) ** 2  # the beam mass rides on the chassis pivot point
        if variant == "10dof":
            t += 0.5 * p["m_Ls"] * qd[ix["z_b"]] ** 2
        return t

    def V(q):
        return sum(0.5 * p[k] * e ** 2 for k, _, e in elongations(q) if k is not None)

    def D(qd):
        return sum(0.5 * p[c] * e ** 2 for _, c, e in elongations(qd))

    def Vg(q):  # gravity potential: weight times height of every translational mass
        v = g * (p["m_ch"] * q[ix["z_ch"]] + p["m_c"] * q[ix["z_c"]] + p["m_s"] * q[ix["z_s"]]
                 + p["m_w1"] * q[ix["z_w1"]] + p["m_w2"] * q[ix["z_w2"]] + p["m_w3"] * q[ix["z_w3"]])
        if variant == "9dof":
            v += g * p["m_Ls"] * ch(q, s_p)
        if variant == "10dof":
            v += g * p["m_Ls"] * q[ix["z_b"]]
        return v

    return tuple(names), T, V, D, Vg


def _hessian_of_quadratic(f, n: int) -> np.ndarray:
    """Matrix H with f(x) = ½ xᵀHx, by polarization of the quadratic form f."""
    e = np.eye(n)
    H = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            H[i, j] = f(e[i] + e[j]) - f(e[i]) - f(e[j])
    return H


# ---------------------------------------------------------------------------
# symmetry and definiteness
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("values", ["default", "odd"])
def test_matrices_symmetric_and_definite(variant, values):
    """M, C, K are symmetric; M is positive definite; K and C are positive semi-definite."""
    p = params_for(variant) if values == "default" else TruckParameters(**ODD)
    m = build_model(p, variant)
    for name in ("M", "C", "K"):
        A = getattr(m, name)
        assert A.shape == (len(m.dofs), len(m.dofs))
        np.testing.assert_allclose(A, A.T, rtol=0, atol=1e-13 * np.abs(A).max(), err_msg=name)
    np.linalg.cholesky(m.M)  # raises unless positive definite
    assert np.linalg.eigvalsh(m.M).min() > 0
    for name in ("K", "C"):
        A = getattr(m, name)
        w = np.linalg.eigvalsh(A)
        assert w.min() >= -1e-10 * w.max(), f"{name} has a negative eigenvalue {w.min():g}"


@pytest.mark.parametrize("variant", VARIANTS)
def test_stiffness_singular_only_for_paper_tandem(variant):
    """K is positive definite when every body is supported; 9dof-paper (chassis on axle 1 only) has exactly one zero eigenvalue."""
    m = build_model(params_for(variant), variant)
    w = scipy.linalg.eigh(m.K, m.M, eigvals_only=True)  # ω², scale-free
    n_zero = int(np.sum(w < 1e-9 * w.max()))
    assert n_zero == (1 if variant == "9dof-paper" else 0)


@pytest.mark.parametrize("variant", VARIANTS)
def test_matrices_match_hand_written_energies(variant):
    """M, K, C equal the Hessians of the kinetic, potential and dissipation energies written from the conventions of docs/model.md."""
    p = TruckParameters(**ODD)
    m = build_model(p, variant)
    names, T, V, D, Vg = _hand_energies(p.values(), variant)
    assert m.dofs == names
    n = len(names)
    for mat, f, label in ((m.M, T, "M"), (m.K, V, "K"), (m.C, D, "C")):
        H = _hessian_of_quadratic(f, n)
        np.testing.assert_allclose(mat, H, rtol=1e-12, atol=1e-9 * np.abs(H).max(), err_msg=label)
    # gravity: generalized force = −∂V_g/∂q, V_g linear in q
    f_g = -np.array([Vg(e) for e in np.eye(n)])
    np.testing.assert_allclose(m.matrices.gravity_force, f_g, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("variant", VARIANTS)
def test_road_input_matrices_are_the_tires(variant):
    """K_u and C_u: road height/rate under axle i pushes only wheel i, with k_ti and c_ti (V = ½k(z_w − u)²)."""
    pv = ODD
    m = build_model(TruckParameters(**pv), variant)
    K_u, C_u = np.zeros((len(m.dofs), 3)), np.zeros((len(m.dofs), 3))
    for i in range(3):
        w = m.dofs.index(f"z_w{i + 1}")
        K_u[w, i], C_u[w, i] = pv[f"k_t{i + 1}"], pv[f"c_t{i + 1}"]
    np.testing.assert_allclose(m.K_u, K_u, rtol=1e-14, atol=0)
    np.testing.assert_allclose(m.C_u, C_u, rtol=1e-14, atol=0)


def test_state_matrices_from_second_order_form():
    """A = [[0, I], [−M⁻¹K, −M⁻¹C]] and B follows from x = [q, q̇ − M⁻¹C_u u] (checked by differentiating the substitution)."""
    m = build_model(TruckParameters(**ODD), "10dof")
    n = len(m.dofs)
    Mi = np.linalg.inv(m.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ m.K, -Mi @ m.C]])
    np.testing.assert_allclose(m.A, A, rtol=1e-10, atol=1e-12 * np.abs(A).max())
    # ẋ₁ = q̇ = x₂ + M⁻¹C_u u ;  ẋ₂ = q̈ − M⁻¹C_u u̇ = M⁻¹(K_u u − K q − C(x₂ + M⁻¹C_u u))
    rng = np.random.default_rng(1)
    x, u, ud = rng.normal(size=2 * n), rng.normal(size=3), rng.normal(size=3)
    q, x2 = x[:n], x[n:]
    qd = x2 + Mi @ m.C_u @ u
    qdd = Mi @ (m.K_u @ u + m.C_u @ ud - m.C @ qd - m.K @ q)
    xdot = np.r_[qd, qdd - Mi @ m.C_u @ ud]
    np.testing.assert_allclose(m.A @ x + m.B @ u, xdot, rtol=1e-9, atol=1e-9 * np.abs(xdot).max())


# ---------------------------------------------------------------------------
# statics
# ---------------------------------------------------------------------------
def _quarter_car_elements(road: int = 0):
    """A 2-DOF quarter car: sprung mass on k_s/c_s, wheel on a tire to ``road`` (the other two unused)."""
    # the assembler wants a tire per road input: the others touch nothing
    tires = tuple(Tire("k_t", "c_t", Dof("z_w") if i == road else Ground(), i) for i in range(3))
    return (
        Mass("m_s", Dof("z_s")),
        Mass("m_w", Dof("z_w")),
        SpringDamper("k_s", "c_s", Dof("z_s"), Dof("z_w"), "suspension"),
    ) + tires


QC = dict(m_s=4000.0, m_w=450.0, k_s=2.1e5, c_s=9e3, k_t=1.2e6, c_t=800.0)


def test_quarter_car_static_deflection():
    """A unit load on the sprung mass deflects it 1/k_s + 1/k_t and the wheel 1/k_t (springs in series)."""
    mats = assemble(_quarter_car_elements(), ("z_s", "z_w"), QC)
    q = np.linalg.solve(mats.K, np.array([1.0, 0.0]))
    np.testing.assert_allclose(q, [1 / QC["k_s"] + 1 / QC["k_t"], 1 / QC["k_t"]], rtol=1e-12)
    # and gravity: total weight on the tire
    assert mats.total_weight == pytest.approx(g * (QC["m_s"] + QC["m_w"]), rel=1e-12)
    q_g = np.linalg.solve(mats.K, mats.gravity_force)
    assert QC["k_t"] * -q_g[1] == pytest.approx(mats.total_weight, rel=1e-12)


def _series(k1, k2):
    return k1 * k2 / (k1 + k2)


def test_8dof_unit_force_at_chassis_cg_vs_rigid_beam_on_three_springs():
    """Unit vertical force at the chassis CG: 8dof equals a hand-solved rigid beam on three series (suspension+tire) springs."""
    p = TruckParameters()
    v = p.values()
    m = build_model(p, "8dof")
    f = np.zeros(len(m.dofs))
    f[m.dofs.index("z_ch")] = 1.0
    q = np.linalg.solve(m.K, f)

    s = np.array([0.0, v["s_2"], v["s_3"]])
    k = np.array([_series(v["k_s1"], v["k_t1"]), _series(v["k_s2"], v["k_t2"]), _series(v["k_s3"], v["k_t3"])])
    d = v["s_ch"] - s  # lever arms: chassis point s moves z + d·th
    K2 = np.array([[k.sum(), (k * d).sum()], [(k * d).sum(), (k * d * d).sum()]])
    z, th = np.linalg.solve(K2, [1.0, 0.0])
    np.testing.assert_allclose([q[m.dofs.index("z_ch")], q[m.dofs.index("th_ch")]], [z, th], rtol=1e-10)
    # the cabin and seat carry no load: they follow the chassis rigidly
    for name, s_pt in (("z_c", v["s_c"]), ("z_s", v["s_seat"])):
        assert q[m.dofs.index(name)] == pytest.approx(z + (v["s_ch"] - s_pt) * th, rel=1e-9)
    assert q[m.dofs.index("th_c")] == pytest.approx(th, rel=1e-9)
    # each wheel sits on its tire carrying the support force k_i·δ_i
    support = -k * (z + d * th)  # compression of each series spring, N
    assert support.sum() == pytest.approx(-1.0, rel=1e-10)  # an upward unit load unloads the supports by 1 N
    for i in range(3):
        zw = q[m.dofs.index(f"z_w{i + 1}")]
        assert zw == pytest.approx(-support[i] / v[f"k_t{i + 1}"], rel=1e-9)


def test_8dof_gravity_loads_vs_hand_statics():
    """8dof static tire loads under gravity equal a hand solution: cabin+seat weight at their CG, rigid chassis on three series springs, wheel weight on its tire."""
    p = TruckParameters(**{k: ODD[k] for k in ("m_ch", "I_ch", "m_c", "m_s", "m_w1", "m_w2", "m_w3", "k_s1", "k_s2", "k_s3", "k_t1", "k_t2", "k_t3", "s_ch", "s_2", "s_3", "s_c", "s_seat")})
    v = p.values()
    se = build_model(p, "8dof").static_equilibrium()

    W_ch, W_cs = g * v["m_ch"], g * (v["m_c"] + v["m_s"])
    s_cs = (v["m_c"] * v["s_c"] + v["m_s"] * v["s_seat"]) / (v["m_c"] + v["m_s"])
    # generalized forces on the chassis (z, th): a vertical force F at s gives moment F·(s_ch − s)
    f = np.array([-(W_ch + W_cs), -W_cs * (v["s_ch"] - s_cs)])
    s = np.array([0.0, v["s_2"], v["s_3"]])
    k = np.array([_series(v["k_s1"], v["k_t1"]), _series(v["k_s2"], v["k_t2"]), _series(v["k_s3"], v["k_t3"])])
    d = v["s_ch"] - s
    W_w = g * np.array([v["m_w1"], v["m_w2"], v["m_w3"]])
    w = W_w / np.array([v["k_t1"], v["k_t2"], v["k_t3"]])  # each wheel first sinks by its own weight on its tire
    # support i: S_i = −k_i (δ_i + w_i) with δ_i = z + d_i·th; chassis balance Σ S_i·[1, d_i] + f = 0
    K2 = np.array([[k.sum(), (k * d).sum()], [(k * d).sum(), (k * d * d).sum()]])
    z, th = np.linalg.solve(K2, f - np.array([(k * w).sum(), (k * w * d).sum()]))
    tire = -k * (z + d * th + w) + W_w
    np.testing.assert_allclose(se.tire_forces, tire, rtol=1e-9)
    assert tire.sum() == pytest.approx(W_ch + W_cs + W_w.sum(), rel=1e-12)


@pytest.mark.parametrize("variant, m_Ls", [("8dof", 0.0), ("8dof", 80.0), ("9dof", 0.0), ("9dof", 80.0), ("10dof", 80.0)])
def test_gravity_tire_loads_sum_to_total_weight(variant, m_Ls):
    """Static tire loads sum to g·(sum of all translational masses), the beam mass included for the beam variants."""
    p = TruckParameters(m_Ls=m_Ls, m_w2=530.0, m_w3=575.0)
    v = p.values()
    se = build_model(p, variant).static_equilibrium()
    masses = v["m_ch"] + v["m_c"] + v["m_s"] + v["m_w1"] + v["m_w2"] + v["m_w3"]
    if variant != "8dof":
        masses += v["m_Ls"]
    assert se.total_weight == pytest.approx(g * masses, rel=1e-12)
    assert se.tire_forces.sum() == pytest.approx(g * masses, rel=1e-10)
    assert np.all(se.tire_forces > 0)  # every tire is pressed (compression +)
    # the static deflection solves K q = f_g: every q is down or small
    m = build_model(p, variant)
    np.testing.assert_allclose(m.K @ se.q, m.matrices.gravity_force, rtol=0, atol=1e-8 * g * masses)


def _leaf_forces(m, q):
    """Leaf-spring forces k_Ls·(wheel − beam end) at both beam ends, computed from the kinematics by hand."""
    v = m.parameters.values()
    d = {n: q[i] for i, n in enumerate(m.dofs)}
    s_p, l = 0.5 * (v["s_2"] + v["s_3"]), 0.5 * (v["s_3"] - v["s_2"])
    pivot = d["z_b"] if "z_b" in d else d["z_ch"] + (v["s_ch"] - s_p) * d["th_ch"]
    end2, end3 = pivot + l * d["th_b"], pivot - l * d["th_b"]
    return v["k_Ls"] * (d["z_w2"] - end2), v["k_Ls"] * (d["z_w3"] - end3)


@pytest.mark.parametrize("variant", ["9dof", "10dof"])
def test_walking_beam_shares_load_equally(variant):
    """Beam moment balance about the mid-point pivot: both leaf ends carry the same force, so equal wheels carry equal loads."""
    se = build_model(params_for(variant), variant).static_equilibrium()
    assert se.tire_forces[1] == pytest.approx(se.tire_forces[2], rel=1e-10)
    # unequal wheels and tires: leaf forces still equal, tire = leaf force + wheel weight
    p = params_for(variant, m_w2=480.0, m_w3=640.0, k_t2=0.9e6, k_t3=1.4e6)
    m = build_model(p, variant)
    se = m.static_equilibrium()
    f2, f3 = _leaf_forces(m, se.q)
    assert f2 == pytest.approx(f3, rel=1e-10)
    assert se.tire_forces[1] == pytest.approx(f2 + g * 480.0, rel=1e-10)
    assert se.tire_forces[2] == pytest.approx(f3 + g * 640.0, rel=1e-10)


def test_9dof_statics_vs_hand_two_support_beam():
    """9dof chassis statics equal a hand-solved beam on axle 1 and one pivot spring 4/(1/k_ser2 + 1/k_ser3) at s_p."""
    p = TruckParameters(m_Ls=70.0, k_t2=0.95e6, k_t3=1.3e6, m_w2=500.0, m_w3=600.0)
    v = p.values()
    m = build_model(p, "9dof")
    se = m.static_equilibrium()
    s_p = 0.5 * (v["s_2"] + v["s_3"])
    W_ch, W_cs, W_b = g * v["m_ch"], g * (v["m_c"] + v["m_s"]), g * v["m_Ls"]
    s_cs = (v["m_c"] * v["s_c"] + v["m_s"] * v["s_seat"]) / (v["m_c"] + v["m_s"])
    f = np.array([-(W_ch + W_cs + W_b), -W_cs * (v["s_ch"] - s_cs) - W_b * (v["s_ch"] - s_p)])
    k1 = _series(v["k_s1"], v["k_t1"])
    kp = 4.0 / (1 / _series(v["k_Ls"], v["k_t2"]) + 1 / _series(v["k_Ls"], v["k_t3"]))
    k, d = np.array([k1, kp]), np.array([v["s_ch"], v["s_ch"] - s_p])
    # wheel weights sink the supports first: axle 1 by W_w1/k_t1, the pivot by the mean of the two rear ones
    w = np.array([g * v["m_w1"] / v["k_t1"], 0.5 * g * (v["m_w2"] / v["k_t2"] + v["m_w3"] / v["k_t3"])])
    K2 = np.array([[k.sum(), (k * d).sum()], [(k * d).sum(), (k * d * d).sum()]])
    z, th = np.linalg.solve(K2, f - np.array([(k * w).sum(), (k * w * d).sum()]))
    assert se.q[m.dofs.index("z_ch")] == pytest.approx(z, rel=1e-9)
    assert se.q[m.dofs.index("th_ch")] == pytest.approx(th, rel=1e-9)
    support = -k * (z + d * th + w)
    expected = np.array([support[0] + g * v["m_w1"], support[1] / 2 + g * v["m_w2"], support[1] / 2 + g * v["m_w3"]])
    np.testing.assert_allclose(se.tire_forces, expected, rtol=1e-9)


def test_8dof_does_not_share_rear_loads_equally():
    """Independent rear axles: the chassis pitch loads axles 2 and 3 differently (no equalizing beam)."""
    se = build_model(TruckParameters(), "8dof").static_equilibrium()
    F2, F3 = se.tire_forces[1], se.tire_forces[2]
    assert abs(F2 - F3) > 0.05 * max(F2, F3)


def test_paper_tandem_has_no_static_equilibrium():
    """9dof-paper: the chassis rests on axle 1 alone, so static_equilibrium raises ValueError."""
    with pytest.raises(ValueError):
        build_model(TruckParameters(), "9dof-paper").static_equilibrium()


def test_uniform_road_lift_moves_everything_rigidly():
    """A road raised by 1 m under all axles lifts every body by 1 m with no pitch (K q = K_u·1 gives the rigid translation)."""
    for variant in ("8dof", "9dof", "10dof"):
        m = build_model(params_for(variant), variant)
        q = np.linalg.solve(m.K, m.K_u @ np.ones(3))
        for i, name in enumerate(m.dofs):
            assert q[i] == pytest.approx(0.0 if name.startswith("th") else 1.0, abs=1e-9), (variant, name)


# ---------------------------------------------------------------------------
# modes
# ---------------------------------------------------------------------------
def test_quarter_car_natural_frequencies_closed_form():
    """Assembled quarter car: undamped ω² from the quadratic m_s m_w ω⁴ − (k_s m_w + (k_s+k_t) m_s) ω² + k_s k_t = 0; damped poles from the quartic."""
    mats = assemble(_quarter_car_elements(), ("z_s", "z_w"), QC)
    ms, mw, ks, kt, cs, ct = (QC[k] for k in ("m_s", "m_w", "k_s", "k_t", "c_s", "c_t"))
    a, b, c = ms * mw, -(ks * mw + (ks + kt) * ms), ks * kt
    w2 = np.sort([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    f_closed = np.sqrt(w2) / (2 * np.pi)

    # run the project's modal analysis on the assembled quarter car (it only needs M, K, A, dofs)
    Mi = np.linalg.inv(mats.M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ mats.K, -Mi @ mats.C]])
    qc = SimpleNamespace(M=mats.M, K=mats.K, C=mats.C, A=A, eigen=eigen_decomposition(A), dofs=mats.dofs, n_dof=2,
                         parameters=SimpleNamespace(s_ch=0.0))
    md = modal_modes(qc)
    np.testing.assert_allclose(md.undamped_frequency_hz, f_closed, rtol=1e-12)

    # damped: det(M s² + C s + K) = 0 written out by hand
    poly = [ms * mw, ms * (cs + ct) + mw * cs, ms * (ks + kt) + mw * ks + cs * ct, cs * kt + ct * ks, ks * kt]
    lam = np.roots(poly)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    np.testing.assert_allclose(md.frequency_hz, np.abs(lam) / (2 * np.pi), rtol=1e-9)
    np.testing.assert_allclose(md.damping_ratio, -lam.real / np.abs(lam), rtol=1e-8)


def test_quarter_car_transmissibility_equals_its_closed_form():
    """z_s/u = S·T/D and z_w/u = T(S − ω²m_s)/D, D = m_s m_w ω⁴ − ω²(m_s(S + T) + m_w S) + S·T, with S = k_s + jωc_s
    and T = k_t + jωc_t (the road-rate term c_t·u̇ included): from the assembled matrices (receptance) and from
    the state-space form x = [q, q̇ − M⁻¹C_u u] (C(sI − A)⁻¹B), with the tire on each road input in turn."""
    ms, mw, ks, cs, kt, ct = (QC[k] for k in ("m_s", "m_w", "k_s", "c_s", "k_t", "c_t"))
    f = np.r_[np.geomspace(0.05, 60.0, 80), 1.2, 9.5]  # through body bounce and wheel hop
    for road in range(3):
        mats = assemble(_quarter_car_elements(road), ("z_s", "z_w"), QC)
        A, B, _ = state_space(mats)
        for fk in f:
            w = 2 * np.pi * fk
            S, T = ks + 1j * w * cs, kt + 1j * w * ct
            D = ms * mw * w**4 - w**2 * (ms * (S + T) + mw * S) + S * T
            expected = np.zeros((2, 3), complex)
            expected[:, road] = S * T / D, T * (S - w**2 * ms) / D  # this road only
            receptance = np.linalg.solve(mats.K - w * w * mats.M + 1j * w * mats.C, mats.K_u + 1j * w * mats.C_u)
            state = np.linalg.solve(1j * w * np.eye(4) - A, B)[:2]
            for H in (receptance, state):
                np.testing.assert_allclose(H, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    # the road-rate term matters: without c_t·u̇ (C_u = 0) the wheel's transmissibility is visibly different
    w = 2 * np.pi * 9.5
    S, T = ks + 1j * w * cs, kt + 1j * w * ct
    z_w = T * (S - w**2 * ms) / (ms * mw * w**4 - w**2 * (ms * (S + T) + mw * S) + S * T)
    no_rate = np.linalg.solve(mats.K - w * w * mats.M + 1j * w * mats.C, mats.K_u)[1, road]
    assert abs(no_rate - z_w) > 0.01 * abs(z_w)


def test_8dof_wheel_hop_with_pinned_chassis():
    """8dof with a near-immovable chassis (m_ch, I_ch at their maximum): wheel hop → √((k_s+k_t)/m_w)."""
    p = TruckParameters(m_ch=1e5, I_ch=1e6, m_w1=450.0, m_w2=600.0, m_w3=700.0)
    v = p.values()
    f = build_model(p, "8dof").modes().undamped_frequency_hz
    for i in (1, 2, 3):
        f_hop = np.sqrt((v[f"k_s{i}"] + v[f"k_t{i}"]) / v[f"m_w{i}"]) / (2 * np.pi)
        # residual coupling through the chassis is of order m_w/m_ch ≈ 0.7 %, times k_s/(k_s+k_t)
        assert np.min(np.abs(f - f_hop)) < 2e-3 * f_hop, (i, f_hop, f)


def test_8dof_default_frequencies_in_documented_band():
    """8dof default modes: eight oscillatory modes between about 1.3 and 8.4 Hz (docs/model.md, "Parameters")."""
    md = build_model(TruckParameters(), "8dof").modes()
    f = md.frequency_hz
    print("8dof modes [Hz]:", np.round(f, 3))
    assert f.size == 8
    assert 1.2 <= f.min() <= 1.4
    assert 8.2 <= f.max() <= 8.5
    assert np.all(np.diff(f) >= 0)


@pytest.mark.parametrize("variant", VARIANTS)
def test_mode_frequency_and_damping_from_eig_of_A(variant):
    """frequency = |λ|/2π and damping = −Re λ/|λ| over the complex eigenvalues of A, recomputed with np.linalg.eig."""
    m = build_model(params_for(variant, c_piv=300.0), variant)
    md = m.modes()
    lam = np.linalg.eig(m.A)[0]
    lam = lam[np.abs(lam) > 1e-6 * np.abs(lam).max()]  # drop the rigid-body pair of 9dof-paper
    osc = lam[lam.imag > 1e-9 * np.abs(lam).max()]
    osc = osc[np.argsort(np.abs(osc))]
    real = lam[np.abs(lam.imag) <= 1e-9 * np.abs(lam).max()]
    assert md.frequency_hz.size == osc.size
    np.testing.assert_allclose(md.frequency_hz, np.abs(osc) / (2 * np.pi), rtol=1e-9)
    np.testing.assert_allclose(md.damping_ratio, -osc.real / np.abs(osc), rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(np.sort(md.real_eigenvalues), np.sort(real.real), rtol=1e-9)
    np.testing.assert_allclose(md.eigenvalues, osc, rtol=1e-9)
    assert np.all(md.damping_ratio > 0) and np.all(md.damping_ratio < 1)
    # undamped frequencies from K φ = ω² M φ
    w2 = np.clip(scipy.linalg.eigh(m.K, m.M, eigvals_only=True), 0, None)
    w2[w2 < 1e-9 * w2.max()] = 0.0
    np.testing.assert_allclose(md.undamped_frequency_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-9, atol=1e-12)
    # displacement shapes are eigenvectors: (λ²M + λC + K) φ = 0
    for j in range(md.shapes.shape[1]):
        l, phi = md.eigenvalues[j], md.shapes[:, j]
        res = (l * l * m.M + l * m.C + m.K) @ phi
        assert np.linalg.norm(res) <= 1e-8 * np.linalg.norm(m.K) * np.linalg.norm(phi)


def test_paper_tandem_rigid_mode_zero_hz_no_nan():
    """9dof-paper: exactly one rigid mode at 0.0 Hz (not NaN): the upper body pitching about the front axle."""
    p = TruckParameters()
    v = p.values()
    m = build_model(p, "9dof-paper")
    md = m.modes()
    assert len(md.rigid_body_labels) == 1
    rows = [r for r in md.table() if r["kind"] == "rigid body"]
    assert len(rows) == 1 and rows[0]["frequency_hz"] == 0.0
    for arr in (md.frequency_hz, md.damping_ratio, md.undamped_frequency_hz, md.eigenvalues, md.shapes,
                md.real_eigenvalues, md.undamped_shapes, md.rigid_body_shapes):
        assert not np.any(np.isnan(arr))
    assert all(np.isfinite(r["frequency_hz"]) and np.isfinite(r["damping_ratio"]) for r in md.table())
    assert md.undamped_frequency_hz[0] == 0.0
    assert md.frequency_hz.size == len(m.dofs) - 1
    assert np.all(md.frequency_hz > 0.5)

    # hand-built rigid mode: every point of chassis, cabin and seat moves −s·θ, wheels and beam still
    phi = np.zeros(len(m.dofs))
    d = {n: i for i, n in enumerate(m.dofs)}
    phi[d["th_ch"]] = phi[d["th_c"]] = 1.0
    phi[d["z_ch"]], phi[d["z_c"]], phi[d["z_s"]] = -v["s_ch"], -v["s_c"], -v["s_seat"]
    assert np.linalg.norm(m.K @ phi) < 1e-9 * np.linalg.norm(m.K)
    assert np.linalg.norm(m.C @ phi) < 1e-9 * np.linalg.norm(m.C)
    reported = md.rigid_body_shapes[:, 0]
    cos = abs(reported @ m.M @ phi) / np.sqrt((reported @ m.M @ reported) * (phi @ m.M @ phi))
    assert cos == pytest.approx(1.0, abs=1e-9)


# ---------------------------------------------------------------------------
# output definitions
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("variant", ["8dof", "10dof"])
def test_deflection_outputs_are_extensions(variant):
    """Each d_* output is the documented spring extension (+ = rebound): upper point minus lower point."""
    p = TruckParameters(**ODD)
    v = p.values()
    m = build_model(p, variant)
    out = m.outputs
    n = len(m.dofs)
    rng = np.random.default_rng(7)
    q = rng.normal(scale=0.01, size=n)
    d = {name: q[i] for i, name in enumerate(m.dofs)}
    ch = lambda s: d["z_ch"] + (v["s_ch"] - s) * d["th_ch"]  # noqa: E731
    cab = lambda s: d["z_c"] + (v["s_c"] - s) * d["th_c"]  # noqa: E731
    # (output, upper point, lower point): the cabin sits on the chassis, the seat on the cabin floor
    expected = {
        "d_s1": ch(0.0) - d["z_w1"],
        "d_cm1": cab(v["s_cm1"]) - ch(v["s_cm1"]),
        "d_cm2": cab(v["s_cm2"]) - ch(v["s_cm2"]),
        "d_seat": d["z_s"] - cab(v["s_seat"]),
    }
    if variant == "8dof":
        expected["d_s2"] = ch(v["s_2"]) - d["z_w2"]
        expected["d_s3"] = ch(v["s_3"]) - d["z_w3"]
    got = {}
    for name in expected:
        assert "extension" in out.descriptions[name] or "+ = rebound" in out.descriptions[name]
        got[name] = out.C[out.index([name])[0]] @ np.r_[q, np.zeros(n)]
    wrong = {k: (got[k], expected[k]) for k in expected if not np.isclose(got[k], expected[k], rtol=1e-12, atol=1e-15)}
    assert not wrong, f"outputs with the wrong sign / definition: {wrong}"


def test_8dof_mode_labels_do_not_invent_a_beam():
    """8dof has independent rear axles and no walking beam, so no mode label may call its motion a beam mode."""
    labels = build_model(TruckParameters(), "8dof").modes().labels
    assert not [lab for lab in labels if "beam" in lab], labels


def test_modes_are_computed_once_per_model_and_read_only():
    model = build_model(TruckParameters(), "9dof")
    first = model.modes()
    assert model.modes() is first
    with pytest.raises(ValueError, match="read-only"):
        first.frequency_hz[0] = 0.0
    fresh = modal_modes(build_model(TruckParameters(), "9dof"))  # computed directly: the same analysis
    np.testing.assert_allclose(first.frequency_hz, fresh.frequency_hz, rtol=1e-12)
    np.testing.assert_allclose(first.damping_ratio, fresh.damping_ratio, rtol=1e-9)
    model.M[0, 0] = model.M[0, 0]  # the model's own mass matrix stays writable
