"""The controller's end of the UDP link: one session with a rig (or its emulator).

:class:`RigLink` does the handshake (HELLO → WELCOME or REFUSE), numbers what it sends, and
takes only the datagrams that pass the protocol's rules (the tag on a keyed link, framing and
CRC, the peer's address, the session, increasing sequence numbers within the window; a reading
also needs a rig time that advances): the rest are dropped and counted by rule in
:attr:`RigLink.drops`. It keeps the latest valid reading and the episode's
:class:`leg_env.hardware.link_stats.LinkStats`. It knows nothing of safety: a missing reading
raises :class:`LinkLost`, and the caller decides what that means
(:class:`leg_env.hardware.rig_io.RigIO` turns the torques off).
"""

from __future__ import annotations

import contextlib
import math
import select
import socket
import time
from collections.abc import Callable

from leg_env.hardware import protocol as p
from leg_env.hardware.config import LinkConfig, RigConfig, link_key
from leg_env.hardware.link_stats import LinkStats


class RigRefused(ConnectionError):
    """The rig refused the session (another controller holds it, or a version mismatch)."""


class RigUnreachable(TimeoutError):
    """No answer from the rig."""


class LinkLost(Exception):
    """No valid reading (or ACK) in time; the message says from whom and for how long."""


def parse_address(address: str | tuple[str, int] | None, rig: RigConfig) -> tuple[str, int]:
    """``"HOST:PORT"``, ``(host, port)`` or None (``link.host``/``link.port`` of the config)."""
    if address is None:
        return rig.link.host, rig.link.port
    if isinstance(address, tuple):
        return str(address[0]), int(address[1])
    host, sep, port = str(address).rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ValueError(f"address: expected HOST:PORT, found {address!r}")
    if not 1 <= int(port) <= 65535:
        raise ValueError(f"address {address!r}: the port must be in [1, 65535], found {port}")
    return host, int(port)


class RigLink:
    """A UDP socket and, after :meth:`handshake`, one session with the rig at ``address``.

    Attributes:
        session, flags: what the rig's WELCOME said.
        msg, msg_seq: the latest valid reading and its sequence number (None, 0 before one).
        last_valid: monotonic time (s) of the latest valid reading or ACK.
        cmd_seq, last_cmd: the sequence number and (mode, τ_hip, τ_knee) of the last command.
        modes_sent: commands sent, by mode name; torque_off_sent: torque-off bursts sent.
        drops: datagrams dropped, by rule (the whole session); stats: the episode's counts.
        key: the shared key of ``link.key_file`` (None: datagrams untagged).

    Raises:
        ValueError: ``address`` is off loopback and ``cfg`` has no key (:func:`link_key`).
    """

    def __init__(self, address: tuple[str, int], cfg: LinkConfig) -> None:
        self.address = address
        self.cfg = cfg
        self.key = link_key(cfg, address[0])
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.sock.bind(("127.0.0.1" if address[0].startswith("127.") else "", 0))
        self.sock.setblocking(False)
        self.closed = False
        self.peer: tuple[str, int] | None = None
        self.session = 0
        self.flags = p.RigFlag.NONE
        self.seq_out = 0
        self.seq_in = p.SeqFilter(cfg.seq_window, cfg.seq_window_per_s)
        self.drops = p.DropCounter()
        self.stats = LinkStats(self.drops)
        self.msg: p.SensorMsg | None = None
        self.msg_seq = 0
        self.last_rig_time = -math.inf
        self.last_valid = time.monotonic()
        self.cmd_seq = 0
        self.last_cmd = (p.Mode.OFF, 0.0, 0.0)
        self.modes_sent = {m.name: 0 for m in p.Mode}
        self.torque_off_sent = 0
        self._gap_ref = 0

    @property
    def text(self) -> str:
        """The rig's address as ``HOST:PORT``."""
        return f"{self.address[0]}:{self.address[1]}"

    # -- session ------------------------------------------------------------------------------

    def handshake(self, nonce: int) -> p.Welcome:
        """HELLO until a WELCOME answers ``nonce`` (``link.handshake_tries`` times).

        Raises:
            RigRefused: the rig refused (the reason is in the message).
            RigUnreachable: no answer.
        """
        hello = p.encode(
            p.MsgType.HELLO, 0, 0, p.Hello(nonce, p.text("legjump", p.NAME_BYTES)), key=self.key
        )
        timeout = self.cfg.handshake_timeout_ms / 1e3
        for _ in range(self.cfg.handshake_tries):
            self.sendto(hello, self.address)
            deadline = time.monotonic() + timeout
            while (left := deadline - time.monotonic()) > 0:
                got = self._recv_raw(left)
                if got is None:
                    break
                data, addr = got
                pkt = p.decode(data, self.key)
                if isinstance(pkt, p.Drop):
                    self.drops[pkt] += 1
                    continue
                if addr != self.address and not (
                    self.address[0] == "localhost" and addr[1] == self.address[1]
                ):
                    self.drops[p.Drop.FOREIGN] += 1
                    continue
                if pkt.type is p.MsgType.REFUSE and pkt.msg.nonce in (nonce, 0):
                    self.close()
                    why = p.decoded_text(pkt.msg.text)
                    raise RigRefused(f"the rig at {self.text} refused the session: {why}")
                if pkt.type is p.MsgType.WELCOME and pkt.msg.nonce == nonce:
                    self.peer = addr
                    self.session = pkt.msg.session
                    self.flags = p.RigFlag(pkt.msg.flags)
                    self.seq_in.check(pkt.seq)
                    return pkt.msg
                self.drops[p.Drop.UNEXPECTED] += 1
        self.close()
        raise RigUnreachable(
            f"no answer from the rig at {self.text} to {self.cfg.handshake_tries} "
            f"HELLOs: is it on (legjump rig emulate --port {self.address[1]})?"
        )

    def bye_and_close(self) -> None:
        """End the session (BYE, repeated: one datagram may be lost) and close the socket."""
        if self.peer is not None and not self.closed:
            for _ in range(self.cfg.torque_off_repeats):
                self.send(p.MsgType.BYE, p.Bye())
        self.close()

    def close(self) -> None:
        self.closed = True
        self.sock.close()

    # -- sending ------------------------------------------------------------------------------

    def send(self, msg_type: p.MsgType, msg) -> int:
        """Send ``msg`` to the peer with the next sequence number; returns it."""
        self.seq_out += 1
        self.sendto(p.encode(msg_type, self.session, self.seq_out, msg, key=self.key), self.peer)
        return self.seq_out

    def sendto(self, data: bytes, addr) -> None:
        with contextlib.suppress(OSError):  # a gone rig: the watchdog will say so
            self.sock.sendto(data, addr)

    def send_command(self, mode: p.Mode, th: float, tk: float, remember: bool = True) -> None:
        """A COMMAND answering the latest reading; ``remember``: it is the one to hold."""
        answer = self.msg_seq if self.msg is not None else 0
        self.cmd_seq = self.send(p.MsgType.COMMAND, p.CommandMsg(int(mode), th, tk, answer))
        self.modes_sent[mode.name] += 1
        if remember:
            self.last_cmd = (mode, th, tk)

    def torque_off(self) -> None:
        """OFF, ``link.torque_off_repeats`` times (one datagram may be lost)."""
        if self.closed or self.peer is None:
            return
        for _ in range(self.cfg.torque_off_repeats):
            self.send_command(p.Mode.OFF, 0.0, 0.0)
        self.torque_off_sent += 1

    # -- receiving ----------------------------------------------------------------------------

    def _recv_raw(self, timeout: float) -> tuple[bytes, tuple] | None:
        try:
            ready, _, _ = select.select([self.sock], [], [], max(0.0, timeout))
            if not ready:
                return None
            return self.sock.recvfrom(4096)
        except (BlockingIOError, InterruptedError):
            return None
        except OSError:  # ICMP port unreachable (the rig's process is gone), a closed socket
            time.sleep(min(max(timeout, 0.0), 0.001))
            return None

    def recv(self, timeout: float) -> p.Packet | None:
        """The next packet from the peer that passes the framing, session and sequence rules
        within ``timeout`` s, or None; drops the rest."""
        deadline = time.monotonic() + timeout
        while True:
            got = self._recv_raw(deadline - time.monotonic())
            if got is None:
                if time.monotonic() >= deadline:
                    return None
                continue
            data, addr = got
            pkt = p.decode(data, self.key)
            if isinstance(pkt, p.Drop):
                self.drops[pkt] += 1
            elif addr != self.peer:
                self.drops[p.Drop.FOREIGN] += 1
            elif pkt.session != self.session:
                self.drops[p.Drop.SESSION] += 1
            elif (why := self.seq_in.check(pkt.seq)) is not None:
                self.drops[why] += 1
            else:
                if pkt.seq > self._gap_ref + 1 and self._gap_ref:
                    self.stats.lost += pkt.seq - self._gap_ref - 1
                self._gap_ref = pkt.seq
                return pkt

    def accept_sensor(self, pkt: p.Packet) -> bool:
        """Take a reading unless stale (its rig time does not advance: a frozen sensor)."""
        m: p.SensorMsg = pkt.msg
        if m.rig_time <= self.last_rig_time:
            self.drops[p.Drop.STALE] += 1
            return False
        self.last_rig_time = m.rig_time
        self.msg = m
        self.msg_seq = pkt.seq
        self.last_valid = time.monotonic()
        self.stats.reading(m)
        return True

    def wait_reading(
        self, want: Callable[[p.SensorMsg, int], bool], since: float, wd: float, what: str
    ) -> None:
        """Take readings until one satisfies ``want``.

        Raises:
            LinkLost: none came within ``wd`` s of the monotonic time ``since``.
        """
        while True:
            left = since + wd - time.monotonic()
            if left <= 0:
                raise LinkLost(
                    f"no valid reading from {self.text} for "
                    f"{1e3 * wd:.0f} ms{' ' + what if what else ''}"
                )
            pkt = self.recv(left)
            if pkt is None or pkt.type is not p.MsgType.SENSOR:
                continue
            if self.accept_sensor(pkt) and want(pkt.msg, pkt.seq):
                return

    def drain(self) -> None:
        """Take every reading already queued (real time: the newest counts)."""
        while True:
            pkt = self.recv(0.0)
            if pkt is None:
                return
            if pkt.type is p.MsgType.SENSOR:
                self.accept_sensor(pkt)

    def request(self, msg_type: p.MsgType, msg) -> None:
        """Send an emulator request until its ACK (status 0) arrives.

        Raises:
            ValueError: the rig refused it (the reason is in the message).
            LinkLost: no ACK to ``link.ack_tries`` tries.
        """
        timeout = self.cfg.ack_timeout_ms / 1e3
        for _ in range(self.cfg.ack_tries):
            seq = self.send(msg_type, msg)
            deadline = time.monotonic() + timeout
            while (left := deadline - time.monotonic()) > 0:
                pkt = self.recv(left)
                if pkt is None:
                    break
                if pkt.type is p.MsgType.SENSOR:
                    self.accept_sensor(pkt)
                elif pkt.type is p.MsgType.ACK and pkt.msg.acked_seq == seq:
                    if pkt.msg.status:
                        raise ValueError(
                            f"the rig refused {msg_type.name}: "
                            f"{p.RefuseReason(pkt.msg.status).name.lower()}"
                        )
                    self.last_valid = time.monotonic()
                    return
        raise LinkLost(
            f"no ACK from {self.text} to {msg_type.name} after {self.cfg.ack_tries} tries"
        )

    def ping(self, ident: int) -> float:
        """Round trip (s) of a PING to the rig and its PONG.

        Raises:
            RigUnreachable: no PONG within ``link.ack_timeout_ms``.
        """
        t0 = time.perf_counter()
        self.send(p.MsgType.PING, p.Ping(ident, t0))
        deadline = time.monotonic() + self.cfg.ack_timeout_ms / 1e3
        while True:
            pkt = self.recv(deadline - time.monotonic())
            if pkt is None:
                raise RigUnreachable(f"no PONG from {self.text}")
            if pkt.type is p.MsgType.PONG and pkt.msg.ident == ident:
                return time.perf_counter() - t0
            if pkt.type is p.MsgType.SENSOR:
                self.accept_sensor(pkt)
