"""Planners: the MIQCP planner, Plan and its checks, plots."""

from planners.miqcp import MiqcpPlanner, PlannerConfig, load_planner_config
from planners.plan import Plan, PlanCheck, PlanJump, TouchdownState, check_plan

__all__ = [
    "MiqcpPlanner",
    "Plan",
    "PlanCheck",
    "PlanJump",
    "PlannerConfig",
    "TouchdownState",
    "check_plan",
    "load_planner_config",
]
