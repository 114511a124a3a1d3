"""Comparisons of run files for the resume, lengthening and carry tests."""
import numpy as np

from granular_slip.cli import main
from granular_slip.io.runfile import load_run


def assert_same_results(run, reference):
    """Same series, profiles, wall values and step count, bit for bit (the frames may differ: a
    lengthened file keeps the shorter run's window besides, a carried one lacks early snapshots)."""
    for name, values in reference.series.items():
        assert np.array_equal(run.series[name], values), name
    for name, value in reference.profiles.items():
        assert np.array_equal(run.profiles[name], value, equal_nan=True), name
    for name, value in reference.wall.items():
        assert np.array_equal(run.wall[name], value, equal_nan=True), name
    assert run.provenance["steps"] == reference.provenance["steps"]


def uninterrupted_run(config_file):
    """``granular-slip run`` of ``config_file`` to ``straight.h5`` beside it, loaded."""
    path = config_file.parent / "straight.h5"
    assert main(["run", str(config_file), "-o", str(path), "--no-progress"]) == 0
    return load_run(path)
