"""RunConfig survives TOML and dict round trips; derived quantities are right."""
import csv
import math
from pathlib import Path

import pytest

from granular_slip.config import (
    DEFAULT_DT_SCALED,
    Base,
    Chute,
    Particles,
    RunConfig,
    RunSettings,
    SolverSection,
    load_config,
)

CONFIGS = Path(__file__).resolve().parents[2] / "data" / "configs"


def make_config(**run):
    settings = dict(duration=5.0, averaging_window=2.0, sampling_interval=0.01, snapshot_interval=0.1)
    return RunConfig(
        particles=Particles(shape="elongated", elliptic_factor=1.5, n_vertices=6, diameter=2e-3),
        base=Base(friction=0.65, restitution=0.1),
        chute=Chute(angle_deg=27.5, height=40, length=60, gravity=19.62),
        solver=SolverSection(dt=5e-5, theta=0.7, tolerance=1e-5, max_iterations=500, criterion="maxm"),
        run=RunSettings(**(settings | run)),
    )


def test_toml_round_trip_is_equal():
    config = make_config(seed=7, checkpoint_interval=10)
    assert RunConfig.from_toml(config.to_toml()) == config


def test_dict_round_trip_is_equal():
    config = make_config()
    assert RunConfig.from_dict(config.to_dict()) == config


def test_canonical_toml_is_a_fixed_point():
    text = make_config().to_toml()
    assert RunConfig.from_toml(text).to_toml() == text


def test_integers_in_toml_become_floats():
    config = RunConfig.from_toml(
        "[chute]\nheight = 30\n[run]\nduration = 5\naveraging_window = 2\n"
        "sampling_interval = 1\nsnapshot_interval = 1\n"
    )
    assert type(config.chute.height) is float and config.chute.height == 30.0
    assert type(config.run.duration) is float


@pytest.mark.parametrize("name", ["demo.toml", "base_case.toml", "regular.toml"])
def test_shipped_configs_load_and_round_trip(name):
    config = load_config(CONFIGS / name)
    assert RunConfig.from_toml(config.to_toml()) == config
    assert RunConfig.from_toml(CONFIGS / name) == config
    assert RunConfig.from_toml(str(CONFIGS / name)) == config


def test_shipped_configs_are_the_letter_cases():
    base_case, regular, demo = (load_config(CONFIGS / name) for name in ("base_case.toml", "regular.toml", "demo.toml"))
    assert (base_case.particles.shape, base_case.particles.elliptic_factor) == ("elongated", 1.5)
    assert (base_case.base.friction, base_case.chute.angle_deg) == (0.8, 29.0)
    assert (base_case.chute.height, base_case.chute.length, base_case.run.duration) == (30.0, 40.0, 5.0)
    assert (regular.particles.shape, regular.particles.elliptic_factor) == ("regular", 1.0)
    assert RunConfig(**{**vars(regular), "particles": base_case.particles}) == base_case
    assert (demo.chute.height, demo.chute.length, demo.run.duration, demo.run.settle_duration) == (8.0, 20.0, 0.2, 0.3)


def test_defaults_are_those_of_the_letter():
    particles, base, chute, solver = Particles(), Base(), Chute(), SolverSection()
    assert (particles.diameter, particles.polydispersity, particles.density) == (1e-3, 0.1, 1000.0)
    assert (particles.friction, particles.restitution, particles.n_vertices) == (0.3, 0.0, 5)
    assert (base.friction, base.restitution) == (0.8, 0.0)
    assert (chute.angle_deg, chute.height, chute.length, chute.gravity) == (29.0, 30.0, 40.0, 9.81)
    assert (solver.dt, solver.dt_scaled, solver.theta, solver.criterion) == (None, DEFAULT_DT_SCALED, 0.5, "quad")


def test_dt_from_dt_scaled_is_in_seconds():
    config = RunConfig(
        chute=Chute(gravity=19.62),
        particles=Particles(diameter=2e-3),
        solver=SolverSection(dt_scaled=0.02),
        run=RunSettings(duration=1, averaging_window=1, sampling_interval=0.01, snapshot_interval=0.1),
    )
    assert config.dt() == pytest.approx(0.02 * math.sqrt(2e-3 / 19.62), rel=1e-15)
    assert make_config().dt() == 5e-5


def test_run_id_is_twelve_hex_digits_and_depends_on_the_seed():
    config = make_config(seed=1)
    assert len(config.run_id()) == 12 and int(config.run_id(), 16) >= 0
    assert config.run_id() == make_config(seed=1).run_id()
    assert config.run_id() != make_config(seed=2).run_id()


def test_sections_are_frozen():
    with pytest.raises(AttributeError):
        make_config().base.friction = 0.5


def test_a_configuration_without_a_launch_keeps_its_toml_and_run_id():
    # the launch keys are left out when None, so every run made before them keeps its run_id
    config = make_config()
    assert "launch" not in config.to_toml()
    launched = RunConfig.from_dict({**config.to_dict(), "chute": {**config.to_dict()["chute"],
                                                                   "launch_angle_deg": 35.0, "launch_duration": 1.0}})
    assert launched.chute.launched and not config.chute.launched
    assert RunConfig.from_toml(launched.to_toml()) == launched
    assert launched.run_id() != config.run_id()


@pytest.mark.parametrize("preset", ["paper", "quick", "quick-replicas"])
def test_the_committed_runs_keep_their_run_ids(preset):
    # a new configuration key must not change the run_id of a run made before it: the campaign would
    # no longer recognise its rows and checkpoints
    rows = list(csv.DictReader((CONFIGS.parent / "processed" / preset / "runs.csv").open(newline="")))
    assert rows
    for row in rows:
        assert load_config(CONFIGS / preset / f"{row['name']}.toml").run_id() == row["run_id"], row["name"]
