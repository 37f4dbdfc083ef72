"""Planners: the MIQCP planner, Plan and its checks, the outcomes (``status``), plots."""

from planners.miqcp import MiqcpPlanner, PlannerConfig, load_planner_config
from planners.plan import Plan, PlanJump, PlanStats, TouchdownState
from planners.plan_check import PlanCheck, check_plan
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
