"""What every constraint group reads and writes while a model is assembled."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from leg_env.action import ActionBounds
from leg_env.robot import RobotParams
from leg_env.terrain import Terrain
from planners.miqcp.assembly import Assembly
from planners.miqcp.config import PlannerConfig
from planners.miqcp.model import Point, SlopeGroup
from planners.miqcp.stance import StanceMatrices
from planners.miqcp.theta import ThetaLayout


class Place(enum.IntEnum):
    """Where a group's rows go in the program, in this order (see :mod:`..assembly`): the
    objective's, then by the phase of the motion they constrain."""

    OBJECTIVE = 0
    FLIGHT = 1
    SWING = 2
    FOOTHOLDS = 3
    STEP_DOWN = 4
    LANDING = 5
    CLEARANCE = 6
    STANCE = 7
    FINAL_TOUCHDOWN = 8
    SAMPLES = 9


@dataclass(kw_only=True)
class ModelContext:
    """One model under construction: the problem's data, the columns made so far (``x``, by
    name) and the rows (``asm``). Groups add columns and rows; nothing else changes it.

    Attributes:
        n: jumps.
        to_goal: False for the take-off model (no row of the landing).
        start_group: slope group of the start segment.
        enabled: the config's group names.
        points: sample points (each stance's candidates, then the final touchdown).
        segs: terrain indices of the segments an intermediate foothold may use.
        seg_group: slope group of each of ``segs``.
        mid_groups: the slope groups of ``segs``, sorted.
        goal_seg, goal_group: the goal's segment and its slope group.
        st: stance sample matrices at the candidates' phases.
        t_grid: flight-time grid (s).
        x: column indices by variable name.
        cells: (sample, slope group) → the sample's cell binaries.
        quad: the quadratic torque rows (F columns, Lᵀ, H column, big-M, κ index).
    """

    robot: RobotParams
    terrain: Terrain
    cfg: PlannerConfig
    bounds: ActionBounds
    slope_groups: list[SlopeGroup]
    layout: ThetaLayout
    n: int
    to_goal: bool
    start_group: int
    enabled: frozenset[str]
    points: list[Point]
    segs: list[int]
    seg_group: dict[int, int]
    mid_groups: tuple[int, ...]
    goal_seg: int
    goal_group: int
    st: StanceMatrices
    t_grid: np.ndarray
    asm: Assembly = field(default_factory=Assembly)
    x: dict[str, np.ndarray | None] = field(default_factory=dict)
    cells: dict[tuple[int, int], np.ndarray] = field(default_factory=dict)
    quad: list[tuple] = field(default_factory=list)

    def selection(self, j: int, grp: int) -> np.ndarray | None:
        """Ξ columns of the segments of slope group ``grp`` at stance ``j`` (their sum is 1
        where the stance's foothold has that slope); None where the slope is fixed (the
        first stance, or a single slope among the candidates)."""
        if j == 0 or len(self.mid_groups) == 1:
            return None
        xi = self.x["xi"]
        return np.array([xi[j - 1, i] for i, s in enumerate(self.segs) if self.seg_group[s] == grp])

    def stance_groups(self, j: int) -> tuple[int, ...]:
        """The slope groups stance ``j``'s foothold may have."""
        return (self.start_group,) if j == 0 else self.mid_groups
