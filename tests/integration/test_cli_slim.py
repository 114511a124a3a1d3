"""``granular-slip slim``: a copy of a run file with only the tilt and the averaging windows gives the
summary of the original and resumes or lengthens bit for bit; it refuses to overwrite anything
unasked, an input that is not a run file and an output that is the input."""
import json
import shutil

import numpy as np
import pytest
from _chute_configs import write_config
from _interrupt import die_when
from _run_equality import assert_same_results

from granular_slip.chute_run import ChuteRun, checkpoint_path, end_state_path
from granular_slip.cli import main
from granular_slip.config import load_config
from granular_slip.io.runfile import load_run
from granular_slip.run_recording import window_indices
from granular_slip.slim import kept_frames

#: Prime, so that checkpoints fall between samples (every 20 steps).
CHECKPOINT_INTERVAL = 233
#: 4 x 8 d_p (about 32 bodies), a snapshot every 0.01 s of a 0.05 s flow averaged over its last 0.02 s
#: with the contact stress of every step: the snapshots at 0.01-0.03 s are neither the tilt nor in the
#: window. Checkpoints fall before the window and in it.
TINY = {
    "chute": {"height": 4.0, "length": 8.0},
    "run": {"settle_duration": 0.1, "duration": 0.05, "averaging_window": 0.02, "snapshot_interval": 0.01,
            "checkpoint_interval": CHECKPOINT_INTERVAL, "contact_stress": "every_step"},
}
#: The same run lengthened: its window starts after the end of the shorter run.
LONGER = {**TINY, "run": {**TINY["run"], "duration": 0.08}}


def _run(config, path):
    assert main(["run", str(config), "-o", str(path), "--no-progress"]) == 0
    return load_run(path)


@pytest.fixture(scope="module")
def configs(tmp_path_factory):
    directory = tmp_path_factory.mktemp("configs")
    return write_config(directory, "tiny.toml", **TINY), write_config(directory, "longer.toml", **LONGER)


@pytest.fixture(scope="module")
def complete(configs, tmp_path_factory):
    """The complete run (with its end state) and the longer run, both straight."""
    directory = tmp_path_factory.mktemp("straight")
    return _run(configs[0], directory / "run.h5"), _run(configs[1], directory / "longer.h5")


def _slim(source, target, *extra):
    return main(["slim", str(source), "-o", str(target), *extra])


def assert_frames_of(copy, original):
    """Every frame of ``copy`` is the frame of ``original`` at its time, bit for bit, with its contact stress."""
    frames = {frame.time: (frame, stress) for frame, stress in zip(original.frames, original.contact_stress)}
    for frame, stress in zip(copy.frames, copy.contact_stress):
        theirs, their_stress = frames[frame.time]
        for name in ("positions", "angles", "velocities", "omegas", "contact_impulses"):
            assert np.array_equal(getattr(frame, name), getattr(theirs, name)), name
        assert (stress is None) == (their_stress is None) and (stress is None or np.array_equal(stress, their_stress))


def assert_same_summary(copy_path, original_path, capsys):
    """``summary`` prints the same table, ``summary --json`` the same object but for the snapshot count."""
    capsys.readouterr()
    printed = []
    for path in (copy_path, original_path):
        main(["summary", str(path)])
        assert main(["summary", str(path), "--json"]) == 0
        *table, document = capsys.readouterr().out.splitlines()
        printed.append((table, {k: v for k, v in json.loads(document).items() if k != "n_snapshots"}))
    assert printed[0] == printed[1]


def test_slim_complete_run_keeps_the_tilt_and_the_window_and_gives_the_same_summary(complete, configs, tmp_path,
                                                                                      capsys):
    reference = complete[0]
    small = tmp_path / "small.h5"
    assert _slim(reference.path, small) == 0
    out = capsys.readouterr().out
    assert f"wrote {small}: " in out and f"wrote {end_state_path(small)}" in out

    copy = load_run(small)
    tilt = reference.frames[0].time
    window = window_indices(reference.frames, tilt, reference.config)
    assert [frame.time for frame in copy.frames] == [reference.frames[k].time for k in [0, *window]]
    assert_frames_of(copy, reference)
    dropped = len(reference.frames) - len(copy.frames)
    assert dropped >= 3 and copy.provenance["carried_frames_dropped"] == dropped
    assert small.stat().st_size < reference.path.stat().st_size
    assert_same_summary(small, reference.path, capsys)
    # resumed with its own configuration, the copy is summarized again from its end state: the same results
    assert main(["run", str(configs[0]), "-o", str(small), "--resume", "--no-progress"]) == 0
    assert_same_results(load_run(small), reference)


def test_slim_complete_run_lengthens_bit_for_bit_and_a_lengthened_run_keeps_both_windows(
        complete, configs, tmp_path, capsys):
    reference, longer = complete
    small = tmp_path / "small.h5"
    assert _slim(reference.path, small) == 0
    assert main(["run", str(configs[1]), "-o", str(small), "--resume", "--no-progress"]) == 0
    assert_same_results(load_run(small), longer)

    # the original lengthened keeps its snapshots; slimmed, it keeps both windows, read alike by `windows`
    lengthened = tmp_path / "lengthened.h5"
    shutil.copyfile(reference.path, lengthened)
    shutil.copyfile(end_state_path(reference.path), end_state_path(lengthened))
    assert main(["run", str(configs[1]), "-o", str(lengthened), "--resume", "--no-progress"]) == 0
    original = load_run(lengthened)
    assert_same_results(original, longer)
    slimmer = tmp_path / "slimmer.h5"
    assert _slim(lengthened, slimmer) == 0
    copy = load_run(slimmer)
    assert_frames_of(copy, original)
    kept = {frame.time for frame in copy.frames}
    for config in (reference.config, original.config):  # the shorter run's window and the longer run's
        window = window_indices(original.frames, original.frames[0].time, config)
        assert {original.frames[k].time for k in window} <= kept
    assert len(copy.frames) < len(original.frames)
    capsys.readouterr()
    windows = []
    for path in (slimmer, lengthened):
        assert main(["windows", str(path), "--window", "0.01", "--every", "0.03"]) == 0
        windows.append(capsys.readouterr().out)
    assert windows[0] == windows[1] and len(windows[0].splitlines()) == 1 + 2  # ends 0.05 and 0.08 s
    assert_same_summary(slimmer, lengthened, capsys)


@pytest.mark.parametrize("phase", ["before the window", "in the window"])
def test_slim_interrupted_run_resumes_bit_for_bit(complete, configs, tmp_path, capsys, phase):
    reference = complete[0]
    dt = reference.frames[0].dt
    tilt_step, total = round(reference.frames[0].time / dt), reference.provenance["steps"]
    checkpoint = ((tilt_step // CHECKPOINT_INTERVAL + 1) if phase == "before the window"
                  else (total - 1) // CHECKPOINT_INTERVAL) * CHECKPOINT_INTERVAL
    window_start = round((reference.config.run.duration - reference.config.run.averaging_window) / dt)
    assert tilt_step < checkpoint and (checkpoint - tilt_step > window_start) == (phase == "in the window")
    interrupted = tmp_path / "interrupted.h5"
    die_when(ChuteRun(load_config(configs[0]), interrupted), lambda run: run.sim.step_count >= checkpoint + 37)

    small = tmp_path / "small.h5"
    assert _slim(interrupted, small) == 0
    assert checkpoint_path(small).exists() and not end_state_path(small).exists()
    copy = load_run(small)
    assert copy.provenance["status"] == "running" and len(copy.frames) < len(load_run(interrupted).frames)
    assert_same_summary(small, interrupted, capsys)
    assert main(["run", str(configs[0]), "-o", str(small), "--resume", "--no-progress"]) == 0
    resumed = load_run(small)
    assert_same_results(resumed, reference)
    assert_frames_of(resumed, reference)
    assert len(resumed.frames) == len(reference.frames) - resumed.provenance["carried_frames_dropped"]


def _refused(capsys, *argv):
    """The error line of a command that must exit with 2."""
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("granular-slip: error: ")
    return err


def test_slim_refuses_an_existing_output_unless_forced(complete, tmp_path, capsys):
    source = complete[0].path
    small = tmp_path / "small.h5"
    assert _slim(source, small) == 0
    written = small.read_bytes()
    assert f"{small}: exists; --force replaces it" in _refused(capsys, "slim", str(source), "-o", str(small))
    assert small.read_bytes() == written
    # a saved state alone is an existing output too; forced, the copy removes the one it has none of
    other = tmp_path / "other.h5"
    checkpoint_path(other).write_bytes(b"an older run's checkpoint")
    assert f"{checkpoint_path(other)}: exists" in _refused(capsys, "slim", str(source), "-o", str(other))
    assert not other.exists()
    assert _slim(source, other, "--force") == 0
    assert not checkpoint_path(other).exists() and end_state_path(other).exists()
    assert load_run(other).wall == load_run(small).wall


def test_slim_refuses_an_input_that_is_not_a_run_file(complete, tmp_path, capsys):
    source = complete[0].path
    text = tmp_path / "notes.txt"
    text.write_text("not a run\n")
    for path in (text, end_state_path(source), tmp_path / "missing.h5"):
        assert str(path) in _refused(capsys, "slim", str(path), "-o", str(tmp_path / "small.h5"))
    assert "not a granular_slip run file" in _refused(capsys, "slim", str(end_state_path(source)),
                                                      "-o", str(tmp_path / "small.h5"))
    assert not (tmp_path / "small.h5").exists()


def test_slim_refuses_an_output_that_is_the_input(complete, tmp_path, capsys):
    source = tmp_path / "run.h5"
    shutil.copyfile(complete[0].path, source)
    before = source.read_bytes()
    for output in (source, tmp_path / "." / ".." / tmp_path.name / "run.h5", checkpoint_path(source)):
        for forced in ((), ("--force",)):
            assert "is the input" in _refused(capsys, "slim", str(source), "-o", str(output), *forced)
    assert source.read_bytes() == before and not checkpoint_path(source).exists()


def test_slim_keeps_a_window_only_begun(complete):
    """A run stopped after the first sample of its window keeps it, though no other sample is beside it."""
    reference = complete[0]
    first = window_indices(reference.frames, reference.frames[0].time, reference.config)[0]
    assert kept_frames(reference.frames[: first + 1], reference.config) == [0, first]
