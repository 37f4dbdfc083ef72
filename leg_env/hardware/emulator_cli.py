"""The emulator's command line (``legjump rig emulate``, or ``python -m`` this module), and
:func:`spawn_emulator` / :func:`stop_process` for tests and benchmarks that run it as a process.

Ctrl-C and SIGTERM stop it: the drives go off, a controller in session gets a last reading
that says so, the socket is closed, the end-of-run line is printed, and the process exits 130
or 143. ``legjump`` turns SIGTERM into :class:`agents.cli.Terminated`; run as a module, the
handler here raises :class:`SystemExit` with 143.
"""

from __future__ import annotations

import argparse
import math
import select
import signal
import subprocess
import sys
import time

from leg_env.exit_status import EXIT_SIGINT, EXIT_SIGTERM
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.faults import FaultSpec

READY = "rig emulator listening on"
"""First line the process prints (then the address), which :func:`spawn_emulator` waits for."""


def spawn_emulator(
    *args: str, timeout: float = 30.0, command: list[str] | None = None
) -> tuple[subprocess.Popen, tuple[str, int]]:
    """Start ``legjump rig emulate --port 0 ARGS`` as a process; returns it and its address.

    ``command`` runs it another way (default: ``python -m`` this module, which imports less
    than ``legjump``). The caller stops it (``terminate()`` then ``wait()``);
    :func:`stop_process` does both.
    """
    cmd = command or [sys.executable, "-m", "leg_env.hardware.emulator_cli"]
    cmd = [*cmd, "--port", "0", *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            break
        line = proc.stdout.readline()
        if not line:
            break
        if line.startswith(READY):
            host, port = line.split()[len(READY.split())].rsplit(":", 1)
            return proc, (host, int(port))
    stop_process(proc)
    raise RuntimeError(f"the emulator did not start: {proc.stderr.read()[-2000:]}")


def stop_process(proc: subprocess.Popen, timeout: float = 5.0) -> int:
    """Terminate ``proc`` (SIGKILL after ``timeout`` s), reap it, and keep what it printed in
    ``proc.output`` (stdout) and ``proc.errors`` (stderr). Idempotent."""
    if getattr(proc, "output", None) is not None:
        return proc.returncode
    if proc.poll() is None:
        proc.terminate()
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate(timeout=timeout)
    proc.output, proc.errors = out or "", err or ""
    return proc.returncode


def add_arguments(parser) -> None:
    """The emulator's options; their defaults read no file (``--help`` needs no configs/)."""
    parser.add_argument(
        "--port",
        type=int,
        default=None,
        help="UDP port on --host (default: the rig YAML's link.port; 0: a free one)",
    )
    parser.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1; another needs a key: --key-file)",
    )
    parser.add_argument(
        "--key-file",
        default=None,
        help="shared HMAC key file: every datagram tagged (default: the rig YAML's "
        "link.key_file; docs/hardware.md, 'Threat model')",
    )
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="one physics tick per command (deterministic; for tests)",
    )
    parser.add_argument(
        "--no-boom", action="store_true", help="the planar model of MujocoIO instead of the boom"
    )
    parser.add_argument(
        "--ideal",
        action="store_true",
        help="noise off: no quantisation, sensor noise, contact threshold, drive lag",
    )
    parser.add_argument(
        "--faults",
        default=None,
        help="e.g. loss=0.05,delay_ms=3,corrupt=0.01,freeze_ms=20,freeze_at=0.3,"
        "motor_fault_at=0.5,kill_at=0.4 (times: s after a PLACE; delay_ms: added round trip)",
    )
    parser.add_argument("--seed", type=int, default=0, help="noise and fault draws")
    parser.add_argument(
        "--rig",
        default=None,
        help="directory of the rig's rig.yaml, driver.yaml and emulator.yaml (default configs/rig)",
    )
    parser.add_argument(
        "--mount",
        choices=["rigid", "roll"],
        default=None,
        help="the leg's mount on the boom (default: the rig YAML's)",
    )
    parser.add_argument(
        "--pivot-height",
        type=float,
        default=None,
        help="m, the boom's pitch axis above z = 0 (default: the rig YAML's)",
    )
    parser.add_argument(
        "--upright-height",
        type=float,
        default=None,
        help="m, the base height at which the leg's plane is vertical, which sets the leg's "
        "mount angle on the boom (default: the rig YAML's)",
    )
    parser.add_argument(
        "--mount-stiffness",
        type=_stiffness,
        default=False,
        metavar="K|none",
        help="N m/rad of the rigid mount's give about the boom's tangent; none: perfectly rigid "
        "(default: the rig YAML's)",
    )


def _stiffness(text: str) -> float | None:
    if text == "none":
        return None
    try:
        k = float(text)
    except ValueError:
        k = math.nan
    if not (math.isfinite(k) and k > 0):
        raise argparse.ArgumentTypeError(f"expected N m/rad > 0 or none, found {text!r}")
    return k


def _give(rig) -> str:
    if rig.boom.mount != "rigid":
        return ""
    k = rig.boom_physics.mount_stiffness
    return " (no give)" if k is None else f" (give {k:g} N m/rad)"


def run(args) -> int:
    """Serve until Ctrl-C or SIGTERM (raised here as exceptions); stop the emulator whatever
    ends it, and print the end-of-run line."""
    from leg_env.hardware.emulator import RigEmulator  # MuJoCo: not for `legjump --help`

    rig = load_rig_config(args.rig)
    boom = {
        "mount": args.mount,
        "pivot_height": args.pivot_height,
        "upright_height": args.upright_height,
    }
    boom = {k: v for k, v in boom.items() if v is not None}
    overrides = {"boom": boom} if boom else {}
    if args.mount_stiffness is not False:
        overrides["boom_physics"] = {"mount_stiffness": args.mount_stiffness}
    if args.key_file is not None:
        overrides["link"] = {"key_file": args.key_file}
    if overrides:
        rig = load_rig_config(rig, **overrides)
    emulator = RigEmulator(
        rig=rig,
        port=rig.link.port if args.port is None else args.port,
        host=args.host,
        lockstep=args.lockstep,
        boom=not args.no_boom,
        ideal=args.ideal,
        faults=FaultSpec.parse(args.faults),
        seed=args.seed,
        exit_on_kill=True,
    )
    host, port = emulator.address
    mode = "lockstep" if args.lockstep else "real time"
    b = rig.boom
    model = (
        "planar, no boom"
        if args.no_boom
        else f"boom, {b.mount} mount{_give(rig)}, pivot {b.pivot_height} m, mount angle "
        f"{math.degrees(b.mount_angle):.1f} deg"
    )
    try:  # (a signal right after the first line still stops the emulator)
        ideal = ", ideal" if args.ideal else ""
        keyed = ", HMAC-keyed" if rig.link.key_file else ""
        print(f"{READY} {host}:{port} ({mode}, {model}{ideal}{keyed})", flush=True)
        emulator.serve()
    finally:
        emulator.stop()
        s = emulator.stats
        print(
            f"rig emulator: {s['sessions']} session(s), {s['refused']} refused, {s['ticks']} "
            f"ticks, commands {s['commands']}, drops "
            f"{ {k.value: v for k, v in s['drops'].items()} }, faults {emulator.injector.counts}",
            flush=True,
        )
    return 0


def _terminated(signum, frame) -> None:
    raise SystemExit(EXIT_SIGTERM)


def main(argv: list[str] | None = None) -> int:
    """``python -m leg_env.hardware.emulator_cli`` = ``legjump rig emulate`` (without the CLI's
    imports: it starts in about a second)."""
    import argparse

    parser = argparse.ArgumentParser(prog="legjump rig emulate")
    add_arguments(parser)
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _terminated)
    try:
        return run(args)
    except KeyboardInterrupt:
        return EXIT_SIGINT
    except (ValueError, FileNotFoundError) as exc:  # (legjump's own guard says it so too)
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
