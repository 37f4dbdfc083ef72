"""Boom flight benchmark: how far the planner's ballistic flight is from the flights the boom rig
flies, next to two flight models a planner could use instead.

The planner policy (the defaults) runs through a lockstep emulator (``rig.yaml``'s rigid boom,
noise on) on paper-1, paper-2 over ``--seeds`` noise seeds and the first ``--mixed`` terrains
of ``mixed``, each episode logged per tick. Every flight of the logs (no contact for at least
``MIN_FLIGHT_TICKS``) gives the measured whole-robot CoM at lift-off (the planner's state: the
rig's planar base, :func:`leg_env.hardware.boom.boom_to_planar`, plus the leg's CoM offset) and
at touchdown. From the lift-off state each model predicts when the CoM comes down through the
touchdown's height, and where it is then:

* ``ballistic``: the planner's parabola in (x, z);
* ``yaw_momentum``: x = R·ψ with the yaw momentum cos²φ·ψ̇ kept as the boom pitches (the yaw
  rate grows with the pitch), z ballistic;
* ``sphere``: the CoM as a point on the boom's sphere about the pivot (yaw momentum kept, the
  pitch under gravity and the centripetal term).

Prints a table (median and largest error of the landing x and the flight time, over all flights
and over the high ones, whose pitch passes ``HIGH_PITCH_DEG``), writes
``benchmarks/results/boom_flight.json`` and a plot ``boom_flight.png`` (landing-x error against
the highest pitch of the flight, per model).

    python benchmarks/boom_flight.py [--seeds N] [--mixed N]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.integrate import cumulative_simpson, solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from agents.cli import run_script
from agents.markdown import pipe_table
from agents.stamp import write_result
from agents.suites import load_suite
from leg_env.env import LegJumpEnv
from leg_env.episode import run_episode
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.emulator_cli import spawn_emulator, stop_process
from leg_env.hardware.log import load_log
from leg_env.hardware.rig_io import RigIO
from leg_env.robot import GRAVITY, RobotParams, com_state, load_robot
from leg_env.terrain import load_terrain
from planners.policy import PlannerPolicy

OUT = Path(__file__).parent / "results" / "boom_flight.json"
MODELS = ("ballistic", "yaw_momentum", "sphere")
MIN_FLIGHT_TICKS = 30
"""Ticks without contact that make a flight (the switch chatters for a few at a touchdown)."""
HIGH_PITCH_DEG = 35.0
"""Flights whose boom pitch passes this are reported apart (paper-2's jump up to the platform)."""
HORIZON_S = 1.5
"""s over which a model's flight is followed to find its touchdown."""


def ballistic(z0: float, vz: float, z_td: float) -> float:
    """s until a ballistic CoM from height z0 at vz comes down through z_td (NaN: never)."""
    disc = vz**2 - 2 * GRAVITY * (z_td - z0)
    return (vz + math.sqrt(disc)) / GRAVITY if disc >= 0 else math.nan


def predict(model: str, com, vel, z_td: float, radius: float, h0: float) -> tuple[float, float]:
    """(flight time s, landing x m) of ``model`` from a lift-off at ``com`` with ``vel``, the
    landing being where the CoM comes down through ``z_td``."""
    if model == "sphere":
        phi0 = math.asin((com[1] - h0) / radius)

        def rates(_t, s):
            _, ph, dpsi, dph = s
            return [
                dpsi,
                dph,
                2 * math.tan(ph) * dph * dpsi,
                -GRAVITY / radius * math.cos(ph) - math.sin(ph) * math.cos(ph) * dpsi**2,
            ]

        def down(_t, s):
            return h0 + radius * math.sin(s[1]) - z_td

        down.terminal, down.direction = True, -1.0
        s0 = [com[0] / radius, phi0, vel[0] / radius, vel[1] / (radius * math.cos(phi0))]
        sol = solve_ivp(rates, (0, HORIZON_S), s0, events=down, rtol=1e-9, atol=1e-12)
        if not len(sol.t_events[0]):
            return math.nan, math.nan
        return float(sol.t_events[0][0]), float(radius * sol.y_events[0][0][0])
    tf = ballistic(com[1], vel[1], z_td)
    if model == "ballistic" or math.isnan(tf):
        return tf, com[0] + vel[0] * tf
    t = np.linspace(0.0, tf, 1001)
    z = com[1] + vel[1] * t - GRAVITY * t**2 / 2
    cos2 = 1.0 - ((z - h0) / radius) ** 2
    vx = vel[0] * cos2[0] / cos2
    return tf, float(com[0] + cumulative_simpson(vx, x=t)[-1])


def flights(robot: RobotParams, log: dict[str, np.ndarray]) -> list[dict]:
    """The measured flights of one episode log: lift-off CoM state, touchdown CoM and time, and
    the boom's pitch at lift-off and its highest."""
    contact = log["contact"].astype(bool)
    out, i, n = [], 0, len(contact)

    def com(k):
        c, v = com_state(
            robot,
            np.array([log["q_hip"][k], log["q_knee"][k]]),
            np.array([log["x"][k], log["z"][k]]),
            np.array([log["dq_hip"][k], log["dq_knee"][k]]),
            np.array([log["vx"][k], log["vz"][k]]),
        )
        return [float(c[0]), float(c[1])], [float(v[0]), float(v[1])]

    while i < n:
        if contact[i]:
            i += 1
            continue
        j = i
        while j < n and not contact[j]:
            j += 1
        if j - i >= MIN_FLIGHT_TICKS and i > 0 and j < n:
            (c0, v0), (c1, _) = com(i), com(j)
            pitch = np.degrees(log["boom_pitch"][i:j])
            out.append(
                {
                    "com_liftoff": c0,
                    "vel_liftoff": v0,
                    "com_touchdown": c1,
                    "flight_time": float(log["t"][j] - log["t"][i]),
                    "pitch_liftoff_deg": float(pitch[0]),
                    "pitch_max_deg": float(pitch.max()),
                }
            )
        i = j
    return out


def cases(seeds: int, n_mixed: int) -> list[tuple[str, int, object]]:
    """(label, noise seed, terrain) of every episode."""
    suite = load_suite("mixed")
    out = [("paper-1", 0, load_terrain("paper-1"))]
    out += [(f"paper-2 seed {s}", s, load_terrain("paper-2")) for s in range(seeds)]
    return out + [(f"mixed-{i:03d}", 0, suite.terrain(i)) for i in range(n_mixed)]


def measure(seeds: int, n_mixed: int, log_dir: Path) -> list[dict]:
    """Every flight of every episode, with each model's errors."""
    robot, rig = load_robot(), load_rig_config()
    radius, h0 = rig.boom.radius, rig.boom.pivot_height
    rows: list[dict] = []
    for label, seed, terrain in cases(seeds, n_mixed):
        proc, addr = spawn_emulator("--lockstep", "--seed", str(seed))
        env = LegJumpEnv(io=RigIO(addr, log_dir=log_dir / label.replace(" ", "-")))
        try:
            episode = run_episode(env, PlannerPolicy(env), 0, terrain)
        finally:
            env.close()  # writes the episode's log
            stop_process(proc)
        found = flights(robot, load_log(env.io.last_log)[0])
        for k, f in enumerate(found):
            for model in MODELS:
                t, x = predict(model, f["com_liftoff"], f["vel_liftoff"],
                               f["com_touchdown"][1], radius, h0)  # fmt: skip
                f[model] = {"x_error": x - f["com_touchdown"][0], "t_error": t - f["flight_time"]}
            rows.append({"episode": label, "flight": k, **f})
        print(f"  {label:>16}: {'ok' if episode.success else episode.failure}, "
              f"{len(found)} flights", flush=True)  # fmt: skip
    return rows


def summary(rows: list[dict]) -> dict:
    """Per model, over all flights and the high ones: median and largest |error|."""
    out: dict = {}
    for part, sel in (
        ("all", rows),
        ("high", [r for r in rows if r["pitch_max_deg"] >= HIGH_PITCH_DEG]),
    ):
        out[part] = {"flights": len(sel)}
        for model in MODELS:
            xe = np.abs([r[model]["x_error"] for r in sel])
            te = np.abs([r[model]["t_error"] for r in sel])
            out[part][model] = {
                "x_error_median_m": float(np.nanmedian(xe)) if len(sel) else None,
                "x_error_max_m": float(np.nanmax(xe)) if len(sel) else None,
                "t_error_median_s": float(np.nanmedian(te)) if len(sel) else None,
                "t_error_max_s": float(np.nanmax(te)) if len(sel) else None,
            }
    return out


def plot(rows: list[dict], png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    pitch = [r["pitch_max_deg"] for r in rows]
    for model, marker in zip(MODELS, ("o", "s", "^"), strict=True):
        ax.scatter(pitch, [100 * r[model]["x_error"] for r in rows], marker=marker, label=model,
                   alpha=0.7)  # fmt: skip
    ax.axhline(0, color="k", lw=0.8)
    ax.axvline(HIGH_PITCH_DEG, color="0.6", ls="--", lw=0.8)
    ax.set_xlabel("highest boom pitch of the flight (deg)")
    ax.set_ylabel("predicted − measured landing x (cm)")
    ax.set_title("Flights on the emulated boom rig, predicted from the measured lift-off")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="paper-2's noise seeds")
    parser.add_argument("--mixed", type=int, default=20, help="mixed terrains")
    args = parser.parse_args()
    if args.seeds < 1:
        parser.error(f"--seeds must be >= 1, found {args.seeds}")
    if args.mixed < 0:
        parser.error(f"--mixed must be >= 0, found {args.mixed}")
    with tempfile.TemporaryDirectory(prefix="legjump-boom-flight-") as tmp:
        rows = measure(args.seeds, args.mixed, Path(tmp))
    result = {"seeds": args.seeds, "mixed": args.mixed, "high_pitch_deg": HIGH_PITCH_DEG,
              "summary": summary(rows)}  # fmt: skip
    result["table"] = table(result)
    result["flights"] = rows
    write_result(OUT, result, indent=2)
    plot(rows, OUT.with_suffix(".png"))
    print(result["table"])
    print(f"-> {OUT}")


def table(result: dict) -> str:
    """The headline table (markdown): each model's landing-x and flight-time errors."""
    s = result["summary"]
    header = ["flights", "model", "landing x error, median", "largest"]
    header += ["flight time error, median", "largest"]
    rows = [
        [
            f"{label} ({s[part]['flights']})",
            model,
            f"{m['x_error_median_m']:.3f} m",
            f"{m['x_error_max_m']:.3f} m",
            f"{m['t_error_median_s']:.3f} s",
            f"{m['t_error_max_s']:.3f} s",
        ]
        for part, label in (("all", "all"), ("high", f"pitch over {HIGH_PITCH_DEG:g} deg"))
        for model in MODELS
        if (m := s[part][model])["x_error_median_m"] is not None
    ]
    return pipe_table(header, rows)


if __name__ == "__main__":
    sys.exit(run_script("boom_flight", main))
