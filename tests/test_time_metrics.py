"""Design metrics of the nonlinear truck from time-domain runs (model/time_metrics.py) and studies with friction.

References:
- with the nonlinear elements neutral (no friction, stops too soft to matter,
  tires that never leave a smooth road) the runs are Gaussian and linear, so
  every metric must converge to the frequency-domain :func:`design_metrics`,
  within the sampling error of the runs;
- lift-off makes the fourth-power load non-Gaussian: the measured Φ must
  exceed what the Gaussian formula gives from the same runs' DLC;
- a friction study's rows equal the single-model random_road_response(friction=True).
"""

from __future__ import annotations

import numpy as np
import pytest

from model import (
    Study,
    StudyParameter,
    TruckParameters,
    build_model,
    design_metrics,
    nonlinear_design_metrics,
    random_road_response,
    run_study,
)

ROAD_METRICS = ("a_w", "a_wf", "vdv", "msdv", "pitch_rms", "travel_rms", "stop_probability", "dlc1", "dlc2", "dlc3",
                "lsc_dynamic", "phi_max", "road_stress", "rear_wear", "liftoff_margin")


def test_neutral_nonlinear_runs_converge_to_the_linear_frequency_domain_metrics():
    # soft stops (k_bs = 1 N/m) count the time beyond the gaps without limiting the travel
    neutral = {"F_f": 0.0, "T_piv": 0.0, "k_bs": 1.0, "gap_c": 0.012, "gap_r": 0.014}
    designs = {"c_piv": [3000.0]}
    spectral = design_metrics(designs, "9dof", base=TruckParameters(**neutral), metrics=ROAD_METRICS, road_class="C", speed=10.0)
    timed = nonlinear_design_metrics(designs, "9dof", base=TruckParameters(**neutral), metrics=ROAD_METRICS, road_class="C",
                                     speed=10.0, seeds=4, duration_s=150.0)
    assert timed["error"][0] == ""
    assert 0.02 < spectral["stop_probability"][0] < 0.3  # the gaps are inside the travel's spread: a real check
    # the sampling error of 600 s: seen within 0.1–1.1 % (VDV the largest), lsc_dynamic 4e-5
    for name in ROAD_METRICS:
        assert timed[name][0] == pytest.approx(spectral[name][0], rel=5e-4 if name == "lsc_dynamic" else 0.03), name


def test_lift_off_makes_the_fourth_power_load_exceed_the_gaussian_formula():
    designs = {"c_piv": [3000.0]}
    timed = nonlinear_design_metrics(designs, "8dof", metrics=("dlc1", "dlc2", "dlc3", "phi_max"), road_class="E", speed=15.0,
                                     seeds=1, duration_s=30.0)
    dlc = np.array([timed[f"dlc{i}"][0] for i in (1, 2, 3)])
    assert dlc.max() > 0.45  # tires leave the road
    gaussian = (1 + 6 * dlc**2 + 3 * dlc**4).max()
    assert timed["phi_max"][0] > 1.08 * gaussian  # a tire landing hits hard: a heavier tail than Gaussian (seen 1.22×)


def test_a_friction_study_is_the_closure_of_each_design():
    done = run_study(Study([StudyParameter("c_piv", 500.0, 8000.0, n=3)], variants=("9dof",), model="friction",
                           metrics=("a_w", "dlc3", "f_bounce"), road_class="D", speed=10.0))
    linear = run_study(Study([StudyParameter("c_piv", 500.0, 8000.0, n=3)], variants=("9dof",),
                             metrics=("a_w", "dlc3", "f_bounce"), road_class="D", speed=10.0))
    for (_, row), (_, lin) in zip(done.results.iterrows(), linear.results.iterrows()):
        model = build_model(TruckParameters(c_piv=row.c_piv), "9dof")
        single = random_road_response(model, "D", 10.0, friction=True)
        assert row.a_w == pytest.approx(single.a_w, rel=1e-9)
        assert row.dlc3 == pytest.approx(single.dlc[2], rel=1e-9)
        assert row.f_bounce == lin.f_bounce  # the modal metrics stay the linear model's
        assert row.dlc3 < 0.85 * lin.dlc3  # the friction the linear model lacks
    assert (done.results["error"] == "").all()


def test_a_nonlinear_study_runs_and_refuses_v_max():
    done = run_study(Study([StudyParameter("F_f", 1000.0, 3000.0, n=2)], variants=("8dof",), model="nonlinear", seeds=1,
                           duration_s=10.0, metrics=("a_w", "dlc2")))
    assert done.results[["a_w", "dlc2"]].notna().all().all()
    assert done.results["dlc2"].iloc[1] < done.results["dlc2"].iloc[0]  # more leaf friction, steadier rear load
    with pytest.raises(ValueError, match="v_max is not offered"):
        nonlinear_design_metrics({"c_piv": [0.0]}, "9dof", metrics=("v_max",))
