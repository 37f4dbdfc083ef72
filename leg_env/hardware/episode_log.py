"""What :class:`leg_env.hardware.rig_io.RigIO` writes of an episode: one row of
:data:`leg_env.hardware.log.COLUMNS` per reading it hands the controller, with the request
that reading answered, and the episode's outcome and link statistics in the meta."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

from leg_env.backend import Sensors
from leg_env.hardware import protocol as p
from leg_env.hardware.link_stats import LinkStats
from leg_env.hardware.log import TickLog
from leg_env.hardware.safety import SafeCommand

NO_REQUEST = (math.nan, math.nan, math.nan, math.nan, -1, 0)
"""The request columns of a row no ``actuate`` preceded."""


class EpisodeLog:
    """The rows of the current episode (none while ``log_dir`` is None).

    Attributes:
        last_log: the path of the latest saved episode (None before one).
    """

    def __init__(self, log_dir: Path | None) -> None:
        self.log_dir = log_dir
        self.last_log: Path | None = None
        self._log: TickLog | None = None
        self._pending: tuple[float, ...] | None = None

    def start(self, meta: dict[str, Any]) -> None:
        """A new episode's log (nothing if there is no ``log_dir``)."""
        self._log = TickLog(meta) if self.log_dir is not None else None
        self._pending = None

    def request(self, tau_hip: float, tau_knee: float, cmd: SafeCommand) -> None:
        """The controller asked for (``tau_hip``, ``tau_knee``) and ``cmd`` was sent."""
        self._pending = (
            tau_hip,
            tau_knee,
            cmd.tau_hip,
            cmd.tau_knee,
            int(cmd.mode),
            int(cmd.clamped),
        )

    def row(self, m: p.SensorMsg, s: Sensors, seq: int, stats: LinkStats) -> None:
        """A reading ``m`` (sequence number ``seq``) handed to the controller as ``s``."""
        if self._log is None:
            return
        pend = self._pending or NO_REQUEST
        self._pending = None
        self._log.add(
            (
                s.time,
                time.monotonic() - stats.wall0,
                seq,
                m.q_hip,
                m.q_knee,
                m.dq_hip,
                m.dq_knee,
                m.boom_yaw,
                m.boom_pitch,
                m.boom_roll,
                s.x,
                s.z,
                s.vx,
                s.vz,
                float(m.contact),
                float(m.faults),
                float(m.mode),
                m.tau_hip,
                m.tau_knee,
                *pend[:4],
                float(pend[4]),
                float(pend[5]),
                stats.latency_ms(m),
                float(stats.lost),
                float(stats.rejected),
            )
        )

    def note(self, key: str, value: Any) -> None:
        """Put ``key`` into the meta of the episode being logged."""
        if self._log is not None:
            self._log.meta[key] = value

    def finish(self, name: str, outcome: str, link: dict[str, Any]) -> None:
        """Save the episode (if it has rows) as ``NAME.npz`` with ``outcome`` unless one was
        noted, and the ``link_*`` statistics ``link``."""
        log, self._log = self._log, None
        if log is None or not log.rows:
            return
        log.meta.setdefault("outcome", outcome)
        log.meta["link"] = {k: v for k, v in link.items() if k != "link_rejects"}
        log.meta["rejects"] = link["link_rejects"]
        self.last_log = log.save(self.log_dir / f"{name}.npz")
