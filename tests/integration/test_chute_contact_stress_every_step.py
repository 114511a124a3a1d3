"""run.contact_stress = "every_step": the profiles' contact stress averaged over every step of the window.

It only observes the flow: the trajectory, the kinematic profiles and the wall quantities are those
of the same run without it, bit for bit. When every step is a sample the two averages are one; when
one step in twenty is, the every-step stress is the more accurate (tests/integration/
test_chute_momentum_balance.py, on a flowing bed). It resumes and lengthens bit for bit, like every run.
"""
import numpy as np
import pytest
from _chute_configs import write_config
from _interrupt import die_when

from granular_slip.chute_run import PROFILE_UNITS, ChuteRun, checkpoint_path, lengthened, run_chute, summarize_run_file
from granular_slip.config import ConfigError, load_config
from granular_slip.io.runfile import load_run

#: A chute of 4 x 8 d_p (about 32 bodies), sampled every 20 steps (dt = 1e-4 s), its window
#: 0.02 s: 10 frames, each beside the mean contact stress of its 20 steps.
TINY = {
    "chute": {"height": 4.0, "length": 8.0},
    "solver": {"dt": 1e-4},
    "run": {"settle_duration": 0.1, "duration": 0.05, "averaging_window": 0.02, "sampling_interval": 0.002,
            "checkpoint_interval": 233},
}
EVERY_STEP = {**TINY["run"], "contact_stress": "every_step"}
KINEMATIC = ("y", "solid_fraction", "velocity", "omega", "granular_temperature", "shear_rate")


def _run(directory, name, run_section, **sections):
    config = load_config(write_config(directory, f"{name}.toml", **{**TINY, "run": run_section, **sections}))
    summary = run_chute(config, directory / f"{name}.h5", progress=False)
    return config, summary, load_run(directory / f"{name}.h5")


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """The same tiny run without and with every-step contact stress."""
    directory = tmp_path_factory.mktemp("every_step")
    return _run(directory, "frames", TINY["run"]), _run(directory, "every_step", EVERY_STEP)


def test_the_key_is_checked_and_absent_by_default(tmp_path):
    config = load_config(write_config(tmp_path, **TINY))
    assert config.run.contact_stress is None and "contact_stress" not in config.to_toml()
    with pytest.raises(ConfigError, match=r"run.contact_stress = 'all' is not allowed: must be one of 'every_step'"):
        load_config(write_config(tmp_path, **{**TINY, "run": {**TINY["run"], "contact_stress": "all"}}))


def test_it_changes_only_the_stresses(pair):
    (_, frames_summary, frames_run), (_, every_summary, every_run) = pair
    for a, b in zip(frames_run.frames, every_run.frames, strict=True):
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.contact_impulses, b.contact_impulses)
    for name in KINEMATIC:
        np.testing.assert_array_equal(frames_run.profiles[name], every_run.profiles[name], err_msg=name)
    for key in ("v_slip", "gamma_dot_wall", "mu_w", "slip_number", "mean_velocity", "wall_sliding_fraction"):
        assert frames_summary[key] == every_summary[key], key
    assert not np.array_equal(frames_run.profiles["stress"], every_run.profiles["stress"])


def test_the_window_frames_keep_their_intervals_stress(pair):
    (config, _, frames_run), (_, _, every_run) = pair
    assert all(stress is None for stress in frames_run.contact_stress)
    kept = [k for k, stress in enumerate(every_run.contact_stress) if stress is not None]
    window_start = every_run.frames[0].time + config.run.duration - config.run.averaging_window
    assert len(kept) == 10 and all(every_run.frames[k].time > window_start for k in kept)
    assert all(every_run.contact_stress[k].shape[1] == 4 for k in kept)


def test_sampling_every_step_makes_the_two_averages_one(tmp_path):
    every = {**TINY["run"], "sampling_interval": 1e-4, "duration": 0.03, "averaging_window": 0.01}
    _, frames_summary, frames_run = _run(tmp_path, "frames", {k: v for k, v in every.items()})
    _, every_summary, every_run = _run(tmp_path, "every_step", {**every, "contact_stress": "every_step"})
    for name in PROFILE_UNITS:  # one step per frame: the same sums, added in another order
        np.testing.assert_allclose(every_run.profiles[name], frames_run.profiles[name], rtol=1e-12, atol=1e-12,
                                   err_msg=name)
    assert every_summary["pressure_wall"] == pytest.approx(frames_summary["pressure_wall"], rel=1e-12)


def test_the_file_is_summarized_again_from_its_intervals(pair):
    (_, _, _), (config, summary, run) = pair
    again = summarize_run_file(config, run.path)
    np.testing.assert_array_equal(again["_profiles"].stress, summary["_profiles"].stress)
    assert [s is None for s in load_run(run.path).contact_stress] == [s is None for s in run.contact_stress]


def test_a_crashed_run_resumes_bit_for_bit(pair, tmp_path):
    (_, _, _), (config, _, straight) = pair
    path = tmp_path / "crashed.h5"
    crash_at = straight.provenance["steps"] - 75  # in the window, after a checkpoint (233-step intervals)
    die_when(ChuteRun(config, path), lambda run: run.sim.step_count >= crash_at)
    assert checkpoint_path(path).exists()
    run_chute(config, path, resume=True, progress=False)
    resumed = load_run(path)
    for a, b in zip(straight.contact_stress, resumed.contact_stress, strict=True):
        assert (a is None and b is None) or np.array_equal(a, b)
    np.testing.assert_array_equal(resumed.profiles["stress"], straight.profiles["stress"])


def test_a_complete_run_lengthens_bit_for_bit(pair, tmp_path):
    (_, _, _), (config, _, _) = pair
    longer = lengthened(config, config.run.averaging_window)
    straight = tmp_path / "straight.h5"
    run_chute(longer, straight, progress=False)
    path = tmp_path / "lengthened.h5"
    run_chute(config, path, progress=False)
    run_chute(longer, path, resume=True, progress=False)
    a, b = load_run(straight), load_run(path)
    np.testing.assert_array_equal(a.profiles["stress"], b.profiles["stress"])
    np.testing.assert_array_equal(a.profiles["stress_sem"], b.profiles["stress_sem"])
