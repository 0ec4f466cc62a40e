"""The mass-weighted MAC between two models' undamped mode shapes (model.modal.mac_matrix).

Expected values come from first principles: the M-orthogonality of the
undamped modes, MAC computed by hand here on shapes from scipy.linalg.eigh(K, M)
of each model's own matrices, and the kinetic-energy share that says which
body a mode moves.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from model import TruckParameters, build_model
from model.modal import MacMatrix, mac_matrix, modes
from model.parameters import plausible_ranges
from model.variants import COMMON_DOFS


def hand_mac(phi: np.ndarray, psi: np.ndarray, M: np.ndarray) -> np.ndarray:
    """(φ_iᵀ M ψ_j)² / ((φ_iᵀ M φ_i)(ψ_jᵀ M ψ_j)), one loop per entry: no vectorized shortcut to share a bug with."""
    out = np.empty((phi.shape[1], psi.shape[1]))
    for i in range(phi.shape[1]):
        for j in range(psi.shape[1]):
            a, b = phi[:, i], psi[:, j]
            out[i, j] = float(a @ M @ b) ** 2 / (float(a @ M @ a) * float(b @ M @ b))
    return out


def eig_shapes(model) -> tuple[np.ndarray, np.ndarray]:
    """Undamped frequencies (Hz) and shapes of K φ = ω² M φ, straight from scipy."""
    w2, V = scipy.linalg.eigh(model.K, model.M)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), V


def on(model, dofs=COMMON_DOFS) -> list[int]:
    return [model.dofs.index(d) for d in dofs]


@pytest.fixture(scope="module")
def models():
    p = TruckParameters()
    return {v: build_model(p, v) for v in ("8dof", "9dof")}


@pytest.mark.parametrize("variant, extra", [("8dof", {}), ("9dof", {}), ("9dof", {"m_Ls": 200.0}), ("10dof", {"m_Ls": 100.0})])
def test_mac_of_a_model_with_itself_is_the_identity(variant, extra):
    """Undamped modes are M-orthogonal: on all of a model's DOFs its MAC with itself is I."""
    m = build_model(TruckParameters(**extra), variant)
    md = modes(m)
    mac = mac_matrix(md, md, m.dofs)
    n = m.n_dof
    assert mac.matrix.shape == (n, n)
    np.testing.assert_allclose(mac.matrix, np.eye(n), atol=1e-9)
    assert mac.labels_a == mac.labels_b == md.undamped_labels and mac.dofs == tuple(m.dofs)
    assert [p.index_b for p in mac.pairs()] == list(range(n)) and all(p.mac == pytest.approx(1.0) for p in mac.pairs())


def test_mac_is_invariant_to_scaling_a_shape(models):
    """By hand: scaling the shapes (sign included) leaves every MAC unchanged; so does mac_matrix."""
    m8, m9 = models["8dof"], models["9dof"]
    _, V8 = eig_shapes(m8)
    _, V9 = eig_shapes(m9)
    phi, psi, M_c = V8[on(m8)], V9[on(m9)], m8.M[np.ix_(on(m8), on(m8))]
    rng = np.random.default_rng(3)
    s8 = rng.uniform(0.1, 50.0, phi.shape[1]) * rng.choice([-1, 1], phi.shape[1])
    s9 = rng.uniform(0.1, 50.0, psi.shape[1]) * rng.choice([-1, 1], psi.shape[1])
    reference = hand_mac(phi, psi, M_c)
    np.testing.assert_allclose(hand_mac(phi * s8, psi * s9, M_c), reference, rtol=1e-10, atol=1e-14)
    a, b = modes(m8), modes(m9)
    scaled_b = dataclasses.replace(b, undamped_shapes=b.undamped_shapes * s9)
    scaled_a = dataclasses.replace(a, undamped_shapes=a.undamped_shapes * s8)
    np.testing.assert_allclose(mac_matrix(scaled_a, scaled_b).matrix, mac_matrix(a, b).matrix, rtol=1e-10, atol=1e-14)
    # and mac_matrix is the hand computation on the common DOFs (no rigid modes here)
    np.testing.assert_allclose(mac_matrix(a, b).matrix, reference, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("pair", [("8dof", "9dof"), ("9dof", "8dof"), ("8dof", "9dof-paper"), ("9dof-paper", "10dof"), ("10dof", "9dof")])
def test_values_lie_in_zero_one(pair):
    """Over random plausible trucks: every MAC in [0, 1], one row per non-rigid mode of a, one column per one of b."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        values = {k: rng.uniform(lo, hi) for k, (lo, hi) in plausible_ranges().items()}
        values["m_Ls"] = max(values["m_Ls"], 10.0)  # 10dof needs a pivot mass
        p = TruckParameters(**values)
        ma, mb = (modes(build_model(p, v)) for v in pair)
        mac = mac_matrix(ma, mb)
        n_a = int(np.sum(ma.undamped_frequency_hz > 0))
        n_b = int(np.sum(mb.undamped_frequency_hz > 0))
        assert mac.matrix.shape == (n_a, n_b) == (len(mac.labels_a), len(mac.labels_b))
        assert np.all(np.isfinite(mac.matrix)) and mac.matrix.min() >= 0.0 and mac.matrix.max() <= 1.0
        assert np.all(mac.frequency_a_hz > 0) and np.all(np.diff(mac.frequency_a_hz) >= 0)


def test_9dof_paper_rigid_mode_is_left_out():
    md = modes(build_model(TruckParameters(), "9dof-paper"))
    mac = mac_matrix(md, md)
    assert mac.matrix.shape == (8, 8) and not any("rigid" in lab for lab in mac.labels_a)


def _dominant(M, V, dof_index: int) -> int:
    """The mode whose kinetic energy is most concentrated in one DOF (an independent mode pick)."""
    share = np.abs(V * (M @ V))
    share /= share.sum(axis=0)
    return int(np.argmax(share[dof_index]))


@pytest.mark.parametrize("dof", ["z_c", "z_s", "z_w1"])
def test_front_modes_of_8dof_and_9dof_match(models, dof):
    """Cabin bounce, seat bounce and wheel 1 hop do not involve the rear: MAC > 0.9, by hand and in mac_matrix."""
    m8, m9 = models["8dof"], models["9dof"]
    f8, V8 = eig_shapes(m8)
    f9, V9 = eig_shapes(m9)
    i = _dominant(m8.M, V8, m8.dofs.index(dof))
    j = _dominant(m9.M, V9, m9.dofs.index(dof))
    M_c = m8.M[np.ix_(on(m8), on(m8))]
    by_hand = hand_mac(V8[on(m8), i:i + 1], V9[on(m9), j:j + 1], M_c)[0, 0]
    assert by_hand > 0.9
    mac = mac_matrix(modes(m8), modes(m9))
    # locate the same modes in the MacMatrix by their (independently computed) frequencies
    ia = int(np.argmin(np.abs(mac.frequency_a_hz - f8[i])))
    jb = int(np.argmin(np.abs(mac.frequency_b_hz - f9[j])))
    assert mac.frequency_a_hz[ia] == pytest.approx(f8[i], rel=1e-9)
    assert mac.frequency_b_hz[jb] == pytest.approx(f9[j], rel=1e-9)
    assert mac.matrix[ia, jb] == pytest.approx(by_hand, rel=1e-8)
    pair = mac.pairs()[ia]
    assert pair.index_b == jb and pair.mac == pytest.approx(by_hand, rel=1e-8)
    assert pair.label_a == pair.label_b == {"z_c": "cabin bounce", "z_s": "seat bounce", "z_w1": "wheel 1 hop"}[dof]


def test_pairs_of_the_rear_modes_prefer_the_nearest_frequency_on_a_tie(models):
    """On the common DOFs 9dof's beam walk and beam pitch look alike; 8dof's tramp pairs with the walk (7 Hz, not 22 Hz)."""
    mac = mac_matrix(modes(models["8dof"]), modes(models["9dof"]))
    tramp = mac.pairs()[mac.labels_a.index("rear axles tramp in anti-phase (wheels 2, 3)")]
    assert tramp.label_b == "beam walk (wheels 2, 3 in anti-phase)" and tramp.mac > 0.9


def test_no_modes_and_missing_dofs(models):
    """An analysis without non-rigid modes gives an empty side, never NaN; an unknown DOF is refused by name."""
    a, b = modes(models["8dof"]), modes(models["9dof"])
    none = dataclasses.replace(a, undamped_frequency_hz=np.zeros_like(a.undamped_frequency_hz))
    left = mac_matrix(none, b)
    assert isinstance(left, MacMatrix) and left.matrix.shape == (0, 9) and left.pairs() == ()
    right = mac_matrix(a, dataclasses.replace(b, undamped_frequency_hz=np.zeros_like(b.undamped_frequency_hz)))
    assert right.matrix.shape == (8, 0) and right.pairs() == ()
    # a shape with no motion on the compared DOFs matches nothing (0, not 0/0)
    flat = b.undamped_shapes.copy()
    flat[: len(COMMON_DOFS), 0] = 0.0
    mac = mac_matrix(a, dataclasses.replace(b, undamped_shapes=flat))
    assert np.all(mac.matrix[:, 0] == 0.0) and np.all(np.isfinite(mac.matrix))
    with pytest.raises(ValueError, match="th_b"):
        mac_matrix(a, b, COMMON_DOFS + ("th_b",))
