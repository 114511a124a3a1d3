"""A checkpoint restores its state bit for bit, types included, and rejects foreign files."""
import h5py
import numpy as np
import pytest

from granular_slip.io.checkpoint import CheckpointError, load_checkpoint, save_checkpoint


def awkward_floats():
    values = np.array([0.0, -0.0, np.inf, -np.inf, 5e-324, np.finfo(float).max, 1 / 3])
    payload_nan = np.array([0x7FF800000000BEEF], dtype=np.uint64).view(np.float64)
    return np.concatenate((values, payload_nan))


STATE = {
    "positions": np.random.default_rng(0).random((7, 2)),
    "awkward": awkward_floats(),
    "impulses": np.random.default_rng(1).normal(size=(5, 2)),
    "contact_bodies": np.array([[0, 1], [-1, 3]], dtype=np.int64),
    "fortran": np.asfortranarray(np.arange(6.0).reshape(2, 3)),
    "empty": np.zeros((0, 2, 2)),
    "zero_d": np.array(2.5),
    "flags": np.array([True, False]),
    "counts": np.arange(4, dtype=np.int32),
    "float32_scalar": np.float32(0.1),
    "rng_word": np.uint64(2**64 - 1),
    "time": 0.1 + 0.2,
    "step": 123456789012,
    "periodic_length": None,
    "converged": True,
    "note": "warm start",
}


def test_round_trip_is_bit_for_bit(tmp_path):
    save_checkpoint(tmp_path / "state.h5", STATE)
    loaded = load_checkpoint(tmp_path / "state.h5")
    assert list(loaded) == list(STATE)
    for key, expected in STATE.items():
        actual = loaded[key]
        assert type(actual) is type(expected), key
        if isinstance(expected, (np.ndarray, np.generic)):
            assert actual.dtype == expected.dtype and actual.shape == expected.shape, key
            assert np.ascontiguousarray(actual).tobytes() == np.ascontiguousarray(expected).tobytes(), key
        else:
            assert actual == expected, key


def test_save_is_atomic_and_rejects_unsupported_values(tmp_path):
    path = tmp_path / "state.h5"
    save_checkpoint(path, {"step": 1})
    with pytest.raises(TypeError, match="'bad'"):
        save_checkpoint(path, {"step": 2, "bad": [1.0, 2.0]})
    with pytest.raises(TypeError, match="identifier"):
        save_checkpoint(path, {"a/b": 1.0})
    with pytest.raises(TypeError, match="'names'"):
        save_checkpoint(path, {"names": np.array(["a", "b"])})
    with pytest.raises(ValueError, match="int64"):
        save_checkpoint(path, {"huge": 2**63})
    assert load_checkpoint(path) == {"step": 1}
    assert sorted(tmp_path.iterdir()) == [path]


def test_foreign_files_are_rejected_naming_the_file(tmp_path):
    missing, garbage, foreign = tmp_path / "missing.h5", tmp_path / "garbage.h5", tmp_path / "foreign.h5"
    garbage.write_bytes(b"\0" * 4096)
    with h5py.File(foreign, "w") as file:
        file.attrs["format"] = "granular_slip.run"
    for path, reason in [(missing, "no such checkpoint"), (garbage, "corrupt"), (foreign, "granular_slip.run")]:
        with pytest.raises(CheckpointError) as exc_info:
            load_checkpoint(path)
        message = str(exc_info.value)
        assert str(path) in message and reason in message and "\n" not in message


def test_truncated_checkpoint_is_rejected(tmp_path):
    path = tmp_path / "state.h5"
    save_checkpoint(path, STATE)
    path.write_bytes(path.read_bytes()[:-200])
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(path)
