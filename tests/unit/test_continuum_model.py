"""The continuum chute against its closed forms: Bagnold's profile, the slip law's limits, Coulomb's threshold."""
import doctest
import math

import numpy as np
import pytest

from granular_slip.continuum import model
from granular_slip.continuum.model import NoSteadyFlow, Rheology, SlipLaw, chute_flow

RHEOLOGY = Rheology(mu_s=0.45, mu_2=1.05, I_0=0.8, phi_max=0.77, phi_min=0.54)
SCENE = {"diameter": 1e-3, "gravity": 9.81, "density": 1000.0, "rheology": RHEOLOGY}
LAW = SlipLaw(4.63, 0.293)


def flow(boundary, angle_deg=29.0, height=33.0, mu_pw=0.8, **changes):
    return chute_flow(angle_deg, height, mu_pw, **{**SCENE, **changes}, boundary=boundary,
                      slip=LAW if boundary == "slip-law" else None)


def test_docstring_example_runs():
    result = doctest.testmod(model)
    assert result.attempted > 0 and result.failed == 0


def test_inertial_number_inverts_the_friction_law():
    for friction in (0.46, 0.5543, 0.9, 1.04):
        assert float(RHEOLOGY.friction(RHEOLOGY.inertial_number(friction))) == pytest.approx(friction, rel=1e-13)


@pytest.mark.parametrize("boundary", ["no-slip", "slip-law"])
def test_profile_is_bagnolds_closed_form(boundary):
    theta, height, d, g = math.radians(28.0), 40.0, 1e-3, 9.81
    chute = flow(boundary, angle_deg=28.0, height=height, n_points=301)
    tan = math.tan(theta)
    inertial = 0.8 * (tan - 0.45) / (1.05 - tan)
    phi = 0.77 - 0.23 * inertial
    depth, y = height * d, chute.y
    bagnold = (2 / 3) * (inertial / d) * math.sqrt(phi * g * math.cos(theta)) * (depth ** 1.5 - (depth - y) ** 1.5)
    assert chute.inertial_number == pytest.approx(inertial, rel=1e-13)
    np.testing.assert_allclose(chute.solid_fraction, phi, rtol=1e-13)
    np.testing.assert_allclose(chute.velocity - chute.v_slip, bagnold, rtol=1e-12, atol=1e-15)
    rate = (inertial / d) * math.sqrt(phi * g * math.cos(theta)) * np.sqrt(depth - y)
    np.testing.assert_allclose(chute.shear_rate, rate, rtol=1e-12, atol=1e-12)
    inner = slice(1, -10)  # v' = gamma_dot by central differences, away from the surface's square root
    np.testing.assert_allclose(np.gradient(chute.velocity, y)[inner], rate[inner], rtol=1e-3)
    assert y[0] == 0.0 and y[-1] == pytest.approx(depth, rel=1e-15)


def test_stresses_are_the_momentum_balance():
    chute = flow("no-slip", density=2500.0)
    theta, phi = math.radians(29.0), chute.solid_fraction[0]
    weight = 2500.0 * phi * 9.81 * (chute.y[-1] - chute.y)
    np.testing.assert_allclose(chute.normal_stress, weight * math.cos(theta), rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(chute.shear_stress, weight * math.sin(theta), rtol=1e-13, atol=1e-12)
    inertial = chute.shear_rate[:-1] * 1e-3 / np.sqrt(chute.normal_stress[:-1] / 2500.0)
    np.testing.assert_allclose(inertial, chute.inertial_number, rtol=1e-12)


def test_density_changes_stresses_only():
    light, heavy = flow("slip-law"), flow("slip-law", density=10000.0)
    np.testing.assert_array_equal(light.velocity, heavy.velocity)
    np.testing.assert_allclose(heavy.normal_stress, 10 * light.normal_stress, rtol=1e-15)


@pytest.mark.parametrize("boundary", ["no-slip", "slip-law"])
def test_flow_rate_is_the_integral_of_phi_v(boundary):
    chute = flow(boundary, n_points=20001)
    integral = np.trapezoid(chute.solid_fraction * chute.velocity, chute.y)
    assert chute.flow_rate == pytest.approx(integral, rel=1e-8)


def test_slip_law_tends_to_no_slip_as_the_ratio_vanishes():
    no_slip = flow("no-slip")
    slips = [flow("slip-law", mu_pw=mu_pw) for mu_pw in (10.0, 1e4, 1e12, 1e24)]
    assert [s.v_slip for s in slips] == sorted((s.v_slip for s in slips), reverse=True)
    assert slips[-1].v_slip < 1e-6 * slips[0].v_slip  # v_slip ~ r^B, B = 0.293
    assert slips[-1].flow_rate == pytest.approx(no_slip.flow_rate, rel=1e-6)


def test_slip_velocity_grows_without_bound_as_the_ratio_nears_one():
    tan = math.tan(math.radians(29.0))
    slips = [flow("slip-law", mu_pw=tan / (1 - gap)).v_slip for gap in (1e-1, 1e-3, 1e-6, 1e-9)]
    assert slips == sorted(slips) and slips[-1] > 100 * slips[0]
    chute = flow("slip-law", mu_pw=tan / (1 - 1e-3))
    r = 1 - 1e-3
    assert chute.v_slip == pytest.approx(4.63 * (r / (1 - r)) ** 0.293 * chute.wall_shear_rate * 1e-3, rel=1e-12)


def test_coulomb_is_no_slip_below_the_threshold():
    tan = math.tan(math.radians(29.0))
    for mu_pw in (tan * 1.0001, 0.8, 5.0):
        stuck, no_slip = flow("coulomb", mu_pw=mu_pw), flow("no-slip", mu_pw=mu_pw)
        assert stuck.v_slip == 0.0
        np.testing.assert_array_equal(stuck.velocity, no_slip.velocity)
        assert stuck.flow_rate == no_slip.flow_rate


@pytest.mark.parametrize("boundary", ["coulomb", "slip-law"])
@pytest.mark.parametrize("factor", [1.0, 1.5])
def test_no_steady_flow_at_or_above_the_wall_friction(boundary, factor):
    tan = math.tan(math.radians(29.0))
    with pytest.raises(NoSteadyFlow, match="no steady flow"):
        flow(boundary, mu_pw=tan / factor)


@pytest.mark.parametrize("angle_deg", [20.0, math.degrees(math.atan(0.45)), math.degrees(math.atan(1.05)), 50.0])
def test_angles_outside_the_rheology_are_refused(angle_deg):
    with pytest.raises(ValueError, match=r"angle_deg = .* must lie in \(mu_s, mu_2\)") as caught:
        flow("no-slip", angle_deg=angle_deg)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize("change, match", [
    ({"height": 0.0}, "height must be finite and > 0"),
    ({"height": math.inf}, "height must be finite and > 0"),
    ({"mu_pw": -0.5}, "mu_pw must be finite and > 0"),
    ({"diameter": 0.0}, "diameter must be finite and > 0"),
    ({"gravity": -9.81}, "gravity must be finite and > 0"),
    ({"density": math.nan}, "density must be finite and > 0"),
    ({"n_points": 1}, "n_points must be an integer >= 2"),
    ({"angle_deg": 90.0}, r"angle_deg must lie in \(0, 90\)"),
])
def test_bad_inputs_are_refused(change, match):
    with pytest.raises(ValueError, match=match):
        flow("no-slip", **change)


def test_boundary_and_slip_law_must_match():
    with pytest.raises(ValueError, match="boundary = 'free' must be one of no-slip, coulomb, slip-law"):
        chute_flow(29.0, 30.0, 0.8, **SCENE, boundary="free")
    with pytest.raises(ValueError, match="required by boundary 'slip-law' and only by it"):
        chute_flow(29.0, 30.0, 0.8, **SCENE, boundary="slip-law")
    with pytest.raises(ValueError, match="required by boundary 'slip-law' and only by it"):
        chute_flow(29.0, 30.0, 0.8, **SCENE, boundary="no-slip", slip=LAW)


@pytest.mark.parametrize("parameters, match", [
    ({"mu_s": 0.6, "mu_2": 0.5}, "need 0 < mu_s < mu_2"),
    ({"mu_s": 0.0}, "need 0 < mu_s < mu_2"),
    ({"I_0": 0.0}, "I_0 must be finite and > 0"),
    ({"phi_min": 0.8}, "need 0 < phi_min <= phi_max <= 1"),
    ({"phi_max": 1.2}, "need 0 < phi_min <= phi_max <= 1"),
    ({"I_ref": -1.0}, "I_ref must be finite and > 0"),
])
def test_rheology_checks_its_parameters(parameters, match):
    values = {"mu_s": 0.45, "mu_2": 1.05, "I_0": 0.8, "phi_max": 0.77, "phi_min": 0.54, **parameters}
    with pytest.raises(ValueError, match=match):
        Rheology(**values)


def test_constant_solid_fraction_by_default():
    rheology = Rheology(mu_s=0.45, mu_2=1.05, I_0=0.8, phi_max=0.73)
    assert rheology.phi_min == 0.73 and float(rheology.solid_fraction(0.4)) == 0.73


@pytest.mark.parametrize("A, B", [(0.0, 0.3), (1.0, 0.0), (-1.0, 0.3), (math.inf, 0.3)])
def test_slip_law_checks_its_parameters(A, B):
    with pytest.raises(ValueError, match="A and B must be finite and > 0"):
        SlipLaw(A, B)
