"""Design metrics (model.metrics) against the one-design functions, analytic identities and a time simulation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtr

from model import TruckParameters, build_model, modes, random_road_response, simulate, speed_sweep
from model.modal import dominant_dof
from model.batch import DesignBatch, design_values
from model.batch_spectral import batch_road_sigma
from model.metrics import (
    DEFAULT_BUMP, METRIC_GROUPS, METRICS, bump_inputs, design_metrics, modal_metrics, profile_inputs,
)

DESIGNS = {"k_Ls": [3e5, 4e5, 6e5], "c_piv": [0.0, 5e3, 1.5e4], "m_ch": [5000.0, 5550.0, 6200.0]}


def _params(d: int) -> TruckParameters:
    return TruckParameters(**{k: v[d] for k, v in DESIGNS.items()})


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
def test_road_metrics_equal_random_road_response(variant):
    out = design_metrics(DESIGNS, variant, road_class="C", speed=17.0, duration_h=2.0)
    for d in range(3):
        r = random_road_response(build_model(_params(d), variant), "C", 17.0, outputs=["th_ch", "a_z_s", "F_t1", "F_t2", "F_t3"])
        np.testing.assert_allclose(out["a_w"][d], r.a_w, rtol=1e-10)
        np.testing.assert_allclose(out["a_wf"][d], r.a_wf, rtol=1e-10)
        np.testing.assert_allclose(out["vdv"][d], r.vdv(7200.0), rtol=1e-10)
        np.testing.assert_allclose(out["msdv"][d], r.msdv(7200.0), rtol=1e-10)
        np.testing.assert_allclose(out["pitch_rms"][d], r.rms["th_ch"], rtol=1e-10)
        np.testing.assert_allclose([out[f"dlc{i}"][d] for i in (1, 2, 3)], r.dlc, rtol=1e-10)
        np.testing.assert_allclose(out["liftoff_margin"][d], np.min(1 - 3 * r.dlc), rtol=1e-10)
        S = r.static.forces
        np.testing.assert_allclose(out["lsc_static"][d], max(S[1], S[2]) / r.static.mean_rear, rtol=1e-10)
    assert list(out["error"]) == ["", "", ""]


def test_fourth_power_factor_is_the_gaussian_fourth_moment():
    """Φ = E[(1 + DLC·Z)⁴] for Z standard normal: check 1 + 6 DLC² + 3 DLC⁴ by Gauss–Hermite quadrature."""
    out = design_metrics(DESIGNS, "8dof", metrics=["dlc1", "dlc2", "dlc3", "phi_max", "road_stress"])
    z, w = np.polynomial.hermite_e.hermegauss(20)
    w = w / w.sum()
    dlc = np.column_stack([out[f"dlc{i}"] for i in (1, 2, 3)])
    phi = np.array([[np.sum(w * (1 + c * z) ** 4) for c in row] for row in dlc])
    np.testing.assert_allclose(out["phi_max"], phi.max(axis=1), rtol=1e-12)
    S = DesignBatch(design_values(DESIGNS), "8dof").static_tire_loads
    np.testing.assert_allclose(out["road_stress"], np.sum(S**4 * phi, axis=1) / np.sum(S**4, axis=1), rtol=1e-12)


def test_walking_beam_shares_the_static_load_exactly():
    """The beam pivots midway between equal wheels: static LSC = 1 and rear_wear = the mean Φ of axles 2, 3."""
    out = design_metrics(DESIGNS, "9dof", metrics=["lsc_static", "dlc2", "dlc3", "rear_wear"])
    np.testing.assert_allclose(out["lsc_static"], 1.0, rtol=1e-9)
    phi = lambda c: 1 + 6 * c**2 + 3 * c**4  # noqa: E731
    np.testing.assert_allclose(out["rear_wear"], 0.5 * (phi(out["dlc2"]) + phi(out["dlc3"])), rtol=1e-9)
    assert np.all(design_metrics(DESIGNS, "8dof", metrics=["lsc_static"])["lsc_static"] > 1.0)  # independent axles: unequal


def test_travel_and_stop_probability_are_gaussian_tails_of_the_wheel_travel():
    batch = DesignBatch(design_values(DESIGNS), "9dof")
    travel = batch_road_sigma(batch, "C", [15.0], 0.011, 2.83, differences={f"t{i}": (f"z_w{i}", f"z_ch_a{i}") for i in (1, 2, 3)})
    sigma = np.column_stack([travel.rms(f"t{i}")[:, 0] for i in (1, 2, 3)])
    out = design_metrics(DESIGNS, "9dof", metrics=["travel_rms", "stop_probability"])
    np.testing.assert_allclose(out["travel_rms"], sigma.max(axis=1), rtol=1e-12)
    p = ndtr(-0.08 / sigma) + ndtr(-0.10 / sigma)  # the default gaps gap_c, gap_r
    np.testing.assert_allclose(out["stop_probability"], p.max(axis=1), rtol=1e-9)
    far = design_metrics({"gap_c": [0.9], "gap_r": [0.9]}, "9dof", metrics=["stop_probability"])
    assert far["stop_probability"][0] < 1e-100


def test_speed_limit_equals_the_speed_sweep():
    speeds = np.arange(4.0, 31.0, 2.0)
    out = design_metrics(DESIGNS, "9dof", metrics=["v_max"], limit_speeds=speeds)
    for d in range(3):
        sweep = speed_sweep(_params(d), ("9dof",), speeds, "C")
        expected = sweep["9dof"].limit.speed
        assert (np.isnan(out["v_max"][d]) and expected is None) or out["v_max"][d] == pytest.approx(expected, rel=1e-9)
    with pytest.raises(ValueError, match="limit_speeds"):
        design_metrics(DESIGNS, "9dof", metrics=["v_max"])


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
def test_named_modes_are_the_modes_tab_modes(variant):
    """Frequencies and damping of the modes() table, picked by the modes' kinetic-energy shares."""
    out = design_metrics(DESIGNS, variant, metrics=list(METRIC_GROUPS["modes"]))
    for d in range(3):
        m = build_model(_params(d), variant)
        md = modes(m)
        share = np.array([dominant_dof(md.shapes[:, k], m.M) for k in range(len(md))])  # (modes, dofs)
        z, th, w2, w3 = (m.dofs.index(n) for n in ("z_ch", "th_ch", "z_w2", "z_w3"))
        two = np.argsort(-(share[:, z] + share[:, th]))[:2]
        bounce, pitch = sorted(two, key=lambda k: -share[k, z] / (share[k, z] + share[k, th]))
        anti = np.array([(md.shapes[w2, k] * np.conj(md.shapes[w3, k])).real < 0 for k in range(len(md))])
        rear = share[:, w2] + share[:, w3]
        walk, hop = np.argmax(np.where(anti, rear, -1)), np.argmax(np.where(anti, -1, rear))
        for name, k in (("bounce", bounce), ("pitch", pitch), ("walk", walk), ("hop", hop)):
            assert out[f"f_{name}"][d] == pytest.approx(md.frequency_hz[k], rel=1e-9), (name, md.labels[k])
            assert out[f"zeta_{name}"][d] == pytest.approx(md.damping_ratio[k], rel=1e-9)
        assert out["zeta_min"][d] == pytest.approx(md.damping_ratio.min(), rel=1e-9)
        assert "anti-phase" in md.labels[walk] and "in phase" in md.labels[hop]
    # the default truck, as its Modes tab names them
    md = modes(build_model(TruckParameters(), variant))
    named = design_metrics({"m_ch": [5550.0]}, variant, metrics=["f_bounce", "f_pitch"])
    label = lambda f: md.labels[int(np.argmin(np.abs(md.frequency_hz - f)))]  # noqa: E731
    assert label(named["f_pitch"][0]) == "chassis pitch"
    assert label(named["f_bounce"][0]).startswith("chassis bounce")


def test_road_friendly_virtual_test_matches_a_free_vibration():
    """Drop the whole truck by 80 mm (all three wheels at once) and measure the chassis over the tandem.

    The modal pick (f_rf, ζ_rf) must match the frequency and logarithmic decrement of that transient.
    A truck with a soft, well-damped chassis suspension and stiff cabin isolates one sprung mode.
    """
    soft = dict(k_s1=1.2e5, k_s2=1.8e5, k_s3=1.8e5, c_s1=2.4e4, c_s2=1.6e4, c_s3=1.6e4, k_c1=5e5, k_c2=5e5, k_seat=1e5)
    p = TruckParameters(**soft)
    out = modal_metrics(DesignBatch(design_values({k: [v] for k, v in soft.items()}), "8dof"))
    m = build_model(p, "8dof")
    t = np.arange(0.0, 6.0, 0.002)
    u = np.where(t[:, None] >= 0.1, -0.08, 0.0) * np.ones(3)
    r = simulate(m, t, u)
    s_p = 0.5 * (p.s_2 + p.s_3)
    z = r["z_ch"] + (p.s_ch - s_p) * r["th_ch"] + 0.08  # about the new rest position
    late = t > 0.6
    peaks = [k for k in np.flatnonzero(late)[1:-1] if abs(z[k]) > abs(z[k - 1]) and abs(z[k]) >= abs(z[k + 1])]
    tp, zp = t[peaks[:4]], np.abs(z[peaks[:4]])
    f_d = 1.0 / (2 * np.mean(np.diff(tp)))  # peaks of |z| every half period
    delta = np.mean(np.log(zp[:-1] / zp[1:])) * 2  # per full period
    zeta = delta / np.sqrt(4 * np.pi**2 + delta**2)
    # measured: f +0.23 %, ζ +1.95 % (a four-peak estimate on a 2 ms grid, with the other modes' tails)
    assert f_d == pytest.approx(out["f_rf"][0], rel=0.006)
    assert zeta == pytest.approx(out["zeta_rf"][0], rel=0.05)
    assert out["road_friendly"][0] == float(out["f_rf"][0] <= 2.0 and out["zeta_rf"][0] >= 0.2)


def _assert_peaks_of_simulate(out, prefix, designs, batch, t, u):
    """Each design's peaks against model.simulate of that design on its road u[d]."""
    for d in range(batch.size):
        r = simulate(build_model(TruckParameters(**{k: v[d] for k, v in designs.items()}), "9dof"), t, u[d])
        S = batch.static_tire_loads[d]
        load = np.array([(S[i] + r[f"F_t{i + 1}"]) / S[i] for i in range(3)])
        assert out[f"{prefix}_seat_peak"][d] == pytest.approx(np.abs(r["a_z_s"]).max(), rel=1e-9)
        assert out[f"{prefix}_load_peak"][d] == pytest.approx(load.max(), rel=1e-9)
        assert out[f"{prefix}_min_load"][d] == pytest.approx(load.min(), rel=1e-9)
        travel = max(np.abs(r[f"z_w{i}"] - r[f"z_ch_a{i}"]).max() for i in (1, 2, 3))
        assert out[f"{prefix}_travel_peak"][d] == pytest.approx(travel, rel=1e-9)


def test_bump_metrics_are_the_peaks_of_simulate():
    """The batched exact recursion against model.simulate on the same sampled road, design by design."""
    designs = {"k_Ls": [3e5, 6e5], "c_t2": [0.0, 4000.0], "s_3": [4.6, 4.9]}
    bump = {"height": 0.12, "speed": 7.0}
    out = design_metrics(designs, "9dof", metrics=list(METRIC_GROUPS["bump"]), bump=bump)
    batch = DesignBatch(design_values(designs), "9dof")
    t, u = bump_inputs(batch, {**DEFAULT_BUMP, **bump})
    _assert_peaks_of_simulate(out, "bump", designs, batch, t, u)
    # the road: axle i meets the bump s_i/v after axle 1, after 0.5 s of level road
    assert u[1, :, 0].max() == pytest.approx(0.12) and np.all(u[:, t < 0.5, :] == 0.0)
    first = [t[np.argmax(u[1, :, i] > 0)] for i in range(3)]
    np.testing.assert_allclose(np.diff(first), np.diff([0.0, 3.54, 4.9]) / 7.0, atol=2 * 0.002)
    with pytest.raises(ValueError, match="unknown bump setting"):
        design_metrics(designs, "9dof", metrics=["bump_seat_peak"], bump={"hieght": 0.1})


def test_profile_metrics_are_the_peaks_of_simulate_on_the_measured_road(monkeypatch):
    """The measured-road metrics against model.simulate on the same road, design by design, in chunks or not."""
    from pathlib import Path

    from model import load_crg
    from model import metrics as metrics_module

    road = load_crg(Path(__file__).parent / "data" / "belgian_block_track.krbi.crg")
    designs = {"k_Ls": [3e5, 6e5, 4e5], "c_t2": [0.0, 4000.0, 2000.0], "s_3": [4.6, 4.9, 4.74]}
    names = list(METRIC_GROUPS["measured road"])
    out = design_metrics(designs, "9dof", metrics=names, road=road, speed=4.0)
    batch = DesignBatch(design_values(designs), "9dof")
    t, u = profile_inputs(batch, road, 4.0)
    _assert_peaks_of_simulate(out, "profile", designs, batch, t, u)
    # the road: 0.5 s of level lead, then the profile (from its first height) under axle i s_i/v after axle 1
    lead = t < 0.5
    np.testing.assert_array_equal(u[:, lead, 0], 0.0)
    np.testing.assert_allclose(u[2, :, 2], road.height_at(4.0 * (t - 0.5) - 4.74) - road.z[0], atol=1e-15)
    assert t[-1] >= 0.5 + (10.0 + 4.9) / 4.0 + 3.0 - 0.002
    monkeypatch.setattr(metrics_module, "PROFILE_CHUNK", 2)  # three designs in two chunks: the same numbers
    chunked = design_metrics(designs, "9dof", metrics=names, road=road, speed=4.0)
    for name in names:
        np.testing.assert_array_equal(chunked[name], out[name])
    with pytest.raises(ValueError, match="need a road"):
        design_metrics(designs, "9dof", metrics=names)
    assert not set(names) & set(design_metrics(designs, "9dof"))  # not in the default set without a road


def test_metric_catalogue_and_bad_input():
    assert set(METRICS) == {n for names in METRIC_GROUPS.values() for n in names}
    assert all(m.sense in ("min", "max", "") for m in METRICS.values())
    with pytest.raises(ValueError, match="unknown metric"):
        design_metrics(DESIGNS, "9dof", metrics=["comfort"])
    with pytest.raises(ValueError, match="duration_h"):
        design_metrics(DESIGNS, "9dof", duration_h=0.0)
    with pytest.raises(ValueError, match="design 0: c_piv"):
        design_metrics({"c_piv": [-1.0]}, "9dof")
