import numpy as np
import pytest

from leg_env.checked_npz import read_entry, write_entry


@pytest.fixture
def entry(tmp_path):
    path = tmp_path / "e.npz"
    arrays = {"a": np.arange(6.0).reshape(2, 3), "b": np.array([True, False])}
    write_entry(path, "k1", 7, arrays)
    return path, arrays


def test_round_trip_returns_the_arrays(entry):
    path, arrays = entry
    got = read_entry(path, "k1", 7, ("a", "b"))
    assert set(got) == {"a", "b"}
    for k in arrays:
        np.testing.assert_array_equal(got[k], arrays[k])
    assert not list(path.parent.glob("*.tmp"))  # the temporary file was renamed


@pytest.mark.parametrize(
    ("key", "version", "names", "match"),
    [
        ("k2", 7, ("a", "b"), "key 'k1', expected 'k2'"),
        ("k1", 8, ("a", "b"), "format version 7, expected 8"),
        ("k1", 7, ("a", "c"), "unreadable"),
    ],
)
def test_another_key_version_or_a_missing_array_is_refused(entry, key, version, names, match):
    with pytest.raises(ValueError, match=match):
        read_entry(entry[0], key, version, names)


def test_an_edited_array_fails_the_checksum(entry):
    path, _ = entry
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    data["a"] = data["a"] + 1.0
    np.savez(path, **data)
    with pytest.raises(ValueError, match="checksum mismatch"):
        read_entry(path, "k1", 7, ("a", "b"))


def test_a_truncated_file_is_unreadable(entry):
    path, _ = entry
    path.write_bytes(path.read_bytes()[:40])
    with pytest.raises(ValueError, match="unreadable"):
        read_entry(path, "k1", 7, ("a", "b"))
