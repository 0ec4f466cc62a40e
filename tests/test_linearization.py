"""Equivalent linearization of the friction elements (model/linearization.py).

Checked against quantities computed here from the run's own outputs (the
deflection rate by differentiating the spring extension), and against the
nonlinear time-domain response it is meant to stand in for.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import pytest

from model import Bump, RandomRoad, TruckParameters, axle_positions, build_model, simulate_nonlinear, time_grid
from model.linearization import equivalent_linearization, friction_dampers

P = TruckParameters()


@pytest.fixture(scope="module")
def iso_c_run():
    """9dof on ISO C at 15 m/s for 60 s, everything on."""
    m = build_model(P, "9dof")
    t = time_grid(60.0, 1e-3)
    road = RandomRoad("C", 1, 2000.0)
    return m, road, simulate_nonlinear(m, t, road.inputs(t, 15.0, axle_positions(P)))


def test_dampers_on_the_friction_rows():
    assert friction_dampers("9dof") == {"G_f2": "c_Ls", "G_f3": "c_Ls", "T_piv": "c_piv"}
    assert friction_dampers("8dof") == {"G_f2": "c_s2", "G_f3": "c_s3"}


def test_statistical_and_energy_damping_from_the_outputs(iso_c_run):
    """c_eq = sqrt(2/π)·F_f/σ(δ̇) and c_eq·∫δ̇² dt = E_f, with δ̇ differentiated here from d_Ls2."""
    _, _, r = iso_c_run
    dt = float(r.t[1] - r.t[0])
    rate = np.gradient(r["d_Ls2"], dt)
    sigma = math.sqrt(np.mean(rate**2))
    stat = equivalent_linearization(r, "statistical")
    assert stat.rms_rate["G_f2"] == pytest.approx(sigma, rel=2e-3)
    assert stat.damping["G_f2"] == pytest.approx(math.sqrt(2 / math.pi) * P.F_f / sigma, rel=2e-3)
    harmonic = equivalent_linearization(r, "harmonic")
    assert harmonic.damping["G_f2"] == pytest.approx(4 * P.F_f / (math.pi * math.sqrt(2) * sigma), rel=2e-3)
    energy = equivalent_linearization(r, "energy")
    assert energy.damping["G_f2"] * np.sum(rate**2) * dt == pytest.approx(r["E_f2"][-1], rel=5e-3)
    # the beam's one c_Ls takes the mean of both ends
    c = stat.damping
    assert stat.parameters.c_Ls == pytest.approx(P.c_Ls + 0.5 * (c["G_f2"] + c["G_f3"]))
    assert stat.parameters.c_piv == pytest.approx(P.c_piv + c["T_piv"])


def test_equivalent_model_reproduces_the_nonlinear_rms(iso_c_run):
    """The bridge: the equivalent linear model's frequency-domain r.m.s. matches the nonlinear run; the plain linear does not."""
    m, road, r = iso_c_run
    for method, tolerance in (("energy", 0.02), ("statistical", 0.06)):
        eq = equivalent_linearization(r, method)
        spectral = eq.random_road_rms(road, 15.0, ["F_t2", "F_t3"])
        compared = eq.rms_comparison(r, ["F_t2", "F_t3"])
        for name in ("F_t2", "F_t3"):
            nonlinear, equivalent, plain = compared[name]
            # the stationary estimate against one 60 s record: a little sampling scatter on top
            assert abs(spectral[name] - nonlinear) <= tolerance * nonlinear, (method, name)
            assert abs(equivalent - nonlinear) <= tolerance * nonlinear, (method, name)
            assert abs(plain - nonlinear) >= 0.10 * nonlinear  # the friction matters, and c_eq captures it
    (f0, z0), (f1, z1) = eq.walk_mode
    assert (f0, z0) == pytest.approx(_walk_eigenvalue(m), rel=1e-9)
    assert (f1, z1) == pytest.approx(_walk_eigenvalue(eq.model), rel=1e-9)
    assert z1 > z0


def _walk_eigenvalue(m) -> tuple[float, float]:
    """(|λ|/2π, −Re λ/|λ|) of the walk: the mode whose rear wheels rock in anti-phase and follow the beam's
    ends (z_w2 − z_w3 ≈ 2·l_Ls·θ_b; the beam's 22 Hz pitch on its leaf has them nearly still).  Eigenvalues
    of the first-order form [[0, I], [−M⁻¹K, −M⁻¹C]], solved here, not by model.modal."""
    n = len(m.dofs)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m.M, m.K), -np.linalg.solve(m.M, m.C)]])
    lam, vec = scipy.linalg.eig(A)
    w2, w3, beam = (m.dofs.index(d) for d in ("z_w2", "z_w3", "th_b"))
    l_Ls = 0.5 * (m.values["s_3"] - m.values["s_2"])
    candidates = [k for k in np.flatnonzero(lam.imag > 1e-9)
                  if abs(vec[w2, k] - vec[w3, k]) > 10 * abs(vec[w2, k] + vec[w3, k])]  # anti-phase
    follows = [abs(vec[w2, k] - vec[w3, k]) / (2 * l_Ls * abs(vec[beam, k])) for k in candidates]
    assert max(follows) > 0.5
    walk = lam[candidates[int(np.argmax(follows))]]
    return abs(walk) / (2 * np.pi), -walk.real / abs(walk)


def test_rejects_runs_without_friction():
    m = build_model(P, "8dof")
    t = time_grid(2.0, 1e-3)
    r = simulate_nonlinear(m, t, Bump(0.05, start=2.0).inputs(t, 5.0, axle_positions(P)), friction=False)
    with pytest.raises(ValueError, match="friction"):
        equivalent_linearization(r)
    with pytest.raises(ValueError, match="method"):
        equivalent_linearization(simulate_nonlinear(m, t, np.zeros((t.size, 3))), "cubic")
