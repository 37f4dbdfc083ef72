"""``legjump plan``: plan jumps over a terrain with the MIQCP planner, or with the paper's NLP
(``--planner nlp --init zeros|heuristic|miqcp``, :mod:`planners.nlp`).

Exit status: 0 with a plan, 2 when the problem is infeasible (the message says why), 1 on a
configuration error, a missing solver or a solver failure (such as a model over a free licence's
size limit), and when the search ended without a proof either way (status ``error`` or
``time_limit``, for example a refinement that ran out of ``max_rounds``).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys

from agents.cli import CommandError
from agents.outputs import png_path

EXIT_INFEASIBLE = 2
NLP_INITS = ("zeros", "heuristic", "miqcp")
"""``--init`` choices: :data:`planners.nlp.INITS` (not imported: the parser loads no planner;
tests/test_nlp.py checks that they agree)."""


@contextlib.contextmanager
def _progress():
    """The planner's progress log (one line per solver round) on stderr while it plans:
    stdout stays the plan JSON or the summary."""
    log = logging.getLogger("planners.miqcp.planner")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("  %(message)s"))
    level = log.level
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    try:
        yield
    finally:
        log.removeHandler(handler)
        log.setLevel(level)


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``plan`` subcommand."""
    p = subparsers.add_parser("plan", help="plan jumps to the goal with the MIQCP planner")
    p.add_argument("--terrain", required=True, help="terrain YAML path or bundled name")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--jumps", type=int, help="exactly N jumps")
    group.add_argument("--max-jumps", type=int, help="fewest jumps up to N (default: config)")
    p.add_argument(
        "--whole-course",
        action="store_true",
        help="choose the footholds inside one MILP per jump count (long courses; see "
        "docs/planner.md); without it, a course beyond the enumerating search falls back to it",
    )
    p.add_argument("--solver", help="HIGHS, SCIP, GUROBI, CPLEX or MOSEK (default: config)")
    p.add_argument(
        "--planner",
        choices=("miqcp", "nlp"),
        default="miqcp",
        help="miqcp (default) or nlp: the paper's NLP of Sec. IV-C, solved by IPOPT",
    )
    p.add_argument(
        "--init",
        choices=NLP_INITS,
        default=None,
        help="the NLP's initial guess (--planner nlp; default heuristic)",
    )
    p.add_argument("--json", action="store_true", help="print the plan JSON on stdout")
    p.add_argument("--png", help="write a plot of the plan to this file")
    p.add_argument("--robot", default=None, help="robot YAML (default configs/robot/leg.yaml)")
    p.add_argument(
        "--config",
        default="miqcp",
        metavar="NAME|PATH",
        help="planner config: a bundled name (miqcp, paper-only) or a YAML path (default miqcp)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key of the planner config (repeatable; with --planner nlp a key of "
        "configs/planner/nlp.yaml)",
    )
    p.set_defaults(func=run, input_error_exit=1)
    return p


def _plan(planner, args: argparse.Namespace):
    """The enumerating search (fewest jumps up to ``max_jumps``, or ``--jumps``), or with
    ``--whole-course`` the one-MILP mode; a fewest-jumps search that is refused by
    ``max_sequences`` or finds no plan up to ``max_jumps`` (where a take-off exists) goes on
    with the one-MILP mode up to ``jump_limit``."""
    from planners.miqcp.planner import ProblemTooLarge
    from planners.plan import TouchdownState
    from planners.status import PlanStatus

    if args.whole_course:
        return _whole_course(planner, args.jumps or args.max_jumps)
    try:
        plan = planner.plan(n_jumps=args.jumps)
    except ProblemTooLarge as exc:
        if args.jumps is not None:
            raise
        print(f"  {exc}: planning the whole course in one MILP per count", file=sys.stderr)
        return _whole_course(planner, None)
    beyond = planner.config.max_jumps < planner.config.jump_limit
    if (
        plan.status is PlanStatus.INFEASIBLE
        and args.jumps is None
        and beyond
        and planner.takes_off(TouchdownState.at_rest(planner.terrain, planner.stand_height))
    ):
        print(
            f"  no plan with 1 to {planner.config.max_jumps} jumps: planning the whole course "
            f"in one MILP per count up to jump_limit {planner.config.jump_limit}",
            file=sys.stderr,
        )
        return _whole_course(planner, None)
    return plan


def _whole_course(planner, max_jumps: int | None):
    """The one-MILP mode; where a count's MILP ends without a proof either way (its
    ``time_limit_s``), the planner policy's receding chain: a plan of the whole course, status
    ``feasible`` (not proved optimal), with what the MILPs proved in ``stats``."""
    import dataclasses

    from leg_env.env import LegJumpEnv
    from planners.miqcp.whole_course import plan_whole_course
    from planners.plan import TouchdownState
    from planners.policy import PlannerPolicy
    from planners.status import PlanStatus

    plan = plan_whole_course(planner, max_jumps=max_jumps)
    if plan.feasible or plan.status is PlanStatus.INFEASIBLE:
        return plan
    print(
        f"  {plan.message}: chaining the receding horizon's plans instead (not proved optimal)",
        file=sys.stderr,
    )
    env = LegJumpEnv(terrain=planner.terrain, robot=planner.robot)
    try:
        env.reset(seed=0)
        start = TouchdownState.at_rest(planner.terrain, planner.stand_height)
        chain = PlannerPolicy(env, config=planner.config).plan_course(start)
    finally:
        env.close()
    stats = dataclasses.replace(chain.stats, whole_course=plan.stats.whole_course)
    if not chain.feasible:
        message = f"{plan.message}; the receding chain: {chain.message}"
        return dataclasses.replace(chain, status=plan.status, message=message, stats=stats)
    solve_s = chain.solve_time_s + plan.solve_time_s
    return dataclasses.replace(chain, solve_time_s=solve_s, stats=stats)


def run(args: argparse.Namespace) -> int:
    from leg_env.env_config import load_env_config
    from leg_env.robot import load_robot
    from leg_env.terrain import load_terrain
    from planners import MiqcpPlanner, check_plan, load_planner_config
    from planners.miqcp import SolverFailed, SolverUnavailable
    from planners.miqcp.solvers import stdout_to_stderr
    from planners.plot import plot_plan
    from planners.status import PlanStatus

    overrides, given = {}, {}
    for item in args.set:
        if "=" not in item:
            raise CommandError(f"--set {item!r}: expected KEY=VALUE")
        k, v = item.split("=", 1)
        overrides[k.strip()], given[k.strip()] = v, f"--set {item}"
    if args.solver:
        overrides["solver"], given["solver"] = args.solver.upper(), f"--solver {args.solver}"
    if args.max_jumps is not None:
        overrides["max_jumps"] = args.max_jumps
        given["max_jumps"] = f"--max-jumps {args.max_jumps}"
    if args.init is not None and args.planner != "nlp":
        raise CommandError(f"--init {args.init}: only --planner nlp takes an initial guess")
    if args.whole_course and args.planner == "nlp":
        raise CommandError("--whole-course: the NLP has no foothold binaries; use --planner miqcp")
    png = png_path(args.png) if args.png else None
    robot = load_robot(args.robot)
    terrain = load_terrain(args.terrain)
    stand = load_env_config().stand_height  # the env's robot stands so at the start
    if args.planner == "nlp":
        from planners.nlp import NlpPlanner, load_nlp_config

        nlp_overrides = {k: v for k, v in overrides.items() if k != "max_jumps"}
        if args.max_jumps is not None:
            nlp_overrides["max_jumps"] = args.max_jumps
        nlp_cfg = load_nlp_config(nlp_overrides)
        init = args.init or "heuristic"
        print(
            f"planning {terrain.name} with the NLP (IPOPT) from {init} ...",
            file=sys.stderr,
            flush=True,
        )
        planner = NlpPlanner(robot, terrain, init, nlp_cfg, stand_height=stand)
    else:
        cfg = load_planner_config(args.config, overrides=overrides, given=given)
        print(f"planning {terrain.name} with {cfg.solver} ...", file=sys.stderr, flush=True)
        planner = MiqcpPlanner(robot, terrain, cfg, stand_height=stand)
    try:
        with stdout_to_stderr(), _progress():
            plan = (
                planner.plan(n_jumps=args.jumps) if args.planner == "nlp" else _plan(planner, args)
            )
    except (SolverUnavailable, SolverFailed) as exc:
        raise CommandError(str(exc)) from exc
    if args.json:
        print(plan.to_json())
    if not plan.feasible:
        nlp = f" ({plan.stats.nlp_status})" if plan.stats.nlp_status is not None else ""
        print(f"{plan.status}{nlp}: {plan.message}", file=sys.stderr)
        if png is not None and plan.jumps:  # an NLP point that fails check_plan: drawn
            print(f"wrote {plot_plan(plan, robot, terrain, png)}", file=sys.stderr)
        return EXIT_INFEASIBLE if plan.status is PlanStatus.INFEASIBLE else 1
    chk = check_plan(plan, robot, terrain)
    if not args.json:
        segs = [j.segment for j in plan.jumps] + [plan.final["segment"]]  # type: ignore[index]
        print(
            f"{plan.status}: {len(plan.jumps)} jump(s) over segments {segs}, solve "
            f"{plan.solve_time_s:.3f} s, build {plan.build_time_s:.3f} s, objective "
            f"{plan.objective:.4f} N s, worst torque ratio {chk.worst_torque_ratio:.3f}"
        )
    if png is not None:
        print(f"wrote {plot_plan(plan, robot, terrain, png)}", file=sys.stderr)
    return 0
