"""A snapshot .npz gives back its Frame field for field, with its configuration and provenance."""
from dataclasses import fields

import numpy as np
import pytest
from _io_frames import synthetic_frames

from granular_slip.frame import Frame
from granular_slip.io.snapshot import UNITS, read_snapshot, write_snapshot


@pytest.mark.parametrize("periodic", [True, False], ids=["periodic", "bounded"])
def test_snapshot_round_trip_is_exact(tmp_path, periodic):
    frame = synthetic_frames(1, periodic=periodic)[0]
    path = tmp_path / "snapshot.npz"
    write_snapshot(path, frame, config_toml="[chute]\nangle_deg = 29.0\n", provenance={"git_commit": "abc"})
    read, config_toml, provenance = read_snapshot(path)
    for item in fields(Frame):
        expected, got = getattr(frame, item.name), getattr(read, item.name)
        if expected is None:
            assert got is None
        else:
            np.testing.assert_array_equal(got, expected, err_msg=item.name)
            assert np.asarray(got).dtype == np.asarray(expected).dtype, item.name
    assert isinstance(read.time, float) and isinstance(read.dt, float)
    assert config_toml == "[chute]\nangle_deg = 29.0\n"
    assert provenance == {"git_commit": "abc"}


def test_snapshot_units_name_every_frame_field():
    assert set(UNITS) == {item.name for item in fields(Frame)}
