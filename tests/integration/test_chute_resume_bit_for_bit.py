"""A chute run that crashed resumes from its checkpoint and ends bit for bit like an uninterrupted one;
a crashed or complete run lengthened ends bit for bit like the longer run."""
import json

import numpy as np
import pytest
from _chute_configs import write_config
from _interrupt import die_when
from _run_equality import assert_same_results, uninterrupted_run

from granular_slip.chute_run import (ChuteRun, checkpoint_path, end_state_path, window_covered,
                                     summarize_run_file, window_summaries)
from granular_slip.cli import main
from granular_slip.config import load_config
from granular_slip.io.checkpoint import load_checkpoint
from granular_slip.io.runfile import load_run

#: Prime, so that checkpoints fall between samples (every 20 steps) and the
#: checkpoint must carry the part of a sampling interval already stepped.
CHECKPOINT_INTERVAL = 233
#: A chute of 4 x 8 d_p (about 32 bodies): checkpoints fall in the deposit
#: (about 1000 steps) and in the flow (about 500 steps).
TINY = {
    "chute": {"height": 4.0, "length": 8.0},
    "run": {"settle_duration": 0.1, "duration": 0.05, "averaging_window": 0.02,
            "checkpoint_interval": CHECKPOINT_INTERVAL},
}
FRAME_ARRAYS = ("positions", "angles", "velocities", "omegas", "contact_bodies", "contact_points",
                "contact_normals", "contact_impulses", "contact_arms")


class Crash(Exception):
    """Stands for the process dying mid-run."""


@pytest.fixture(scope="module")
def config_file(tmp_path_factory):
    return write_config(tmp_path_factory.mktemp("resume"), **TINY)


@pytest.fixture(scope="module")
def straight(config_file):
    return uninterrupted_run(config_file)


def crash(config_file, path, at_step):
    """Run in-process until ``at_step`` steps are done, then die without cleaning up."""
    die_when(ChuteRun(load_config(config_file), path), lambda run: run.sim.step_count >= at_step, Crash)


def crash_step(straight, phase):
    """A step a few dozen steps after the first checkpoint of the deposit, or the last of the flow
    (which must not fall on a sample)."""
    dt = straight.frames[0].dt
    tilt_step = round(straight.frames[0].time / dt)
    total = straight.provenance["steps"]
    checkpoint = CHECKPOINT_INTERVAL if phase == "settle" else (total - 1) // CHECKPOINT_INTERVAL * CHECKPOINT_INTERVAL
    assert (checkpoint < tilt_step) == (phase == "settle"), "the scenario needs a checkpoint in this phase"
    sample_every = round(straight.config.run.sampling_interval / dt)
    assert phase == "settle" or (checkpoint - tilt_step) % sample_every != 0
    return checkpoint + 37


def assert_same_run(resumed, straight):
    for name, values in straight.series.items():
        assert np.array_equal(resumed.series[name], values), name
    assert len(resumed.frames) == len(straight.frames)
    for index, (a, b) in enumerate(zip(resumed.frames, straight.frames)):
        assert a.time == b.time
        for name in FRAME_ARRAYS:
            assert np.array_equal(getattr(a, name), getattr(b, name)), (index, name)
    for name, value in straight.profiles.items():
        assert np.array_equal(resumed.profiles[name], value, equal_nan=True), name
    assert resumed.wall.keys() == straight.wall.keys()
    for name, value in straight.wall.items():
        assert np.array_equal(resumed.wall[name], value, equal_nan=True), name
    for name in ("steps", "unconverged_steps", "iterations_mean", "bed_height_m", "status"):
        assert resumed.provenance[name] == straight.provenance[name], name


@pytest.mark.parametrize("phase", ["settle", "flow"])
def test_resume_after_a_crash_is_bit_for_bit(config_file, straight, tmp_path, phase):
    path = tmp_path / "run.h5"
    crash(config_file, path, crash_step(straight, phase))
    assert checkpoint_path(path).exists()
    assert path.exists() == (phase == "flow")  # the run file is first written at a checkpoint of the flow
    assert main(["run", str(config_file), "-o", str(path), "--resume", "--no-progress"]) == 0
    assert not checkpoint_path(path).exists()
    assert_same_run(load_run(path), straight)


#: TINY launched at 40 degrees for 0.03 s (297 steps, longer than a checkpoint interval), then at 29.
LAUNCHED_CHUTE = {**TINY["chute"], "launch_angle_deg": 40.0, "launch_duration": 0.03}


def test_resume_after_a_crash_in_the_launch_is_bit_for_bit(tmp_path):
    config_file = write_config(tmp_path, "launched.toml", chute=LAUNCHED_CHUTE, run=TINY["run"])
    reference = tmp_path / "straight.h5"
    assert main(["run", str(config_file), "-o", str(reference), "--no-progress"]) == 0
    straight = load_run(reference)
    dt = straight.frames[0].dt
    tilt_step = round(straight.frames[0].time / dt)
    launch_end = tilt_step + round(LAUNCHED_CHUTE["launch_duration"] / dt)
    checkpoint = -(-(tilt_step + 1) // CHECKPOINT_INTERVAL) * CHECKPOINT_INTERVAL  # the first of the flow
    assert checkpoint + 37 < launch_end, "the scenario needs a checkpoint and the crash inside the launch"
    path = tmp_path / "run.h5"
    crash(config_file, path, checkpoint + 37)
    assert main(["run", str(config_file), "-o", str(path), "--resume", "--no-progress"]) == 0
    assert_same_run(load_run(path), straight)


def test_crashed_run_is_reported_incomplete_and_resume_checks_the_config(config_file, straight, tmp_path, capsys):
    path = tmp_path / "run.h5"
    crash(config_file, path, crash_step(straight, "flow"))
    capsys.readouterr()

    assert main(["summary", str(path)]) == 1
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 1 and "incomplete" in error[0] and "'running'" in error[0] and "--resume" in error[0]

    assert main(["summary", str(path), "--json"]) == 0
    partial = json.loads(capsys.readouterr().out)
    assert partial["status"] == "running"
    assert "v_slip" not in partial
    assert 0 < partial["flow_time"] < partial["duration"]
    assert partial["n_bodies"] == straight.frames[0].n_bodies

    saved = checkpoint_path(path).read_bytes(), path.read_bytes()
    other = write_config(tmp_path, "other.toml", chute=TINY["chute"], run={**TINY["run"], "seed": 1})
    assert main(["run", str(other), "-o", str(path), "--resume"]) == 2
    assert "another configuration" in capsys.readouterr().err
    assert (checkpoint_path(path).read_bytes(), path.read_bytes()) == saved  # the refused resume touched nothing


#: The TINY run lengthened: twice the flow, the averaging window starting after every checkpoint of TINY.
LONGER = {**TINY["run"], "duration": 0.1, "averaging_window": 0.04}


@pytest.fixture(scope="module")
def longer(config_file):
    """The configuration file of the lengthened run and its uninterrupted run."""
    path = write_config(config_file.parent, "longer.toml", chute=TINY["chute"], run=LONGER)
    reference = config_file.parent / "longer_straight.h5"
    assert main(["run", str(path), "-o", str(reference), "--no-progress"]) == 0
    return path, load_run(reference)


def test_a_crashed_run_resumed_longer_ends_like_the_longer_run(config_file, straight, longer, tmp_path):
    path = tmp_path / "run.h5"
    crash(config_file, path, crash_step(straight, "flow"))
    assert main(["run", str(longer[0]), "-o", str(path), "--resume", "--no-progress"]) == 0
    assert_same_results(load_run(path), longer[1])


def test_a_complete_run_resumed_longer_from_its_end_state_ends_like_the_longer_run(config_file, straight, longer,
                                                                                    tmp_path):
    path = tmp_path / "run.h5"
    assert main(["run", str(config_file), "-o", str(path), "--no-progress"]) == 0
    assert end_state_path(path).exists() and not checkpoint_path(path).exists()
    assert load_checkpoint(end_state_path(path))["config_toml"] == load_config(config_file).to_toml()
    assert main(["run", str(longer[0]), "-o", str(path), "--resume", "--no-progress"]) == 0
    assert_same_results(load_run(path), longer[1])
    assert load_checkpoint(end_state_path(path))["config_toml"] == load_config(longer[0]).to_toml()
    # the lengthened file keeps the shorter run's window: summarized there, it is the shorter run
    short, long_ = load_config(config_file), load_config(longer[0])
    run = load_run(path)
    assert window_covered(run, long_, short.run.averaging_window, short.run.duration)
    assert not window_covered(run, long_, short.run.averaging_window, short.run.duration + 0.005)  # not recorded
    (earlier,) = window_summaries(long_, path, short.run.averaging_window, [short.run.duration])
    reference = summarize_run_file(short, straight.path)
    for key in ("slip_number", "v_slip", "gamma_dot_wall", "mu_w", "velocity_drift", "mean_velocity"):
        assert earlier[key] == reference[key], key


def test_a_run_started_afresh_removes_the_end_state_of_the_earlier_run(config_file, straight, tmp_path):
    # else a later --resume could continue the earlier run's state with the new run's frames
    path = tmp_path / "run.h5"
    assert main(["run", str(config_file), "-o", str(path), "--no-progress"]) == 0
    crash(config_file, path, crash_step(straight, "flow"))
    assert not end_state_path(path).exists() and checkpoint_path(path).exists()


def test_lengthening_is_refused_when_the_new_window_would_start_before_the_checkpoint(
        config_file, straight, tmp_path, capsys):
    path = tmp_path / "run.h5"
    crash(config_file, path, crash_step(straight, "flow"))
    saved = checkpoint_path(path).read_bytes(), path.read_bytes()
    short_window_start = write_config(tmp_path, "late.toml", chute=TINY["chute"],
                                      run={**TINY["run"], "duration": 0.06, "averaging_window": 0.05})
    capsys.readouterr()
    assert main(["run", str(short_window_start), "-o", str(path), "--resume"]) == 2
    assert "cannot extend this run" in capsys.readouterr().err
    assert (checkpoint_path(path).read_bytes(), path.read_bytes()) == saved


def test_resuming_a_complete_run_with_another_configuration_is_refused(config_file, tmp_path, capsys):
    path = tmp_path / "run.h5"
    assert main(["run", str(config_file), "-o", str(path), "--no-progress"]) == 0
    saved = end_state_path(path).read_bytes(), path.read_bytes()
    other = write_config(tmp_path, "other.toml", chute=TINY["chute"], run={**TINY["run"], "seed": 1})
    capsys.readouterr()
    assert main(["run", str(other), "-o", str(path), "--resume"]) == 2
    assert "another configuration" in capsys.readouterr().err
    assert (end_state_path(path).read_bytes(), path.read_bytes()) == saved
