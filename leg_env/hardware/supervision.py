"""The stops of :class:`leg_env.hardware.rig_io.RigIO`, and who minds the rig between steps.

A stop (``link_lost``, ``joint_limit``, ``boom_limit``, ``rig_fault``) sends torque-off first,
then is remembered, so that every later call raises the same
:class:`leg_env.backend.BackendStop` until the next reset.

On a real-time rig time passes between env steps (the policy thinks): while the controller is
silent for ``link.idle_after_ms`` a thread holds the pose (the last torques plus a joint PD,
for at most ``link.hold_max_s``, then DAMPING) and keeps both watchdogs fed; during a reset
it sends OFF. A lockstep emulator waits for the controller, so between steps that thread only
sends a PING now and then, which keeps the session from timing out.
"""

from __future__ import annotations

import threading
import time

from leg_env.backend import BackendStop
from leg_env.hardware import protocol as p
from leg_env.hardware.link import RigLink
from leg_env.hardware.safety import SafetyLimits, sanitise_command

IDLE_PERIOD_S = 0.001
"""s between the idle thread's looks (one control period)."""
LOCKSTEP_PING_S = 0.2
"""s between the PINGs that keep a lockstep session alive while the controller is silent (a
lockstep rig does not tick without commands, but ends a session silent for its timeout)."""


def safe_command(
    link: RigLink, tau_hip: float, tau_knee: float, limits: SafetyLimits, planar: bool
):
    """:func:`leg_env.hardware.safety.sanitise_command` for a request against the latest
    reading (a planar rig has no boom angles to check)."""
    m = link.msg
    return sanitise_command(
        tau_hip,
        tau_knee,
        m.q_hip,
        m.q_knee,
        m.dq_hip,
        m.dq_knee,
        None if planar else m.boom_yaw,
        None if planar else m.boom_pitch,
        m.faults,
        limits,
    )


class Supervisor:
    """The stop state of a link, and the idle thread (see the module docstring).

    Attributes:
        stopped: (failure, reason) of the stop in force, or None.
        stop_delay_s: s from the last valid reading to the latest stop.
        resetting: a reset is under way (the idle thread sends OFF).
        last_actuate: monotonic time (s) the controller last acted (idle counts from it).
    """

    def __init__(
        self, link: RigLink, limits: SafetyLimits, lock: threading.RLock, planar: bool
    ) -> None:
        self.link = link
        self.cfg = link.cfg
        self.limits = limits
        self.lock = lock
        self.planar = planar
        self.stopped: tuple[str, str] | None = None
        self.stop_delay_s = 0.0
        self.resetting = False
        self.last_actuate = 0.0
        self._last_ping = 0.0
        self._hold_q: tuple | None = None
        self._thread = threading.Thread(target=self._idle_loop, name="rig-idle", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def join(self, timeout: float) -> None:
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def clear(self) -> None:
        """A new episode: no stop, no pose held."""
        self.stopped = None
        self._hold_q = None

    def halt(self, failure: str, reason: str) -> None:
        """Torques off and remember why."""
        self.link.torque_off()
        self.stopped = (failure, reason)
        self.stop_delay_s = time.monotonic() - self.link.last_valid

    def stop(self, failure: str, reason: str) -> None:
        """:meth:`halt`, then raise :class:`BackendStop`."""
        self.halt(failure, reason)
        raise BackendStop(failure, reason)

    def raise_if_stopped(self) -> None:
        if self.link.closed:
            raise BackendStop("link_lost", "the RigIO is closed")
        if self.stopped is not None:
            raise BackendStop(*self.stopped)

    def _idle_loop(self) -> None:
        """While the controller is silent: real time, hold the pose (OFF during a reset), so
        neither watchdog fires while the policy thinks; lockstep, PING now and then."""
        link = self.link
        while not link.closed:
            time.sleep(IDLE_PERIOD_S)
            if link.closed or self.stopped is not None:
                continue
            silent = time.monotonic() - self.last_actuate
            if silent * 1e3 < self.cfg.idle_after_ms:
                continue
            if not self.lock.acquire(timeout=0.0):
                continue
            try:
                if link.closed or self.stopped is not None:
                    continue
                if link.flags & p.RigFlag.LOCKSTEP:
                    now = time.monotonic()
                    if now - max(self._last_ping, self.last_actuate) > LOCKSTEP_PING_S:
                        self._last_ping = now
                        link.send(p.MsgType.PING, p.Ping(0, now))
                    link.drain()
                    continue
                link.drain()
                if (time.monotonic() - link.last_valid) * 1e3 > self.cfg.watchdog_ms:
                    self.halt(
                        "link_lost",
                        f"no valid reading from {link.text}"
                        f" for {self.cfg.watchdog_ms:.0f} ms (idle)",
                    )
                    continue
                if self.resetting or link.msg is None:  # (before the first reset: OFF too)
                    link.send_command(p.Mode.OFF, 0.0, 0.0)
                    continue
                self._hold(silent)
            except OSError:
                return
            finally:
                self.lock.release()

    def _hold(self, silent: float) -> None:
        m = self.link.msg
        if self._hold_q is None or self._hold_q[3] != self.last_actuate:
            self._hold_q = (m.q_hip, m.q_knee, self.link.last_cmd, self.last_actuate)
        qh, qk, (mode, th, tk), _ = self._hold_q
        if silent > self.cfg.hold_max_s or mode is not p.Mode.TORQUE:
            self.link.send_command(p.Mode.DAMPING if mode is not p.Mode.OFF else p.Mode.OFF, 0, 0)
            return
        kp, kd = self.cfg.hold_kp, self.cfg.hold_kd
        cmd = safe_command(
            self.link,
            th + kp * (qh - m.q_hip) - kd * m.dq_hip,
            tk + kp * (qk - m.q_knee) - kd * m.dq_knee,
            self.limits,
            self.planar,
        )
        if cmd.stop is not None:
            self.halt(cmd.stop, cmd.reason)
            return
        self.link.send_command(cmd.mode, cmd.tau_hip, cmd.tau_knee, remember=False)
