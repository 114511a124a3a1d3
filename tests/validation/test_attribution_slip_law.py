"""The letter's conventions: the decision rule, applied to the committed data, chooses the published
reading, whose slip law is reproduced from the committed profiles; and how that law compares with the
letter's.

``data/processed/attribution/`` is written by ``granular-slip attribution``. Refitting the committed
runs under every reading (a few seconds per reading with a small bootstrap) must choose the reading
``decision.json`` names, and give its A and B back to the least-squares tolerance (the bootstrap
intervals are checked at the published 2000 resamples for the chosen reading only).

Under the chosen reading the regular pentagons' law counts as reproduced when A is within 15 % and B
within 0.05 of the letter's (``LETTER_TOLERANCE_A``, ``_B``); where it is not, the miss must be a
measured one: the letter's A or B outside the published 95 % interval.
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from granular_slip.analysis.attribution import (BASE_FACTOR, analysis_table, chosen_convention, convention_of,
                                                read_table, scatter_floors)
from granular_slip.analysis.conventions import fit_convention
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, letter_agreement, partition_runs
from granular_slip.campaign import read_rows

ROOT = Path(__file__).resolve().parents[2]
PROCESSED = ROOT / "data" / "processed"
DECISION = PROCESSED / "attribution" / "decision.json"
#: As the published slip law's refit (tests/validation/test_paper_slip_law.py).
REFIT_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def decision():
    return json.loads(DECISION.read_text())


def _published_rows():
    return read_table(PROCESSED / "attribution" / "analysis.csv")


def test_the_rule_chooses_the_published_reading(decision):
    assert convention_of(decision["chosen"]) == chosen_convention(_published_rows())


def test_every_reading_refits_to_the_published_law():
    # A and B do not depend on the bootstrap: refitted without it
    floors = scatter_floors(PROCESSED / "quick" / "replicas.json")
    table = analysis_table(PROCESSED, floors, n_bootstrap=0)
    published = {_key(row): row for row in _published_rows()}
    assert len(table) == len(published)
    for row in table:
        mine = published[_key(row)]
        assert row["n_points"] == mine["n_points"]
        for name in ("A", "B"):
            if math.isnan(row[name]):
                assert math.isnan(mine[name]), _key(row)
            else:
                assert row[name] == pytest.approx(mine[name], rel=REFIT_TOLERANCE), _key(row)


def _key(row):
    return tuple(row[name] for name in ("shape", "slip_velocity", "shear_rate", "strain_rate", "wall_friction"))


@pytest.mark.parametrize("shape, factor", [("regular", 1.0), ("elongated", BASE_FACTOR)])
def test_chosen_reading_against_the_letter(decision, shape, factor):
    fit_row = decision["fits"][shape]
    rows = partition_runs(read_rows(PROCESSED / "paper" / "runs.csv"), shape=shape, elliptic_factor=factor)[0]
    profiles = [dict(np.load(PROCESSED / "paper" / "profiles" / f"{row['name']}.npz")) for row in rows]
    fit = fit_convention(rows, profiles, convention_of(decision["chosen"]))
    assert fit.n_points == fit_row["n_points"]
    if fit.n_points < 3:
        assert math.isnan(fit_row["A"])
        return
    for name in ("A", "B"):
        assert getattr(fit, name) == pytest.approx(fit_row[name], rel=REFIT_TOLERANCE)
    assert fit.A_ci == pytest.approx((fit_row["A_low"], fit_row["A_high"]), rel=1e-6)
    assert fit.B_ci == pytest.approx((fit_row["B_low"], fit_row["B_high"]), rel=1e-6)
    if not letter_agreement(shape, fit.A, fit.B)["reproduced"]:
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        inside = fit.A_ci[0] <= letter_A <= fit.A_ci[1] and fit.B_ci[0] <= letter_B <= fit.B_ci[1]
        assert not inside, f"{shape}: the letter's A, B lie inside our intervals: under-resolved, not a miss"


@pytest.mark.parametrize("shape", ["regular", "elongated"])
def test_letter_preset_against_the_letter(decision, shape):
    # the preset of the chosen conventions: reproduced within the tolerance, or a measured miss
    entry = decision.get("letter", {}).get(shape)
    if entry is None or not math.isfinite(entry["A"]):
        pytest.skip(f"{shape}: the letter preset has fewer than 3 steady runs of this shape")
    assert entry["A_low"] <= entry["A"] <= entry["A_high"] and entry["B_low"] <= entry["B"] <= entry["B_high"]
    if not letter_agreement(shape, entry["A"], entry["B"])["reproduced"]:
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        inside = entry["A_low"] <= letter_A <= entry["A_high"] and entry["B_low"] <= letter_B <= entry["B_high"]
        assert not inside, f"{shape}: the letter's A, B lie inside the preset's intervals: under-resolved, not a miss"


def test_lmgc90s_face_gaps_bring_the_regular_law_within_the_letters_tolerance(decision):
    # H8: the letter preset with LMGC90's face gaps (preset letter-vertex-gaps), refitted from its
    # committed regular runs under the chosen reading, as simulation.csv records it
    directory = PROCESSED / "letter-vertex-gaps"
    rows = partition_runs(read_rows(directory / "runs.csv"), shape="regular", elliptic_factor=1.0)[0]
    profiles = [dict(np.load(directory / "profiles" / f"{row['name']}.npz")) for row in rows]
    chosen = convention_of(decision["chosen"])
    fit = fit_convention(rows, profiles, chosen, n_bootstrap=0)
    (recorded,) = [row for row in read_table(PROCESSED / "attribution" / "simulation.csv")
                   if row["hypothesis"] == "H8" and row["shape"] == "regular" and row["runs"] == "setting"
                   and convention_of(row) == chosen]
    assert fit.n_points == recorded["n_points"] == 11
    for name in ("A", "B"):
        assert getattr(fit, name) == pytest.approx(recorded[name], rel=REFIT_TOLERANCE)
    assert letter_agreement("regular", fit.A, fit.B)["reproduced"]
