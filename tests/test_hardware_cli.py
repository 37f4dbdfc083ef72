"""``legjump rig run`` and ``rig emulate`` on bad input (issue 28): one line ``legjump rig:
error: ...`` naming the option and value, exit 2, no traceback, and nothing sent to a rig before
every input and output has been checked. Every datagram goes to 127.0.0.1."""

import socket

import pytest

from agents.cli import main
from leg_env.hardware.emulator import RigEmulator
from leg_env.hardware.rig_io import RigIO


@pytest.fixture
def silent():
    """The address of a bound UDP socket that never answers."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    yield f"127.0.0.1:{s.getsockname()[1]}"
    s.close()


@pytest.fixture
def emulator():
    emu = RigEmulator(lockstep=True, boom=False, ideal=True).start()
    yield emu
    emu.stop()


def _error(capsys, *argv: str) -> str:
    """The one error line of ``legjump rig ARGV`` (which must exit 2)."""
    rc = main(["rig", *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, (rc, err)
    assert err[0].startswith("legjump rig: error: "), err
    return err[0]


def _run(address: str, *extra: str) -> list[str]:
    return ["run", "--address", address, "--terrain", "flat", *extra]


def test_no_rig_listening(capsys, silent):
    line = _error(capsys, *_run(silent))
    assert f"no answer from the rig at {silent}" in line


def test_a_busy_rig(capsys, emulator):
    host, port = emulator.address
    with RigIO(emulator.address):
        line = _error(capsys, *_run(f"{host}:{port}"))
    assert line.endswith("refused the session: busy: another controller holds the rig")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--effective-mass", "nan"], "--effective-mass: expected kg > 0, 'robot' or 'backend', "
         "found 'nan'"),
        (["--effective-mass", "-1"], "found '-1'"),
        (["--effective-mass", "2", "--policy", "random"], "for the planner policy only"),
        (["--episodes", "0"], "--episodes must be >= 1, found 0"),
    ],
)  # fmt: skip
def test_bad_values_before_the_rig_is_contacted(capsys, emulator, extra, message):
    host, port = emulator.address
    assert message in _error(capsys, *_run(f"{host}:{port}", *extra))
    assert emulator.stats["received"]["HELLO"] == 0  # the rig never heard of it


def test_address_port_out_of_range(capsys):
    line = _error(capsys, *_run("127.0.0.1:99999"))
    assert "address '127.0.0.1:99999': the port must be in [1, 65535], found 99999" in line


@pytest.mark.parametrize("which", ["--log-dir", "--png"])
def test_outputs_are_checked_before_the_rig_moves(capsys, emulator, tmp_path, which):
    a_file, a_dir = tmp_path / "file", tmp_path / "plot.png"
    a_file.write_text("x")
    a_dir.mkdir()
    host, port = emulator.address
    bad = ["--log-dir", str(a_file)] if which == "--log-dir" else ["--png", str(a_dir)]
    line = _error(capsys, *_run(f"{host}:{port}", "--log-dir", str(tmp_path / "logs"), *bad))
    assert which in line
    s = emulator.stats
    assert s["received"]["HELLO"] == 0 and s["sessions"] == 0 and sum(s["commands"].values()) == 0


def test_emulate_port_out_of_range(capsys):
    assert "port must be in [0, 65535], found 70000" in _error(capsys, "emulate", "--port", "70000")


def test_emulate_port_in_use(capsys):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    try:
        line = _error(capsys, "emulate", "--port", str(port), "--lockstep", "--no-boom")
    finally:
        s.close()
    assert f"port {port}: cannot listen on 127.0.0.1:{port}" in line


def test_emulate_off_loopback_needs_a_key(capsys):
    line = _error(capsys, "emulate", "--host", "192.0.2.1", "--port", "0")
    assert "address '192.0.2.1' is not loopback and link.key_file is not set" in line
