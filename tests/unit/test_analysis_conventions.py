"""Readings of the slip number: exact on synthetic profiles, the package's reading is the published one,
and the decision rule's score and choice."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from granular_slip.analysis.attribution import chosen_convention, scatter_floors, settings_kept
from granular_slip.analysis.conventions import (PACKAGE_CONVENTION, SHEAR_RATES, SLIP_VELOCITIES, WALL_FRICTIONS,
                                                Convention,
                                                all_conventions, fit_convention, letter_score, wall_reading)
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, partition_runs
from granular_slip.analysis.shear import bagnold_fit
from granular_slip.campaign import read_rows

D = 1e-3
PAPER = Path(__file__).resolve().parents[2] / "data" / "processed" / "paper"
Y = (np.arange(40) + 0.5)              # slab centres [d]
SURFACE = 30.0


def _row(v_slip, **extra):
    row = {"v_slip": v_slip, "v_sliding": 0.8 * v_slip, "v_rolling": 0.2 * v_slip, "bed_height": SURFACE * D,
           "bed_height_over_d": SURFACE, "gamma_dot_wall": 50.0, "inertial_number_wall": 0.1, "density": 1000.0, "flow_rate": 1.0,
           "mu_w": 0.55, "mu_pw": 0.8, "tan_theta": 0.5543}
    row.update(extra)
    return row


def _profile(velocity, omega0=-40.0):
    phi = np.where(Y < SURFACE, 0.75, 0.0)
    velocity = np.where(Y < SURFACE, velocity, np.nan)
    return {"y": Y * D, "velocity": np.column_stack((velocity, np.zeros_like(velocity))),
            "omega": np.full(Y.shape, omega0), "solid_fraction": phi, "sxy_over_syy": np.full(Y.shape, -0.56)}


def test_linear_profile_every_reading_of_the_shear_rate_is_its_slope():
    # v = v_s + g y: every shear-rate reading gives g, the profile readings of v_slip give v_s (extrapolated,
    # Bagnold's fit cannot: the profile is not Bagnold's) or v_s + g d / 2 (the first layer's centre)
    v_s, g = 0.1, 50.0
    profile = _profile(v_s + g * Y * D)
    for rate in ("layers 2-4", "layers 1-2"):
        reading = wall_reading(_row(v_s), profile, Convention(rate, "base grains"))
        assert reading.shear_rate == pytest.approx(g, rel=1e-9)
        assert reading.slip_number == pytest.approx(v_s / (g * D), rel=1e-9)
    # the depth average takes v at the free surface h = 30 d from the highest filled slab (29.5 d)
    depth = wall_reading(_row(v_s), profile, Convention("depth average", "base grains"))
    assert depth.shear_rate == pytest.approx(g * 29.5 / 30.0, rel=1e-9)
    assert wall_reading(_row(v_s), profile, Convention("layers 2-4", "extrapolated")).v_slip == pytest.approx(v_s)
    first = wall_reading(_row(v_s), profile, Convention("layers 2-4", "first layer"))
    assert first.v_slip == pytest.approx(v_s + g * 0.5 * D)
    # the first layer's rolling part is -omega d / 2 of the lowest slab
    assert first.v_rolling == pytest.approx(40.0 * D / 2)
    assert first.rolling_over_sliding == pytest.approx(0.02 / (first.v_slip - 0.02))


def test_strain_rate_halves_the_shear_rate_and_doubles_the_slip_number():
    profile = _profile(0.1 + 50.0 * Y * D)
    gradient = wall_reading(_row(0.1), profile, Convention("layers 2-4", "base grains", False))
    strain = wall_reading(_row(0.1), profile, Convention("layers 2-4", "base grains", True))
    assert strain.shear_rate == pytest.approx(0.5 * gradient.shear_rate, rel=1e-12)
    assert strain.slip_number == pytest.approx(2.0 * gradient.slip_number, rel=1e-12)
    assert strain.inertial_number == pytest.approx(0.5 * gradient.inertial_number, rel=1e-12)


def test_bagnold_profile_is_read_back_exactly_at_the_wall():
    v0, c = 0.3, 0.004
    velocity = v0 + c * (SURFACE ** 1.5 - np.clip(SURFACE - Y, 0.0, None) ** 1.5)
    fit = bagnold_fit(Y, np.where(Y < SURFACE, velocity, np.nan), np.where(Y < SURFACE, 0.75, 0.0))
    assert fit.wall_velocity == pytest.approx(v0, rel=1e-10)
    assert fit.wall_shear_rate == pytest.approx(1.5 * c * math.sqrt(SURFACE), rel=1e-10)
    reading = wall_reading(_row(0.01), _profile(velocity), Convention("Bagnold at the wall", "Bagnold at the wall"))
    assert reading.slip_number == pytest.approx(v0 / (1.5 * c * math.sqrt(SURFACE)), rel=1e-9)


def test_negative_extrapolation_is_no_point():
    # a basal layer sheared less than the bulk: the bulk extended down crosses zero above the wall
    velocity = -0.05 + 0.002 * (SURFACE ** 1.5 - np.clip(SURFACE - Y, 0.0, None) ** 1.5)
    reading = wall_reading(_row(0.01), _profile(velocity), Convention("Bagnold at the wall", "Bagnold at the wall"))
    assert math.isnan(reading.slip_number)


def test_bad_names_are_refused():
    with pytest.raises(ValueError, match="shear_rate"):
        Convention("slope", "base grains")
    with pytest.raises(ValueError, match="slip_velocity"):
        Convention("layers 2-4", "centre")
    with pytest.raises(ValueError, match="wall_friction"):
        Convention("layers 2-4", "base grains", False, "slope")
    assert len(all_conventions()) == 2 * len(SHEAR_RATES) * len(SLIP_VELOCITIES) * len(WALL_FRICTIONS)


def test_wall_friction_readings():
    profile = _profile(0.1 + 50.0 * Y * D)
    ratios = {friction: wall_reading(_row(0.1), profile, Convention(wall_friction=friction)).ratio
              for friction in WALL_FRICTIONS}
    assert ratios == pytest.approx({"base traction": 0.55 / 0.8, "wall-slab stress": 0.56 / 0.8,
                                    "tan theta": 0.5543 / 0.8}, rel=1e-12)


def test_package_reading_is_the_published_slip_number():
    rows = partition_runs(read_rows(PAPER / "runs.csv"), shape="regular", elliptic_factor=1.0)[0]
    assert len(rows) >= 3
    for row in rows:
        with np.load(PAPER / "profiles" / f"{row['name']}.npz") as data:
            reading = wall_reading(row, data, PACKAGE_CONVENTION)
        assert reading.slip_number == pytest.approx(row["slip_number"], rel=1e-9)
        assert reading.inertial_number == pytest.approx(row["inertial_number_wall"], rel=1e-6)
        # Q / Q_no-slip - 1 of the campaign
        assert reading.flow_rate_excess == pytest.approx(row["flow_rate"] / row["flow_rate_no_slip"] - 1, rel=1e-6)


def test_fit_under_the_package_reading_is_the_published_fit():
    rows = partition_runs(read_rows(PAPER / "runs.csv"), shape="regular", elliptic_factor=1.0)[0]
    profiles = [dict(np.load(PAPER / "profiles" / f"{row['name']}.npz")) for row in rows]
    fit = fit_convention(rows, profiles, PACKAGE_CONVENTION, n_bootstrap=200)
    published = json.loads((PAPER / "slip_law.json").read_text())["regular"]
    assert fit.A == pytest.approx(published["A"], rel=1e-9)
    assert fit.B == pytest.approx(published["B"], rel=1e-9)


class _Fit:
    def __init__(self, A, B, A_ci, B_ci):
        self.A, self.B, self.A_ci, self.B_ci = A, B, A_ci, B_ci


def test_letter_score_counts_the_larger_miss_in_units_of_the_uncertainty():
    A, B = LETTER_SLIP_LAWS["regular"]
    assert letter_score(_Fit(A, B, (A - 1, A + 1), (B - 0.1, B + 0.1)), "regular", floor_A=0.0, floor_B=0.0) == 0.0
    # A one half-width off, B three: 3
    assert letter_score(_Fit(A + 1, B + 0.3, (A, A + 2), (B + 0.2, B + 0.4)), "regular",
                        floor_A=0.0, floor_B=0.0) == pytest.approx(3.0)
    # an interval narrower than the scatter between realisations is widened to it
    assert letter_score(_Fit(A, B + 0.3, (A, A), (B + 0.3, B + 0.3)), "regular",
                        floor_A=0.1, floor_B=0.1) == pytest.approx(3.0)
    assert math.isnan(letter_score(_Fit(math.nan, math.nan, (0, 0), (0, 0)), "regular", floor_A=0, floor_B=0))


def test_choice_skips_readings_outside_the_letters_inertial_numbers():
    def row(score, i_max, rate):
        return {"shape": "regular", "score": score, "I_w_max": i_max, "shear_rate": rate,
                "slip_velocity": "base grains", "strain_rate": False, "wall_friction": "base traction"}
    table = [row(1.0, 0.30, "layers 1-2"), row(2.0, 0.17, "depth average"), row(3.0, 0.10, "layers 2-4"),
             {**row(0.5, 0.1, "layers 2-4"), "shape": "elongated"}]
    assert chosen_convention(table) == Convention("depth average", "base grains")
    with pytest.raises(ValueError, match="I_w"):
        chosen_convention([row(1.0, 0.30, "layers 1-2")])


def test_scatter_floors_are_the_quick_replicas_sd():
    floors = scatter_floors(PAPER.parent / "quick" / "replicas.json")
    assert set(floors) == {"regular", "elongated"}
    assert 0 < floors["regular"][0] < 0.2 and 0 < floors["regular"][1] < 0.1


def test_a_setting_is_kept_when_it_scores_below_its_reference():
    reading = {"shear_rate": "layers 2-4", "slip_velocity": "base grains", "strain_rate": False,
               "wall_friction": "base traction"}
    other = {**reading, "slip_velocity": "first layer"}
    rows = [
        {**reading, "shape": "regular", "setting": "H4", "runs": "setting", "reference": "paper", "score": 1.5},
        {**reading, "shape": "regular", "setting": "H4", "runs": "reference", "reference": "paper", "score": 1.7},
        {**reading, "shape": "regular", "setting": "H7", "runs": "setting", "reference": "H4 preset", "score": 2.0},
        {**reading, "shape": "regular", "setting": "H7", "runs": "reference", "reference": "H4 preset", "score": 1.5},
        # another reading's scores do not count
        {**other, "shape": "regular", "setting": "H7", "runs": "setting", "reference": "H4 preset", "score": 0.1},
        # a setting without its reference's fit is not judged
        {**reading, "shape": "regular", "setting": "H6", "runs": "setting", "reference": "H4 preset", "score": 0.2},
    ]
    kept = settings_kept(rows, PACKAGE_CONVENTION)
    assert [(k["setting"], k["kept"], k["reference"]) for k in kept] == [("H4", True, "paper"),
                                                                         ("H7", False, "H4 preset")]
    assert kept[1]["reference_score"] == 1.5 and kept[1]["score"] == 2.0
