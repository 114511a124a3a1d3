"""The continuum's calibration on synthetic runs: bulk means of a profile, mu(I) and phi(I) recovered."""
import math

import numpy as np
import pytest

from granular_slip.continuum.calibration import BulkPoint, bulk_point, fit_rheology, rheology_rows
from granular_slip.continuum.model import Rheology

TRUE = Rheology(mu_s=0.44, mu_2=0.95, I_0=0.6, phi_max=0.77, phi_min=0.54)
CLOSURE = (0.45, 1.06)


def points_at(angles_deg, rheology=TRUE):
    """Exact bulk points of ``rheology`` at each angle."""
    points = []
    for angle in angles_deg:
        friction = math.tan(math.radians(angle))
        inertial = rheology.inertial_number(friction)
        points.append(BulkPoint(friction, inertial, float(rheology.solid_fraction(inertial)), 24.0))
    return points


def test_three_angles_fix_the_three_parameters():
    angles = [27.0, 28.0, 29.0, 29.0, 30.0]
    fit = fit_rheology(points_at(angles), angles, CLOSURE)
    for name in ("mu_s", "mu_2", "I_0", "phi_max", "phi_min"):
        assert fit["rheology"][name] == pytest.approx(getattr(TRUE, name), rel=1e-6), name
    assert fit["fixed"] == [] and fit["n_angles"] == 4 and fit["n_runs"] == 5 and fit["phi_trend"]


def test_intervals_cover_the_law_of_noisy_points():
    rng = np.random.default_rng(3)
    angles = [27.0, 28.0, 30.0] + [29.0] * 12
    points = [BulkPoint(p.friction, p.inertial_number * (1 + 0.02 * rng.standard_normal()), p.solid_fraction, 24.0)
              for p in points_at(angles)]
    fit = fit_rheology(points, angles, CLOSURE)
    low, high = fit["intervals"]["mu_s"]
    assert low < TRUE.mu_s < high and high - low > 0


def test_one_angle_fits_I_0_alone_at_the_closure():
    angles = [29.0] * 6
    rng = np.random.default_rng(1)
    points = [BulkPoint(p.friction, p.inertial_number * (1 + 0.03 * rng.standard_normal()), 0.73 + 0.002 * k, 24.0)
              for k, p in enumerate(points_at(angles))]
    fit = fit_rheology(points, angles, CLOSURE)
    rheology = Rheology(**fit["rheology"])
    assert (rheology.mu_s, rheology.mu_2) == CLOSURE and fit["fixed"] == ["mu_s", "mu_2"]
    mean = np.mean([p.inertial_number for p in points])
    assert rheology.inertial_number(math.tan(math.radians(29.0))) == pytest.approx(mean, rel=1e-12)
    assert not fit["phi_trend"] and rheology.phi_max == rheology.phi_min == pytest.approx(0.735, rel=1e-12)
    low, high = fit["intervals"]["I_0"]
    assert low < rheology.I_0 < high
    assert all(math.isnan(v) for v in fit["intervals"]["mu_s"] + fit["intervals"]["mu_2"])


def test_no_phi_trend_without_a_significant_slope():
    angles = [27.0, 28.0, 29.0, 30.0]
    points = [BulkPoint(p.friction, p.inertial_number, phi, 24.0)
              for p, phi in zip(points_at(angles), (0.731, 0.729, 0.732, 0.730))]
    fit = fit_rheology(points, angles, CLOSURE)
    assert not fit["phi_trend"] and fit["rheology"]["phi_max"] == pytest.approx(0.7305, rel=1e-12)


def test_no_runs_is_refused():
    with pytest.raises(ValueError, match="no runs"):
        fit_rheology([], [], CLOSURE)


def synthetic_profile(d=1e-3, height=33.0, angle_deg=29.0, density=2000.0, g=9.81):
    """Bagnold's profile of :data:`TRUE` on 1 d slabs, with an empty slab above the surface."""
    y = (np.arange(int(height) + 2) + 0.5) * d
    theta = math.radians(angle_deg)
    inertial = TRUE.inertial_number(math.tan(theta))
    phi = float(TRUE.solid_fraction(inertial))
    depth = np.clip(height * d - y, 0.0, None)
    normal = density * phi * g * math.cos(theta) * depth
    stress = np.zeros((y.size, 2, 2))
    stress[:, 1, 1], stress[:, 0, 1] = normal, -math.tan(theta) * normal
    rate = inertial / d * np.sqrt(normal / density)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(normal > 0, stress[:, 0, 1] / normal, np.nan)
    solid = np.where(depth > 0, phi, 0.0)
    profile = {"y": y, "solid_fraction": solid, "stress": stress, "shear_rate": rate, "sxy_over_syy": ratio}
    row = {"name": "synthetic", "density": density, "bed_height": 30 * d, "bed_height_over_d": 30.0}
    return row, profile, inertial, phi


def test_bulk_point_reads_the_rheology_off_a_profile():
    row, profile, inertial, phi = synthetic_profile()
    point = bulk_point(row, profile)
    assert point.friction == pytest.approx(math.tan(math.radians(29.0)), rel=1e-12)
    assert point.inertial_number == pytest.approx(inertial, rel=1e-12)
    assert point.solid_fraction == pytest.approx(phi, rel=1e-12)
    assert point.solid_height == pytest.approx(phi * 33.0, rel=1e-12)


def test_bulk_point_needs_bulk_slabs():
    row, profile, _, _ = synthetic_profile(height=12.0)
    with pytest.raises(ValueError, match="synthetic: .* bulk slabs .* at least 4 are needed"):
        bulk_point(row, profile)


def test_rheology_rows_keep_steady_flowing_runs_once_per_trajectory():
    base = {"shape": "elongated", "elliptic_factor": 1.5, "mu_pw": 0.8, "angle_deg": 29.0, "height": 30.0,
            "length": 20.0, "slip_number": 0.3, "mu_w": 0.55, "steps": 10, "unconverged_steps": 0,
            "iterations_mean": 5.0, "steady": True, "flowing": True}
    rows = [{**base, "name": "a"}, {**base, "name": "twin"}, {**base, "name": "slow", "steady": False},
            {**base, "name": "jammed", "flowing": False, "slip_number": 0.0},
            {**base, "name": "other", "slip_number": 0.4}]
    assert [row["name"] for row in rheology_rows(rows)] == ["a", "other"]
