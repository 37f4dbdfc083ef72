"""Per-episode link statistics of :class:`leg_env.hardware.rig_io.RigIO` (``info["link_*"]``).

Readings taken, rig packets lost (gaps in the rig's sequence numbers), datagrams rejected by a
protocol rule (by rule), the latency of the rig's clock from a reading to the command that
answers it (median and p99, ms), and the safety rules' tick counts (clamped, damping).
"""

from __future__ import annotations

import time
from typing import Any

from leg_env.hardware import protocol as p
from leg_env.hardware.log import percentile_ms


class LinkStats:
    """Counters since the last :meth:`restart` (a reset); ``drops`` is the link's running
    :class:`leg_env.hardware.protocol.DropCounter`, which this reads relative to the restart."""

    def __init__(self, drops: p.DropCounter) -> None:
        self.drops = drops
        self.restart()

    def restart(self) -> None:
        """Start a new episode's counts."""
        self.readings = 0
        self.lost = 0
        self.latencies: list[float] = []
        self._lat_cmd = -1
        self.skip_latency = -1
        """A command answering a reading from before a pause: its latency is not the link's."""
        self._drops0 = self.drops.total
        self._drops0_by = self.drops.as_dict()
        self.clamped = 0
        self.damping = 0
        self.ticks = 0
        self.wall0 = time.monotonic()

    @property
    def rejected(self) -> int:
        """Datagrams dropped by a protocol rule since the restart."""
        return self.drops.total - self._drops0

    def reading(self, m: p.SensorMsg) -> None:
        """Count an accepted reading and, once per command, the latency it reports."""
        self.readings += 1
        if m.latency_us != p.NO_LATENCY and m.cmd_seq not in (self._lat_cmd, self.skip_latency):
            self._lat_cmd = m.cmd_seq
            self.latencies.append(m.latency_us * 1e-6)

    def latency_ms(self, m: p.SensorMsg) -> float:
        """The reading's latency (ms) for the log; NaN where it is not the link's."""
        known = m.latency_us != p.NO_LATENCY and m.cmd_seq != self.skip_latency
        return m.latency_us * 1e-3 if known else float("nan")

    def info(self) -> dict[str, Any]:
        """The ``link_*`` entries of the env's ``info``."""
        return {
            "link_readings": self.readings,
            "link_lost": self.lost,
            "link_rejected": self.rejected,
            "link_rejects": {
                k: v - self._drops0_by.get(k, 0) for k, v in self.drops.as_dict().items()
            },
            "link_latency_median_ms": percentile_ms(self.latencies, 50),
            "link_latency_p99_ms": percentile_ms(self.latencies, 99),
            "link_clamped_ticks": self.clamped,
            "link_damping_ticks": self.damping,
            "link_ticks": self.ticks,
        }
