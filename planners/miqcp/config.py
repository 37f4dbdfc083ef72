"""Planner settings (``configs/planner/miqcp.yaml``), one frozen dataclass.

Every resolution, the constraint groups and the solver are read from a YAML file, a bundled
config by name (``miqcp``, the default, or ``paper-only``) or any path; a file may start
from another with ``extends: NAME|PATH`` and change some keys. :func:`load_planner_config`
accepts overrides (``{"n_r": 4}``) so benchmarks and the ``--set`` CLI option change one value
without editing the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leg_env.config import (
    ConfigError,
    bundled_names,
    from_dict,
    load_yaml,
    parse_yaml,
    resolve_config_file,
)

SOLVERS = ("HIGHS", "SCIP", "GUROBI", "CPLEX", "MOSEK")
TORQUE_MODELS = ("polygon", "quadratic")

SIZE_LIMITS = {
    "n_r": 16,
    "n_theta": 32,
    "sdp_points": 64,
    "n_t": 32,
    "refine_factor": 32,
    "refine_factor_one_jump": 32,
    "dense_check": 10001,
    "polygon_sides": 256,
    "workers": 64,
    "jump_limit": 12,
    "max_sequences": 100000,
}
"""Largest value each resolution may take: the model's rows and binaries grow with them (cells
n_r·n_theta, samples n_t·refine per stance, and so on), and beyond these a model no longer fits
a workstation's memory and time. ``flight_time`` / ``flight_time_step`` may give at most
:data:`MAX_FLIGHT_GRID` grid points."""
MAX_FLIGHT_GRID = 200


@dataclass(frozen=True)
class PlannerConfig:
    """Resolutions, ranges and solver of the MIQCP planner.

    Attributes:
        n_r: radial cells of Ω. More cells: tighter torque bounds, more binaries.
        n_theta: angular cells of Ω.
        sdp_points: points per cell at which X_d ⪰ J Jᵀ is imposed; 0 means the cell's vertices
            (the paper's choice, Fig. 4), n > vertices adds interior grid points.
        n_t: CoM/GRF samples per stance at equal phases including touchdown and take-off.
        refine_factor: candidate samples per interval between two ``n_t`` samples; the torque
            refinement switches them on only where the dense check fails.
        refine_factor_one_jump: the same for 1-jump plans (the replans after each landing):
            their model is small, and a finer grid puts a refined sample next to the violation.
        dense_check: instants per stance where true torques and Ω are re-checked.
        flight_time_step: spacing (s) of the flight-time grid (one binary per grid point and
            jump, exact flight; see :mod:`planners.miqcp.flight`). Finer: closer to the
            continuous-T optimum, more binaries.
        flight_time: range (s) of the flight time.
        takeoff_vx: range (m/s) of the take-off velocity, x (the disaggregation's box).
        takeoff_vz: range (m/s) of the take-off velocity, z.
        max_jumps: largest number of jumps the fewest-jumps mode tries.
        jump_limit: most jumps a plan may be asked for (explicitly or by ``max_jumps``): the
            model grows with every jump.
        max_sequences: most foothold-segment sequences one search may open (the standable
            segments to the power jumps − 1); a bigger problem is refused as beyond the
            configured size instead of exhausting time and memory.
        edge_margin: distance (m) footholds keep from segment ends.
        swing_speed: how fast (m/s, per axis) the flight leg can move the foot relative to the
            CoM: the foot's move from take-off to landing must fit in swing_speed·T_flt.
        step_up_margin: distance (m) footholds keep from the start of a segment that rises
            above the segment it touches (a step up).
        riser_margin: distance (m) intermediate footholds keep from the end of a segment
            where a step up follows: the foot lifts clear of the step's wall before it swings
            forward.
        landing_descent: least downward speed (m/s) of every touchdown: the env's swing holds
            the foot target relative to the base until touchdown, so a body still rising
            carries the foot up with it and lands later and farther than planned.
        final_landing_speed: largest |v_x| and downward v_z (m/s) of the final touchdown, so
            the settle on the goal can stop the robot within its torque limits.
        step_margin: distance (m) footholds keep from the start of a segment that lies below
            the ground behind it (a step down): the trailing knee clears the edge.
        step_down_com_margin: distance (m) past such a step-down edge that the CoM lands at
            (the touchdown onto that segment): the knee, ahead of the hip, then clears the
            edge too.
        flight_clearance: heights (m) the CoM keeps above the ground it flies over (the
            segments between take-off and landing, and the landing segment's near edge) at
            the matching ``clearance_fractions`` of each flight: room for the tucked, then
            extending leg. Empty disables it.
        clearance_fractions: shares of the flight time at which the clearances are imposed.
        min_normal_force: least normal force (N) of the inner Bézier coefficients 1–3 of each
            stance GRF (the Bézier stays above it there): keeps the foot loaded until push-off.
        flight_model_iterations: with a flight model (:mod:`planners.miqcp.flight_model`), the
            most plans solved per jump count, each with the flights' shifts the model gives
            at the last one's take-offs, for the shifts to agree.
        flight_model_tolerance: largest difference (m) between a plan's shifts and the
            model's at its take-offs at which they agree.
        solver: HIGHS, SCIP, GUROBI, CPLEX or MOSEK.
        torque_model: ``polygon`` (inscribed n-gon: a MILP) or ``quadratic`` (the paper's
            FᵀX_dF ≤ τ²: needs SCIP, Gurobi, CPLEX or MOSEK).
        polygon_sides: sides of the inscribed n-gon; the bound loses 1 - cos(π/n) of τ_max.
        relax_cells_min_jumps: plans of at least this many jumps solve with the hull of the
            cells first and restore the exact cell disjunction only where a sample fails the
            check (exact, faster there); shorter plans use the exact cells from the start.
        groups: the constraint groups of the program (:mod:`planners.miqcp.groups`): the
            paper's and legjump's additions; ``paper-only`` lists the paper's only.
        max_rounds: cap on relax-and-check and refinement rounds per foothold-segment sequence.
        torque_tighten: factor on the torque bound of the used samples next to an instant
            whose true torque exceeds the limit.
        cell_shrink: m inside Ω that a refinement candidate's rows of Ω's boundary keep it;
            and m added to the depth of a dense workspace violation between used samples, by
            which their cells shrink (the paper's samples) or their boundary rows move in
            (candidates).
        workers: threads solving foothold-segment sequences in parallel, each with its own copy
            of the model (HiGHS releases the GIL while it solves).
        sequence_window: the open foothold-segment sequences whose lower bound is within this
            share of the lowest take turns, fewest rounds first, so the one that is cheapest
            to finish gives the incumbent that cuts the others off.
        repair: re-solve a round whose checks add rows at its flight times first (cheap; the
            full round follows only when that repair is not within ``mip_gap``).
        repair_window: share above a sequence's bound within which a repair at the last
            flight times is looked for before a full round (see ``MiqcpPlanner._repair``).
        repair_lp_cells: cells tried per exact sample in a repair's LPs (its nearest ones to
            the last solution; a sample that lies in a cell meeting its bound keeps that one).
        repair_lp_tries: LPs (every binary fixed) a repair solves before its MILP; 0: none.
        repair_retries: repairs tried again, with the rows the check then added, at the same
            flight times when a repair's plan fails the check (0: the full round follows).
        mip_gap: relative MIP gap accepted as optimal, in [0, 1).
        time_limit_s: limit (s) per solver call, > 0.
        highs_options: options passed verbatim to HiGHS.
    """

    n_r: int
    n_theta: int
    sdp_points: int
    n_t: int
    refine_factor: int
    refine_factor_one_jump: int
    dense_check: int
    flight_time_step: float
    flight_time: tuple[float, float]
    takeoff_vx: tuple[float, float]
    takeoff_vz: tuple[float, float]
    max_jumps: int
    jump_limit: int
    max_sequences: int
    edge_margin: float
    step_margin: float
    step_up_margin: float
    riser_margin: float
    step_down_com_margin: float
    landing_descent: float
    final_landing_speed: tuple[float, float]
    swing_speed: float
    flight_clearance: tuple[float, ...]
    clearance_fractions: tuple[float, ...]
    min_normal_force: float
    flight_model_iterations: int
    flight_model_tolerance: float
    groups: tuple[str, ...]
    solver: str
    torque_model: str
    polygon_sides: int
    relax_cells_min_jumps: int
    max_rounds: int
    torque_tighten: float
    cell_shrink: float
    sequence_window: float
    workers: int
    repair: bool
    repair_window: float
    repair_lp_cells: int
    repair_lp_tries: int
    repair_retries: int
    mip_gap: float
    time_limit_s: float
    highs_options: dict[str, Any]

    def __post_init__(self) -> None:
        from planners.miqcp.groups import check_groups  # the groups read this module

        check_groups(self.groups)
        if len(self.flight_clearance) != len(self.clearance_fractions):
            raise ValueError(
                f"flight_clearance {list(self.flight_clearance)} and clearance_fractions "
                f"{list(self.clearance_fractions)} need the same length"
            )
        if any(not 0 < a < 1 for a in self.clearance_fractions):
            raise ValueError(
                f"clearance_fractions must be in (0, 1), found {list(self.clearance_fractions)}"
            )
        for name in ("n_r", "n_theta", "max_jumps", "relax_cells_min_jumps", "workers"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, found {getattr(self, name)}")
        if self.flight_model_iterations < 1:
            raise ValueError(
                f"flight_model_iterations must be >= 1, found {self.flight_model_iterations}"
            )
        if not self.flight_model_tolerance > 0:
            raise ValueError(
                f"flight_model_tolerance must be > 0 (m), found {self.flight_model_tolerance}"
            )
        for name in ("jump_limit", "max_sequences"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, found {getattr(self, name)}")
        for name, limit in SIZE_LIMITS.items():
            if getattr(self, name) > limit:
                raise ValueError(f"{name} must be <= {limit}, found {getattr(self, name)}")
        if self.max_jumps > self.jump_limit:
            raise ValueError(
                f"max_jumps must be <= jump_limit = {self.jump_limit}, found {self.max_jumps}"
            )
        if not 0 <= self.mip_gap < 1:
            raise ValueError(f"mip_gap must be in [0, 1), found {self.mip_gap}")
        if not self.time_limit_s > 0:
            raise ValueError(f"time_limit_s must be > 0 s, found {self.time_limit_s}")
        if self.n_t < 2:
            raise ValueError(f"n_t must be >= 2 (touchdown and take-off), found {self.n_t}")
        for name in ("refine_factor", "refine_factor_one_jump"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, found {getattr(self, name)}")
        if self.sdp_points < 0:
            raise ValueError(f"sdp_points must be >= 0, found {self.sdp_points}")
        if self.dense_check < 3:
            raise ValueError(f"dense_check must be >= 3, found {self.dense_check}")
        for name in ("flight_time", "takeoff_vx", "takeoff_vz"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(f"{name} needs lower < upper, found [{lo}, {hi}]")
        if not 0 < self.flight_time_step <= self.flight_time[1] - self.flight_time[0]:
            raise ValueError(
                f"flight_time_step must be in (0, {self.flight_time[1] - self.flight_time[0]}] s, "
                f"found {self.flight_time_step}"
            )
        if self.flight_time[0] <= 0:
            raise ValueError(f"flight_time must be > 0 s, found {list(self.flight_time)}")
        grid = (self.flight_time[1] - self.flight_time[0]) / self.flight_time_step + 1
        if grid > MAX_FLIGHT_GRID:
            raise ValueError(
                f"flight_time_step {self.flight_time_step} s gives {int(grid)} grid points over "
                f"{list(self.flight_time)} s, more than the limit {MAX_FLIGHT_GRID}"
            )
        if self.solver.upper() not in SOLVERS:
            raise ValueError(f"solver must be one of {list(SOLVERS)}, found {self.solver!r}")
        if self.torque_model not in TORQUE_MODELS:
            raise ValueError(
                f"torque_model must be one of {list(TORQUE_MODELS)}, found {self.torque_model!r}"
            )
        if self.torque_model == "quadratic" and self.solver.upper() == "HIGHS":
            raise ValueError(
                "torque_model 'quadratic' needs a MIQCP solver (SCIP, GUROBI, CPLEX, MOSEK); "
                "HIGHS solves the 'polygon' MILP only"
            )
        if self.cell_shrink < 0:
            raise ValueError(f"cell_shrink must be >= 0 m, found {self.cell_shrink}")
        if self.repair_window < 0:
            raise ValueError(f"repair_window must be >= 0, found {self.repair_window}")
        if self.repair_lp_cells < 1:
            raise ValueError(f"repair_lp_cells must be >= 1, found {self.repair_lp_cells}")
        if self.repair_lp_tries < 0:
            raise ValueError(f"repair_lp_tries must be >= 0, found {self.repair_lp_tries}")
        if self.repair_retries < 0:
            raise ValueError(f"repair_retries must be >= 0, found {self.repair_retries}")
        if self.sequence_window < 0:
            raise ValueError(f"sequence_window must be >= 0, found {self.sequence_window}")
        if self.polygon_sides < 3:
            raise ValueError(f"polygon_sides must be >= 3, found {self.polygon_sides}")
        if not 0 < self.torque_tighten < 1:
            raise ValueError(f"torque_tighten must be in (0, 1), found {self.torque_tighten}")
        if self.edge_margin < 0 or self.step_margin < self.edge_margin:
            raise ValueError(
                f"need 0 <= edge_margin <= step_margin, found {self.edge_margin}, "
                f"{self.step_margin}"
            )
        if self.riser_margin < self.edge_margin:
            raise ValueError(
                f"need riser_margin >= edge_margin, found {self.riser_margin}, {self.edge_margin}"
            )

    def refinement(self, n_jumps: int) -> int:
        """Candidate samples per interval between two ``n_t`` samples, for ``n_jumps`` jumps."""
        return self.refine_factor_one_jump if n_jumps == 1 else self.refine_factor

    def n_candidates(self, n_jumps: int) -> int:
        """Candidate samples per stance for ``n_jumps`` jumps: the ``n_t`` samples and the
        refinement ones between."""
        return (self.n_t - 1) * self.refinement(n_jumps) + 1


def _parse_override(value: Any) -> Any:
    """``--set key=value`` strings are YAML scalars or lists (``[0.1, 0.5]``)."""
    return parse_yaml(value) if isinstance(value, str) else value


OTHER_CONFIGS = ("policy", "nlp")
"""Files in ``configs/planner/`` that are not MIQCP configs: the policy's and the NLP's."""


def planner_configs() -> list[str]:
    """Names of the bundled MIQCP planner configs (``configs/planner/``, without
    :data:`OTHER_CONFIGS`)."""
    return [name for name in bundled_names("planner") if name not in OTHER_CONFIGS]


def _read(config: str | Path, seen: tuple[Path, ...] = ()) -> tuple[dict[str, Any], Path]:
    """A config file's keys, with those of the file it ``extends`` under them."""
    if not Path(config).is_file() and str(config) not in planner_configs():
        raise ConfigError(
            f"unknown planner config {str(config)!r}: not a file, and not one of the bundled "
            f"{planner_configs()}"
        )
    path = resolve_config_file(config, "planner").resolve()
    if path in seen:
        raise ConfigError(f"{path}: extends: a cycle through {[str(p) for p in seen]}")
    data = dict(load_yaml(path) or {})
    base = data.pop("extends", None)
    if base is None:
        return data, path
    if not isinstance(base, str):
        raise ConfigError(f"{path}: extends: a config name or path, found {base!r}")
    near = path.parent / base
    parent, _ = _read(near if near.is_file() else base, (*seen, path))
    return {**parent, **data}, path


def load_planner_config(
    config: str | Path | None = None,
    overrides: dict[str, Any] | None = None,
    given: dict[str, str] | None = None,
) -> PlannerConfig:
    """A bundled planner config by name (default ``miqcp``) or a YAML path, with
    ``overrides`` applied.

    Args:
        config: the name or path.
        overrides: keys and values (text is parsed as YAML) over the file's.
        given: how each override was given (``{"mip_gap": "--set mip_gap=-1"}``), for the
            error messages; default ``key=value``.

    Raises:
        ConfigError: on an unknown config or key (in the file or the overrides) or a bad
            value; a value error names the file and, where there are overrides, them too.
    """
    data, path = _read("miqcp" if config is None else config)
    for key, value in (overrides or {}).items():
        if key == "highs_options" or key.startswith("highs_options."):
            sub = dict(data.get("highs_options") or {})
            if key == "highs_options":
                sub = dict(_parse_override(value))
            else:
                sub[key.split(".", 1)[1]] = _parse_override(value)
            data["highs_options"] = sub
            continue
        if key not in PlannerConfig.__dataclass_fields__:
            raise ConfigError(
                f"override {key!r}: unknown key; valid keys are "
                f"{sorted(PlannerConfig.__dataclass_fields__)}"
            )
        data[key] = _parse_override(value)
    if isinstance(data.get("solver"), str):
        data["solver"] = data["solver"].upper()
    source = str(path)
    if overrides:
        shown = {k: f"{k}={v}" for k, v in overrides.items()} | (given or {})
        source += f" with {', '.join(shown[k] for k in overrides)}"
    return from_dict(PlannerConfig, data, source)
