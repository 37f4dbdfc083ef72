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
from leg_env.settings import check_settings, setting

SOLVERS = ("HIGHS", "SCIP", "GUROBI", "CPLEX", "MOSEK")
TORQUE_MODELS = ("polygon", "quadratic")

MAX_FLIGHT_GRID = 200
"""Most points the flight-time grid (``flight_time`` by ``flight_time_step``) may have: one
binary per point and jump."""


@dataclass(frozen=True)
class PlannerConfig:
    """Resolutions, constraint groups, search and solver of the MIQCP planner: one field per key
    of ``configs/planner/miqcp.yaml``, each key's meaning, unit and range in docs/settings.md
    (written from the declarations below by ``python -m agents.settings_page``)."""

    n_r: int = setting(
        "Radial cells of the workspace Ω: more cells give tighter torque bounds and more binaries.",
        range=">= 1",
        most=16,
    )
    n_theta: int = setting("Angular cells of Ω.", range=">= 1", most=32)
    sdp_points: int = setting(
        "Points per cell at which the torque ellipse X_d ⪰ J Jᵀ is imposed: 0 means the cell's "
        "vertices (the paper's choice, Fig. 4); more than the vertices adds interior grid "
        "points.",
        range=">= 0",
        most=64,
    )
    n_t: int = setting(
        "CoM/GRF samples per stance (the paper's N_t), at equal phases including touchdown and "
        "take-off.",
        range=">= 2",
        most=32,
    )
    refine_factor: int = setting(
        "Candidate samples per interval between two `n_t` samples; the torque refinement "
        "switches them on only where the dense check fails.",
        range=">= 1",
        most=32,
    )
    refine_factor_one_jump: int = setting(
        "The same for 1-jump plans (the replans after each landing): their model is small, and "
        "a finer grid puts a refined sample next to the violation.",
        range=">= 1",
        most=32,
    )
    dense_check: int = setting(
        "Instants per stance at which the true torques and Ω are checked (by the refinement "
        "and by `check_plan`).",
        range=">= 3",
        most=10001,
    )
    flight_time_step: float = setting(
        "Spacing of the flight-time grid: one binary per grid point and jump, the flight exact "
        "on it (`planners.miqcp.flight`). Finer: closer to the continuous-time optimum, more "
        "binaries. At most `flight_time`'s width, and at most "
        f"{MAX_FLIGHT_GRID} grid points.",
        unit="s",
    )
    flight_time: tuple[float, float] = setting(
        "Range of the flight time.", unit="s", range="> 0", ordered=True
    )
    takeoff_vx: tuple[float, float] = setting(
        "Range of the take-off velocity, x (the box of its disaggregation over the grid).",
        unit="m/s",
        ordered=True,
    )
    takeoff_vz: tuple[float, float] = setting(
        "Range of the take-off velocity, z.", unit="m/s", ordered=True
    )
    max_jumps: int = setting(
        "Largest number of jumps the fewest-jumps mode tries (1, 2, … max_jumps); at most "
        "`jump_limit`.",
        range=">= 1",
    )
    jump_limit: int = setting(
        "Most jumps a plan may be asked for, explicitly or by `max_jumps`: the model grows with "
        "every jump.",
        range=">= 1",
        most=12,
    )
    max_sequences: int = setting(
        "Most foothold-segment sequences one search may open (the standable segments to the "
        "power jumps − 1); a bigger problem is refused as beyond the configured size instead "
        "of exhausting time and memory.",
        range=">= 1",
        most=100000,
    )
    edge_margin: float = setting(
        "Distance footholds keep from segment ends: room for the closed loop's landing error.",
        unit="m",
        range=">= 0",
    )
    step_margin: float = setting(
        "Distance footholds keep from the start of a segment that lies below the ground behind "
        "it (a step down), so that the trailing knee clears the edge; at least `edge_margin`.",
        unit="m",
    )
    step_up_margin: float = setting(
        "Distance footholds keep from the start of a segment that rises above the segment it "
        "touches (a step up), so that the swinging foot clears its corner.",
        unit="m",
    )
    riser_margin: float = setting(
        "Distance intermediate footholds keep from the end of a segment where a step up "
        "follows: the foot lifts clear of the step's wall before it swings forward; at least "
        "`edge_margin`.",
        unit="m",
    )
    step_down_com_margin: float = setting(
        "Distance past a step-down edge at which the CoM lands (the touchdown onto that "
        "segment): the knee, ahead of the hip, then clears the edge too.",
        unit="m",
    )
    landing_descent: float = setting(
        "Least downward CoM speed at every touchdown: the env's swing holds the foot target "
        "relative to the base until touchdown, so a body still rising carries the foot up with "
        "it and lands later and farther than planned.",
        unit="m/s",
    )
    final_landing_speed: tuple[float, float] = setting(
        "Largest |v_x| and downward v_z of the final touchdown, so that the settle on the goal "
        "can stop the robot within its torque limits.",
        unit="m/s",
    )
    swing_speed: float = setting(
        "How fast, per axis, the flight leg can move the foot relative to the CoM: the foot's "
        "move from take-off to landing must fit in swing_speed · T_flight.",
        unit="m/s",
    )
    flight_clearance: tuple[float, ...] = setting(
        "Heights the CoM keeps above the ground it flies over (the segments between take-off "
        "and landing, and the landing segment's near edge) at the matching "
        "`clearance_fractions` of each flight: room for the tucked, then extending leg below "
        "the CoM. Empty disables it.",
        unit="m",
    )
    clearance_fractions: tuple[float, ...] = setting(
        "Shares of the flight time at which the `flight_clearance` heights are imposed, as many "
        "as heights.",
        range="(0, 1)",
    )
    base_clearance: float = setting(
        "Distance the base box keeps from a step-up corner: behind it, or above it once past "
        "(`planners.miqcp.groups.base_clearance`): the stance tracks the planned CoM to about "
        "a centimetre, and the rule is checked at the model's moments only.",
        unit="m",
        range=">= 0",
    )
    base_clearance_fractions: tuple[float, ...] = setting(
        "Shares of each flight at which the base is checked against the corners, after every "
        "stance sample, before `flight_clearance` takes over at mid-flight; increasing.",
        range="(0, 1)",
    )
    tucked_foot_depth: float = setting(
        "How far below the CoM the tucked foot's bottom hangs during a flight: the env "
        "controller's `swing_tuck_depth` plus the foot's radius (`base_clearance` holds the "
        "tucked foot clear of step-up corners too).",
        unit="m",
        range="> 0",
    )
    tucked_foot_fractions: tuple[float, ...] = setting(
        "Shares of each flight at which the tucked foot is checked against the corners: from "
        "the controller's tuck (`swing_retract`) to the start of its extension (`swing_end` − "
        "`swing_extend`); increasing; empty: the foot is not checked.",
        range="(0, 1)",
    )
    knee_clearance: float = setting(
        "Distance the CoM keeps, beyond a thigh, past or above a step-down corner a flight "
        "passes, when the env's swing extends the leg (`planners.miqcp.groups.knee_clearance`): "
        "the extending knee trails the hip by up to a thigh and drops up to a thigh under it.",
        unit="m",
        range=">= 0",
    )
    swing_extension: tuple[float, float] = setting(
        "Shares of a flight at which the env's swing starts extending the leg at the earliest "
        "(its `swing_end` − `swing_extend`) and has it extended (`swing_end`).",
        range="(0, 1]",
        ordered=True,
    )
    min_extend_time: float = setting(
        "Least time the env's swing takes to extend the leg (its `min_extend_time`): with "
        "`swing_extension`, the latest start of the extension.",
        unit="s",
        range="> 0",
    )
    min_normal_force: float = setting(
        "Least normal force of the inner Bézier coefficients 1–3 of each stance GRF (the Bézier "
        "stays above it there): keeps the foot loaded until push-off.",
        unit="N",
    )
    flight_model_iterations: int = setting(
        "With a flight model (`planners.miqcp.flight_model`, the boom rig's), the most plans "
        "solved per jump count, each with the flights' shifts the model gives at the last "
        "one's take-offs, for the shifts to agree.",
        range=">= 1",
    )
    flight_model_tolerance: float = setting(
        "Largest difference between a plan's flight shifts and the model's at its take-offs at "
        "which they agree.",
        unit="m",
        range="> 0",
    )
    groups: tuple[str, ...] = setting(
        "The constraint groups of the program (`planners/miqcp/groups/`, one module each): the "
        "paper's `dynamics`, `flight`, `footholds`, `friction`, `cells`, `torque` and "
        "legjump's `swing_speed`, `step_margins`, `landing_speeds`, `flight_clearance`, "
        "`base_clearance`, `knee_clearance`, `normal_force`; `paper-only` lists the paper's only."
    )
    solver: str = setting(
        "The MILP/MIQCP solver; HiGHS through its own API, the others through cvxpy.",
        choices=SOLVERS,
    )
    torque_model: str = setting(
        "`polygon`: an inscribed n-gon of each torque ellipse (a MILP); `quadratic`: the "
        "paper's FᵀX_dF ≤ τ² (a MIQCP: needs SCIP, Gurobi, CPLEX or MOSEK).",
        choices=TORQUE_MODELS,
    )
    polygon_sides: int = setting(
        "Sides of the inscribed n-gon; the bound loses 1 − cos(π/n) of τ_max.",
        range=">= 3",
        most=256,
    )
    relax_cells_min_jumps: int = setting(
        "Plans of at least this many jumps solve with the hull of the cells first and restore "
        "the exact cell disjunction only where a sample fails the check (exact, and faster "
        "there); shorter plans use the exact cells from the start.",
        range=">= 1",
    )
    max_rounds: int = setting(
        "Cap on the relax-and-check and refinement rounds per foothold-segment sequence."
    )
    torque_tighten: float = setting(
        "Factor on the torque bound of the used samples next to an instant whose true torque "
        "exceeds the limit.",
        range="(0, 1)",
    )
    cell_shrink: float = setting(
        "How far inside Ω a refinement candidate's rows of Ω's boundary keep it; and the "
        "distance added to the depth of a dense workspace violation between used samples, by "
        "which their cells shrink (the paper's samples) or their boundary rows move in "
        "(candidates).",
        unit="m",
        range=">= 0",
    )
    sequence_window: float = setting(
        "The open foothold-segment sequences whose lower bound is within this share of the "
        "lowest take turns, fewest rounds first, so that the one cheapest to finish gives the "
        "incumbent that cuts the others off.",
        range=">= 0",
    )
    workers: int = setting(
        "Threads solving foothold-segment sequences in parallel, each with its own copy of the "
        "model (HiGHS releases the GIL while it solves).",
        range=">= 1",
        most=64,
    )
    repair: bool = setting(
        "Re-solve a round whose checks add rows at its flight times first (cheap; the full "
        "round follows only when that repair is not within `mip_gap`)."
    )
    repair_window: float = setting(
        "Share above a sequence's bound within which a repair's plan at the last flight times "
        "counts as a plan before the full round (`planners.miqcp.repair`).",
        range=">= 0",
    )
    repair_lp_cells: int = setting(
        "Cells tried per exact sample in a repair's LPs: its nearest ones to the last solution "
        "(a sample that lies in a cell meeting its bound keeps that one).",
        range=">= 1",
    )
    repair_lp_tries: int = setting(
        "LPs (every binary fixed) a repair solves before its MILP; 0: none (HiGHS only).",
        range=">= 0",
    )
    repair_retries: int = setting(
        "Repairs tried again, with the rows the check then added, at the same flight times when "
        "a repair's plan fails the check (0: the full round follows).",
        range=">= 0",
    )
    mip_gap: float = setting(
        "Relative MIP gap accepted as optimal, for every solve and for pruning a sequence.",
        range="[0, 1)",
    )
    time_limit_s: float = setting(
        "Limit per solver call; a solve that reaches it ends the plan as `time_limit`.",
        unit="s",
        range="> 0",
    )
    highs_options: dict[str, Any] = setting(
        "Options passed verbatim to HiGHS (its option names); `threads: 1` because the planner "
        "runs `workers` solves at once."
    )

    def __post_init__(self) -> None:
        from planners.miqcp.groups import check_groups  # the groups read this module

        check_groups(self.groups)
        check_settings(self)
        if len(self.flight_clearance) != len(self.clearance_fractions):
            raise ValueError(
                f"flight_clearance {list(self.flight_clearance)} and clearance_fractions "
                f"{list(self.clearance_fractions)} need the same length"
            )
        for name in ("base_clearance_fractions", "tucked_foot_fractions"):
            shares = list(getattr(self, name))
            if shares != sorted(set(shares)):
                raise ValueError(f"{name} must be increasing, found {shares}")
        if self.max_jumps > self.jump_limit:
            raise ValueError(
                f"max_jumps must be <= jump_limit = {self.jump_limit}, found {self.max_jumps}"
            )
        if not 0 < self.flight_time_step <= self.flight_time[1] - self.flight_time[0]:
            raise ValueError(
                f"flight_time_step must be in (0, {self.flight_time[1] - self.flight_time[0]}] s, "
                f"found {self.flight_time_step}"
            )
        grid = (self.flight_time[1] - self.flight_time[0]) / self.flight_time_step + 1
        if grid > MAX_FLIGHT_GRID:
            raise ValueError(
                f"flight_time_step {self.flight_time_step} s gives {int(grid)} grid points over "
                f"{list(self.flight_time)} s, more than the limit {MAX_FLIGHT_GRID}"
            )
        if self.torque_model == "quadratic" and self.solver == "HIGHS":
            raise ValueError(
                "torque_model 'quadratic' needs a MIQCP solver (SCIP, GUROBI, CPLEX, MOSEK); "
                "HIGHS solves the 'polygon' MILP only"
            )
        if self.step_margin < self.edge_margin:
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
