"""What the search of one planner reads and never changes: the robot, terrain, config, the
env's action bounds, and the terrain's slope groups."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.config import PlannerConfig
from planners.miqcp.model import SLOPE_DECIMALS, BuiltModel, SlopeGroup

log = logging.getLogger("planners.miqcp.planner")
"""Progress of the search: each round and repair, each new incumbent (INFO)."""


@dataclass(frozen=True, kw_only=True)
class PlanningProblem:
    """One planner's fixed data.

    Attributes:
        robot: the leg.
        terrain: the ground, goal and start.
        config: resolutions, constraint groups and solver.
        bounds: the env's action box.
        slope_groups: cells, torque matrices and friction rows per distinct slope.
        slope_index: rounded slope (rad) → index into ``slope_groups``.
        refine: whether rounds get the dense refinement (true torque and Ω between the
            samples) and plans must pass ``check_plan``; False: the program of the samples
            alone, the one :mod:`planners.miqcp.oracle` solves in one MILP to check the search.
    """

    robot: RobotParams
    terrain: Terrain
    config: PlannerConfig
    bounds: ActionBounds
    slope_groups: list[SlopeGroup]
    slope_index: dict[float, int]
    refine: bool = True

    def group_of_segment(self, segment: int) -> int:
        """The slope group of terrain segment ``segment``."""
        return self.slope_index[round(self.terrain.slope_angle(segment), SLOPE_DECIMALS)]

    def point_group(self, mdl: BuiltModel, values: np.ndarray, idx: int) -> int:
        """The slope group of sample point ``idx`` in the solution ``values``: the one its
        stance may have, or the one of the segment Ξ chose."""
        pt = mdl.points[idx]
        if len(pt.slope_groups) == 1:
            return pt.slope_groups[0]
        xi = values[mdl.cols["xi"]][pt.jump - 1]
        return self.group_of_segment(mdl.segment_ids[int(np.argmax(xi))])

    def below(self, bound: float, incumbent: float | None) -> bool:
        """Whether a sequence with this lower ``bound`` (N s) can still beat the
        ``incumbent`` by more than the MIP gap; always with no incumbent."""
        return incumbent is None or bound < incumbent * (1 - self.config.mip_gap)
