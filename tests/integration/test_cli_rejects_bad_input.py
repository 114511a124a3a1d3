"""Bad input gives exit code 2, one line on stderr naming the key or file, no traceback, no output file."""
import json
import math
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from _chute_configs import write_config

from granular_slip.cli import main
from granular_slip.continuum import query


def assert_rejected(capsys, argv, *fragments, exit_code=2):
    """``main(argv)`` fails with ``exit_code`` and one stderr line holding every fragment."""
    assert main([str(arg) for arg in argv]) == exit_code
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("granular-slip: error: ")
    assert "Traceback" not in captured.err
    for fragment in fragments:
        assert str(fragment) in lines[0]
    return lines[0]


@pytest.fixture
def foreign_h5(tmp_path):
    """An HDF5 file that is not a run file."""
    path = tmp_path / "foreign.h5"
    with h5py.File(path, "w") as file:
        file["data"] = np.arange(3.0)
    return path


@pytest.mark.parametrize(("sections", "fragments"), [
    ({"base": {"friction": -1.0}}, ("base.friction = -1.0", "must be >= 0")),
    ({"chute": {"slope": 3.0}}, ("unknown key chute.slope",)),
    ({"run": {"averaging_window": 1.0}}, ("run.averaging_window", "run.duration")),
    ({"run": {"averaging_window": 0.004}}, ("run.averaging_window", "at least 3 samples")),
    ({"particles": {"shape": "round"}}, ("particles.shape = 'round'",)),
    ({"chute": {"height": 1e9}}, ("chute.height = 1000000000.0 is out of range", "about 1.2e+10 grains (≈ 265 TiB)")),
    ({"chute": {"height": 0.2}}, ("chute.height = 0.2 is out of range: must be >= 2 with run.slab_width = 1",)),
])
def test_run_rejects_a_bad_config(capsys, tmp_path, sections, fragments):
    config = write_config(tmp_path, **sections)
    output = tmp_path / "run.h5"
    assert_rejected(capsys, ["run", config, "-o", output], str(config), *fragments)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


def test_run_rejects_a_missing_config(capsys, tmp_path):
    assert_rejected(capsys, ["run", tmp_path / "absent.toml", "-o", tmp_path / "run.h5"],
                    tmp_path / "absent.toml", "cannot read")
    assert list(tmp_path.iterdir()) == []


def test_run_rejects_a_missing_output_directory(capsys, tmp_path):
    config = write_config(tmp_path)
    assert_rejected(capsys, ["run", config, "-o", tmp_path / "nowhere" / "run.h5"], "nowhere", "does not exist")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


def test_resume_without_a_checkpoint_is_rejected(capsys, tmp_path):
    config = write_config(tmp_path)
    assert_rejected(capsys, ["run", config, "-o", tmp_path / "run.h5", "--resume"],
                    tmp_path / "run.h5.checkpoint", "no checkpoint")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


@pytest.mark.parametrize("command", [["summary"], ["summary", "--json"], ["vtk", "-o", "out"],
                                     ["profiles", "-o", "out.png"]])
def test_commands_reject_a_foreign_run_file(capsys, tmp_path, foreign_h5, command):
    argv = [command[0], foreign_h5, *[tmp_path / a if a.startswith("out") else a for a in command[1:]]]
    assert_rejected(capsys, argv, foreign_h5, "not a granular_slip run file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["foreign.h5"]


@pytest.mark.parametrize("command", ["summary", "vtk", "profiles"])
def test_commands_reject_a_missing_run_file(capsys, tmp_path, command):
    argv = [command, tmp_path / "absent.h5"] + ([] if command == "summary" else ["-o", tmp_path / "out"])
    assert_rejected(capsys, argv, tmp_path / "absent.h5", "no such run file")
    assert list(tmp_path.iterdir()) == []


def test_usage_errors_are_one_line(capsys):
    assert_rejected(capsys, ["run"], "required", "CONFIG", "granular-slip run --help")
    assert_rejected(capsys, ["fly"], "invalid choice: 'fly'")


def test_the_installed_program_exits_with_2(tmp_path):
    """The real process: exit status 2 and no traceback, via python -m granular_slip."""
    result = subprocess.run([sys.executable, "-m", "granular_slip", "summary", str(tmp_path / "absent.h5")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.splitlines() == [f"granular-slip: error: {tmp_path / 'absent.h5'}: no such run file"]
    assert result.stdout == ""


def test_version(capsys):
    from granular_slip import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"granular-slip {__version__}"


@pytest.mark.parametrize(("options", "fragments"), [
    (["--launch-angle", "95"], ("chute.launch_angle_deg = 95.0", ">= 0 and < 90")),
    (["--launch-angle", "30", "--launch-duration", "0"], ("chute.launch_duration = 0.0", "> 0")),
    (["--launch-angle", "30", "--launch-duration", "1e-6"], ("chute.launch_duration = 1e-06", ">= the time step")),
    (["--launch-duration", "1"], ("--launch-duration needs --launch-angle",)),
    (["--max-bisections", "-1"], ("max_bisections must be an integer >= 0, got -1",)),
    (["--low", "32", "--high", "32"], ("need 0 < low < high (diameters), got low=32.0, high=32.0",)),
    (["--high", "inf"], ("need 0 < low < high (diameters), got low=4.0, high=inf",)),
])
def test_a_bad_launch_of_hstop_is_rejected_before_any_run(capsys, tmp_path, options, fragments):
    # (the observation is added to the launch, so the window always follows it)
    assert_rejected(capsys, ["hstop", "27", "--data", tmp_path, *options], *fragments)
    assert not (tmp_path / "runs").exists()


#: The committed data/ that ``predict`` reads.
DATA = Path(__file__).resolve().parents[2] / "data"


def _angle_bounds(preset, group):
    """atan mu_s and atan mu_2 of a group of a committed continuum.json [degrees], as predict prints them."""
    path = DATA / "processed" / preset / "continuum.json"
    rheology = json.loads(path.read_text())["in_sample"]["groups"][group]["rheology"]["rheology"]
    return tuple(f"{math.degrees(math.atan(rheology[name])):.4g}" for name in ("mu_s", "mu_2"))


@pytest.mark.parametrize(("options", "fragments"), [
    (["--angle", "20"], ("--angle = 20.0 is out of range: must lie in ({}, {}) degrees".format(
        *_angle_bounds("letter-vertex-gaps", "regular")), "atan μ_s < θ < atan μ_2 of the regular rheology")),
    (["--angle", "60"], ("--angle = 60.0 is out of range",)),
    (["--angle", "nan"], ("--angle = nan is out of range",)),
    (["--mu-pw", "0"], ("--mu-pw = 0.0 is out of range: must be finite and > 0",)),
    (["--mu-pw", "-0.8"], ("--mu-pw = -0.8 is out of range",)),
    (["--mu-pw", "inf"], ("--mu-pw = inf is out of range",)),
    (["--height", "1.5"], ("--height = 1.5 is out of range: must be finite and >= 2",)),
    (["--height", "nan"], ("--height = nan is out of range",)),
    (["--preset", "quick"], ("--preset quick: no ", "continuum.json", "python -m granular_slip.continuum quick")),
    (["--preset", "nowhere"], ("argument --preset: invalid choice: 'nowhere'",)),
    (["--grain", "round"], ("argument --grain: invalid choice: 'round'",)),
])
def test_predict_refuses_a_bad_chute_before_any_work(capsys, monkeypatch, options, fragments):
    def no_work(*args):
        raise AssertionError("predict computed a flow for a bad chute")

    monkeypatch.setattr(query, "chute_prediction", no_work)
    given = dict(zip(options[::2], options[1::2]))
    chute = {"--angle": "29", "--height": "30", "--mu-pw": "0.8", "--grain": "regular", "--data": DATA, **given}
    assert_rejected(capsys, ["predict", *[item for pair in chute.items() for item in pair]], *fragments)


def test_predict_needs_every_parameter_of_the_chute(capsys):
    assert_rejected(capsys, ["predict", "--angle", "29", "--height", "30"], "required: --mu-pw")


def test_campaign_without_a_preset_names_the_list(capsys):
    assert_rejected(capsys, ["campaign"], "give a preset", "campaign --list")
