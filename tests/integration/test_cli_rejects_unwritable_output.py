"""A run file that cannot be written is refused before the deposit starts: exit code 2, one line
naming the path, no file left behind."""
import subprocess
import sys

import pytest
from _chute_configs import write_config

from granular_slip import chute_run
from granular_slip.chute_run import ChuteRun
from granular_slip.cli import main
from granular_slip.config import load_config


@pytest.fixture
def no_deposit(monkeypatch):
    """Building the simulation (the start of the deposit) fails the test."""
    def forbidden(*args, **kwargs):
        raise AssertionError("the simulation was built before the output path was checked")

    monkeypatch.setattr(chute_run, "chute_simulation", forbidden)


def assert_refused(capsys, config, output, *fragments):
    assert main(["run", str(config), "-o", str(output), "--no-progress"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    (line,) = captured.err.splitlines()
    assert line.startswith(f"granular-slip: error: {output}: ")
    for fragment in fragments:
        assert fragment in line


def test_a_missing_directory_is_refused_before_the_deposit(capsys, tmp_path, no_deposit):
    config = write_config(tmp_path)
    assert_refused(capsys, config, tmp_path / "nowhere" / "run.h5", "does not exist")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


def test_a_path_under_a_regular_file_is_refused_before_the_deposit(capsys, tmp_path, no_deposit):
    config = write_config(tmp_path)
    assert_refused(capsys, config, config / "run.h5", f"{config} is not a directory")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


def test_a_directory_without_write_permission_is_refused_before_the_deposit(capsys, tmp_path, no_deposit):
    config = write_config(tmp_path)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        try:  # root creates files whatever the mode
            (locked / "probe").touch()
        except PermissionError:
            pass
        else:
            pytest.skip("this user writes into a directory of mode 0o500 (root)")
        assert_refused(capsys, config, locked / "run.h5", f"cannot create files in {locked}", "Permission denied")
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o700)


def test_the_run_checks_its_path_before_building_the_simulation(tmp_path, no_deposit):
    # the library path too (campaigns, h_stop): an OSError naming the run file, no probe file left
    config = load_config(write_config(tmp_path))
    path = tmp_path / "chute.toml" / "run.h5"
    with pytest.raises(OSError) as exc_info:
        ChuteRun(config, path)
    assert exc_info.value.filename == str(path)
    assert "cannot create files in" in exc_info.value.strerror
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]


@pytest.mark.parametrize("where", ["missing", "under_a_file"])
def test_the_installed_program_refuses_an_unwritable_output_at_once(tmp_path, where):
    config = write_config(tmp_path)
    output = (tmp_path / "nonexistent_dir" if where == "missing" else config) / "x.h5"
    result = subprocess.run([sys.executable, "-m", "granular_slip", "run", str(config), "-o", str(output)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"granular-slip: error: {output}: ")
    assert result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chute.toml"]
