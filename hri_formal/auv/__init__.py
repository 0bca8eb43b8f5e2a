"""AUV companion module: REMUS 100 model, LQR / switched-LQR collaborative control.

Depends on numpy, scipy, cvxpy (Clarabel), shapely and pyyaml/pydantic only; nothing here
imports the model-checking side of hri-formal. See :mod:`hri_formal.auv.missions` and
:mod:`hri_formal.auv.studies` for entry points; :mod:`hri_formal.viz.auv` is a leaf
that nothing else imports.
"""

from hri_formal.auv.cache import cached_riccati, load_srs, problem_hash, save_srs
from hri_formal.auv.currents import BandCurrent, NoCurrent, UniformCurrent
from hri_formal.auv.guidance import DriftObserver, PathPoint, RouteProgress, path_point
from hri_formal.auv.linearize import LinearModel, Trim, linearize, trim_cruise
from hri_formal.auv.lqr import LQRResult, dlqr, riccati_map
from hri_formal.auv.missions import (
    ControlConfig,
    ControlDesign,
    MissionResult,
    SwitchEvent,
    collaborative_problem,
    design_controllers,
    path_model,
    riccati_cache,
    simulate_mission,
)
from hri_formal.auv.obstacles import (
    BoxObstacle,
    ObstacleConfig,
    ObstacleResult,
    design_obstacle_controller,
    simulate_obstacle_mission,
)
from hri_formal.auv.operator import AutonomousPilot, HumanLimits, HumanOperator
from hri_formal.auv.scenario import load_scenario
from hri_formal.auv.slqr import (
    RedundancyTester,
    RiccatiSet,
    SRSResult,
    SwitchedLQRProblem,
    SwitchedPolicy,
    prune,
    switched_riccati_sets,
)
from hri_formal.auv.vehicle import VehicleParams, load_vehicle, rk4_step, vehicle_derivative
from hri_formal.auv.workload import utilization_step

__all__ = [
    "cached_riccati",
    "load_srs",
    "problem_hash",
    "save_srs",
    "DriftObserver",
    "PathPoint",
    "RouteProgress",
    "path_point",
    "SwitchEvent",
    "collaborative_problem",
    "path_model",
    "riccati_cache",
    "AutonomousPilot",
    "HumanLimits",
    "HumanOperator",
    "BandCurrent",
    "NoCurrent",
    "UniformCurrent",
    "LinearModel",
    "Trim",
    "linearize",
    "trim_cruise",
    "LQRResult",
    "dlqr",
    "riccati_map",
    "ControlConfig",
    "ControlDesign",
    "MissionResult",
    "design_controllers",
    "simulate_mission",
    "BoxObstacle",
    "ObstacleConfig",
    "ObstacleResult",
    "design_obstacle_controller",
    "simulate_obstacle_mission",
    "load_scenario",
    "RedundancyTester",
    "RiccatiSet",
    "SRSResult",
    "SwitchedLQRProblem",
    "SwitchedPolicy",
    "prune",
    "switched_riccati_sets",
    "VehicleParams",
    "load_vehicle",
    "rk4_step",
    "vehicle_derivative",
    "utilization_step",
]
