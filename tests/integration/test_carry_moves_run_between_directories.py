"""An unfinished run packed (granular_slip.carry), unpacked into another run directory and resumed ends with
the results of the run never interrupted; only the snapshots outside the tilt and the window are left
behind."""
import numpy as np
import pytest
from _chute_configs import write_config
from _interrupt import die_when
from _run_equality import assert_same_results

from granular_slip.carry import pack, unpack
from granular_slip.chute_run import ChuteRun, checkpoint_path
from granular_slip.cli import main
from granular_slip.config import load_config
from granular_slip.io.runfile import load_run
from granular_slip.run_recording import window_indices

#: 4 x 8 d_p (about 32 bodies), a snapshot every 0.01 s of a 0.05 s flow averaged over its last
#: 0.02 s: the snapshots at 0.01-0.03 s are neither the tilt nor in the window. A prime checkpoint
#: interval puts checkpoints between samples.
CARRIED = {
    "chute": {"height": 4.0, "length": 8.0},
    "run": {"settle_duration": 0.1, "duration": 0.05, "averaging_window": 0.02, "snapshot_interval": 0.01,
            "checkpoint_interval": 233},
}
NAME = "run"


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    directory = tmp_path_factory.mktemp("straight")
    config = write_config(directory, **CARRIED)
    assert main(["run", str(config), "-o", str(directory / "run.h5"), "--no-progress"]) == 0
    return config, load_run(directory / "run.h5")


@pytest.mark.parametrize("phase", ["settle", "flow"])
def test_carry_run_packed_moved_to_another_directory_and_resumed_ends_with_the_same_results(straight, tmp_path, phase):
    config_file, reference = straight
    dt = reference.frames[0].dt
    tilt_step, total = round(reference.frames[0].time / dt), reference.provenance["steps"]
    stop = 233 + 37 if phase == "settle" else (total - 1) // 233 * 233 + 37  # after the first or the last checkpoint
    assert (stop < tilt_step) == (phase == "settle")
    here, carried, there = tmp_path / "here", tmp_path / "carry", tmp_path / "there"
    here.mkdir()
    die_when(ChuteRun(load_config(config_file), here / f"{NAME}.h5"), lambda run: run.sim.step_count >= stop)

    packed = pack(here, carried)
    kept, dropped = packed[NAME]
    if phase == "settle":  # nothing but the checkpoint to carry
        assert (kept, dropped) == (0, 0) and not (carried / f"{NAME}.h5").exists()
    else:
        # at least the snapshots at 0.01-0.03 s (snapshots fall every 99 steps, samples every 20, so
        # a later one may be off the window's samples too)
        assert dropped >= 3 and kept == len(load_run(carried / f"{NAME}.h5").frames)
        assert (carried / f"{NAME}.h5").stat().st_size < (here / f"{NAME}.h5").stat().st_size
    assert unpack(carried, there) == {NAME: "unpacked"}
    assert main(["run", str(config_file), "-o", str(there / f"{NAME}.h5"), "--resume", "--no-progress"]) == 0

    resumed = load_run(there / f"{NAME}.h5")
    assert_same_results(resumed, reference)
    # the same frames, bit for bit, except the snapshots left behind
    times = {frame.time: frame for frame in reference.frames}
    assert len(resumed.frames) == len(reference.frames) - dropped
    kept_times = {frame.time for frame in resumed.frames}
    assert {reference.frames[k].time for k in [0, *window_indices(reference.frames, reference.frames[0].time,
                                                                  reference.config)]} <= kept_times
    for frame in resumed.frames:
        assert np.array_equal(frame.positions, times[frame.time].positions)
    assert resumed.provenance.get("carried_frames_dropped", 0) == dropped


def test_carry_unpack_leaves_a_run_under_way_alone_and_pack_forgets_finished_runs(straight, tmp_path, capsys):
    config_file, reference = straight
    here, carried = tmp_path / "runs" / "paper", tmp_path / "carry" / "paper"  # as the command lays them out
    here.mkdir(parents=True)
    die_when(ChuteRun(load_config(config_file), here / f"{NAME}.h5"), lambda run: run.sim.step_count >= 270)
    assert main(["carry", "pack", "paper", "--data", str(tmp_path)]) == 0
    assert f"{NAME}: packed into {carried} (0 frames kept, 0 snapshots dropped)" in capsys.readouterr().out
    saved = checkpoint_path(here / f"{NAME}.h5").read_bytes()
    assert main(["carry", "unpack", "paper", "--data", str(tmp_path)]) == 0
    assert f"{NAME}: left out: this data directory has its own state of it" in capsys.readouterr().out
    assert checkpoint_path(here / f"{NAME}.h5").read_bytes() == saved
    # a data directory that has not unpacked it yet keeps the copy when it packs its own runs
    assert pack(tmp_path / "elsewhere", carried) == {} and (carried / f"{NAME}.h5.checkpoint").exists()
    # the run finishes here: packing again removes its copy
    assert main(["run", str(config_file), "-o", str(here / f"{NAME}.h5"), "--resume", "--no-progress"]) == 0
    assert pack(here, carried) == {}
    assert list(carried.iterdir()) == []
