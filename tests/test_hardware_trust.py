"""The rig protocol against a hostile local sender (issue 28): secret session ids, a REFUSE that
names nobody, the sequence window, the HMAC tag, a HELLO flood, PLACE's ranges. Every datagram
goes to 127.0.0.1."""

import math
import random
import socket
import subprocess
import sys
import time

import pytest
from processes import wait_until

from leg_env.hardware import protocol as p
from leg_env.hardware.config import load_rig_config
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.emulator_cli import spawn_emulator, stop_process
from leg_env.hardware.link import RigUnreachable
from leg_env.hardware.rig_io import RigIO

STAND = [0.0, 0.25, -0.9, 1.8]
KEY = b"0123456789abcdef0123456789abcdef"


def _raw_socket(timeout: float = 0.5) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(timeout)
    return s


@pytest.fixture
def emulator():
    emu = RigEmulator(lockstep=True, boom=False, ideal=True).start()
    yield emu
    emu.stop()


@pytest.fixture
def keyed(tmp_path):
    """A rig config whose link.key_file holds :data:`KEY`."""
    path = tmp_path / "rig.key"
    path.write_bytes(KEY + b"\n")
    path.chmod(0o600)
    return load_rig_config(None, link={"key_file": str(path)})


# -- session ids and REFUSE -----------------------------------------------------------------


def test_session_ids_differ_across_emulator_starts_with_the_same_seed():
    ids = []
    for _ in range(2):
        with RigEmulator(lockstep=True, boom=False, ideal=True, seed=0) as emu:
            with RigIO(emu.address) as io:
                ids.append(io.session)
    assert ids[0] != ids[1]
    assert 0xD82C07CD not in ids  # the old one, Random(0).getrandbits(32) | 1


def test_refuse_names_neither_the_holders_address_nor_its_session(emulator):
    with RigIO(emulator.address) as io:
        s = _raw_socket()
        s.sendto(p.encode(p.MsgType.HELLO, 0, 0, p.Hello(5, b"second")), emulator.address)
        pkt = p.decode(s.recv(4096))
        s.close()
        assert pkt.type is p.MsgType.REFUSE and pkt.msg.reason == p.RefuseReason.BUSY
        text = p.decoded_text(pkt.msg.text)
        host, port = io.local_address
        assert text == "busy: another controller holds the rig"
        assert host not in text and str(port) not in text
        assert f"{io.session:08x}" not in text and pkt.session == 0


# -- the sequence window ----------------------------------------------------------------------


def test_seq_window_drops_far_ahead_without_moving_and_widens_with_silence():
    now = [0.0]
    f = p.SeqFilter(16, 1000.0, clock=lambda: now[0])
    assert f.check(1) is None
    assert f.check(0xFFFFFFFF) is p.Drop.AHEAD and f.last == 1  # the newest is kept
    assert f.check(2) is None and f.check(18) is None  # 16 ahead: inside
    assert f.check(35) is p.Drop.AHEAD and f.last == 18
    now[0] = 0.1  # 100 ms with nothing accepted: a lost burst of up to 16 + 100
    assert f.check(18 + 116) is None
    assert f.check(18 + 116 + 17) is p.Drop.AHEAD


def test_a_spoofed_far_ahead_datagram_from_the_holders_port_does_not_stop_the_rig(emulator):
    with RigIO(emulator.address) as io:
        io.reset(STAND)
        t0, cmds0 = io.sense().time, dict(emulator.stats["commands"])
        # from the holder's own socket, its session: only the sequence number is forged
        spoof = p.CommandMsg(int(p.Mode.OFF), 0.0, 0.0, io.link.msg_seq)
        io.link.sock.sendto(
            p.encode(p.MsgType.COMMAND, io.session, 0xFFFFFFFF, spoof), emulator.address
        )
        time.sleep(0.05)  # (a lockstep rig takes it at once)
        for _ in range(50):  # the genuine commands go on being taken: one tick each
            io.actuate(0.0, 0.0)
            io.advance()
        assert io.sense().time == pytest.approx(t0 + 0.050)
        drops = emulator.stats["drops"]
        assert drops[p.Drop.OUT_OF_ORDER] == 0 and drops[p.Drop.AHEAD] == 1
        assert emulator.stats["commands"]["OFF"] == cmds0["OFF"]  # the spoof was not acted on
        assert emulator.stats["commands"]["TORQUE"] == cmds0["TORQUE"] + 50


# -- the HMAC tag -----------------------------------------------------------------------------


def test_tag_round_trip_and_every_bad_tag_is_auth():
    ping = p.Ping(3, 1.5)
    good = p.encode(p.MsgType.PING, 9, 4, ping, key=KEY)
    plain = p.encode(p.MsgType.PING, 9, 4, ping)
    assert len(good) == len(plain) + p.TAG_BYTES and good.startswith(plain)
    assert p.decode(good, KEY) == p.Packet(p.MsgType.PING, 9, 4, ping)
    assert p.decode(good, KEY[::-1]) is p.Drop.AUTH  # another key
    assert p.decode(plain, KEY) is p.Drop.AUTH  # untagged
    assert p.decode(good[:-1] + bytes([good[-1] ^ 1]), KEY) is p.Drop.AUTH  # tag changed
    assert p.decode(bytes([good[0] ^ 1]) + good[1:], KEY) is p.Drop.AUTH  # body changed
    assert p.decode(good) is p.Drop.CRC  # an unkeyed end reads the tag's last 4 bytes as the CRC
    rng = random.Random(3)
    for _ in range(3000):  # fuzz: never raises, never accepts a forged tag
        b = bytearray(rng.choice([good, plain, rng.randbytes(rng.randrange(0, 80))]))
        if b:
            b[rng.randrange(len(b))] ^= 1 + rng.randrange(255)
        assert p.decode(bytes(b), KEY) is p.Drop.AUTH


def test_keyed_rig_takes_tagged_datagrams_and_drops_bad_or_missing_tags(keyed):
    with RigEmulator(rig=keyed, lockstep=True, boom=False, ideal=True) as emu:
        with pytest.raises(RigUnreachable):  # an unkeyed controller: its HELLOs are dropped
            RigIO(emu.address, rig=load_rig_config(None, link={"handshake_tries": 1}))
        assert emu.stats["drops"][p.Drop.AUTH] == 1 and emu.stats["sessions"] == 0
        with RigIO(emu.address, rig=keyed) as io:
            assert io.link.key == KEY
            io.reset(STAND)
            t0, ticks0 = io.sense().time, emu.stats["ticks"]
            seq = io.link.seq_out + 1
            cmd = p.CommandMsg(int(p.Mode.TORQUE), 5.0, 5.0, io.link.msg_seq)
            for key in (None, KEY[::-1]):  # untagged, wrong key: same session, next seq
                data = p.encode(p.MsgType.COMMAND, io.session, seq, cmd, key=key)
                io.link.sock.sendto(data, emu.address)
            assert wait_until(lambda: emu.stats["drops"][p.Drop.AUTH] == 3)
            assert emu.stats["ticks"] == ticks0  # neither was acted on
            for _ in range(10):  # the tagged session goes on
                io.actuate(0.0, 0.0)
                io.advance()
            assert io.sense().time == pytest.approx(t0 + 0.010)
            # and at the controller: a reading forged without the key is dropped
            fake = io.link.msg._replace(rig_time=99.0)
            emu._sock.sendto(
                p.encode(p.MsgType.SENSOR, io.session, io.link.msg_seq + 1, fake),
                io.local_address,
            )
            time.sleep(0.05)
            io.link.drain()
            assert io.drops[p.Drop.AUTH] == 1 and io.sense().time < 1.0


def test_off_loopback_without_a_key_is_refused_before_anything_is_sent(keyed):
    with pytest.raises(ValueError, match=r"address '192\.0\.2\.1' is not loopback"):
        RigEmulator(host="192.0.2.1", lockstep=True, boom=False)
    with pytest.raises(ValueError, match=r"address '192\.0\.2\.1' is not loopback"):
        RigIO(("192.0.2.1", 9870))
    with pytest.raises(ValueError, match=r"address 'rig\.lab' is not loopback"):
        RigIO(("rig.lab", 9870))  # a name is not resolved: off loopback unless 'localhost'
    short = keyed.link.key_file + ".short"
    with open(short, "wb") as f:
        f.write(b"tooshort")
    with pytest.raises(ValueError, match=r"link.key_file .*at least 16 bytes, found 8"):
        RigIO(("127.0.0.1", 9870), rig=load_rig_config(None, link={"key_file": short}))


# -- a HELLO flood ----------------------------------------------------------------------------

FLOOD = """
import socket, sys, time
data, port, seconds = bytes.fromhex(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sys.stdin.readline()  # go
end, sent = time.monotonic() + seconds, 0
while time.monotonic() < end:
    for _ in range(200):
        try:
            s.sendto(data, ("127.0.0.1", port))
            sent += 1
        except OSError:
            pass
    time.sleep(0.0005)
print(sent, flush=True)
"""
FLOOD_S = 2.0
"""s the flood lasts (some 80 000 HELLOs a second from another socket)."""
FLOOD_TRIES = 3


def _silence_under_flood(flood_s: float, listen_s: float) -> tuple[float, float | None, int]:
    """A controller takes a session on a real-time emulator process, has one DAMPING command
    taken, then falls silent as another socket floods HELLOs for ``flood_s`` s (0: none);
    returns the readings/s it gets from 0.2 s to ``listen_s`` - 0.2 s after, the s to the
    first OFF reading (the watchdog's), and the HELLOs sent."""
    proc, addr = spawn_emulator("--no-boom", "--ideal")
    hello = p.encode(p.MsgType.HELLO, 0, 0, p.Hello(1, b"flood")).hex()
    flood = subprocess.Popen(
        [sys.executable, "-c", FLOOD, hello, str(addr[1]), str(flood_s)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    c = _raw_socket(timeout=0.2)
    try:
        c.sendto(p.encode(p.MsgType.HELLO, 0, 0, p.Hello(7, b"ctl")), addr)
        sid, seq = None, 0
        while sid is None:
            pkt = p.decode(c.recv(4096))
            if pkt.type is p.MsgType.WELCOME:
                sid = pkt.msg.session
        # DAMPING (always taken) answering readings until the rig has taken one
        while True:
            pkt = p.decode(c.recv(4096))
            if pkt.type is not p.MsgType.SENSOR:
                continue
            if seq and pkt.msg.cmd_seq == seq:
                break
            seq += 1
            cmd = p.CommandMsg(int(p.Mode.DAMPING), 0.0, 0.0, pkt.seq)
            c.sendto(p.encode(p.MsgType.COMMAND, sid, seq, cmd), addr)
        taken = time.monotonic()  # the rig's last command: silence from here, and the flood
        flood.stdin.write("go\n")
        flood.stdin.flush()
        arrivals, off_at = [], None
        while time.monotonic() < taken + listen_s:
            try:
                pkt = p.decode(c.recv(4096))
            except TimeoutError:
                continue
            if isinstance(pkt, p.Packet) and pkt.type is p.MsgType.SENSOR:
                now = time.monotonic()
                arrivals.append(now)
                if off_at is None and pkt.msg.mode == p.Mode.OFF:
                    off_at = now - taken
        sent = int(flood.communicate(timeout=10)[0])
    finally:
        c.close()
        if flood.poll() is None:
            flood.kill()
            flood.wait()
        stop_process(proc)
    span = [t for t in arrivals if taken + 0.2 <= t < taken + listen_s - 0.2]
    return len(span) / (listen_s - 0.4), off_at, sent


def test_a_hello_flood_keeps_the_rate_and_the_watchdog():
    # the best of up to TRIES: on a busy 2-core machine the emulator process alone loses ticks
    # to other work now and then (about 900-950 readings/s without a flood there); a starved
    # loop (every datagram taken, each HELLO answered) gets a few readings/s in every try
    tries = []
    for _ in range(FLOOD_TRIES):
        rate, off_at, sent = _silence_under_flood(FLOOD_S, FLOOD_S - 0.2)
        tries.append(f"{rate:.0f} readings/s, OFF at {off_at} s, {sent / FLOOD_S:.0f} HELLOs/s")
        assert sent > 20_000, tries  # it was a flood
        if rate >= 900 and off_at is not None and off_at <= 0.250:  # watchdog 20 + 200 ms
            return
    pytest.fail(f"under a HELLO flood: {tries}")


# -- PLACE ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("pose", "boom"),
    [
        ((0.0, 0.25, -0.9, math.radians(200)), False),  # knee past its limit
        ((0.0, 0.25, math.radians(-170), 1.8), True),  # hip past its limit
        ((0.0, 5.0, -0.9, 1.8), True),  # base out of the boom's reach
        ((10.0, 0.25, -0.9, 1.8), True),  # boom yaw past its stop
    ],
)
def test_place_out_of_range_is_refused_and_the_rig_goes_on(pose, boom):
    with RigEmulator(lockstep=True, boom=boom, ideal=True) as emu:
        with RigIO(emu.address) as io:
            io.reset(STAND)
            before = io.sense()
            with pytest.raises(ValueError, match="the rig refused PLACE: invalid"):
                io.place_emulated(pose)
            assert emu.stats["place_refused"] == 1
            assert emu.model.place_error(p.Place(*pose)) is not None
            assert io.reset(STAND).time == 0.0  # the rig still serves, and a good PLACE works
            io.actuate(0.0, 0.0)
            io.advance()
            assert io.sense().q_knee == pytest.approx(before.q_knee, abs=1e-3)
