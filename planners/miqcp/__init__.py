"""The paper's MIQCP jump planner (TOWR-like layout: a module per constraint group + builder).

Modules: ``config`` (PlannerConfig), ``workspace`` (cells of Ω), ``torque`` (X_d SDP, cache,
polygons), ``stance`` (Bézier dynamics), ``flight`` (McCormick, piecewise T²), ``footholds``
(Ξ, friction), ``builder`` (assembly with Parameters), ``solvers``, ``planner``.
"""

from planners.miqcp.config import PlannerConfig, load_planner_config
from planners.miqcp.planner import MiqcpPlanner, ProblemTooLarge
from planners.miqcp.solvers import SolverFailed, SolverUnavailable

__all__ = [
    "MiqcpPlanner",
    "PlannerConfig",
    "ProblemTooLarge",
    "SolverFailed",
    "SolverUnavailable",
    "load_planner_config",
]
