"""Undamped and lightly damped modes in the random-road and speed-sweep results, and the
record definition shared by the profile sweep and a time simulation.

Every expectation is computed independently of the code under test: damping ratios from
the eigenvalues of A, band shares from dense uniform-grid integrals of |H_comb|²·G_u or
from the FFT of a time simulation, ride metrics from simulate + ride_comfort.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.integrate import trapezoid

from model import TruckParameters, build_model, simulate
from model.comfort import ride_comfort
from model.loads import tire_load_report
from model.modal import LIGHT_DAMPING, UNDAMPED_ZETA
from model.road import Bump, axle_positions, time_grid
from model.roughness import temporal_road_psd
from model.spectral import integration_grid, random_road_spectra
from model.stochastic import random_road_response
from model.sweep import speed_sweep

P = TruckParameters()
#: The paper's linear case (the "Paper: undamped tires and pivot" preset): walk mode ζ ≈ 0.00065.
PAPER = P.updated(c_t1=0.0, c_t2=0.0, c_t3=0.0, c_piv=0.0)
#: No damping anywhere in the tandem: the beam walk and beam pitch modes are exactly undamped.
UNDAMPED = PAPER.updated(c_Ls=0.0)
BUMP = Bump(0.1, 1.0, 1.0, start=5.0)


def _zeta_from_eigenvalues(model) -> tuple[np.ndarray, np.ndarray]:
    """ζ and damped frequency (Hz) of the oscillatory poles of A (rigid-body poles at 0 excluded)."""
    lam = np.linalg.eigvals(model.A)
    lam = lam[(lam.imag > 1e-6) & (np.abs(lam) > 1e-3)]
    return -lam.real / np.abs(lam), lam.imag / (2 * np.pi)


# ---------------------------------------------------------------------------
# undamped modes: a clear ValueError instead of overflow or grid-dependent numbers
# ---------------------------------------------------------------------------


def _damped_by(message: str, label: str) -> list[str]:
    clause = re.search(re.escape(f"'{label}'") + r"[^;]*?would be damped by ([^(;]+)\(zero now", message)
    assert clause, message
    return [name.strip() for name in clause.group(1).split(",")]


def test_undamped_mode_raises_in_random_road_response():
    m = build_model(UNDAMPED, "9dof")
    zeta, f_d = _zeta_from_eigenvalues(m)
    walk = np.argmin(np.abs(f_d - 6.97))
    assert abs(zeta[walk]) < UNDAMPED_ZETA  # the premise, from the eigenvalues alone
    with pytest.raises(ValueError) as err:
        random_road_response(m, "C", 15.0)
    msg = str(err.value)
    assert msg.startswith("9dof")
    assert "'beam walk (wheels 2, 3 in anti-phase)'" in msg and f"{f_d[walk]:.3g} Hz" in msg and "ζ = 0" in msg
    assert "variance is infinite" in msg and "beam pitch" in msg  # the 22.5 Hz one is in the band too
    names = _damped_by(msg, "beam walk (wheels 2, 3 in anti-phase)")
    assert set(names) >= {"c_piv", "c_t2", "c_t3"} and "c_s1" not in names and "c_t1" not in names
    for name in names:
        assert UNDAMPED.values()[name] == 0.0
        # each one named really damps the mode: set it alone to a modest value
        z, f = _zeta_from_eigenvalues(build_model(UNDAMPED.updated(**{name: 1e3}), "9dof"))
        assert z[np.argmin(np.abs(f - f_d[walk]))] > 1e-4, name
    # the engine itself refuses too
    with pytest.raises(ValueError, match="variance is infinite"):
        random_road_spectra(m, "C", np.array([15.0]), 0.011, 2.83, 2000, ("a_z_s", "F_t1", "F_t2", "F_t3"))


def test_exactly_undamped_pole_does_not_overflow():
    # a pole with Re λ exactly 0.0 once made the integration grid's pole cluster infinite
    m = build_model(UNDAMPED, "9dof")
    eig = m.eigen
    values = np.where(np.abs(eig.values.real) < 1e-9, 1j * eig.values.imag, eig.values)
    assert np.sum(values.real == 0.0) >= 2
    m.__dict__["eigen"] = dataclasses.replace(eig, values=values)
    f = integration_grid(m, 0.011, 5.0, 2000)  # both undamped modes above this band
    assert np.all(np.isfinite(f)) and f[0] == 0.011 and f[-1] == 5.0
    with pytest.raises(ValueError, match="infinite"):
        random_road_response(m, "C", 15.0)


def test_undamped_mode_raises_in_random_road_sweep_but_not_in_profile_sweep():
    speeds = np.linspace(1.0, 30.0, 30)
    with pytest.raises(ValueError) as err:
        speed_sweep(UNDAMPED, ["8dof", "9dof"], speeds=speeds, road="C")
    msg = str(err.value)
    assert msg.startswith("9dof") and "beam walk" in msg and "variance is infinite" in msg
    _, f_d = _zeta_from_eigenvalues(build_model(UNDAMPED, "9dof"))
    walk = f_d[np.argmin(np.abs(f_d - 6.97))]
    first = speeds[speeds * 2.83 >= walk][0]  # lowest swept speed whose band reaches the mode
    assert f"in the band at {first:.3g}–30 m/s" in msg
    assert set(_damped_by(msg, "beam walk (wheels 2, 3 in anti-phase)")) >= {"c_piv", "c_t2", "c_t3"}
    # below the modes' frequencies the band holds no undamped mode: finite numbers
    low = speed_sweep(UNDAMPED, ["9dof"], speeds=[1.0, 2.0], road="C")["9dof"]
    assert np.all(np.isfinite(low.a_w)) and np.all(np.isfinite(low.dlc))
    # a crossing rings but stays finite, and says where its energy is
    bump = speed_sweep(UNDAMPED, ["9dof"], speeds=speeds, road=BUMP)["9dof"]
    assert np.all(np.isfinite(bump.a_w)) and np.all(np.isfinite(bump.dlc))
    assert bump.light_flags["dlc"][-1]


# ---------------------------------------------------------------------------
# lightly damped modes: flags and band shares
# ---------------------------------------------------------------------------


def test_table_flags_light_modes_against_eigenvalues():
    for params, variant in ((P, "8dof"), (P, "9dof"), (PAPER, "9dof"), (PAPER, "9dof-paper")):
        m = build_model(params, variant)
        zeta, _ = _zeta_from_eigenvalues(m)
        rows = m.modes().table()
        light = [r for r in rows if r["lightly_damped"]]
        assert all(r["kind"] == "oscillatory" and r["damping_ratio"] < LIGHT_DAMPING for r in light)
        assert len(light) == int(np.sum(zeta < LIGHT_DAMPING)), (variant, zeta)
        assert all(isinstance(r["lightly_damped"], bool) for r in rows)
    assert not any(r["lightly_damped"] for r in build_model(P, "9dof").modes().table())  # walk ζ ≈ 0.05
    walk = [r for r in build_model(PAPER, "9dof").modes().table() if r["lightly_damped"]]
    assert [r["label"] for r in walk] == ["beam walk (wheels 2, 3 in anti-phase)"]


def _dense_variance(model, v, name, lo, hi, n=200_001):
    f = np.linspace(lo, hi, n)
    H = model.frequency_response(f, [name], speed=v).combined[:, 0]
    return trapezoid(np.abs(H) ** 2 * temporal_road_psd("C", v, f), f)


def test_random_road_band_share_matches_dense_integral():
    m, v = build_model(PAPER, "9dof"), 15.0
    r = random_road_response(m, "C", v, outputs=["z_ch", "F_t2"])
    zeta, f_d = _zeta_from_eigenvalues(m)
    k = np.argmin(np.abs(f_d - 6.97))
    half = 3 * zeta[k] * f_d[k]
    band = _dense_variance(m, v, "F_t2", f_d[k] - half, f_d[k] + half)
    total = _dense_variance(m, v, "F_t2", v * 0.011, v * 2.83, n=400_001)
    (label, f_hz, z, share), = r.light_modes["F_t2"]
    assert label == "beam walk (wheels 2, 3 in anti-phase)"
    assert f_hz == pytest.approx(f_d[k], rel=1e-9) and z == pytest.approx(zeta[k], rel=1e-6)
    assert share == pytest.approx(band / total, abs=2e-3)
    # the walk mode dominates F_t2, so the share approaches the single-peak (2/π)·atan(3)
    assert 0.75 < share < 2 / math.pi * math.atan(3) + 1e-3
    assert r.light_modes["dlc2"] == r.light_modes["F_t2"]
    assert r.light_modes["a_w"] == () and r.light_modes["z_ch"] == ()  # the seat and chassis hardly see it
    text = [w for w in r.warnings() if w.startswith("dlc2:")]
    assert text == [f"dlc2: {100 * share:.0f} % of the variance is in the lightly damped mode '{label}' "
                    f"({f_hz:.3g} Hz, ζ = {z:.2g}); the r.m.s. depends on that small damping"]
    # the sweep's share at the same speed: the union of bands is this one band
    sweep = speed_sweep(PAPER, ["9dof"], speeds=[v], road="C")["9dof"]
    tire_shares = [s for *_, s in r.light_modes["dlc2"] + r.light_modes["dlc3"]]
    assert sweep.light_share["dlc"][0] == pytest.approx(max(tire_shares), rel=1e-6)
    assert sweep.light_flags["dlc"][0] and not sweep.light_flags["a_w"][0]
    assert [m_[0] for m_ in sweep.light_modes] == [label]


def test_defaults_have_no_light_flags():
    for variant in ("8dof", "9dof"):
        r = random_road_response(build_model(P, variant), "C", 15.0)
        assert r.warnings() == [] and all(found == () for found in r.light_modes.values())
        assert set(r.light_modes) == set(r.outputs) | {"a_w", "dlc1", "dlc2", "dlc3"}
    for road in ("C", BUMP):
        sweep = speed_sweep(P, ["8dof", "9dof"], road=road)
        for variant in sweep.variants:
            assert sweep[variant].light_modes == ()
            for key in ("a_w", "dlc"):
                assert sweep[variant].light_share[key].shape == sweep.speeds.shape
                assert not np.any(sweep[variant].light_flags[key])


def test_profile_light_share_matches_fft_of_a_simulation():
    v, duration, start, dt = 12.0, 25.0, 1.0, 0.002
    m = build_model(PAPER, "9dof")
    zeta, f_d = _zeta_from_eigenvalues(m)
    k = np.argmin(np.abs(f_d - 6.97))
    sweep = speed_sweep(PAPER, ["9dof"], speeds=[v], road=Bump(0.1, 1.0, 1.0), record_time=duration,
                        lead_time=start, dt=dt)["9dof"]
    t = time_grid(duration, dt)
    run = simulate(m, t, Bump(0.1, 1.0, 1.0, start=v * start).inputs(t, v, axle_positions(PAPER)))
    shares = []
    for name in ("F_t1", "F_t2", "F_t3"):
        X = np.fft.rfft(run[name], n=2 * t.size)  # zero padded: the record's own energy spectrum
        f = np.fft.rfftfreq(2 * t.size, dt)
        w = np.where((f == 0) | (f == f[-1]), 1.0, 2.0) * np.abs(X) ** 2
        inside = np.abs(f - f_d[k]) <= max(3 * zeta[k] * f_d[k], 1.0 / (t.size * dt))
        shares.append(w[inside].sum() / w.sum())
    assert sweep.light_share["dlc"][0] == pytest.approx(max(shares), abs=0.01)
    assert sweep.light_flags["dlc"][0]


# ---------------------------------------------------------------------------
# record_time: the sweep's record is the run's record
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("variant, v", [("8dof", 5.0), ("9dof", 12.0)])
def test_record_time_reproduces_a_time_simulation(variant, v):
    duration, start, dt = 25.0, 1.0, 0.002
    m = build_model(P, variant)
    t = time_grid(duration, dt)
    bump = Bump(0.1, 1.0, 1.0, start=v * start)  # axle 1 meets it at t = start
    run = simulate(m, t, bump.inputs(t, v, axle_positions(P)))
    ride, tires = ride_comfort(t, run["a_z_s"]), tire_load_report(run)
    sweep = speed_sweep(P, [variant], speeds=[v], road=bump, record_time=duration, lead_time=start, dt=dt)[variant]
    assert sweep.record_duration[0] == duration
    assert sweep.a_w[0] == pytest.approx(ride.a_w, rel=0.01)
    assert sweep.a_wf[0] * math.sqrt(ride.duration) == pytest.approx(ride.msdv, rel=0.01)
    assert sweep.vdv[0] == pytest.approx(ride.vdv, rel=0.01)
    np.testing.assert_allclose(sweep.dlc[0], tires.dlc, rtol=0.01)
    np.testing.assert_allclose(sweep.min_total_load[0], tires.total_min, rtol=0.01)
    # the default record (lead + crossing + settle) is another, shorter one
    default = speed_sweep(P, [variant], speeds=[v], road=bump, dt=dt)[variant]
    crossing = (bump.length + axle_positions(P)[2]) / v
    assert default.record_duration[0] == pytest.approx(1.0 + crossing + 5.0)
    assert default.a_w[0] > 1.2 * ride.a_w


def test_record_time_validation():
    for bad in (0.0, -1.0, 1e5, math.nan, "long"):
        with pytest.raises(ValueError, match=r"record_time must .*\[0\.004, 3600\] s"):
            speed_sweep(P, ["8dof"], speeds=[5.0], road=BUMP, record_time=bad)
    with pytest.raises(ValueError, match="record_time"):
        speed_sweep(P, ["8dof"], speeds=[5.0], road="C", record_time=25.0)
