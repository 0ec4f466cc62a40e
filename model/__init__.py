"""Half-truck ride models of the Tatra T810: independent axles vs walking beam.

Public API (see the README, "The model in five lines")::

    from model import TruckParameters, build_model, simulate
    p = TruckParameters(k_Ls=5e5)
    m = build_model(p, "9dof")        # "8dof", "9dof-paper", "9dof", "10dof"
    r = simulate(m, t, u)             # r["z_ch"], r["a_z_s"], r["F_t2"], ...
    r = simulate_nonlinear(m, t, u)   # + friction, bump stops, tire lift-off: r["G_f2"], r["contact2"], ...
    run_study(Study([StudyParameter("l_Ls"), StudyParameter("c_piv")]))   # many designs: a DataFrame
"""

from .comfort import COMFORT_BANDS, comfort_class, ride_comfort
from .frequency import FrequencyResponse, axle_delays, frequency_response
from .loads import StaticLoads, TireLoadReport, static_axle_loads, tire_load_report, tire_loads_from_signals
from .metrics import METRICS, design_metrics
from .modal import MacMatrix, ModalAnalysis, mac_matrix, modes
from .nonlinear import NonlinearResult, nonlinear_output_names, simulate_nonlinear
from .parameters import GROUPS, PARAMETER_SPECS, PRESETS, TruckParameters
from .road import Bump, DistanceRoad, ProfileRoad, RandomRoad, Road, TimeRoad, axle_positions, load_road_csv, time_grid
from .roughness import ISO8608_GD_N0, iso8608_profile, road_psd
from .solver import SimulationResult, simulate
from .stochastic import StochasticResponse, random_road_response
from .study import Study, StudyParameter, StudyResult, pareto_front, run_study
from .sweep import SpeedLimit, SpeedSweep, VariantSweep, max_safe_speed, speed_sweep
from .system import TruckModel, build_model
from .variants import VARIANT_NAMES, VARIANTS
from .weighting import apply_weighting, weighting_gain, weighting_response

__all__ = [
    # parameters and models
    "TruckParameters", "PARAMETER_SPECS", "GROUPS", "PRESETS",
    "build_model", "TruckModel", "VARIANTS", "VARIANT_NAMES",
    # responses
    "simulate", "SimulationResult", "modes", "ModalAnalysis",
    "simulate_nonlinear", "NonlinearResult", "nonlinear_output_names",
    "frequency_response", "FrequencyResponse", "axle_delays",
    # roads
    "Road", "DistanceRoad", "Bump", "RandomRoad", "ProfileRoad", "TimeRoad",
    "axle_positions", "time_grid", "load_road_csv", "iso8608_profile", "road_psd", "ISO8608_GD_N0",
    # ride comfort, motion sickness and tire loads
    "ride_comfort", "weighting_gain", "weighting_response", "apply_weighting", "comfort_class", "COMFORT_BANDS",
    "static_axle_loads", "StaticLoads", "tire_load_report", "tire_loads_from_signals", "TireLoadReport",
    "random_road_response", "StochasticResponse", "speed_sweep", "SpeedSweep", "VariantSweep",
    "max_safe_speed", "SpeedLimit",
    # design studies
    "Study", "StudyParameter", "StudyResult", "run_study", "pareto_front", "design_metrics", "METRICS",
    "mac_matrix", "MacMatrix",
]
