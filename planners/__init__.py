"""Planners: the MIQCP planner, Plan and its checks, the outcomes (``status``), plots."""

from planners.miqcp import MiqcpPlanner, PlannerConfig, load_planner_config
from planners.plan import Plan, PlanCheck, PlanJump, PlanStats, TouchdownState, check_plan
from planners.status import PlanStatus

__all__ = [
    "MiqcpPlanner",
    "Plan",
    "PlanCheck",
    "PlanJump",
    "PlanStats",
    "PlanStatus",
    "PlannerConfig",
    "TouchdownState",
    "check_plan",
    "load_planner_config",
]
