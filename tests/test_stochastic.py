"""Tests of model.stochastic (random-road response), model.sweep (speed sweeps) and road.RandomRoad.

The frequency-domain results are checked against independent computations:
closed forms of the ISO 8608 PSD, brute-force integrals on dense uniform grids,
long time-domain simulations of random roads, and time-domain bump crossings
weighted by the causal ISO 2631 filters of model.comfort.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from model import TruckParameters, build_model, simulate
from model.comfort import ride_comfort
from model.road import Bump, ProfileRoad, RandomRoad, TimeRoad, axle_positions, time_grid
from model.roughness import ISO8608_GD_N0, N0, profile_rms, temporal_road_psd
from model.stochastic import StochasticResponse, random_road_response, stationary_vdv
from model.sweep import SpeedSweep, max_safe_speed, speed_sweep
from model.weighting import weighting_gain

P = TruckParameters()
UNDAMPED_TIRES = {"c_t1": 0.0, "c_t2": 0.0, "c_t3": 0.0}


@pytest.fixture(scope="module")
def models():
    return {v: build_model(P, v) for v in ("8dof", "9dof", "9dof-paper")}


# ---------------------------------------------------------------------------
# RandomRoad
# ---------------------------------------------------------------------------


def _random_road(road_class, seed, v, t, pos, dx=0.05):
    """The road that just covers the run: axle 3 at the profile start at t = 0, a few steps spare at the end."""
    return RandomRoad(road_class, seed=seed, length=pos[2] + v * t[-1] + 4 * dx, dx=dx, start=-pos[2])


def test_random_road_delays_and_band():
    v, dt = 12.0, 0.005
    t = time_grid(40.0, dt)
    pos = axle_positions(P)
    road = _random_road("D", 7, v, t, pos)
    u = road.inputs(t, v, pos)
    x, z = road.profile
    assert u.shape == (t.size, 3)
    assert x[-1] - x[0] >= v * t[-1] + pos[2]  # axle 3 covers the whole run on the profile
    # axle i is at x = v t − s_i: axle 3 starts at the profile start
    for i in range(3):
        np.testing.assert_allclose(u[:, i], np.interp(v * t - pos[i], x, z), atol=1e-15)
    assert u[0, 2] == pytest.approx(z[0])
    # the same seed gives the same road; the band is ISO 8608's 0.011..2.83 cycles/m
    np.testing.assert_array_equal(_random_road("D", 7, v, t, pos).inputs(t, v, pos), u)
    dn = 1.0 / (x[-1] - x[0])
    k = np.arange(math.ceil(0.011 / dn), math.floor(2.83 / dn) + 1)
    discrete_var = np.sum(ISO8608_GD_N0["D"] * (k * dn / N0) ** -2 * dn)  # Σ A_k²/2 over the harmonics
    assert np.var(z[:-1]) == pytest.approx(discrete_var, rel=1e-9)
    with pytest.raises(ValueError, match="dx"):
        RandomRoad("C", dx=0.2)  # Nyquist 2.5 < 2.83 cycles/m
    with pytest.raises(ValueError, match="speed"):
        road.inputs(t, 0.0, pos)
    with pytest.raises(ValueError, match="road_class"):
        RandomRoad("Z")


# ---------------------------------------------------------------------------
# random_road_response against closed forms and brute-force integrals
# ---------------------------------------------------------------------------


def test_road_input_rms_is_the_iso_band_rms(models):
    m = models["8dof"]
    for v in (5.0, 20.0):
        r = random_road_response(m, "C", v, outputs=["u1", "u3"])
        assert isinstance(r, StochasticResponse)
        # H = 1 (with a pure delay for axle 3): the band r.m.s. of the road itself
        expected = profile_rms("C", 0.011, 2.83)
        assert r.rms["u1"] == pytest.approx(expected, rel=1e-6)
        assert r.rms["u3"] == pytest.approx(expected, rel=1e-6)
        assert r.f_band == pytest.approx((v * 0.011, v * 2.83))
    # unbounded band: sqrt(Gd(n0) n0² / n_min), through the analytic tail (undamped tires: with
    # tire damping the tire force, always computed for the loads, has no finite variance there)
    m = build_model(P.updated(**UNDAMPED_TIRES), "8dof")
    r = random_road_response(m, "B", 15.0, outputs=["u1"], n_max=math.inf)
    assert r.rms["u1"] == pytest.approx(math.sqrt(ISO8608_GD_N0["B"] * N0**2 / 0.011), rel=1e-6)


def _brute_force(model, v, name, weighting=None, n=400_001):
    f = np.linspace(v * 0.011, v * 2.83, n)
    H = model.frequency_response(f, [name], speed=v).combined[:, 0]
    g = np.abs(H) ** 2 * temporal_road_psd("C", v, f)
    if weighting:
        g = g * weighting_gain(weighting, f) ** 2
    return math.sqrt(trapezoid(g, f))


@pytest.mark.parametrize("variant", ["8dof", "9dof", "9dof-paper"])
def test_rms_matches_dense_uniform_integral(models, variant):
    m, v = models[variant], 15.0
    r = random_road_response(m, "C", v, outputs=["z_ch", "a_z_s", "F_t2"])
    # the 9dof tramp mode (ζ ≈ 0.0007) is the hard case for the integration grid
    for name in ("z_ch", "a_z_s", "F_t2"):
        assert r.rms[name] == pytest.approx(_brute_force(m, v, name), rel=2e-4), name
    assert r.a_w == pytest.approx(_brute_force(m, v, "a_z_s", "Wk"), rel=2e-4)
    assert r.a_wf == pytest.approx(_brute_force(m, v, "a_z_s", "Wf"), rel=2e-4)
    assert r.tire_rms[1] == pytest.approx(r.rms["F_t2"])
    np.testing.assert_allclose(r.dlc, r.tire_rms / r.static.forces)
    if variant == "9dof-paper":
        assert r.static.note


def test_psd_on_a_user_grid(models):
    m, v = models["9dof"], 10.0
    f = np.linspace(0.05, 40.0, 200_001)  # wider than the band: zero outside it
    r = random_road_response(m, "C", v, outputs=["z_ch"], f_hz=f)
    assert np.all(r.psd_of("z_ch")[f < v * 0.011] == 0) and np.all(r.psd_of("z_ch")[f > v * 2.83] == 0)
    H = m.frequency_response(f, ["z_ch"], speed=v).combined[:, 0]
    band = (f >= v * 0.011) & (f <= v * 2.83)
    np.testing.assert_allclose(r.psd_of("z_ch")[band], (np.abs(H) ** 2 * temporal_road_psd("C", v, f))[band], rtol=1e-10)
    np.testing.assert_allclose(r.road_psd[band], temporal_road_psd("C", v, f[band]), rtol=1e-12)
    assert math.sqrt(trapezoid(r.seat_psd_wk, f)) == pytest.approx(r.a_w, rel=2e-3)


def test_grid_convergence_and_class_scaling(models):
    m = models["9dof"]
    a = random_road_response(m, "C", 12.0)
    b = random_road_response(m, "C", 12.0, n_points=8000)
    for name in a.outputs:
        assert a.rms[name] == pytest.approx(b.rms[name], rel=1e-4), name
    # Gd(n0) is 4x per class: every r.m.s. doubles
    d = random_road_response(m, "D", 12.0)
    for name in a.outputs:
        assert d.rms[name] == pytest.approx(2 * a.rms[name], rel=1e-12)
    assert d.a_w == pytest.approx(2 * a.a_w, rel=1e-12)


def test_tire_force_tail_without_upper_band_limit():
    # beyond the wheel-hop modes the wheel stands still and F_t = k_t·u, so the road band
    # above n = 10 cycles/m adds k_t² Gd(n0) n0² / 10 to the variance
    m = build_model(P.updated(**UNDAMPED_TIRES), "8dof")
    v = 15.0
    finite = random_road_response(m, "C", v, outputs=["F_t1", "a_z_s"], n_max=10.0)
    inf = random_road_response(m, "C", v, outputs=["F_t1", "a_z_s"], n_max=math.inf)
    extra = inf.rms["F_t1"] ** 2 - finite.rms["F_t1"] ** 2
    assert extra == pytest.approx(P.k_t1**2 * ISO8608_GD_N0["C"] * N0**2 / 10.0, rel=0.01)
    assert inf.a_w == pytest.approx(finite.a_w, rel=1e-4)  # the seat does not feel the short waves
    # with tire damping the tire force PSD is flat at high frequency: no finite variance
    damped = build_model(P.updated(**{**UNDAMPED_TIRES, "c_t1": 500.0}), "8dof")
    with pytest.raises(ValueError, match="F_t1.*n_max"):
        random_road_response(damped, "C", v, outputs=["F_t1"], n_max=math.inf)


def test_random_road_response_rejects_bad_input(models):
    m = models["8dof"]
    with pytest.raises(ValueError, match="speed"):
        random_road_response(m, "C", -1.0)
    with pytest.raises(ValueError, match="road_class"):
        random_road_response(m, "Q", 10.0)
    with pytest.raises(ValueError, match="unknown output"):
        random_road_response(m, "C", 10.0, outputs=["nope"])
    with pytest.raises(ValueError, match="n_max"):
        random_road_response(m, "C", 10.0, n_min=1.0, n_max=0.5)
    with pytest.raises(ValueError, match="n_points"):
        random_road_response(m, "C", 10.0, n_points=10)


# ---------------------------------------------------------------------------
# frequency domain against long time-domain simulations of random roads
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "variant, changes",
    [
        ("8dof", {}),
        # The default 9dof tramp mode has ζ ≈ 0.0007: a 35 s time constant and a 0.01 Hz
        # band, so a 1000 s record estimates its share of F_t2 only to about ±5 %.  A little
        # pivot damping (ζ ≈ 9 %) makes the record long enough; the coupled-beam code is the same.
        ("9dof", {"c_piv": 4e3}),
    ],
)
def test_frequency_domain_matches_long_simulation(variant, changes):
    p = P.updated(**changes)
    m = build_model(p, variant)
    v, dt, settle = 15.0, 0.004, 20.0
    t = time_grid(1000.0, dt)  # 15 km of class C road
    u = _random_road("C", 11, v, t, axle_positions(p)).inputs(t, v, axle_positions(p))
    r = simulate(m, t, u)
    fd = random_road_response(m, "C", v, outputs=["z_ch", "a_z_s", "F_t2"])
    k = int(round(settle / dt))  # drop the start-up transient (the run starts at rest on an uneven road)
    # Tolerances are ~2.5x the error this fixed seed (11) shows (8dof / 9dof): z_ch -0.14/-0.10 %,
    # a_z_s +0.015/+0.018 %, F_t2 -0.75/-0.37 % (the sampled road's short waves: -0.7 % on every seed
    # for 8dof), a_w +0.015/+0.026 %, VDV -0.05/-0.08 %, MSDV -0.13/-0.13 %.  Another seed moves them by
    # the record's sampling spread (a_w up to 0.3 %, VDV up to 1.2 % over seeds 1-6), so keep the seed.
    tol = {"z_ch": 0.004, "a_z_s": 5e-4, "F_t2": 0.02}
    for name in ("z_ch", "a_z_s", "F_t2"):
        td = math.sqrt(np.mean(r[name][k:] ** 2))
        assert td == pytest.approx(fd.rms[name], rel=tol[name]), name
    rc = ride_comfort(t, r["a_z_s"], settle_time=settle)
    assert rc.a_w == pytest.approx(fd.a_w, rel=8e-4)
    # Gaussian stationary response: VDV = a_w (3T)^¼, MSDV = a_wf √T
    assert rc.vdv == pytest.approx(fd.vdv(rc.duration), rel=0.002)
    assert rc.msdv == pytest.approx(fd.msdv(rc.duration), rel=0.003)


def test_stationary_vdv_is_the_fourth_moment_of_a_gaussian(models):
    """VDV = (∫a_w(t)⁴dt)^¼ → (T·E[a⁴])^¼ for a stationary Gaussian a_w(t) of r.m.s. a_w; E[a⁴] here by
    Gauss-Hermite quadrature of the normal density (exact for a quartic), not by the factor 3."""
    x, weight = np.polynomial.hermite_e.hermegauss(8)  # ∫ f(x) exp(-x²/2) dx
    fourth_moment = np.sum(weight * x**4) / math.sqrt(2 * math.pi)  # E[X⁴], X ~ N(0, 1)
    second_moment = np.sum(weight * x**2) / math.sqrt(2 * math.pi)
    fd = random_road_response(models["8dof"], "C", 15.0)
    for T in (60.0, 3600.0, 8 * 3600.0):
        expected = (T * fourth_moment * fd.a_w**4) ** 0.25
        assert fd.vdv(T) == pytest.approx(expected, rel=1e-12)
        assert stationary_vdv(fd.a_w, T) == pytest.approx(expected, rel=1e-12)
        # MSDV = (∫a_wf² dt)^½ = a_wf √T: the second moment, by the same quadrature
        assert fd.msdv(T) == pytest.approx(math.sqrt(T * second_moment * fd.a_wf**2), rel=1e-12)


# ---------------------------------------------------------------------------
# speed sweeps
# ---------------------------------------------------------------------------


def test_random_sweep_equals_single_speed_response(models):
    speeds = np.linspace(4.0, 28.0, 13)  # contains 16 m/s
    sw = speed_sweep(P, ("8dof", "9dof"), speeds, "C", route_length=5000.0)
    assert isinstance(sw, SpeedSweep) and sw.kind == "random road"
    j = int(np.flatnonzero(np.isclose(speeds, 16.0))[0])
    for variant in ("8dof", "9dof"):
        r = random_road_response(models[variant], "C", 16.0)
        res = sw[variant]
        # two different integration grids (this speed's band vs the whole sweep's)
        assert res.a_w[j] == pytest.approx(r.a_w, rel=1e-4)
        assert res.a_wf[j] == pytest.approx(r.a_wf, rel=1e-4)
        np.testing.assert_allclose(res.dlc[j], r.dlc, rtol=1e-4)
        assert res.worst_dlc[j] == pytest.approx(r.worst_dlc, rel=1e-4)
        assert res.imbalance_dynamic_rms[j] == pytest.approx(r.imbalance_dynamic_rms, rel=1e-4)
        T = 5000.0 / 16.0
        assert res.vdv[j] == pytest.approx(r.a_w * (3 * T) ** 0.25, rel=1e-4)
        assert res.msdv[j] == pytest.approx(r.a_wf * math.sqrt(T), rel=1e-4)
        np.testing.assert_allclose(res.min_total_load[j], r.static.forces - 3 * r.tire_rms, rtol=1e-4)
        assert res.comfort[j] == r.comfort


def test_aw_rises_with_speed_on_a_random_road():
    # above the wheelbase-filtering plateau (≈ 6-8 m/s for the 8dof) a_w rises monotonically
    speeds = np.linspace(9.0, 30.0, 22)
    sw = speed_sweep(P, ("8dof", "9dof"), speeds, "C")
    for variant in sw.variants:
        assert np.all(np.diff(sw[variant].a_w) > 0), variant
        assert np.all(np.diff(sw[variant].vdv) > 0)  # a_w grows faster than T^-¼ shrinks


def test_sweep_limit_is_consistent_with_its_criteria():
    speeds = np.linspace(2.0, 30.0, 50)
    sw = speed_sweep(P, ("8dof",), speeds, "C")
    res = sw["8dof"]
    lim = res.limit
    k = int(np.flatnonzero(speeds == lim.grid_speed)[0])
    ok = (res.a_w < 0.63) & (res.worst_dlc < 1 / 3)
    assert np.all(ok[: k + 1]) and not ok[k + 1]
    assert speeds[k] <= lim.speed <= speeds[k + 1]
    np.testing.assert_array_equal(res.tires_on_ground, res.worst_dlc < 1 / 3)


def _td_bump(p, variant, bump, v, record, dt=0.004, lead=1.0):
    m = build_model(p, variant)
    t = time_grid(record, dt)
    r = simulate(m, t, dataclasses.replace(bump, start=v * lead).inputs(t, v, axle_positions(p)))
    return t, r


def _assert_tire_loads_match(res, r):
    """Tire loads of a one-speed sweep against a time-domain crossing: DLC and minimum total load over the record."""
    S = res.static.forces
    F = r.outputs(["F_t1", "F_t2", "F_t3"])
    np.testing.assert_allclose(res.dlc[0], np.sqrt(np.mean(F**2, axis=0)) / S, rtol=0.01)
    np.testing.assert_allclose(res.min_total_load[0], S + F.min(axis=0), atol=0.02 * S.min())


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
@pytest.mark.parametrize("v", [4.0, 20.0])
def test_bump_sweep_matches_time_domain(variant, v):
    bump = Bump(0.05, 0.5, 0.5)
    zero = speed_sweep(P, (variant,), [v], bump)[variant]
    causal = speed_sweep(P, (variant,), [v], bump, weighting_phase="causal")[variant]
    record = zero.record_duration[0]
    assert record == pytest.approx(1.0 + (bump.length + P.s_3) / v + 5.0)
    t, r = _td_bump(P, variant, bump, v, record)
    rc = ride_comfort(t, r["a_z_s"])  # causal digital Wk/Wf filters from rest
    # a_w and MSDV are weighted energies, the same for |W| and W (Parseval): only the
    # digital filter's ≤ 1 % tolerance and the Wf tail after the record separate them.
    for res in (zero, causal):
        assert res.a_w[0] == pytest.approx(rc.a_w, rel=0.01)
        assert res.msdv[0] == pytest.approx(rc.msdv, rel=0.01)
    # VDV (fourth power) depends on the phase: causal matches, zero-phase reshapes the peaks
    assert causal.vdv[0] == pytest.approx(rc.vdv, rel=0.01)
    assert zero.vdv[0] == pytest.approx(rc.vdv, rel=0.08)
    _assert_tire_loads_match(zero, r)


def test_bump_sweep_is_free_of_wraparound():
    # The 9dof tramp mode rings for minutes.  Alone, 10 m/s gets a short FFT period; in a sweep
    # down to 2 m/s a much longer one.  Without the exponential window the ringing would wrap
    # differently onto the start of the two records.
    bump = Bump(0.05, 0.5, 0.5)
    alone = speed_sweep(P, ("9dof",), [10.0], bump)["9dof"]
    swept = speed_sweep(P, ("9dof",), [2.0, 6.0, 10.0], bump)["9dof"]
    for field in ("a_w", "vdv", "msdv", "worst_dlc", "imbalance_dynamic_rms"):
        assert getattr(swept, field)[2] == pytest.approx(getattr(alone, field)[0], rel=1e-4), field
    np.testing.assert_allclose(swept.min_total_load[2], alone.min_total_load[0], rtol=1e-4)


def test_bump_liftoff_in_sweep_matches_simulation():
    bump = Bump(0.03, 0.4, 0.4)
    sw = speed_sweep(P, ("8dof",), [3.0, 15.0], bump)["8dof"]
    for j, v in enumerate((3.0, 15.0)):
        t, r = _td_bump(P, "8dof", bump, v, sw.record_duration[j])
        total_min = sw.static.forces + r.outputs(["F_t1", "F_t2", "F_t3"]).min(axis=0)
        assert sw.tires_on_ground[j] == bool(np.all(total_min > 0))
    assert sw.tires_on_ground[0] and not sw.tires_on_ground[1]


def test_sweep_road_objects():
    speeds = [5.0, 15.0]
    # a RandomRoad sweeps its class and band; its seed and length do not matter
    letter = speed_sweep(P, ("8dof",), speeds, "c", n_min=0.02, n_max=2.0)
    obj = speed_sweep(P, ("8dof",), speeds, RandomRoad("C", seed=3, length=500.0, n_min=0.02, n_max=2.0))
    assert letter.road == "C" and obj.kind == letter.kind == "random road"
    for field in ("a_w", "vdv", "dlc", "min_total_load"):
        np.testing.assert_array_equal(getattr(obj["8dof"], field), getattr(letter["8dof"], field))
    # where a bump lies does not matter: axle 1 meets its start lead_time after the start
    at0 = speed_sweep(P, ("8dof",), speeds, Bump(0.05, 0.5, 0.5))["8dof"]
    at40 = speed_sweep(P, ("8dof",), speeds, Bump(0.05, 0.5, 0.5, start=40.0))["8dof"]
    for field in ("a_w", "vdv", "msdv", "dlc", "min_total_load", "record_duration"):
        np.testing.assert_allclose(getattr(at40, field), getattr(at0, field), rtol=1e-9)
    # the same bump as a finely sampled profile
    bump = Bump(0.05, 0.5, 0.5, start=-7.0)
    x = np.linspace(-7.0, -7.0 + bump.length, 2001)
    prof = speed_sweep(P, ("8dof",), speeds, ProfileRoad(x, bump.height_at(x)))
    assert prof.kind == "profile"
    for field in ("a_w", "vdv", "msdv", "dlc", "min_total_load", "record_duration"):
        np.testing.assert_allclose(getattr(prof["8dof"], field), getattr(at0, field), rtol=1e-4)


def test_profile_sweep_matches_time_domain():
    # a measured-looking profile that starts and ends at different heights, away from x = 0:
    # the truck approaches at rest on level road at the height of the profile's start
    x = np.linspace(30.0, 42.0, 121)
    z = 0.02 + 0.01 * np.sin(2 * np.pi * (x - 30.0) / 3.0) + 0.015 * (x - 30.0) / 12.0
    road = ProfileRoad(x, z)
    v, lead = 8.0, 1.0
    res = speed_sweep(P, ("8dof",), [v], road, lead_time=lead, weighting_phase="causal")["8dof"]
    record = res.record_duration[0]
    assert record == pytest.approx(lead + (12.0 + P.s_3) / v + 5.0)
    t = time_grid(record, 0.004)
    x1 = 30.0 + v * (t - lead)  # axle 1 at x = 30 m at t = lead
    u = np.column_stack([road.height_at(x1 - s) for s in axle_positions(P)]) - z[0]
    r = simulate(build_model(P, "8dof"), t, u)
    rc = ride_comfort(t, r["a_z_s"])
    assert res.a_w[0] == pytest.approx(rc.a_w, rel=0.01)
    assert res.vdv[0] == pytest.approx(rc.vdv, rel=0.01)
    assert res.msdv[0] == pytest.approx(rc.msdv, rel=0.01)
    _assert_tire_loads_match(res, r)


def test_sweep_other_variants_and_bad_input():
    sw = speed_sweep(P, ("9dof-paper",), [5.0, 10.0], "B")
    assert sw["9dof-paper"].static.note
    sb = speed_sweep(P.updated(m_Ls=100.0), ("10dof",), [5.0, 10.0], Bump())
    assert np.all(np.isfinite(sb["10dof"].a_w))
    with pytest.raises(ValueError, match="speeds"):
        speed_sweep(P, ("8dof",), [10.0, 5.0])
    with pytest.raises(ValueError, match="speeds"):
        speed_sweep(P, ("8dof",), [0.0, 5.0])
    with pytest.raises(ValueError, match="road"):
        speed_sweep(P, ("8dof",), [5.0], 3.0)
    with pytest.raises(ValueError, match="road_class"):
        speed_sweep(P, ("8dof",), [5.0], "X")
    with pytest.raises(ValueError, match="variant"):
        speed_sweep(P, ("11dof",), [5.0])
    with pytest.raises(ValueError, match="weighting_phase"):
        speed_sweep(P, ("8dof",), [5.0], Bump(), weighting_phase="linear")
    with pytest.raises(ValueError, match="route_length"):
        speed_sweep(P, ("8dof",), [5.0], "C", route_length=0.0)
    with pytest.raises(ValueError, match="time-history road"):
        speed_sweep(P, ("8dof",), [5.0], TimeRoad([0.0, 1.0], np.zeros((2, 3))))
    with pytest.raises(ValueError, match="n_min"):
        speed_sweep(P, ("8dof",), [5.0], RandomRoad("C"), n_min=0.05)
    with pytest.raises(ValueError, match="lead_time"):
        speed_sweep(P, ("8dof",), [5.0], Bump(), lead_time=-1.0)
    with pytest.raises(ValueError, match="variant"):
        sw["8dof"]


# ---------------------------------------------------------------------------
# highest-speed logic on synthetic data
# ---------------------------------------------------------------------------


def test_max_safe_speed_synthetic():
    v = np.arange(1.0, 11.0)  # 1..10 m/s
    ones = np.ones_like(v)
    # comfort: a_w = 0.1 v crosses 0.63 at 6.3 m/s
    lim = max_safe_speed(v, 0.1 * v, ones, 0.63)
    assert lim.speed == pytest.approx(6.3) and lim.grid_speed == 6.0 and lim.limited_by == "comfort"
    # tires: margin 1 − v/7.5 crosses 0 at 7.5 m/s
    lim = max_safe_speed(v, 0.01 * v, 1 - v / 7.5, 0.63)
    assert lim.speed == pytest.approx(7.5) and lim.grid_speed == 7.0 and lim.limited_by == "tire lift-off"
    # both fail between 6 and 7 m/s; the earlier crossing (comfort, 6.3) binds
    lim = max_safe_speed(v, 0.1 * v, 1 - v / 6.5, 0.63)
    assert lim.speed == pytest.approx(6.3) and lim.limited_by == "comfort"
    # the same crossing: both named
    lim = max_safe_speed(v, 0.1 * v, 1 - v / 6.3, 0.63)
    assert lim.speed == pytest.approx(6.3) and lim.limited_by == "comfort and tire lift-off"
    # a resonance: fails at 4 m/s, acceptable again above; the limit is the first crossing
    aw = np.where(v == 4.0, 0.8, 0.3)
    lim = max_safe_speed(v, aw, ones, 0.63)
    assert lim.grid_speed == 3.0 and lim.speed == pytest.approx(3.0 + 0.33 / 0.5)
    # everything acceptable / nothing acceptable
    lim = max_safe_speed(v, 0.01 * v, ones)
    assert lim.speed == 10.0 and lim.limited_by == "none within the sweep"
    lim = max_safe_speed(v, 0.7 + 0 * v, ones)
    assert lim.speed is None and lim.grid_speed is None and lim.limited_by == "comfort"
    with pytest.raises(ValueError, match="a_w"):
        max_safe_speed(v, -ones, ones)
    with pytest.raises(ValueError, match="comfort_threshold"):
        max_safe_speed(v, ones, ones, 0.0)


# ---------------------------------------------------------------------------
# one eigen-decomposition per model
# ---------------------------------------------------------------------------


def test_one_eigen_decomposition_per_model(monkeypatch):
    calls = []
    eig = np.linalg.eig
    monkeypatch.setattr(np.linalg, "eig", lambda a: calls.append(a.shape) or eig(a))
    for variant in ("8dof", "9dof-paper"):
        m = build_model(P, variant)
        md = m.modes()
        fr = m.frequency_response([0.5, 2.0, 10.0], ["z_ch", "F_t2"], speed=10.0)
        random_road_response(m, "C", 10.0)
        m.modes()
        assert len(calls) == 1
        # the shared arrays are read-only, and modes() sorted a copy
        assert not m.eigen.values.flags.writeable and not m.eigen.vectors.flags.writeable
        np.testing.assert_allclose(md.eigenvalues, m.modes().eigenvalues)
        assert np.all(np.isfinite(fr.combined))
        calls.clear()
    from model import sweep as sweep_module

    with sweep_module._SWEEPS_LOCK:
        sweep_module._SWEEPS.clear()
    speed_sweep(P, ("8dof", "9dof"), [5.0, 10.0], Bump())
    assert len(calls) == 2  # one per swept model
    speed_sweep(P, ("8dof", "9dof"), [5.0, 10.0], Bump())
    assert len(calls) == 2  # and none again: an equal design's sweep is shared


def test_transfer_without_eigenvectors_matches_modal_sum():
    # 9dof-paper's rigid pitch makes V ill-conditioned (cond ≈ 1e7 at the defaults; from 1e8 on
    # transfer() solves (sI − A) X = B instead): both ways agree
    from model.frequency import transfer

    m = build_model(P, "9dof-paper")
    s = 0.3 + 2j * np.pi * np.geomspace(0.05, 50.0, 40)
    modal = transfer(m, s, ("z_ch", "th_ch", "a_z_s", "F_t2"))
    m.__dict__["eigen"] = dataclasses.replace(m.eigen, defective=True, modal_inputs=None)
    solved = transfer(m, s, ("z_ch", "th_ch", "a_z_s", "F_t2"))
    for j in range(solved.shape[1]):  # per output: their units differ
        np.testing.assert_allclose(modal[:, j], solved[:, j], rtol=1e-6, atol=1e-9 * np.abs(solved[:, j]).max())


def test_sweeps_are_computed_once_per_design_and_road():
    """Equal designs on an equal road share a variant's sweep; a parameter only the 9dof reads re-sweeps the 9dof
    alone; a road given by identity (a profile) is not mistaken for another; a cached sweep equals a fresh one."""
    from model import sweep as sweep_module
    from model.sweep import speed_sweep

    speeds = np.linspace(2.0, 20.0, 5)
    bump = Bump(0.1, 1.0, 1.0, start=5.0)
    first = speed_sweep(TruckParameters(), ("8dof", "9dof"), speeds, road=bump)
    again = speed_sweep(TruckParameters(), ("8dof", "9dof"), speeds, road=Bump(0.1, 1.0, 1.0, start=5.0))
    assert again.results["8dof"] is first.results["8dof"] and again.results["9dof"] is first.results["9dof"]
    beam = speed_sweep(TruckParameters(k_Ls=1.5 * TruckParameters().k_Ls), ("8dof", "9dof"), speeds, road=bump)
    assert beam.results["8dof"] is first.results["8dof"] and beam.results["9dof"] is not first.results["9dof"]
    x = np.linspace(0.0, 30.0, 301)
    profile_a, profile_b = ProfileRoad(x, 0.05 * np.sin(x)), ProfileRoad(x, 0.05 * np.cos(x))
    a = speed_sweep(TruckParameters(), ("9dof",), speeds, road=profile_a).results["9dof"]
    b = speed_sweep(TruckParameters(), ("9dof",), speeds, road=profile_b).results["9dof"]
    assert not np.allclose(a.a_w, b.a_w)
    with sweep_module._SWEEPS_LOCK:
        sweep_module._SWEEPS.clear()
    fresh = speed_sweep(TruckParameters(), ("8dof", "9dof"), speeds, road=bump)
    assert fresh.results["9dof"] is not first.results["9dof"]
    np.testing.assert_array_equal(fresh.results["9dof"].a_w, first.results["9dof"].a_w)
    np.testing.assert_array_equal(fresh.results["8dof"].dlc, first.results["8dof"].dlc)
