"""The planner policy's settings (``configs/planner/policy.yaml``): the margins it plans
with, its rescue planner and its receding horizon, checked where they load."""

from __future__ import annotations

from dataclasses import dataclass

from leg_env.config import config_dir, from_dict, load_yaml
from planners.course import JumpReach


@dataclass(frozen=True)
class PolicyConfig:
    """Margins of :class:`PlannerPolicy` (``configs/planner/policy.yaml``), in m, and its
    rescue planner's ``rescue_knee_clearance`` (m; None: no rescue), and its
    receding horizon: ``horizon_jumps`` (most jumps per decision on a course beyond it; None:
    never recede), ``horizon_candidates`` (intermediate landings tried per decision, best
    first), ``horizon_cell`` (m, the course graph's landing cells) and ``horizon_reach`` (the
    graph's bounds of one jump; :mod:`planners.course`)."""

    goal_margin: float
    foot_target_margin: float
    compensation_iterations: int
    start_into_workspace: float
    recovery_hop_speed: float
    rescue_knee_clearance: float | None
    horizon_jumps: int | None
    horizon_candidates: int
    horizon_cell: float
    horizon_reach: JumpReach
    effective_mass: float | None = None
    backend_effective_mass: bool = True
    backend_foot_slide: float | None = None
    backend_flight: bool = True

    def __post_init__(self) -> None:
        if self.horizon_jumps is not None and self.horizon_jumps < 1:
            raise ValueError(f"horizon_jumps must be >= 1 or null, found {self.horizon_jumps}")
        if self.horizon_candidates < 1:
            raise ValueError(f"horizon_candidates must be >= 1, found {self.horizon_candidates}")
        if self.horizon_cell <= 0:
            raise ValueError(f"horizon_cell must be > 0 m, found {self.horizon_cell}")
        if self.effective_mass is not None and self.effective_mass <= 0:
            raise ValueError(f"effective_mass must be > 0 kg or null, found {self.effective_mass}")
        if self.backend_foot_slide is not None and self.backend_foot_slide <= 0:
            raise ValueError(
                f"backend_foot_slide must be > 0 m or null, found {self.backend_foot_slide}"
            )
        if self.goal_margin < 0 or self.foot_target_margin < 0:
            raise ValueError("goal_margin and foot_target_margin must be >= 0 m")
        if self.compensation_iterations < 0:
            raise ValueError("compensation_iterations must be >= 0")
        if self.recovery_hop_speed < 0:
            raise ValueError(
                f"recovery_hop_speed must be >= 0 m/s, found {self.recovery_hop_speed}"
            )
        if self.rescue_knee_clearance is not None and self.rescue_knee_clearance < 0:
            raise ValueError(
                f"rescue_knee_clearance must be >= 0 m or null, found {self.rescue_knee_clearance}"
            )
        if self.start_into_workspace < 0:
            raise ValueError(
                f"start_into_workspace must be >= 0 m, found {self.start_into_workspace}"
            )


def load_policy_config() -> PolicyConfig:
    path = config_dir() / "planner" / "policy.yaml"
    return from_dict(PolicyConfig, load_yaml(path), str(path))


__all__ = ["PolicyConfig", "load_policy_config"]
