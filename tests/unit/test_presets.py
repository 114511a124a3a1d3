"""Solver presets: what they set, that each and its plain counterpart were measured from one flowing
state, their order in cost, and that the extrapolation moves no observable beyond the replica scatter."""
import json
import math
from pathlib import Path

import pytest

from granular_slip.config import ConfigError, RunConfig
from granular_slip.presets import SOLVER_PRESETS, measured_setting, with_solver_preset

CONVERGENCE = Path(__file__).resolve().parents[2] / "data" / "processed" / "convergence"
FRONT = CONVERGENCE / "steady_front.json"
PRESETS_FRONT = CONVERGENCE / "presets_front.json"
OBSERVABLES = ("slip_number", "mu_w", "phi_bulk", "syy_over_sxx_bulk")
BASE = {"run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1},
        "solver": {"dt": 1e-4, "criterion": "maxm"}}


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_a_preset_replaces_the_time_step_theta_tolerance_cap_and_extrapolation_only(name):
    config = with_solver_preset(RunConfig.from_dict(BASE), name)
    keys = SOLVER_PRESETS[name]
    assert config.solver.dt is None and config.solver.dt_scaled == keys["dt_scaled"]
    assert (config.solver.theta, config.solver.tolerance, config.solver.max_iterations) == (
        keys["theta"], keys["tolerance"], keys["max_iterations"])
    assert (config.solver.anderson_memory, config.solver.anderson_period) == (
        keys["anderson_memory"], keys["anderson_period"])
    assert config.solver.criterion == "maxm"
    assert config.run == RunConfig.from_dict(BASE).run


def test_an_unknown_preset_is_named_with_the_choices():
    with pytest.raises(ConfigError, match="preset must be one of fast, default, accurate, got 'quick'"):
        with_solver_preset(RunConfig.from_dict(BASE), "quick")


def front_entry(name, extrapolated=True, source=PRESETS_FRONT):
    study = json.loads(source.read_text())
    setting = measured_setting(study, name, extrapolated=extrapolated)
    assert setting is not None, f"preset {name} was not measured in {source}"
    return study["summary"]["settings"][setting]


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_every_preset_was_measured_and_converges(name):
    entry = front_entry(name)
    assert "failed" not in entry and entry["replicas"] >= 3
    assert set(entry["errors"]) >= set(OBSERVABLES)
    assert SOLVER_PRESETS[name]["dt_scaled"] <= 0.01  # the runaway guard's bound on developed flows
    # a preset may leave a few steps at the sweep cap (tolerance 1e-5 stalls on 0.1-0.3 % of them),
    # not more; and it keeps the interpenetration far below 1 % d
    assert entry["unconverged_fraction"]["mean"] < 0.005
    assert entry["mean_overlap_d"]["mean"] < 1e-3


def test_fast_default_accurate_are_in_increasing_measured_cost():
    costs = [front_entry(name)["wall_s_per_simulated_s"]["mean"] for name in ("fast", "default", "accurate")]
    assert costs == sorted(costs)


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_a_preset_costs_less_than_its_tolerance_without_extrapolation(name):
    extrapolated, plain = front_entry(name), front_entry(name, extrapolated=False)
    assert plain["replicas"] >= 3
    assert extrapolated["sweeps_per_step"]["mean"] < 0.5 * plain["sweeps_per_step"]["mean"]
    assert extrapolated["wall_s_per_simulated_s"]["mean"] < plain["wall_s_per_simulated_s"]["mean"]


@pytest.mark.parametrize("name", sorted(SOLVER_PRESETS))
def test_the_extrapolation_moves_no_observable_beyond_the_replica_scatter(name):
    # the same criterion met in fewer sweeps: a preset and its plain counterpart, from one state,
    # differ by less than 3 sigma of the difference of two means (sigma from the replica scatter
    # pooled over the settings); 3, not 2: twelve comparisons, a 2-sigma excursion among them is likely
    extrapolated, plain = front_entry(name), front_entry(name, extrapolated=False)
    for key in OBSERVABLES:
        a, b = extrapolated[key], plain[key]
        assert abs(a["mean"] - b["mean"]) < 3 * math.hypot(a["standard_error"], b["standard_error"]), key


def test_the_plain_front_holds_the_presets_tolerances():
    for name in SOLVER_PRESETS:
        entry = front_entry(name, extrapolated=False, source=FRONT)
        assert entry["replicas"] >= 3 and entry["unconverged_fraction"]["mean"] < 0.005
