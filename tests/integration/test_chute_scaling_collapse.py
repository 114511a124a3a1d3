"""Gravity and density scaling of a whole chute run (the letter's g and rho_p variations).

With e = 0 the chute has no material time or stress scale besides g, d_p and
rho_p: in units of d_p, sqrt(d_p / g) and rho_p g d_p, a run at other g or
rho_p is the same run, provided its times (dt, durations, sampling) are scaled
by sqrt(g0 / g) -- as the campaign's gravity variations are. For factors that
are powers of two every operation of the engine and of the sampling scales
exactly in floating point, so the dimensionless results are the same bits.
"""
import math

import numpy as np
import pytest
from _chute_configs import SMALL

from granular_slip.chute_run import run_chute
from granular_slip.config import RunConfig

GRAVITY = 9.81
DENSITY = 1000.0
DIAMETER = 0.001
#: Wall values and their units as powers of (velocity scale, rate scale, stress scale).
WALL_SCALES = {"v_slip": (1, 0, 0), "v_sliding": (1, 0, 0), "v_rolling": (1, 0, 0), "gamma_dot_wall": (0, 1, 0),
               "mu_w": (0, 0, 0), "slip_number": (0, 0, 0), "inertial_number_wall": (0, 0, 0),
               "pressure_wall": (0, 0, 1), "velocity_drift": (0, 0, 0), "momentum_balance_error": (0, 0, 0)}


def scaled_run(tmp_path, gravity, density):
    """The small chute at (gravity, density), its times scaled by sqrt(GRAVITY / gravity)."""
    base = RunConfig.from_dict(SMALL)
    factor = math.sqrt(GRAVITY / gravity)
    config = RunConfig.from_dict({**SMALL, "chute": {**SMALL["chute"], "gravity": gravity},
                                  "particles": {**SMALL["particles"], "density": density},
                                  "run": {**SMALL["run"], **base.run.times_scaled(factor)}})
    summary = run_chute(config, tmp_path / f"g{gravity:g}_rho{density:g}.h5", progress=False)
    velocity = math.sqrt(gravity * DIAMETER)
    scales = (velocity, velocity / DIAMETER, density * gravity * DIAMETER)
    wall = {name: summary[name] / math.prod(s ** p for s, p in zip(scales, powers))
            for name, powers in WALL_SCALES.items()}
    profiles = summary["_profiles"]
    dimensionless = {"solid_fraction": profiles.solid_fraction, "velocity": profiles.velocity / velocity,
                     "omega": profiles.omega / scales[1], "stress": profiles.stress / scales[2]}
    return summary, wall, dimensionless


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return scaled_run(tmp_path_factory.mktemp("scaling"), GRAVITY, DENSITY)


@pytest.mark.parametrize("gravity, density", [(4 * GRAVITY, DENSITY), (GRAVITY, 8 * DENSITY),
                                              (GRAVITY / 4, 2 * DENSITY)])
def test_power_of_two_rescaled_chute_is_the_same_run(reference, tmp_path, gravity, density):
    base_summary, base_wall, base_profiles = reference
    summary, wall, profiles = scaled_run(tmp_path, gravity, density)
    assert summary["steps"] == base_summary["steps"]
    assert summary["iterations_mean"] == base_summary["iterations_mean"]
    assert wall == base_wall
    for name, values in profiles.items():
        np.testing.assert_array_equal(values, base_profiles[name], err_msg=name)
    # the verdict is dimensionless too
    assert summary["steady"] == base_summary["steady"] and summary["flowing"] == base_summary["flowing"]
