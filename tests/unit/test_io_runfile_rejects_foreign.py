"""Missing, truncated, corrupt, foreign and too-new files are a one-line RunFileError naming the file,
from the whole-file reader and from the header reader alike."""
import h5py
import numpy as np
import pytest
from _io_frames import synthetic_frames

from granular_slip.io.checkpoint import save_checkpoint
from granular_slip.io.runfile import FORMAT, SCHEMA_VERSION, RunFileError, load_run, read_run_header, write_run


@pytest.fixture
def run_path(tmp_path):
    path = tmp_path / "run.h5"
    write_run(path, config_toml="", run_id="0123456789ab", provenance={"seed": 0}, frames=synthetic_frames(4),
              series={"time": (np.arange(5.0), "s")})
    load_run(path)
    return path


def assert_rejected(path, *fragments, readers=(load_run, read_run_header)):
    for reader in readers:
        with pytest.raises(RunFileError) as exc_info:
            reader(path)
        message = str(exc_info.value)
        assert "\n" not in message and str(path) in message, reader.__name__
        for fragment in fragments:
            assert fragment in message, reader.__name__


def test_missing_file(tmp_path):
    assert_rejected(tmp_path / "absent.h5", "no such run file")


@pytest.mark.parametrize("kept", [0.5, 0.9, 0.999])
def test_truncated_file(run_path, kept):
    data = run_path.read_bytes()
    run_path.write_bytes(data[: int(kept * len(data))])
    assert_rejected(run_path, "corrupt")


def test_garbage_bytes(tmp_path):
    path = tmp_path / "run.h5"
    path.write_bytes(b"not an hdf5 file at all" * 100)
    assert_rejected(path, "corrupt")


def test_hdf5_without_format(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as file:
        file.create_dataset("data", data=np.arange(3))
    assert_rejected(path, "not a granular_slip run file", "no format attribute")


def test_hdf5_of_another_format(tmp_path):
    path = tmp_path / "checkpoint.h5"
    save_checkpoint(path, {"step": 3})
    assert_rejected(path, "not a granular_slip run file", "granular_slip.checkpoint", FORMAT)


def test_newer_schema_version(run_path):
    with h5py.File(run_path, "r+") as file:
        file.attrs["schema_version"] = SCHEMA_VERSION + 1
    assert_rejected(run_path, f"schema_version {SCHEMA_VERSION + 1}", "newer")


def test_right_header_but_missing_content(run_path):
    with h5py.File(run_path, "r+") as file:
        del file["shapes/masses"]
    assert_rejected(run_path, "corrupt", readers=(load_run,))
    assert read_run_header(run_path).run_id == "0123456789ab"  # the header reader never reads the shapes
