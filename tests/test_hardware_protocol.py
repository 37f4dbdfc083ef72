"""The wire protocol: round trips, every drop rule counted and not acted on, fuzzing."""

import random
import socket
import struct
import time
import zlib

import pytest
from processes import wait_until

from leg_env.hardware import protocol as p
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.rig_io import RigIO

SAMPLES = {
    p.MsgType.HELLO: p.Hello(7, p.text("ctl", p.NAME_BYTES).ljust(p.NAME_BYTES, b"\0")),
    p.MsgType.WELCOME: p.Welcome(7, 0xDEADBEEF, 1000, 3, 1.25, 0.35, -0.08),
    p.MsgType.REFUSE: p.Refuse(7, 1, p.text("busy").ljust(p.TEXT_BYTES, b"\0")),
    p.MsgType.BYE: p.Bye(),
    p.MsgType.SENSOR: p.SensorMsg(
        1.5,
        9,
        8,
        250,
        0.1,
        -0.2,
        0.3,
        1.7,
        0.01,
        0.02,
        -1.0,
        2.0,
        3.5,
        -4.5,
        0.05,
        -0.5,
        1,
        4,
        2,
        0,
    ),
    p.MsgType.COMMAND: p.CommandMsg(2, 9.5, -3.25, 41),
    p.MsgType.PING: p.Ping(3, 12.5),
    p.MsgType.PONG: p.Pong(3, 12.5),
    p.MsgType.TERRAIN: p.TerrainMsg(
        b"paper-2".ljust(p.NAME_BYTES, b"\0"),
        2,
        1.1,
        1.5,
        0.0,
        tuple(float(i) for i in range(4 * p.MAX_SEGMENTS)),
    ),
    p.MsgType.PLACE: p.Place(0.0, 0.25, -0.9, 1.8),
    p.MsgType.ACK: p.Ack(16, 0, 12),
}


@pytest.mark.parametrize("msg_type", list(p.MsgType))
def test_encode_decode_round_trip(msg_type):
    data = p.encode(msg_type, 0x1234, 77, SAMPLES[msg_type])
    pkt = p.decode(data)
    assert pkt == p.Packet(msg_type, 0x1234, 77, SAMPLES[msg_type])
    fmt = p.PAYLOADS[msg_type][0]
    assert len(data) == p.HEADER.size + fmt.size + p.CRC.size
    head = p.HEADER.unpack_from(data)
    assert head == (b"LJRG", 1, int(msg_type), fmt.size, 0x1234, 77)
    assert struct.unpack_from("<I", data, len(data) - 4)[0] == zlib.crc32(data[:-4])


def test_sensor_layout_is_little_endian_and_fixed():
    data = p.encode(p.MsgType.SENSOR, 1, 2, SAMPLES[p.MsgType.SENSOR])
    assert len(data) == 16 + 120 + 4
    assert struct.unpack_from("<d", data, 16)[0] == 1.5  # rig time first
    assert data[16 + 116 : 16 + 120] == bytes([1, 4, 2, 0])  # contact, faults, mode, flags


def _framed(msg_type, payload: bytes, version=p.VERSION, length=None) -> bytes:
    head = p.HEADER.pack(
        p.MAGIC, version, msg_type, len(payload) if length is None else length, 1, 1
    )
    return head + payload + p.CRC.pack(zlib.crc32(head + payload))


@pytest.mark.parametrize(
    ("data", "why"),
    [
        (b"", p.Drop.MALFORMED),
        (b"LJRG" + bytes(10), p.Drop.MALFORMED),  # shorter than a header and a CRC
        (b"XXXX" + p.encode(p.MsgType.BYE, 1, 1, p.Bye())[4:], p.Drop.MALFORMED),  # magic
        (p.encode(p.MsgType.PING, 1, 1, p.Ping(1, 0.0))[:-1] + b"\0", p.Drop.CRC),
        (p.encode(p.MsgType.PING, 1, 1, p.Ping(1, 0.0), version=2), p.Drop.VERSION),
        (_framed(99, b""), p.Drop.MALFORMED),  # unknown type
        (_framed(int(p.MsgType.PING), bytes(15)), p.Drop.MALFORMED),  # wrong payload length
        (_framed(int(p.MsgType.PING), bytes(16), length=20), p.Drop.MALFORMED),  # length field
        (_framed(int(p.MsgType.PING), struct.pack("<Qd", 1, float("nan"))), p.Drop.MALFORMED),
    ],
)
def test_decode_drops_with_the_rule(data, why):
    assert p.decode(data) is why


def test_seq_filter_duplicate_and_out_of_order():
    f = p.SeqFilter(16, 0.0)
    assert f.check(1) is None and f.check(3) is None
    assert f.check(3) is p.Drop.DUPLICATE
    assert f.check(2) is p.Drop.OUT_OF_ORDER
    assert f.check(4) is None and f.last == 4


def test_decode_never_raises_on_random_bytes():
    rng = random.Random(5)
    valid = [p.encode(t, 9, 3, m) for t, m in SAMPLES.items()]
    for _ in range(20000):
        kind = rng.random()
        if kind < 0.4:
            data = rng.randbytes(rng.randrange(0, 300))
        elif kind < 0.7:  # a valid packet with a few bytes changed
            b = bytearray(rng.choice(valid))
            for _ in range(rng.randrange(1, 4)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            data = bytes(b)
        else:  # a valid header, random payload, right CRC: the length rule must catch it
            head = p.HEADER.pack(p.MAGIC, 1, rng.choice(list(p.MsgType)), rng.randrange(200), 9, 3)
            body = head + rng.randbytes(rng.randrange(200))
            data = body + p.CRC.pack(zlib.crc32(body))
        out = p.decode(data)
        assert isinstance(out, (p.Packet, p.Drop))


# -- both ends, live, on 127.0.0.1 --------------------------------------------------------


@pytest.fixture
def emulator():
    emu = RigEmulator(lockstep=True, boom=False, ideal=True).start()
    yield emu
    emu.stop()


def _raw_socket():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(0.5)
    return s


def test_every_rule_is_counted_at_the_rig_and_not_acted_on(emulator):
    with RigIO(emulator.address) as io:
        io.reset([0.0, 0.25, -0.9, 1.8])
        sid, addr = io.session, emulator.address
        ticks0, cmds0 = emulator.stats["ticks"], dict(emulator.stats["commands"])
        seq = io.link.seq_out + 10  # (within the window)
        answer = io.link.msg_seq
        cmd = p.CommandMsg(int(p.Mode.TORQUE), 5.0, 5.0, answer)
        good = p.encode(p.MsgType.COMMAND, sid, seq, cmd)
        cases = {
            p.Drop.CRC: good[:-1] + bytes([good[-1] ^ 1]),
            p.Drop.VERSION: p.encode(p.MsgType.COMMAND, sid, seq, cmd, version=3),
            p.Drop.SESSION: p.encode(p.MsgType.COMMAND, sid ^ 0xFF, seq, cmd),
            p.Drop.MALFORMED: _framed(int(p.MsgType.COMMAND), bytes(30)),  # wrong length
            p.Drop.AHEAD: p.encode(p.MsgType.COMMAND, sid, seq + 10**6, cmd),
        }
        # the same command from another socket is foreign
        rogue = _raw_socket()
        rogue.sendto(good, addr)
        for data in cases.values():
            io.link.sock.sendto(data, addr)
        # sequence rules: an accepted command first (a lockstep tick), then its duplicate,
        # then an older one, then one answering a reading long gone (stale)
        io.link.sock.sendto(good, addr)
        assert wait_until(lambda: emulator.stats["ticks"] == ticks0 + 1)
        io.link.sock.sendto(good, addr)
        io.link.sock.sendto(p.encode(p.MsgType.COMMAND, sid, seq - 1, cmd), addr)
        stale = p.CommandMsg(int(p.Mode.TORQUE), 5.0, 5.0, max(0, answer - 50))
        for _ in range(60):  # move the rig's readings on with OFF commands (always taken)
            seq += 1
            off = p.CommandMsg(int(p.Mode.OFF), 0.0, 0.0, answer)
            io.link.sock.sendto(p.encode(p.MsgType.COMMAND, sid, seq, off), addr)
        assert wait_until(lambda: emulator.stats["ticks"] == ticks0 + 61)
        seq += 1
        io.link.sock.sendto(p.encode(p.MsgType.COMMAND, sid, seq, stale), addr)
        drops = emulator.stats["drops"]
        assert wait_until(lambda: drops[p.Drop.STALE] == 1)
        for rule in (
            p.Drop.CRC,
            p.Drop.VERSION,
            p.Drop.SESSION,
            p.Drop.MALFORMED,
            p.Drop.FOREIGN,
            p.Drop.DUPLICATE,
            p.Drop.OUT_OF_ORDER,
            p.Drop.AHEAD,
        ):
            assert drops[rule] == 1, rule
        # not acted on: one TORQUE command and 60 OFF ones were the only ones applied
        assert emulator.stats["commands"]["TORQUE"] == cmds0["TORQUE"] + 1
        assert emulator.stats["ticks"] == ticks0 + 61
        rogue.close()


def test_every_rule_is_counted_at_the_controller_and_not_acted_on(emulator):
    with RigIO(emulator.address) as io:
        s0 = io.reset([0.0, 0.25, -0.9, 1.8])
        sid, last = io.session, io.link.seq_in.last
        fake = p.SensorMsg(9.0, 0, 0, 0, 5.0, 5.0, 0.5, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 2, 0)
        here = io.local_address
        # sent from the rig's own socket, so only the rule under test applies
        rig = emulator._sock
        good = p.encode(p.MsgType.SENSOR, sid, last + 5, fake)
        for data in (
            good[:-1] + bytes([good[-1] ^ 4]),  # crc
            p.encode(p.MsgType.SENSOR, sid, last + 5, fake, version=9),
            p.encode(p.MsgType.SENSOR, sid + 1, last + 5, fake),  # session
            _framed(int(p.MsgType.SENSOR), bytes(40)),  # malformed: wrong length
            p.encode(p.MsgType.SENSOR, sid, last, fake),  # duplicate of the last accepted
            p.encode(p.MsgType.SENSOR, sid, last - 1, fake),  # out of order
            p.encode(p.MsgType.SENSOR, sid, last + 6, fake._replace(rig_time=s0.time)),  # stale
        ):
            rig.sendto(data, here)
        rogue = _raw_socket()
        rogue.sendto(good, here)  # foreign
        time.sleep(0.05)
        io.link.drain()
        assert io.drops.as_dict() | {"unexpected": 0} == {
            "malformed": 1,
            "crc": 1,
            "version": 1,
            "session": 1,
            "stale": 1,
            "duplicate": 1,
            "out_of_order": 1,
            "foreign": 1,
            "unexpected": 0,
            "ahead": 0,
            "auth": 0,
        }
        assert io.sense() == s0  # none of them was taken as a reading
        rogue.close()


def test_fuzz_both_ends_keep_working(emulator):
    rng = random.Random(11)
    with RigIO(emulator.address) as io:
        io.reset([0.0, 0.25, -0.9, 1.8])
        rogue = _raw_socket()
        rig_sock = emulator._sock
        for _ in range(400):
            data = rng.randbytes(rng.randrange(0, 200))
            rogue.sendto(data, emulator.address)  # at the rig, from a stranger
            rig_sock.sendto(rng.randbytes(rng.randrange(0, 200)), io.local_address)  # at RigIO
        time.sleep(0.1)
        # both still serve the session: ten ticks go through
        for _ in range(10):
            io.actuate(0.0, 0.0)
            io.advance()
        assert io.sense().time == pytest.approx(0.010)
        assert emulator.stats["drops"].total >= 390  # a random datagram is all but never valid
        assert io.drops.total >= 390
        rogue.close()


def test_second_client_refused_with_a_reason(emulator):
    with RigIO(emulator.address):
        with pytest.raises(
            ConnectionError,
            match=r"refused the session: busy: another controller holds the rig$",
        ):
            RigIO(emulator.address)
    # the first one said BYE: the rig is free again
    with RigIO(emulator.address) as again:
        assert again.session != 0


def test_wrong_version_hello_refused_with_a_reason(emulator):
    s = _raw_socket()
    s.sendto(p.encode(p.MsgType.HELLO, 0, 0, p.Hello(5, b"old"), version=0), emulator.address)
    pkt = p.decode(s.recv(4096))
    assert pkt.type is p.MsgType.REFUSE and pkt.msg.reason == p.RefuseReason.VERSION
    assert "rig speaks version 1" in p.decoded_text(pkt.msg.text)
    s.close()


def test_no_rig_is_a_clear_error():
    s = _raw_socket()
    port = s.getsockname()[1]  # bound but silent
    with pytest.raises(TimeoutError, match=rf"no answer from the rig at 127\.0\.0\.1:{port}"):
        RigIO(("127.0.0.1", port), rig=None)
    s.close()
