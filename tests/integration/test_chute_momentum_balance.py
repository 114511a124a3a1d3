"""Momentum balance of chute runs: a flowing bed, whose base carries the weight, and an
accelerating one (tan theta > mu_pw), which the steady-state test must reject.

In steady, fully developed flow the base carries the weight of the bed:
sigma_yy(0) = rho_p g cos(theta) integral phi dy and sigma_xy(0) / sigma_yy(0) = tan(theta).
The base stresses of the series are averages of the base impulses over each
sampling interval, so over the averaging window of duration T they deviate from
the weight only by the change of momentum: |Delta v_x| / (g sin(theta) T)
tangentially, |Delta v_y| / (g cos(theta) T) normally: 1e-3 to 2e-2 in the flow below.
"""
import math

import numpy as np
import pytest
from _chute_configs import write_config

from granular_slip.analysis.steady import MOMENTUM_BALANCE, VELOCITY_DRIFT
from granular_slip.analysis.stress_balance import wall_slab_weight
from granular_slip.chute_run import run_chute, summarize
from granular_slip.config import load_config
from granular_slip.io.runfile import load_run

#: Elongated pentagons (the letter's grains), mu_pw = 0.8, H = 10 d_p, L = 15 d_p (153 bodies).
#: Beds of H = 10 d_p jam within 0.5 s at theta = 22-28 degrees, hence theta = 30. Measured on this
#: chute (flow continued to 2.4 s): the mean velocity rises to ~0.15 m/s by 0.9 s of flow, hovers
#: at 0.13-0.16 m/s until 1.6 s, then surges to 0.20 m/s. Such a small bed fluctuates by ~10 % in
#: mean velocity on a ~0.2 s time scale, so the 5 % velocity-drift test of analysis.steady says
#: "steady" in only a third of the 0.4 s windows after 0.9 s (it does in the window [0.8, 1.2] s used
#: here: drift 0.042); no chute small enough for the suite passed it robustly (H = 8-12, L = 12-30,
#: theta = 29-32, windows up to 0.8 s). This test asserts the balances, which held in every 0.4 s
#: window ending between 1.2 and 2.4 s, not that verdict. Gauss-Seidel tolerance 1e-3 halves the
#: cost; the balances hold whatever the tolerance, since the velocities are updated with exactly the
#: impulses that are summed.
FLOWING = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5},
    "base": {"friction": 0.8},
    "chute": {"angle_deg": 30.0, "height": 10.0, "length": 15.0},
    "solver": {"tolerance": 1e-3},
    "run": {"settle_duration": 0.2, "duration": 1.2, "averaging_window": 0.4, "sampling_interval": 0.002,
            "snapshot_interval": 0.2, "checkpoint_interval": 100000, "contact_stress": "every_step"},
}
#: tan(40 deg) = 0.84 > mu_pw = 0.3: the bed slides and accelerates, at no less
#: than g (sin theta - mu_pw cos theta) = 4.05 m/s^2.
ACCELERATING = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5},
    "base": {"friction": 0.3},
    "chute": {"angle_deg": 40.0, "height": 4.0, "length": 8.0},
    "run": {"settle_duration": 0.1, "duration": 0.05, "averaging_window": 0.03, "sampling_interval": 0.002,
            "snapshot_interval": 0.01, "checkpoint_interval": 100000},
}

#: The accelerating bed launched for 0.02 s (198 steps, not a whole number of 20-step sampling
#: intervals) at 40 degrees, then on a chute of 10 degrees, where tan(10 deg) = 0.18 < mu_pw: it
#: speeds up during the launch, then slows down.
LAUNCHED = {**ACCELERATING, "chute": {**ACCELERATING["chute"], "angle_deg": 10.0, "launch_angle_deg": 40.0,
                                      "launch_duration": 0.02}}


def run(tmp_path_factory, name, sections):
    directory = tmp_path_factory.mktemp(name)
    config = load_config(write_config(directory, template=sections))
    summary = run_chute(config, directory / "run.h5", progress=False)
    return summary, load_run(directory / "run.h5")


@pytest.fixture(scope="module")
def flowing(tmp_path_factory):
    return run(tmp_path_factory, "flowing", FLOWING)


@pytest.fixture(scope="module", params=["plain", "anderson"])
def accelerating(tmp_path_factory, request):
    # with Anderson extrapolation the velocities are mixed with the impulses: the balance still holds
    sections = ACCELERATING
    if request.param == "anderson":
        sections = {**ACCELERATING, "solver": {"anderson_memory": 3, "anderson_period": 2}}
    return run(tmp_path_factory, f"accelerating_{request.param}", sections)


def window(run_file):
    """Mask of the series samples in the averaging window (as analysis.steady takes them)."""
    time = run_file.series["time"]
    return time >= time[-1] - run_file.config.run.averaging_window * (1 + 1e-9)


def weight_stress(run_file):
    """rho_p g integral phi dy [Pa]: the weight of the bed per unit base length, from the profiles."""
    config = run_file.config
    profiles = run_file.profiles
    width = profiles["y"][1] - profiles["y"][0]
    return config.particles.density * config.chute.gravity * float(np.sum(profiles["solid_fraction"])) * width


def test_the_bed_flows_and_its_base_balances_the_weight(flowing):
    summary, _ = flowing
    assert summary["flowing"]
    assert summary["v_slip"] > 0
    assert summary["momentum_balance_error"] < MOMENTUM_BALANCE


def test_coarse_grained_mass_is_the_total_mass(flowing):
    _, run_file = flowing
    config = run_file.config
    mass = float(run_file.frames[-1].masses.sum())
    coarse_grained = config.chute.length * config.particles.diameter * weight_stress(run_file) / config.chute.gravity
    # every body is clipped exactly into the slabs, except the slivers pressed into the base below
    # y = 0 (depth ~1e-8 m = 1e-5 d_p): 1e-6 relative, where a wrong slab area would be O(1)
    assert coarse_grained == pytest.approx(mass, rel=1e-6)


def test_base_normal_stress_carries_the_weight(flowing):
    _, run_file = flowing
    weight = weight_stress(run_file) * math.cos(math.radians(run_file.config.chute.angle_deg))
    sigma_yy = float(np.mean(run_file.series["base_normal_stress"][window(run_file)]))
    # a 2 % tolerance; sigma_yy(0) differs from the weight only by the change of vertical
    # momentum over the window, |Delta v_y| / (g cos(theta) T): the bed's centre of mass oscillates
    # vertically at up to 0.03 m/s, which makes at most 1.3 % in the 0.4 s windows of this chute
    # after 0.8 s of flow (0.13 % in this one)
    assert sigma_yy == pytest.approx(weight, rel=0.02)


def test_base_stress_ratio_is_tan_theta(flowing):
    _, run_file = flowing
    tan_theta = math.tan(math.radians(run_file.config.chute.angle_deg))
    in_window = window(run_file)
    ratio = float(np.mean(run_file.series["base_shear_stress"][in_window])
                  / np.mean(run_file.series["base_normal_stress"][in_window]))
    # a 3 % tolerance; the deviation is the bed's mean acceleration over the window relative to
    # g sin(theta) (exactly: see test_base_impulses_account_for_the_change_of_momentum), measured
    # at most 2.0 % in the 0.4 s windows of this chute ending between 1.2 and 2.0 s (0.2 % in this one)
    assert abs(ratio) == pytest.approx(tan_theta, rel=0.03)


def _sampled(run_file):
    """The summary of the flowing run with the frames' single-step contact stress (the default)."""
    config = run_file.config
    window = [frame for frame, stress in zip(run_file.frames, run_file.contact_stress) if stress is not None]
    cost = {key: run_file.provenance[key] for key in ("steps", "unconverged_steps", "iterations_mean")}
    return summarize(config, {name: np.asarray(values) for name, values in run_file.series.items()}, window,
                     run_file.provenance["bed_height_m"], True, 0.0, cost)


def _weight_above(run_file):
    """Slab average of rho g cos(theta) integral_y^top phi over the lowest slab, phi uniform within each slab."""
    config, profiles = run_file.config, run_file.profiles
    return wall_slab_weight(profiles["y"], profiles["solid_fraction"], config.particles.density,
                            config.chute.gravity, config.chute.angle_deg)


def test_lowest_slab_stress_matches_the_weight_above_it(flowing):
    """The coarse-grained stress (contact branches with mirror particles, plus the kinetic part),
    averaged over every step of the window (run.contact_stress = "every_step")."""
    _, run_file = flowing
    tan_theta = math.tan(math.radians(run_file.config.chute.angle_deg))
    stress = run_file.profiles["stress"]
    # every step: what is left is the change of momentum over the window (1.3 % at most, see
    # test_base_normal_stress_carries_the_weight) and the layering of grains on a flat base, which
    # makes phi vary by tens of per cent across the wall slab where the expectation takes it uniform:
    # measured +1.3 %; 4 % catches a lost share of the steps, a wrong normalisation or a missing
    # mirror branch (which halves slab 0's stress)
    assert stress[0, 1, 1] == pytest.approx(_weight_above(run_file), rel=0.04)
    assert -stress[0, 0, 1] / stress[0, 1, 1] == pytest.approx(tan_theta, rel=0.04)  # measured +0.6 %


def test_single_step_stress_matches_it_within_its_sampling_error(flowing):
    _, run_file = flowing
    stress = _sampled(run_file)["_profiles"].stress
    # single steps, one in twenty over the window: sampling error of several per cent (measured +12 %
    # here, 4 % in another solver setting): 20 % still catches a wrong normalisation or a sign error
    assert stress[0, 1, 1] == pytest.approx(_weight_above(run_file), rel=0.20)
    assert -stress[0, 0, 1] / stress[0, 1, 1] == pytest.approx(math.tan(math.radians(30.0)), rel=0.20)


def test_every_step_stress_has_the_smaller_error(flowing):
    summary, run_file = flowing
    bed = run_file.profiles["solid_fraction"] > 0.5
    every = summary["_profile_sem"]["stress_sem"][bed, 1, 1]
    sampled = _sampled(run_file)["_profile_sem"]["stress_sem"][: bed.size][bed, 1, 1]
    # 20 steps per frame instead of one: the batch-means error of sigma_yy in the bed falls to a
    # median 0.26x (measured); 0.6 fails if the intervals' stress were a single step's
    assert np.median(every / sampled) < 0.6


def test_base_impulses_account_for_the_change_of_momentum(accelerating):
    """M (v_k - v_(k-1)) = (M g sin(theta) - L sigma_xy,k) Delta t between samples, exactly."""
    _, run_file = accelerating
    config = run_file.config
    mass = float(run_file.frames[0].masses.sum())
    length = config.chute.length * config.particles.diameter
    series = run_file.series
    change = mass * np.diff(series["mean_velocity"])
    interval = np.diff(series["time"])
    impulse = (mass * config.chute.gravity * math.sin(math.radians(config.chute.angle_deg))
               - length * series["base_shear_stress"][1:]) * interval
    # the same sums in another order: rounding only, relative to the weight's impulse M g dt_sample
    scale = mass * config.chute.gravity * interval
    assert np.max(np.abs(change - impulse) / scale) < 1e-9


@pytest.fixture(scope="module")
def launched(tmp_path_factory):
    return run(tmp_path_factory, "launched", LAUNCHED)


def test_a_launched_bed_feels_the_launch_angle_for_exactly_the_launch_steps(launched):
    """The balance above, step by step: every step up to ``launch_duration / dt`` under the launch
    angle, every later one under ``angle_deg``."""
    _, run_file = launched
    config = run_file.config
    mass = float(run_file.frames[0].masses.sum())
    length = config.chute.length * config.particles.diameter
    dt, series = config.dt(), run_file.series
    steps = np.rint(series["time"] / dt).astype(int)  # flow steps of the samples
    launch_steps = round(config.chute.launch_duration / dt)
    assert launch_steps % (steps[1] - steps[0]) != 0  # the switch falls inside a sampling interval
    flow_step = np.arange(1, steps[-1] + 1)
    sine = np.where(flow_step <= launch_steps, math.sin(math.radians(config.chute.launch_angle_deg)),
                    math.sin(math.radians(config.chute.angle_deg)))
    drive = np.array([np.sum(sine[a:b]) for a, b in zip(steps[:-1], steps[1:])]) * mass * config.chute.gravity * dt
    change = mass * np.diff(series["mean_velocity"])
    impulse = drive - length * series["base_shear_stress"][1:] * np.diff(series["time"])
    scale = mass * config.chute.gravity * np.diff(series["time"])
    # rounding only; a switch one step early or late leaves (sin 40 - sin 10) / 20 = 0.024
    assert np.max(np.abs(change - impulse) / scale) < 1e-9
    velocity = series["mean_velocity"]
    assert velocity[steps == launch_steps - launch_steps % 20].item() > velocity[1]  # sped up on the launch
    assert velocity[-1] < np.max(velocity)  # slowed down after it


def test_accelerating_bed_is_not_steady(accelerating):
    summary, run_file = accelerating
    config = run_file.config
    theta = math.radians(config.chute.angle_deg)
    assert not summary["steady"]
    assert summary["flowing"]
    # Coulomb at every base contact bounds the base traction ratio by mu_pw ...
    in_window = window(run_file)
    ratio = np.mean(run_file.series["base_shear_stress"][in_window]) / np.mean(
        run_file.series["base_normal_stress"][in_window])
    assert ratio <= config.base.friction * (1 + 1e-9)
    # ... and keeps the momentum balance error at least 1 - mu_pw / tan(theta) = 0.64:
    shortfall = 1 - config.base.friction / math.tan(theta)
    assert summary["momentum_balance_error"] >= shortfall * (1 - 1e-9)
    # Between any two samples the bed gains at least g (sin - mu_pw cos) dt in velocity, and the least-
    # squares slope is a positive average of these, while <v> <= g sin(theta) t_end from rest at the tilt:
    # the drift slope T / <v> is at least shortfall T / t_end = 0.38 here, far above the 5 % threshold.
    # 0.9: the base normal stress equals the weight's only up to the (small) change of vertical momentum.
    bound = shortfall * config.run.averaging_window / config.run.duration
    assert summary["velocity_drift"] > 0.9 * bound > 5 * VELOCITY_DRIFT
