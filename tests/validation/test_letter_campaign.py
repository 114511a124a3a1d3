"""The headline: the letter's campaign under the letter's conventions (preset ``letter``) gives the
letter's slip laws, or misses them by a measured amount.

``data/processed/letter/slip_law_letter.json`` is the published fit under the letter's reading
(``make campaign``: ``granular-slip fit --preset letter --reading letter``). Refitting the committed
runs must give it back (the bootstrap is seeded). Each shape's law counts as reproduced when A lies
within 15 % and B within 0.05 of the letter's (``LETTER_TOLERANCE_A``, ``_B``); otherwise the
letter's A or B must lie outside the fitted 95 % interval (a measured miss, not an under-resolved
fit).

What is calibrated and what is tested: the reading was chosen on the regular pentagons' law (its
agreement is a calibration); the elongated grain's factor on the ratio of the two A (so A of the
elongated grain follows from it); the elongated B and everything else are tests.
"""
import json
from pathlib import Path

import pytest

from granular_slip.analysis.fit import LETTER_SLIP_LAWS, letter_agreement
from granular_slip.analysis.readings import reading_table

DATA = Path(__file__).resolve().parents[2] / "data"
PUBLISHED = DATA / "processed" / "letter" / "slip_law_letter.json"
#: As tests/validation/test_paper_slip_law.py: scipy's curve_fit stops at a relative step of 1.5e-8.
REFIT_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def published():
    return json.loads(PUBLISHED.read_text())


@pytest.fixture(scope="module")
def refit():
    return reading_table(DATA, "letter", "letter")


@pytest.mark.parametrize("shape", ["regular", "elongated"])
def test_the_committed_runs_refit_to_the_published_law(published, refit, shape):
    assert refit[shape]["n_points"] == published[shape]["n_points"]
    for key in ("A", "B"):
        assert refit[shape][key] == pytest.approx(published[shape][key], rel=REFIT_TOLERANCE)
    for key in ("A_ci", "B_ci"):
        assert refit[shape][key] == pytest.approx(published[shape][key], rel=REFIT_TOLERANCE)


@pytest.mark.parametrize("shape", ["regular", "elongated"])
def test_the_letters_law_is_reproduced_or_missed_by_a_measured_amount(published, shape):
    entry = published[shape]
    assert entry["n_points"] >= 6, f"{shape}: too few runs for a law"
    if letter_agreement(shape, entry["A"], entry["B"])["reproduced"]:
        return
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    inside = entry["A_ci"][0] <= letter_A <= entry["A_ci"][1] and entry["B_ci"][0] <= letter_B <= entry["B_ci"][1]
    assert not inside, f"{shape}: the letter's A, B lie inside the intervals: under-resolved, not a miss"
