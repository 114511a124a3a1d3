"""A run file gives back exactly what was written, and every dataset carries its units."""
import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest
from _io_frames import synthetic_frames

from granular_slip.config import load_config
from granular_slip.io.runfile import FORMAT, SCHEMA_VERSION, collect_provenance, load_run, read_run_header, write_run

CONFIGS = Path(__file__).resolve().parents[2] / "data" / "configs"


def write_example(path, frames, *, profiles=None, wall=None):
    config = load_config(CONFIGS / "demo.toml")
    text = (CONFIGS / "demo.toml").read_text()
    provenance = collect_provenance(seed=config.run.seed, wall_time_s=12.5)
    series = {"time": (np.linspace(0.0, 0.2, 11), "s"), "mean_velocity": (np.random.default_rng(1).random(11), "m/s")}
    write_run(path, config_toml=text, run_id=config.run_id(), provenance=provenance, frames=frames,
              series=series, profiles=profiles, wall=wall)
    return config, text, provenance, series


def assert_frames_equal(actual, expected):
    for field in dataclasses.fields(expected):
        a, e = getattr(actual, field.name), getattr(expected, field.name)
        if isinstance(e, np.ndarray):
            assert a.dtype == e.dtype and a.shape == e.shape, field.name
            assert a.tobytes() == e.tobytes(), field.name
        else:
            assert a == e and type(a) is type(e), field.name


@pytest.mark.parametrize("periodic", [True, False])
def test_round_trip_is_exact(tmp_path, periodic):
    frames = synthetic_frames(3, periodic=periodic, vertex_counts=(5, 5, 6, 5, 3, 5, 5))
    profiles = {"y": (np.arange(8) * 1e-3, "m"), "stress": (np.random.default_rng(2).random((8, 2, 2)), "Pa")}
    wall = {"slip_velocity": (0.031, "m/s"), "mu_w": (0.55, "1")}
    config, text, provenance, series = write_example(tmp_path / "run.h5", frames, profiles=profiles, wall=wall)

    run = load_run(tmp_path / "run.h5")

    assert run.schema_version == SCHEMA_VERSION and run.run_id == config.run_id()
    assert run.config_toml == text and run.config == config
    assert run.provenance == provenance
    assert len(run.frames) == len(frames)
    for actual, expected in zip(run.frames, frames):
        assert_frames_equal(actual, expected)
    assert run.series.keys() == series.keys()
    for name, (values, units) in series.items():
        assert np.array_equal(run.series[name], values) and run.units[f"series/{name}"] == units
    for name, (values, units) in profiles.items():
        assert np.array_equal(run.profiles[name], values) and run.units[f"profiles/{name}"] == units
    assert run.wall == {name: value for name, (value, _) in wall.items()}
    assert run.units["wall/mu_w"] == "1"


def test_header_is_the_whole_file_identity(tmp_path):
    config, text, provenance, _ = write_example(tmp_path / "run.h5", synthetic_frames(2))
    run, header = load_run(tmp_path / "run.h5"), read_run_header(tmp_path / "run.h5")
    assert dataclasses.asdict(header) == {field.name: getattr(run, field.name) for field in dataclasses.fields(header)}
    assert header.run_id == config.run_id() and header.config_toml == text and header.provenance == provenance


def test_profiles_and_wall_may_be_absent(tmp_path):
    write_example(tmp_path / "run.h5", synthetic_frames(1))
    run = load_run(tmp_path / "run.h5")
    assert run.profiles is None and run.wall is None


def test_every_dataset_has_units_and_the_root_is_labelled(tmp_path):
    write_example(tmp_path / "run.h5", synthetic_frames(2), profiles={"phi": (np.ones(3), "1")},
                  wall={"slip_velocity": (0.1, "m/s")})
    datasets = []
    with h5py.File(tmp_path / "run.h5") as file:
        assert file.attrs["format"] == FORMAT and file.attrs["schema_version"] == SCHEMA_VERSION
        file.visititems(lambda name, item: datasets.append((name, item)) if isinstance(item, h5py.Dataset) else None)
        assert len(datasets) == 5 + 2 + 2 + 2 * 9 + 1 + 1
        for name, dataset in datasets:
            assert isinstance(dataset.attrs.get("units"), str) and dataset.attrs["units"], name


def test_provenance_is_complete():
    provenance = collect_provenance(seed=3, wall_time_s=1.0)
    assert set(provenance) == {"package_version", "git_commit", "seed", "platform", "python", "numpy",
                               "created", "wall_time_s"}
    assert provenance["seed"] == 3 and provenance["created"].endswith("+00:00") and provenance["git_commit"]


def test_writer_refuses_what_it_cannot_round_trip(tmp_path):
    frames = synthetic_frames(2)
    moved_wall = dataclasses.replace(frames[1], wall_points=frames[1].wall_points + 1e-3)
    with pytest.raises(ValueError, match="frame 1 differs"):
        write_example(tmp_path / "run.h5", [frames[0], moved_wall])
    with pytest.raises(ValueError, match="at least one frame"):
        write_example(tmp_path / "run.h5", [])
    with pytest.raises(ValueError, match="include 'time'"):
        write_run(tmp_path / "run.h5", config_toml="", run_id="x", provenance={}, frames=frames,
                  series={"time": (np.zeros(3), "s"), "v": (np.zeros(4), "m/s")})
    assert not (tmp_path / "run.h5").exists()
