"""Quarter cars built with the project's assembler: their road transmissibility, road-rate term included,
against the closed form of the two-mass system (an independent reference for K_u, C_u and the state-space form)."""

from __future__ import annotations

import numpy as np

from model.assembly import assemble
from model.elements import Dof, Mass, SpringDamper, Tire
from model.system import state_space

# Three independent quarter cars, one per road input (sprung z_s, unsprung z_u); tire damping on.
QUARTER = {  # m_s kg, m_u kg, k_s N/m, c_s N·s/m, k_t N/m, c_t N·s/m
    1: (2900.0, 650.0, 2.9e5, 1.2e4, 1.1e6, 2000.0),
    2: (3400.0, 800.0, 4.6e5, 1.6e4, 2.2e6, 2500.0),
    3: (1800.0, 420.0, 1.5e5, 6.0e3, 0.9e6, 1200.0),
}


def _quarter_cars():
    elements, values = [], {}
    for i, (m_s, m_u, k_s, c_s, k_t, c_t) in QUARTER.items():
        values.update({f"m_s{i}": m_s, f"m_u{i}": m_u, f"k_s{i}": k_s, f"c_s{i}": c_s, f"k_t{i}": k_t, f"c_t{i}": c_t})
        elements += [
            Mass(f"m_s{i}", Dof(f"z_s{i}")),
            Mass(f"m_u{i}", Dof(f"z_u{i}")),
            SpringDamper(f"k_s{i}", f"c_s{i}", Dof(f"z_s{i}"), Dof(f"z_u{i}")),
            Tire(f"k_t{i}", f"c_t{i}", Dof(f"z_u{i}"), road=i - 1),
        ]
    dofs = [f"z_{b}{i}" for i in QUARTER for b in ("s", "u")]
    return assemble(elements, dofs, values), dofs


def _quarter_car_closed_form(w, m_s, m_u, k_s, c_s, k_t, c_t):
    """Sprung and unsprung response to the road height, with S = k_s + jωc_s and T = k_t + jωc_t:
    z_s/u = S·T/D and z_u/u = T(S − ω²m_s)/D, D = m_s m_u ω⁴ − ω²(m_s(S + T) + m_u S) + S·T."""
    S, T = k_s + 1j * w * c_s, k_t + 1j * w * c_t
    D = m_s * m_u * w**4 - w**2 * (m_s * (S + T) + m_u * S) + S * T
    return S * T / D, T * (S - w**2 * m_s) / D


def test_quarter_car_transmissibility_equals_its_closed_form():
    """Each quarter car's z_s/u and z_u/u, from the assembled matrices (receptance) and from the state-space
    form x = [q, q̇ − M⁻¹C_u u] (C(sI − A)⁻¹B), equals the closed form with the road-rate term c_t·u̇;
    each car answers only its own road input."""
    mat, dofs = _quarter_cars()
    A, B, _ = state_space(mat)
    n = len(dofs)
    f = np.r_[np.geomspace(0.05, 60.0, 80), 1.4, 9.5]  # through body bounce and wheel hop
    for fk in f:
        w = 2 * np.pi * fk
        receptance = np.linalg.solve(mat.K - w * w * mat.M + 1j * w * mat.C, mat.K_u + 1j * w * mat.C_u)
        state = np.linalg.solve(1j * w * np.eye(2 * n) - A, B)[:n]
        for i, car in QUARTER.items():
            zs, zu = _quarter_car_closed_form(w, *car)
            for H in (receptance, state):
                rows = [dofs.index(f"z_s{i}"), dofs.index(f"z_u{i}")]
                expected = np.zeros((2, 3), complex)
                expected[:, i - 1] = zs, zu
                np.testing.assert_allclose(H[rows], expected, rtol=0, atol=1e-12 * max(abs(zs), abs(zu)))
    # the road-rate term matters: without c_t·u̇ (C_u = 0) the transmissibility is visibly different
    w = 2 * np.pi * 9.5
    no_rate = np.linalg.solve(mat.K - w * w * mat.M + 1j * w * mat.C, mat.K_u)
    zs, zu = _quarter_car_closed_form(w, *QUARTER[1])
    assert abs(no_rate[dofs.index("z_u1"), 0] - zu) > 0.01 * abs(zu)
