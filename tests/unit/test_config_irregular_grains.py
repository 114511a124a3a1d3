"""The keys of irregular grains, particles.vertex_phase and particles.elliptic_factor_spread: their TOML
round trip, their absence leaving a configuration's TOML and run id as they are, their rejections, and the
run names that mark them."""
import re

import numpy as np
import pytest

from granular_slip.campaign import run_name
from granular_slip.config import ConfigError, Particles, RunConfig
from granular_slip.geometry import polydisperse_polygons

RUN = {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1}
ELONGATED = {"shape": "elongated", "elliptic_factor": 1.5}
#: The run id of `_config()`, the SHA-256 of a TOML that holds neither key.
RUN_ID_WITHOUT_THE_KEYS = "46a483217a43"


def _config(run=None, **particles):
    return RunConfig.from_dict({"particles": ELONGATED | particles, "chute": {"height": 5.0, "length": 5.0},
                                "run": RUN | (run or {})})


def test_toml_round_trip_keeps_both_keys():
    config = _config(vertex_phase="random", elliptic_factor_spread=0.2)
    text = config.to_toml()
    assert 'vertex_phase = "random"' in text and "elliptic_factor_spread = 0.2" in text
    assert RunConfig.from_toml(text) == config


def test_a_config_without_the_keys_keeps_its_toml_and_run_id():
    config = _config()
    assert "vertex_phase" not in config.to_toml() and "elliptic_factor_spread" not in config.to_toml()
    assert config.run_id() == RUN_ID_WITHOUT_THE_KEYS
    assert _config(vertex_phase="random").run_id() != RUN_ID_WITHOUT_THE_KEYS


@pytest.mark.parametrize("particles, message", [
    ({"shape": "regular", "elliptic_factor": 1.0, "vertex_phase": "random"},
     "particles.vertex_phase = 'random' is out of range: must be absent for shape 'regular'"),
    (ELONGATED | {"vertex_phase": "random", "vertex_axis": "major"},
     "particles.vertex_phase = 'random' is out of range: must be absent when particles.vertex_axis = 'major' is set"),
    (ELONGATED | {"vertex_phase": "fixed"}, "particles.vertex_phase = 'fixed' is not allowed: must be one of 'random'"),
    ({"shape": "regular", "elliptic_factor": 1.0, "elliptic_factor_spread": 0.1},
     "particles.elliptic_factor_spread = 0.1 is out of range: must be absent for shape 'regular'"),
    (ELONGATED | {"elliptic_factor_spread": 0.4},
     "particles.elliptic_factor_spread = 0.4 is out of range: must be <= 0.333333 (1 - 1 / particles.elliptic_factor, "
     "with particles.elliptic_factor = 1.5)"),
    (ELONGATED | {"elliptic_factor_spread": 0.0},
     "particles.elliptic_factor_spread = 0.0 is out of range: must be > 0 and < 1"),
    (ELONGATED | {"elliptic_factor_spread": -0.1},
     "particles.elliptic_factor_spread = -0.1 is out of range: must be > 0 and < 1"),
    ({"shape": "elongated", "elliptic_factor": 3.0, "elliptic_factor_spread": 1.0},
     "particles.elliptic_factor_spread = 1.0 is out of range: must be > 0 and < 1"),
])
def test_bad_irregular_keys_are_rejected_naming_the_key(particles, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        RunConfig.from_dict({"particles": particles, "run": RUN})


@pytest.mark.parametrize("factor", [1.05, 1.1, 1.25, 1.5, 2.0, 3.7])
def test_the_largest_spread_a_rejection_names_is_accepted(factor):
    with pytest.raises(ConfigError) as rejection:
        Particles(shape="elongated", elliptic_factor=factor, elliptic_factor_spread=0.99)
    largest = float(re.search(r"must be <= (\S+)", str(rejection.value)).group(1))
    assert 0 < largest <= 1 - 1 / factor < largest + 1e-6
    Particles(shape="elongated", elliptic_factor=factor, elliptic_factor_spread=largest)
    polydisperse_polygons(20, n_vertices=5, elliptic_factor=factor, diameter=1e-3, polydispersity=0.1,
                          rng=np.random.default_rng(0), elliptic_factor_spread=largest)


def test_run_name_marks_each_key_before_the_seed():
    plain = run_name(_config(run={"seed": 3}))
    assert plain.endswith("_rho1000_seed3")
    assert run_name(_config(run={"seed": 3}, vertex_phase="random")) == plain.replace("_seed3", "_phaseRandom_seed3")
    assert run_name(_config(run={"seed": 3}, elliptic_factor_spread=0.1)) == plain.replace("_seed3", "_efs0.1_seed3")
    assert (run_name(_config(vertex_phase="random", elliptic_factor_spread=0.25))
            == run_name(_config()) + "_phaseRandom_efs0.25")
