"""SIGTERM or SIGINT during ``granular-slip run`` stops it at a step boundary with its checkpoint
written: exit code 143 or 130 and one line saying where the checkpoint is and how to resume; the
run resumed ends bit for bit like an uninterrupted one."""
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _chute_configs import write_config
from _run_equality import assert_same_results, uninterrupted_run

from granular_slip.chute_run import checkpoint_path, end_state_path
from granular_slip.cli import main
from granular_slip.io.checkpoint import load_checkpoint
from granular_slip.io.runfile import load_run, read_run_header

#: A chute of 4 x 8 d_p (about 32 bodies) deposited for about 1000 steps, then flowing 2000 steps; the
#: run file appears at the first checkpoint of the flow, more than a thousand steps before the end.
TINY = {
    "chute": {"height": 4.0, "length": 8.0},
    "run": {"settle_duration": 0.1, "duration": 0.2, "averaging_window": 0.02, "checkpoint_interval": 233},
}
FRAME_ARRAYS = ("positions", "angles", "velocities", "omegas", "contact_impulses")


@pytest.fixture(scope="module")
def config_file(tmp_path_factory):
    return write_config(tmp_path_factory.mktemp("signal"), **TINY)


@pytest.fixture(scope="module")
def straight(config_file):
    return uninterrupted_run(config_file)


def interrupted(config_file, path, signum):
    """Start ``granular-slip run`` in a process, send it ``signum`` a few hundred steps after it
    flows (its run file exists), between checkpoints; returns the finished process and its stdout
    and stderr."""
    process = subprocess.Popen([sys.executable, "-m", "granular_slip", "run", str(config_file), "-o", str(path),
                                "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not path.exists():
        if process.poll() is not None or time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"the run ended or stalled before it flowed: {process.communicate()}")
        time.sleep(0.01)
    time.sleep(0.3)
    process.send_signal(signum)
    out, err = process.communicate(timeout=120)
    return process, out, err


@pytest.mark.parametrize(("signum", "exit_code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)],
                         ids=["SIGTERM", "SIGINT"])
def test_a_signal_checkpoints_the_run_and_its_resume_ends_bit_for_bit(config_file, straight, tmp_path, signum,
                                                                      exit_code):
    path = tmp_path / "run.h5"
    process, out, err = interrupted(config_file, path, signum)
    assert process.returncode == exit_code, err
    assert out == ""
    state = load_checkpoint(checkpoint_path(path))
    step = state["sim_step_count"]
    assert err.splitlines() == [
        f"granular-slip: error: interrupted by {signal.Signals(signum).name} at step {step}: checkpoint written to "
        f"{checkpoint_path(path)}; resume with 'granular-slip run {config_file} -o {path} --resume'"]
    # the checkpoint is that of the step the run stopped at, after the first checkpoint of the flow (which
    # wrote the run file) and short of the end; nothing half-written
    tilt_step = round(straight.frames[0].time / straight.frames[0].dt)
    interval = TINY["run"]["checkpoint_interval"]
    assert state["phase"] == "flow" and -(-tilt_step // interval) * interval < step < straight.provenance["steps"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.h5", "run.h5.checkpoint"]
    assert read_run_header(path).provenance["status"] == "running"

    assert main(["run", str(config_file), "-o", str(path), "--resume", "--no-progress"]) == 0
    resumed = load_run(path)
    assert_same_results(resumed, straight)
    assert [f.time for f in resumed.frames] == [f.time for f in straight.frames]
    for a, b in zip(resumed.frames, straight.frames):
        for name in FRAME_ARRAYS:
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    end, reference = load_checkpoint(end_state_path(path)), load_checkpoint(end_state_path(straight.path))
    for key in reference:
        if key.startswith(("sim_", "series_")) and key != "sim_timings":
            assert np.array_equal(end[key], reference[key]), key
