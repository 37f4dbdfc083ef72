"""Rig link benchmark: loopback latency, real-time control rate, lockstep speed, and the planner
policy through the emulated boom rig next to the plain simulation.

Every emulator is a ``legjump rig emulate`` process on 127.0.0.1 (a free port), stopped at the
end of its part. Prints tables and writes ``benchmarks/results/rig_link.json``.

    python benchmarks/rig_link.py [--episodes N] [--seconds S] [--skip-policy] [--hmac-only]

Parts:

* **latency**: PING → PONG round trips (lockstep emulator: it answers at once; real-time: it
  answers between ticks), and the rig-measured loop latency (reading sent → its command
  arrived) while the controller stands the leg in real time;
* **hmac**: the cost of the shared-key tag (``link.key_file``): PING round trips through a
  lockstep emulator untagged and tagged, and the µs to encode and decode one SENSOR datagram
  either way (``--hmac-only`` reruns just this part and keeps the rest of the results file);
* **rate**: the controller's period in real time (1 kHz target), from the per-tick log of a
  3 s stand: median, p99 of |period - 1 ms|, the aim being < 0.5 ms;
* **speed**: jumps/s of random valid hops on ``flat``, ``MujocoIO`` against ``RigIO`` → a
  lockstep emulator (no boom, ideal: the contract setting; and with the boom), one after the
  other in this run;
* **policy**: the planner policy (replan) on paper-1, paper-2 and the ``mixed`` suite, in the
  plain simulation and through the lockstep emulator with the boom (noise on; the rigid mount
  of ``rig.yaml`` and the roll mount), with the planner's mass as the robot's and as the rig's
  effective mass (leg + boom I/R²), and on the rigid mount with ballistic flights (no
  ``backend_flight``), without the foot reach (``backend_foot_slide``), perfectly rigid (no
  ``mount_stiffness``) and with two more seeds of the emulator's noise too; and paper-2 alone
  over ``--paper2-seeds`` noise seeds (where its landing on the platform lies in the goal).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import secrets
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import leg_env  # noqa: F401
from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import stamped, write_result
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.hardware import protocol as p
from leg_env.hardware.config import link_key, load_rig_config
from leg_env.hardware.emulator_cli import spawn_emulator, stop_process
from leg_env.hardware.log import load_log
from leg_env.hardware.rig_io import RigIO
from leg_env.terrain import load_terrain

OUT = Path(__file__).parent / "results" / "rig_link.json"


def _stats_ms(values_s) -> dict:
    a = np.asarray(values_s, float) * 1e3
    return {
        "median_ms": float(np.median(a)),
        "p99_ms": float(np.percentile(a, 99)),
        "max_ms": float(a.max()),
        "n": int(a.size),
    }


def bench_ping(lockstep: bool, n: int, key_file: Path | None = None) -> dict:
    """PING → PONG round trips (ms), with every datagram tagged under ``key_file`` if given."""
    keyed = ["--key-file", str(key_file)] if key_file is not None else []
    proc, addr = spawn_emulator(*(["--lockstep"] if lockstep else []), "--no-boom", *keyed)
    rig = load_rig_config(None, link={"key_file": str(key_file)}) if key_file else None
    try:
        with RigIO(addr, rig=rig) as io:
            for i in range(50):  # warm up
                io.ping(i + 1)
            rtt = [io.ping(100 + i) for i in range(n)]
    finally:
        stop_process(proc)
    return _stats_ms(rtt)


def bench_hmac(n: int, tmp: Path) -> dict:
    """The tag's cost: lockstep PING round trips untagged and tagged (ms), and µs per SENSOR
    datagram encoded then decoded, untagged and tagged (best of 5 runs of 20 000)."""
    tmp.mkdir(parents=True, exist_ok=True)
    key_file = tmp / "rig.key"
    key_file.write_text(secrets.token_hex(32))
    key_file.chmod(0o600)
    key = link_key(load_rig_config(None, link={"key_file": str(key_file)}).link, "127.0.0.1")
    out = {
        "ping_lockstep_plain": bench_ping(True, n),
        "ping_lockstep_hmac": bench_ping(True, n, key_file),
    }
    reading = p.SensorMsg(0.5, 1, 1, 250, *([0.1] * 12), 1, 0, 2, 0)
    per = {}
    for name, k in (("plain", None), ("hmac", key)):
        best = math.inf
        for _ in range(5):
            t = time.perf_counter()
            for i in range(20_000):
                p.decode(p.encode(p.MsgType.SENSOR, 7, i, reading, key=k), k)
            best = min(best, (time.perf_counter() - t) / 20_000 * 1e6)
        per[name] = best
    out["sensor_encode_decode_us"] = per
    return out


def bench_real_time(seconds: float, tmp: Path) -> dict:
    """Stand the leg for ``seconds`` in real time (the boom model), per-tick log."""
    proc, addr = spawn_emulator()
    try:
        env = LegJumpEnv(terrain="flat", io=RigIO(addr, log_dir=tmp))
        env.reset(seed=0)
        c = env.config
        env.controller.stand(env.io, env.foothold, c.stand_height, seconds)
        info = env.io.step_info()
        env.close()
    finally:
        stop_process(proc)
    cols, _ = load_log(env.io.last_log)
    wall = cols["wall"]
    period = np.diff(wall)
    jitter = np.abs(period - 1e-3)
    return {
        "ticks": len(wall),
        "rate_hz": float((len(wall) - 1) / (wall[-1] - wall[0])),
        "period": _stats_ms(period),
        "jitter_p99_ms": float(np.percentile(jitter, 99) * 1e3),
        "jitter_median_ms": float(np.median(jitter) * 1e3),
        "rig_latency_median_ms": info["link_latency_median_ms"],
        "rig_latency_p99_ms": info["link_latency_p99_ms"],
        "lost": info["link_lost"],
        "skipped_readings": int(np.sum(np.diff(cols["seq"]) > 1)),
    }


def _random_hops(env: LegJumpEnv, seconds: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    low, high = env.action_space.low, env.action_space.high
    env.reset(seed=seed)
    jumps, wall, t0 = 0, 0.0, time.perf_counter()
    while wall < seconds:
        a = (low + (high - low) * rng.random(10) * 0.35).astype(np.float32)
        a[0:4] = rng.uniform(-0.15, 0.15, 4) * high[0:4]
        a[8:10] = rng.uniform([-0.1, -0.3], [0.15, -0.22])
        t = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(a)
        wall += time.perf_counter() - t
        jumps += 1
        if terminated or truncated:
            env.reset(seed=int(rng.integers(1 << 31)))
    return {"jumps_per_s": jumps / wall, "jumps": jumps, "wall_s": time.perf_counter() - t0}


def bench_speed(seconds: float) -> dict:
    out = {"mujoco_io": _random_hops(LegJumpEnv(terrain="flat"), seconds, 0)}
    for name, args in (
        ("rig_lockstep_no_boom", ["--lockstep", "--no-boom", "--ideal"]),
        ("rig_lockstep_boom", ["--lockstep"]),
    ):
        proc, addr = spawn_emulator(*args)
        try:
            env = LegJumpEnv(terrain="flat", io=RigIO(addr))
            out[name] = _random_hops(env, seconds, 0)
            env.close()
        finally:
            stop_process(proc)
    return out


CONFIG = "config"
"""A setup's foot slide: policy.yaml's ``backend_foot_slide``."""


def _policy_episode(env, terrain, mass, slide, seed=0, flight=True) -> dict:
    from planners.policy import PlannerPolicy
    from planners.policy_config import load_policy_config

    terrain = load_terrain(terrain) if isinstance(terrain, str) else terrain
    config = dataclasses.replace(load_policy_config(), backend_flight=flight)
    if slide != CONFIG:
        config = dataclasses.replace(config, backend_foot_slide=slide)
    policy = PlannerPolicy(env, effective_mass=mass, policy_config=config)
    episode = run_episode(env, policy, seed, terrain)
    return {
        "terrain": terrain.name,
        "success": episode.success,
        "failure": episode.failure,
        "jumps": len(episode.jumps),
        "landing_error": episode.landing_errors,
        "footholds": [list(j.foothold) for j in episode.jumps],
    }


def policy_cases(n_mixed: int | None) -> list[tuple[str, object]]:
    """(label, terrain) of paper-1, paper-2 and the first ``n_mixed`` (None: all) of ``mixed``."""
    from agents.suites import load_suite

    suite = load_suite("mixed")
    n = suite.n_terrains if n_mixed is None else min(n_mixed, suite.n_terrains)
    cases = [("paper-1", "paper-1"), ("paper-2", "paper-2")]
    return cases + [(f"mixed-{i:03d}", suite.terrain(i)) for i in range(n)]


def run_policy(name: str, cases: list, setup: tuple[list[str], str, object] | None) -> dict:
    """The planner policy on ``cases`` in the plain simulation (``setup`` None) or through a
    lockstep emulator started with ``setup``'s arguments, the planner's mass ``setup[1]``
    ("robot" or "backend"), foot slide ``setup[2]`` (m, None: no foot reach, or
    :data:`CONFIG`) and, where it has one, ``setup[3]``: False plans ballistic flights (no
    ``backend_flight``). The summary (paper-1, paper-2, mixed successes, failures, the landing
    error's median) and every episode."""
    t0 = time.perf_counter()
    proc = None
    flight = True
    if setup is None:
        env, mass, slide = LegJumpEnv(), "robot", CONFIG
    else:
        proc, addr = spawn_emulator(*setup[0])
        env, mass, slide = LegJumpEnv(io=RigIO(addr)), setup[1], setup[2]
        flight = setup[3] if len(setup) > 3 else True
    rows = []
    try:
        for label, terrain in cases:
            rows.append(_policy_episode(env, terrain, mass, slide, flight=flight))
            r = rows[-1]
            print(f"  {name:>20} {label:>10}: {'ok' if r['success'] else r['failure']}", flush=True)
    except BaseException:
        if proc is not None:
            stop_process(proc)
            print(f"emulator ({proc.returncode}): {proc.output[-500:]} {proc.errors[-2000:]}")
        raise
    finally:
        env.close()
        if proc is not None:
            stop_process(proc)
    mixed = rows[2:]
    errs = [e for r in rows for e in r["landing_error"]]
    return {
        "paper-1": rows[0]["success"],
        "paper-2": rows[1]["success"],
        "mixed_success": sum(r["success"] for r in mixed),
        "mixed_rate": sum(r["success"] for r in mixed) / max(1, len(mixed)),
        "failures": dict(sorted(Counter(r["failure"] for r in rows if not r["success"]).items())),
        "landing_error_median_m": float(np.median(errs)) if errs else math.nan,
        "wall_s": time.perf_counter() - t0,
        "episodes": rows,
    }


def bench_policy(n_mixed: int | None, only: list[str] | None = None) -> dict:
    cases = policy_cases(n_mixed)
    level = ["--pivot-height", "0.35", "--upright-height", "0.35"]  # the boom level at the hip
    setups = {
        "sim": None,
        "boom": (["--lockstep"], "robot", CONFIG),  # rig.yaml's boom: rigid, axis at the ground
        "boom_effective_mass": (["--lockstep"], "backend", CONFIG),  # the policy's defaults
        **{  # the same, other draws of the sensor noise
            f"boom_effective_mass_seed{seed}": (
                ["--lockstep", "--seed", str(seed)],
                "backend",
                CONFIG,
            )
            for seed in (1, 2)
        },
        "boom_effective_mass_ballistic_flight": (["--lockstep"], "backend", CONFIG, False),
        "boom_effective_mass_no_reach": (["--lockstep"], "backend", None),
        "boom_effective_mass_no_give": (
            ["--lockstep", "--mount-stiffness", "none"],
            "backend",
            CONFIG,
        ),
        "boom_roll_mount": (["--lockstep", "--mount", "roll", *level], "robot", CONFIG),
        "boom_roll_mount_effective_mass": (
            ["--lockstep", "--mount", "roll", *level],
            "backend",
            CONFIG,
        ),
    }
    if only:
        setups = {k: v for k, v in setups.items() if k in only}
    out: dict = {"mixed_episodes": len(cases) - 2}
    for name, setup in setups.items():
        out[name] = run_policy(name, cases, setup)
    return out


def bench_paper2_seeds(n: int) -> dict:
    """paper-2 alone with the policy's defaults through a lockstep emulator for each of ``n``
    noise seeds: where on the platform it lands (the last foothold against the goal)."""
    rows = []
    for seed in range(n):
        proc, addr = spawn_emulator("--lockstep", "--seed", str(seed))
        env = LegJumpEnv(io=RigIO(addr))
        try:
            rows.append({"seed": seed, **_policy_episode(env, "paper-2", "backend", CONFIG)})
        finally:
            env.close()
            stop_process(proc)
        r = rows[-1]
        print(f"  paper-2 seed {seed}: {'ok' if r['success'] else r['failure']}", flush=True)
    return {
        "success": sum(r["success"] for r in rows),
        "seeds": n,
        "goal": list(load_terrain("paper-2").goal),
        "episodes": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=None, help="mixed terrains (default all)")
    parser.add_argument("--seconds", type=float, default=5.0, help="per speed measurement")
    parser.add_argument("--pings", type=int, default=2000)
    parser.add_argument(
        "--skip-policy", action="store_true", help="keep the policy results of the last run"
    )
    parser.add_argument("--policy-only", action="store_true", help="keep the link results")
    parser.add_argument(
        "--setups",
        default=None,
        help="comma-separated policy setups to (re)run; the others are kept "
        "from the last results file",
    )
    parser.add_argument(
        "--paper2-seeds",
        type=int,
        default=10,
        help="noise seeds of the paper-2 part (setup name paper2_seeds)",
    )
    parser.add_argument(
        "--hmac-only",
        action="store_true",
        help="rerun only the HMAC part (--pings round trips each way); keep the rest",
    )
    parser.add_argument("--tmp", default="/tmp/legjump-rig-bench")
    args = parser.parse_args()
    if args.paper2_seeds < 1:
        parser.error(f"--paper2-seeds must be >= 1, found {args.paper2_seeds}")
    tmp = Path(args.tmp)
    result: dict = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
    }
    if args.hmac_only:
        kept = json.loads(OUT.read_text()) if OUT.is_file() else {}
        print("hmac ...", flush=True)
        result = {**kept, **result, "hmac": stamped(bench_hmac(args.pings, tmp))}
        write_result(OUT, result, indent=2)
        print(hmac_table(result["hmac"]))
        print(f"-> {OUT}")
        return
    if args.policy_only and OUT.is_file():
        kept = json.loads(OUT.read_text())
        result.update(
            {
                k: kept[k]
                for k in ("ping_lockstep", "ping_real_time", "real_time", "speed", "hmac")
                if k in kept
            }
        )
    else:
        print("latency ...", flush=True)
        result["ping_lockstep"] = stamped(bench_ping(True, args.pings))
        result["ping_real_time"] = stamped(bench_ping(False, args.pings))
        print("real-time rate ...", flush=True)
        result["real_time"] = stamped(bench_real_time(3.0, tmp))
        print("speed ...", flush=True)
        result["speed"] = stamped(bench_speed(args.seconds))
        print("hmac ...", flush=True)
        result["hmac"] = stamped(bench_hmac(args.pings, tmp))
    if not args.skip_policy:
        print("policy ...", flush=True)
        only = args.setups.split(",") if args.setups else None
        policy = {k: stamped(v) for k, v in bench_policy(args.episodes, only).items()}
        if not only or "paper2_seeds" in only:
            policy["paper2_seeds"] = stamped(bench_paper2_seeds(args.paper2_seeds))
        if only and OUT.is_file():
            kept = json.loads(OUT.read_text()).get("policy", {})
            policy = {**kept, **policy}
        result["policy"] = policy
    elif OUT.is_file() and "policy" in (kept := json.loads(OUT.read_text())):
        result["policy"] = kept["policy"]
    write_result(OUT, result, indent=2)
    print(tables(result))
    print(f"-> {OUT}")


def hmac_table(h: dict) -> str:
    """The HMAC tag's cost (markdown): the lockstep PING round trip and one SENSOR datagram,
    untagged and tagged."""
    a, b = h["ping_lockstep_plain"], h["ping_lockstep_hmac"]
    e = h["sensor_encode_decode_us"]
    rows = [
        [
            "PING round trip, lockstep, median / p99",
            f"{a['median_ms']:.3f} / {a['p99_ms']:.3f} ms",
            f"{b['median_ms']:.3f} / {b['p99_ms']:.3f} ms",
        ],
        ["SENSOR datagram encoded + decoded", f"{e['plain']:.2f} us", f"{e['hmac']:.2f} us"],
    ]
    return pipe_table(["HMAC-SHA256 tag (link.key_file)", "untagged", "tagged"], rows)


def _ms(v: float) -> str:
    return f"{v:.3f} ms"


def tables(r: dict) -> str:
    """A result's tables (markdown): the link's latencies and the real-time loop, the HMAC
    tag's cost where measured, the backends' speed, and the planner policy per setup."""
    pl, pr, rt, sp = r["ping_lockstep"], r["ping_real_time"], r["real_time"], r["speed"]
    link = [
        ["PING round trip, lockstep emulator", _ms(pl["median_ms"]), _ms(pl["p99_ms"])],
        ["PING round trip, real-time emulator", _ms(pr["median_ms"]), _ms(pr["p99_ms"])],
        [
            "reading → command at the rig (real time)",
            _ms(rt["rig_latency_median_ms"]),
            _ms(rt["rig_latency_p99_ms"]),
        ],
        [
            "control period (real time, target 1 ms)",
            _ms(rt["period"]["median_ms"]),
            _ms(rt["period"]["p99_ms"]),
        ],
        [
            "period jitter, abs(period - 1 ms) (aim p99 < 0.5 ms)",
            _ms(rt["jitter_median_ms"]),
            _ms(rt["jitter_p99_ms"]),
        ],
    ]
    parts = [
        pipe_table(["link (loopback, 127.0.0.1)", "median", "p99"], link),
        f"real-time rate achieved: {rt['rate_hz']:.1f} Hz over {rt['ticks']} ticks, "
        f"{rt['skipped_readings']} ticks that skipped a reading, {rt['lost']} lost",
    ]
    if "hmac" in r:
        parts.append(hmac_table(r["hmac"]))
    speed = [[k, f"{v['jumps_per_s']:.1f}"] for k, v in sp.items()]
    parts.append(pipe_table(["backend (random hops on flat)", "jumps/s"], speed))
    if "policy" in r:
        p = r["policy"]
        header = ["planner policy (replan)", "paper-1", "paper-2", f"mixed ({p['mixed_episodes']})"]
        header += ["landing error median", "failures"]
        rows = [
            [
                k,
                "ok" if v["paper-1"] else "fail",
                "ok" if v["paper-2"] else "fail",
                f"{v['mixed_success']}/{p['mixed_episodes']}",
                f"{1e3 * v['landing_error_median_m']:.1f} mm",
                v["failures"] or "-",
            ]
            for k, v in p.items()
            if isinstance(v, dict) and "paper-1" in v
        ]
        parts.append(pipe_table(header, rows))
        if "paper2_seeds" in p:
            q = p["paper2_seeds"]
            lo, hi = q["goal"]
            first = [  # the first landing in the goal's range: where the platform jump ended
                next((f[0] for f in e["footholds"] if f[0] >= lo), math.nan) for e in q["episodes"]
            ]
            parts.append(
                f"paper-2 over {q['seeds']} noise seeds (the defaults): {q['success']} ok; "
                f"the platform landing at x {min(first):.3f}-{max(first):.3f} m, the goal "
                f"{lo}-{hi} m"
            )
    return "\n\n".join(parts)


if __name__ == "__main__":
    sys.exit(run_script("rig_link.py", main))
