"""``granular-slip run --preset``: the run file records the preset's solver settings."""
from _chute_configs import write_config

from granular_slip.cli import main
from granular_slip.io.runfile import load_run
from granular_slip.presets import SOLVER_PRESETS


def test_run_with_a_preset_records_its_solver_settings(tmp_path):
    config = write_config(tmp_path)
    output = tmp_path / "run.h5"
    assert main(["run", str(config), "-o", str(output), "--preset", "fast", "--no-progress"]) == 0
    solver = load_run(output).config.solver
    fast = SOLVER_PRESETS["fast"]
    assert (solver.dt_scaled, solver.theta, solver.tolerance, solver.max_iterations) == (
        fast["dt_scaled"], fast["theta"], fast["tolerance"], fast["max_iterations"])
    assert (solver.anderson_memory, solver.anderson_period) == (fast["anderson_memory"], fast["anderson_period"])


def test_an_unknown_preset_is_a_usage_error(tmp_path, capsys):
    config = write_config(tmp_path)
    assert main(["run", str(config), "-o", str(tmp_path / "run.h5"), "--preset", "quick"]) == 2
    error = capsys.readouterr().err
    assert "--preset" in error and "'fast', 'default', 'accurate'" in error
    assert not (tmp_path / "run.h5").exists()
