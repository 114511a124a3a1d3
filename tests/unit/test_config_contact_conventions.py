"""The contact conventions LMGC90 differs by are solver keys of a run's config, checked by name."""
import numpy as np
import pytest

from granular_slip.chute import chute_simulation
from granular_slip.config import ConfigError, RunConfig
from granular_slip.contact import ContactDetector
from granular_slip.geometry import regular_polygon

RUN = {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1}
BASE = {"particles": {"shape": "regular"}, "chute": {"height": 5.0, "length": 5.0}, "run": RUN}


@pytest.mark.parametrize("key, default, other", [
    ("face_gap", "clipped", "vertex"),
    ("wall_contact_points", "all", "two-lowest"),
])
def test_a_contact_convention_is_a_solver_key(key, default, other):
    assert getattr(chute_simulation(RunConfig.from_dict(BASE)).detector, key) == default
    chosen = RunConfig.from_dict({**BASE, "solver": {key: other}})
    assert getattr(chute_simulation(chosen).detector, key) == other
    with pytest.raises(ConfigError, match=f"solver.{key}"):
        RunConfig.from_dict({**BASE, "solver": {key: "neither"}})
    pentagon = regular_polygon(5, 1e-3)
    with pytest.raises(ValueError, match=key):
        ContactDetector(pentagon, np.array([0, 5]), np.zeros((0, 2)), np.zeros((0, 2)), None, **{key: "neither"})
