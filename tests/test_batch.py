"""Batched designs (model.batch, model.batch_spectral) against the one-design model and independent integrals."""

from __future__ import annotations

import numpy as np
import pytest

from model import TruckParameters, build_model, random_road_response, static_axle_loads
from model.batch import DesignBatch, design_values
from model.batch_spectral import batch_road_sigma
from model.roughness import road_psd
from model.spectral import random_road_spectra

RNG = np.random.default_rng(7)
N = 12
#: varied parameters, including geometry (moves the rows J) and zero tire damping (no feedthrough E)
DESIGNS = {
    "m_ch": RNG.uniform(4500, 6500, N),
    "k_Ls": RNG.uniform(2.5e5, 6.5e5, N),
    "c_piv": RNG.uniform(0, 2e4, N),
    "s_3": RNG.uniform(4.6, 4.9, N),
    "s_ch": RNG.uniform(2.3, 2.9, N),
    "c_t2": np.where(np.arange(N) % 3 == 0, 0.0, RNG.uniform(1e3, 5e3, N)),
    "k_s2": RNG.uniform(2.5e5, 6e5, N),
}
VALUES = design_values(DESIGNS)


def _model(d: int, variant: str):
    return build_model(TruckParameters(**{k: v[d] for k, v in VALUES.items()}), variant)


@pytest.mark.parametrize("variant", ["8dof", "9dof", "10dof"])
def test_batch_matrices_equal_each_built_model(variant):
    values = {**VALUES, "m_Ls": np.full(N, 120.0)} if variant == "10dof" else VALUES
    batch = DesignBatch(values, variant)
    for d in (0, 5, N - 1):
        m = build_model(TruckParameters(**{k: v[d] for k, v in values.items()}), variant)
        for name in ("M", "C", "K", "K_u", "C_u", "A", "B"):
            ours = getattr(batch.matrices, name) if name in ("M", "C", "K", "K_u", "C_u") else getattr(batch, name)
            np.testing.assert_allclose(ours[d], getattr(m, name), rtol=1e-13, atol=1e-9, err_msg=name)
        assert batch.outputs.names == m.outputs.names
        for part in ("C", "D", "E"):
            np.testing.assert_allclose(getattr(batch.outputs, part)[d], getattr(m.outputs, part), rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(batch.static_tire_loads[d], static_axle_loads(m).forces, rtol=1e-12)


@pytest.mark.parametrize("variant", ["8dof", "9dof"])
def test_batch_road_sigma_equals_random_road_response(variant):
    """The batch integrates on each design's own grid with the same quadrature: equal to rounding."""
    batch = DesignBatch(VALUES, variant)
    spectra = batch_road_sigma(batch, "D", [12.0], 0.011, 2.83, 2000, outputs=["th_ch", "z_ch"])
    assert spectra.reason == {}
    for d in range(N):
        ref = random_road_response(_model(d, variant), "D", 12.0, outputs=["th_ch", "z_ch", "a_z_s", "F_t1", "F_t2", "F_t3"])
        np.testing.assert_allclose(spectra.rms("Wk·a_z_s")[d, 0], ref.a_w, rtol=1e-10)
        np.testing.assert_allclose(spectra.rms("Wf·a_z_s")[d, 0], ref.a_wf, rtol=1e-10)
        np.testing.assert_allclose([spectra.rms(f"F_t{i}")[d, 0] for i in (1, 2, 3)], ref.tire_rms, rtol=1e-10)
        np.testing.assert_allclose(spectra.rms("F_t2−F_t3")[d, 0], ref.imbalance_dynamic_rms * ref.static.mean_rear, rtol=1e-10)
        np.testing.assert_allclose([spectra.rms(n)[d, 0] for n in ("th_ch", "z_ch")], [ref.rms["th_ch"], ref.rms["z_ch"]], rtol=1e-10)


def test_batch_speeds_equal_the_sweep_engine():
    """Several speeds share one grid, as speed_sweep's random_road_spectra does."""
    speeds = np.array([6.0, 11.0, 19.0, 27.0])
    batch = DesignBatch(VALUES, "9dof")
    spectra = batch_road_sigma(batch, "C", speeds, 0.011, 2.83, 1500)
    for d in (1, 7):
        ref = random_road_spectra(_model(d, "9dof"), "C", speeds, 0.011, 2.83, 1500, ["a_z_s", "F_t1", "F_t2", "F_t3"])
        for name in ("Wk·a_z_s", "F_t3", "F_t2−F_t3"):
            np.testing.assert_allclose(spectra.rms(name)[d], ref.rms(name), rtol=1e-10)


def test_batch_variance_against_an_independent_dense_integral():
    """σ of the difference channel z_w2 − z_ch_a2 from frequency_response on a dense uniform grid."""
    v, d = 15.0, 3
    batch = DesignBatch(VALUES, "9dof")
    spectra = batch_road_sigma(batch, "C", [v], 0.011, 2.83, 2000, differences={"travel2": ("z_w2", "z_ch_a2")})
    m = _model(d, "9dof")
    f = np.linspace(v * 0.011, v * 2.83, 400_001)
    fr = m.frequency_response(f, outputs=["z_w2", "z_ch_a2"], speed=v)
    H = fr.response("z_w2") - fr.response("z_ch_a2")
    S = np.abs(H) ** 2 * road_psd("C", f / v) / v
    sigma = np.sqrt(np.sum((S[1:] + S[:-1]) / 2 * np.diff(f)))
    np.testing.assert_allclose(spectra.rms("travel2")[d, 0], sigma, rtol=2e-4)


def test_undamped_design_is_marked_not_guessed():
    """No damper at all: every mode is undamped, random_road_response refuses the design, the batch marks it."""
    dampers = ("c_s1", "c_c1", "c_c2", "c_seat", "c_Ls", "c_piv", "c_t1", "c_t2", "c_t3")
    values = design_values({name: [TruckParameters().values()[name], 0.0] for name in dampers})
    m = build_model(TruckParameters(**{k: v[1] for k, v in values.items()}), "9dof")
    with pytest.raises(ValueError, match="infinite"):
        random_road_response(m, "C", 15.0)
    spectra = batch_road_sigma(DesignBatch(values, "9dof"), "C", [15.0], 0.011, 2.83)
    assert set(spectra.reason) == {1} and "infinite variance" in spectra.reason[1]
    assert np.all(np.isnan(spectra.sigma[1])) and np.all(np.isfinite(spectra.sigma[0]))


def test_invalid_design_names_its_index_and_parameter():
    with pytest.raises(ValueError, match=r"design 2: k_Ls .*\(0, 1e\+08\]"):
        DesignBatch(design_values({"k_Ls": [4e5, 5e5, -1.0]}), "9dof")
    with pytest.raises(ValueError, match="design 1: s_3 must be greater than s_2"):
        DesignBatch(design_values({"s_3": [4.74, 3.0]}), "8dof")
    with pytest.raises(ValueError, match="design 0: m_Ls must be > 0 kg for 10dof"):
        DesignBatch(design_values({"k_Ls": [4e5]}), "10dof")
    with pytest.raises(ValueError, match="unknown truck parameter"):
        design_values({"k_LS": [1.0]})
    with pytest.raises(ValueError, match="variant must be one of"):
        DesignBatch(design_values({"k_Ls": [4e5]}), "9dof-paper")
