"""Solver presets: what they set, that each was measured on the committed front, and their order in cost."""
import json
from pathlib import Path

import pytest

from granular_slip.config import ConfigError, RunConfig
from granular_slip.presets import SOLVER_PRESETS, measured_setting, with_solver_preset

FRONT = Path(__file__).resolve().parents[2] / "data" / "processed" / "convergence" / "steady_front.json"
BASE = {"run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1},
        "solver": {"dt": 1e-4, "criterion": "maxm"}}


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_a_preset_replaces_the_time_step_theta_tolerance_and_cap_only(name):
    config = with_solver_preset(RunConfig.from_dict(BASE), name)
    keys = SOLVER_PRESETS[name]
    assert config.solver.dt is None and config.solver.dt_scaled == keys["dt_scaled"]
    assert (config.solver.theta, config.solver.tolerance, config.solver.max_iterations) == (
        keys["theta"], keys["tolerance"], keys["max_iterations"])
    assert config.solver.criterion == "maxm"
    assert config.run == RunConfig.from_dict(BASE).run


def test_an_unknown_preset_is_named_with_the_choices():
    with pytest.raises(ConfigError, match="preset must be one of fast, default, accurate, got 'quick'"):
        with_solver_preset(RunConfig.from_dict(BASE), "quick")


def front_entry(name):
    study = json.loads(FRONT.read_text())
    setting = measured_setting(study, name)
    assert setting is not None, f"preset {name} was not measured on the front ({FRONT})"
    return study["summary"]["settings"][setting]


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_every_preset_was_measured_on_the_front_and_converges(name):
    entry = front_entry(name)
    assert "failed" not in entry and entry["replicas"] >= 2
    assert set(entry["errors"]) >= {"slip_number", "mu_w", "phi_bulk", "syy_over_sxx_bulk"}
    assert SOLVER_PRESETS[name]["dt_scaled"] <= 0.01  # the runaway guard's bound on developed flows
    # a preset may leave a few steps at the sweep cap (tolerance 1e-5 stalls on 0.1-0.3 % of them),
    # not more; and it keeps the interpenetration far below 1 % d
    assert entry["unconverged_fraction"]["mean"] < 0.005
    assert entry["mean_overlap_d"]["mean"] < 1e-3


def test_fast_default_accurate_are_in_increasing_measured_cost():
    costs = [front_entry(name)["wall_s_per_simulated_s"]["mean"] for name in ("fast", "default", "accurate")]
    assert costs == sorted(costs)
