"""``legjump rig``: the emulated rig (``emulate``) and policy episodes on a rig (``run``).

``legjump rig emulate --port P [--lockstep] [--no-boom] [--ideal] [--faults ...]`` serves the
rig protocol on 127.0.0.1 until Ctrl-C. ``legjump rig run --address HOST:PORT --terrain T``
runs a policy through ``LegJumpHardware-v0``, prints each jump with the link statistics,
writes every tick to ``--log-dir`` and, with ``--png``, plots the last episode's log. Every
input and output is checked before the rig is contacted, so an error never comes after the rig
has moved; a rig that does not answer or is busy is an input error too (one line, exit 2).
"""

from __future__ import annotations

import argparse
import atexit
import json
import math
import os
import signal
import sys
import threading

from agents.agent_dir import TRUST_PICKLE_HELP
from agents.cli import CommandError
from leg_env.exit_status import EXIT_SIGINT, EXIT_SIGTERM
from leg_env.hardware import emulator_cli


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("rig", help="the emulated rig, and policy episodes on a rig")
    rig_sub = p.add_subparsers(dest="rig_command", required=True)
    e = rig_sub.add_parser("emulate", help="serve the rig protocol with a MuJoCo boom rig")
    emulator_cli.add_arguments(e)
    e.set_defaults(func=emulate)
    r = rig_sub.add_parser("run", help="run a policy on a rig through LegJumpHardware-v0")
    r.add_argument("--address", default=None, help="the rig, HOST:PORT (default from driver.yaml)")
    r.add_argument("--terrain", required=True, help="terrain YAML path or bundled name")
    r.add_argument(
        "--policy",
        default="planner",
        help="planner | planner:open_loop | random | an agent directory | "
        "ALGO:PATH.zip (with --trust-pickle)",
    )
    r.add_argument("--episodes", type=int, default=1, help="episodes to run (>= 1)")
    r.add_argument(
        "--operator",
        default="auto",
        choices=["auto", "prompt", "emulator"],
        help="who places the leg at a reset (auto: the emulator, else a prompt)",
    )
    r.add_argument(
        "--effective-mass",
        default=None,
        help="planner only: the mass it lumps at the base, kg, 'robot', or 'backend' (the "
        "leg plus the boom's I/R^2; the default, configs/planner/policy.yaml)",
    )
    r.add_argument("--log-dir", default="rig-logs", help="per-tick logs (.npz) go here")
    r.add_argument("--png", default=None, help="plot the last episode's log to this PNG")
    r.add_argument("--trust-pickle", action="store_true", help=TRUST_PICKLE_HELP)
    r.add_argument(
        "--key-file",
        default=None,
        help="shared HMAC key file of the rig (default: driver.yaml's link.key_file; needed off "
        "loopback; docs/hardware.md, 'Threat model')",
    )
    r.add_argument("--seed", type=int, default=0)
    r.set_defaults(func=run)


def emulate(args: argparse.Namespace) -> int:
    """Serve until Ctrl-C or SIGTERM. By the time the exception leaves, the emulator has
    turned its drives off, closed its socket and printed its last line; the process then ends
    at once (130 or 143, after agents.cli's message) instead of tearing down the modules every
    command's parser imported, which takes seconds and holds nothing of the rig's."""
    term = signal.getsignal(signal.SIGTERM)
    chain = callable(term) and threading.current_thread() is threading.main_thread()

    def on_term(signum, frame) -> None:
        atexit.register(_exit_now, EXIT_SIGTERM)
        term(signum, frame)  # agents.cli's: raises Terminated

    if chain:
        signal.signal(signal.SIGTERM, on_term)
    try:
        return emulator_cli.run(args)
    except KeyboardInterrupt:
        atexit.register(_exit_now, EXIT_SIGINT)
        raise
    finally:
        if chain:
            signal.signal(signal.SIGTERM, term)


def _exit_now(code: int) -> None:
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def run(args: argparse.Namespace) -> int:
    import gymnasium as gym
    import numpy as np

    import leg_env  # noqa: F401  (registers LegJumpHardware-v0)
    from agents.outputs import output_dir, png_path
    from agents.policies import make_policy
    from leg_env.episode import Expert
    from leg_env.hardware.config import load_rig_config
    from leg_env.hardware.link import RigRefused, RigUnreachable, parse_address
    from leg_env.hardware.log import plot_log

    # everything is checked before the rig is contacted: on hardware, nothing may fail after
    # the first command
    if args.episodes < 1:
        raise CommandError(f"--episodes must be >= 1, found {args.episodes}")
    options = _planner_options(args.policy, args.effective_mass)
    log_dir = output_dir(args.log_dir, "--log-dir")
    png = png_path(args.png) if args.png else None
    rig = load_rig_config(None, **({"link": {"key_file": args.key_file}} if args.key_file else {}))
    address = parse_address(args.address, rig)
    try:
        env = gym.make(
            "LegJumpHardware-v0",
            terrain=args.terrain,
            address=address,
            operator=args.operator,
            log_dir=log_dir,
            rig=rig,
        )
    except (RigUnreachable, RigRefused) as exc:
        raise CommandError(str(exc)) from exc
    successes = 0
    try:
        policy = make_policy(args.policy, env, args.trust_pickle, **options)
        base = env.unwrapped
        for episode in range(args.episodes):
            obs, _ = env.reset(seed=args.seed + episode)
            info: dict = {}
            jumps = 0
            while True:
                action, _ = policy.predict(obs, None, np.array([jumps == 0]), deterministic=True)
                if isinstance(policy, Expert) and policy.no_plan:
                    print(f"episode {episode}: the planner found no plan")
                    break
                obs, _, terminated, truncated, info = env.step(action)
                jumps += 1
                fx, fz = info["foothold"]
                print(
                    f"jump {jumps}: foothold ({fx:.3f}, {fz:.3f}) failure {info['failure']} "
                    f"link: {info['link_readings']} readings, {info['link_lost']} lost, "
                    f"{info['link_rejected']} rejected, latency median "
                    f"{_ms(info['link_latency_median_ms'])} p99 {_ms(info['link_latency_p99_ms'])}"
                    f", {info['link_clamped_ticks']} clamped ticks",
                    flush=True,
                )
                if terminated or truncated:
                    break
            ok = bool(info.get("is_success"))
            successes += ok
            outcome = "success" if ok else f"no success ({info.get('failure') or 'no plan'})"
            print(f"episode {episode} on {base.terrain.name}: {outcome} after {jumps} jump(s)")
            if info:
                rejects = {k: v for k, v in info["link_rejects"].items() if v}
                print("link rejects:", json.dumps(rejects) if rejects else "none")
    finally:
        env.close()
    last = base.io.last_log
    if last is not None:
        print(f"log -> {last}")
        if png is not None:
            print(f"plot -> {plot_log(last, png)}")
    return 0 if successes == args.episodes else 1


def _planner_options(policy: str, effective_mass: str | None) -> dict:
    """``make_policy``'s options of ``--effective-mass`` (kg > 0, ``robot`` or ``backend``).

    Raises:
        CommandError: a mass that is not one of those, or a policy that is not the planner.
    """
    if effective_mass is None:
        return {}
    if not policy.startswith("planner"):
        raise CommandError(f"--effective-mass is for the planner policy only, not {policy!r}")
    if effective_mass in ("backend", "robot"):
        return {"effective_mass": effective_mass}
    try:
        m = float(effective_mass)
    except ValueError:
        m = math.nan
    if not (math.isfinite(m) and m > 0):
        raise CommandError(
            f"--effective-mass: expected kg > 0, 'robot' or 'backend', found {effective_mass!r}"
        )
    return {"effective_mass": m}


def _ms(v: float) -> str:
    return "n/a" if math.isnan(v) else f"{v:.3f} ms"
