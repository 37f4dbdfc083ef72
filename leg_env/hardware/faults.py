"""Fault injection of the emulated rig: what :class:`FaultSpec` asks, applied to datagrams.

:class:`FaultInjector` sits between the emulator and its socket, both ways: a datagram may be
lost (``loss``), get one bit flipped (``corrupt``) and be held ``delay_ms / 2`` before it
leaves or is acted on, so that the link's round trip grows by ``delay_ms``. The faults of the
rig itself (a sensor freeze, the driver fault bit, the process dying) are times in
:class:`FaultSpec` that the emulator checks each tick.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import random
from dataclasses import dataclass

OUT, IN = "out", "in"
"""The direction of a held datagram: to the controller, from it."""


@dataclass(frozen=True)
class FaultSpec:
    """Faults the emulator injects. Times are s of rig time after the last PLACE.

    Attributes:
        loss: probability that a datagram is lost, each direction.
        delay_ms: added round trip: every datagram is held delay_ms / 2 each way.
        corrupt: probability that a datagram has one bit flipped, each direction.
        freeze_ms: the sensors freeze this long: readings repeat the last values and rig time.
        freeze_at: when the freeze begins.
        motor_fault_at: when the driver fault bit comes on (the drives go off; a PLACE clears it).
        kill_at: when the emulator dies without a word (the process exits; a thread stops).
    """

    loss: float = 0.0
    delay_ms: float = 0.0
    corrupt: float = 0.0
    freeze_ms: float = 0.0
    freeze_at: float = 0.3
    motor_fault_at: float | None = None
    kill_at: float | None = None

    def __post_init__(self) -> None:
        for f in ("loss", "corrupt"):
            if not 0 <= getattr(self, f) <= 1:
                raise ValueError(f"faults: {f} must be in [0, 1], found {getattr(self, f)}")
        for f in ("delay_ms", "freeze_ms", "freeze_at"):
            if getattr(self, f) < 0:
                raise ValueError(f"faults: {f} must be >= 0, found {getattr(self, f)}")

    @classmethod
    def parse(cls, text: str | None) -> FaultSpec:
        """``"loss=0.05,delay_ms=3,corrupt=0.01,freeze_ms=20,motor_fault_at=0.4"``."""
        if not text:
            return cls()
        names = [f.name for f in dataclasses.fields(cls)]
        values: dict[str, float] = {}
        for item in text.split(","):
            key, sep, value = item.partition("=")
            key = key.strip()
            if not sep or key not in names:
                raise ValueError(f"faults: expected KEY=VALUE with KEY in {names}, found {item!r}")
            try:
                values[key] = float(value)
            except ValueError:
                raise ValueError(f"faults: {key} needs a number, found {value!r}") from None
        return cls(**values)

    def frozen(self, rig_time: float) -> bool:
        """The sensors are frozen at ``rig_time``."""
        t = rig_time - self.freeze_at
        return self.freeze_ms > 0 and 0 <= t < self.freeze_ms / 1e3


class FaultInjector:
    """Loss, corruption and delay of the datagrams of one emulator (draws from ``rng``).

    Attributes:
        counts: datagrams lost and corrupted so far, by direction (``lost_out``, ...).
    """

    def __init__(self, spec: FaultSpec, rng: random.Random) -> None:
        self.spec = spec
        self._rng = rng
        self._held: list[tuple[float, int, str, bytes, tuple]] = []
        self._order = itertools.count()
        self.counts = {f"{k}_{d}": 0 for k in ("lost", "corrupted") for d in (OUT, IN)}

    def _damage(self, data: bytes, direction: str) -> bytes | None:
        """``data`` as it comes through: None if lost, else maybe with one bit flipped."""
        s = self.spec
        if s.loss and self._rng.random() < s.loss:
            self.counts[f"lost_{direction}"] += 1
            return None
        if s.corrupt and self._rng.random() < s.corrupt:
            self.counts[f"corrupted_{direction}"] += 1
            b = bytearray(data)
            b[self._rng.randrange(len(b))] ^= 1 << self._rng.randrange(8)
            return bytes(b)
        return data

    def through(self, data: bytes, addr: tuple, direction: str, now: float) -> bytes | None:
        """A datagram to send (``OUT``) or just received (``IN``) at ``now`` (s): what to pass
        on at once, or None (lost, or held until :meth:`due` hands it back)."""
        data = self._damage(data, direction)
        if data is None:
            return None
        if self.spec.delay_ms > 0:
            due = now + self.spec.delay_ms / 2e3
            heapq.heappush(self._held, (due, next(self._order), direction, data, addr))
            return None
        return data

    def next_due(self) -> float | None:
        """When the first held datagram is due (s), or None."""
        return self._held[0][0] if self._held else None

    def due(self, now: float) -> list[tuple[str, bytes, tuple]]:
        """The held datagrams due by ``now``, in order: (direction, data, address)."""
        out = []
        while self._held and self._held[0][0] <= now:
            _, _, direction, data, addr = heapq.heappop(self._held)
            out.append((direction, data, addr))
        return out

    def clear(self) -> None:
        """Forget what is held (the rig is shutting down)."""
        self._held.clear()
