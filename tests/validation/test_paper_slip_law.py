"""Refitting data/ gives the slip law we publish, and how it compares with the letter's.

``data/processed/paper/slip_law.json`` is the published fit, written by ``make campaign``
(``granular-slip fit --preset paper -o data/processed/paper/slip_law.json``) and quoted by the
report. Refitting the committed runs must give it back: the bootstrap is seeded, so points and
intervals are reproduced to the least-squares solver's tolerance (REFIT_TOLERANCE); a shape with
fewer than 3 steady, flowing runs has no fit, and then the published file must say so too.

The letter's law counts as reproduced when A is within 15 % and B within 0.05 of its values
(``LETTER_TOLERANCE_A``, ``LETTER_TOLERANCE_B``). Where it is not, the disagreement
must be a measured one: the letter's A or B must lie outside our 95 % interval, otherwise the fit is
only under-resolved and the test fails.
"""
import json
from pathlib import Path

import pytest

from granular_slip.analysis.fit import LETTER_SLIP_LAWS, fit_table, letter_agreement

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "data" / "processed" / "paper" / "slip_law.json"
SHAPES = ("elongated", "regular")
#: Relative agreement of a refit with the published fit. scipy's curve_fit stops at a relative step
#: of 1.5e-8 (its xtol), so another numpy or scipy reaches a slightly different point: numpy 2.4.6
#: and scipy 1.17.1 refit A, B and their intervals 2e-9 from the published values,
#: whose earlier rel 1e-9 they failed. One run more or less moves A by more than 1e-3.
REFIT_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def refit():
    return fit_table(ROOT / "data", "paper")


@pytest.fixture(scope="module")
def published():
    return json.loads(PUBLISHED.read_text())


@pytest.mark.parametrize("shape", SHAPES)
def test_refit_gives_the_published_law(refit, published, shape):
    entry, mine = refit[shape], published[shape]
    assert entry["n_points"] == mine["n_points"] and entry["n_excluded"] == mine["n_excluded"]
    if mine["A"] is None:
        assert entry["A"] is None and mine["n_points"] < 3
        return
    for key in ("A", "B", "A_ci", "B_ci", "reduced_chi2"):
        assert (entry[key] is None) if mine[key] is None else entry[key] == pytest.approx(mine[key], rel=REFIT_TOLERANCE), key


@pytest.mark.parametrize("shape", SHAPES)
def test_published_law_against_the_letter(published, shape):
    mine = published[shape]
    if mine["A"] is None:
        pytest.skip(f"{shape}: {mine['n_points']} steady, flowing runs so far, 3 needed for a fit")
    (low_A, high_A), (low_B, high_B) = mine["A_ci"], mine["B_ci"]
    assert low_A <= mine["A"] <= high_A and low_B <= mine["B"] <= high_B
    if not letter_agreement(shape, mine["A"], mine["B"])["reproduced"]:
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        assert not (low_A <= letter_A <= high_A) or not (low_B <= letter_B <= high_B), (
            f"{shape}: A, B = {mine['A']:.3g}, {mine['B']:.3g} miss the letter's aim, yet its values lie inside "
            "our intervals: the fit is under-resolved, not a measured disagreement")
