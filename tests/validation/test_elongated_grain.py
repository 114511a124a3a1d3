"""The elongated grain: the rule of data/processed/elliptic-factor-band/decision_rule.md, applied to the
committed runs, chooses the factor ``choice.json`` records and the campaigns run (``CHOSEN_ELLIPTIC_FACTOR``),
and under that grain the letter's elongated law is reproduced (A within 15 %, B within 0.05) or missed
by a measured amount (the letter's A, B outside the fitted intervals).

The factor is one parameter chosen on one number, the ratio of the elongated to the regular A; B and
the letter's other claims are then tests, not targets.
"""
import json
from pathlib import Path

import pytest

from granular_slip.analysis.elliptic_factor import CHOICE, TARGET_RATIO, decide
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, letter_agreement
from granular_slip.campaign import CHOSEN_ELLIPTIC_FACTOR

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.fixture(scope="module")
def committed():
    return json.loads((DATA / CHOICE).read_text())


@pytest.fixture(scope="module")
def recomputed():
    return decide(DATA)


def test_the_rule_applied_to_the_committed_runs_gives_the_committed_choice(committed, recomputed):
    assert recomputed["choice"]["elliptic_factor"] == committed["choice"]["elliptic_factor"]
    assert recomputed["choice"]["how"] == committed["choice"]["how"]
    for mine, theirs in zip(recomputed["band"], committed["band"]):
        assert mine["elliptic_factor"] == theirs["elliptic_factor"] and mine["n_points"] == theirs["n_points"]
        for key in ("A", "B", "ratio"):
            assert mine[key] == pytest.approx(theirs[key], rel=1e-9) if theirs[key] is not None else mine[key] is None
    assert recomputed["check"]["state"] == committed["check"]["state"]


def test_the_campaigns_run_the_chosen_grain(committed):
    assert CHOSEN_ELLIPTIC_FACTOR == committed["choice"]["elliptic_factor"]


def test_the_chosen_grain_against_the_letters_elongated_law(committed):
    choice = committed["choice"]
    entry = next(e for e in committed["band"] if e["elliptic_factor"] == choice["elliptic_factor"])
    assert entry["n_points"] >= 6  # a full series
    letter_A, letter_B = LETTER_SLIP_LAWS["elongated"]
    if letter_agreement("elongated", entry["A"], entry["B"])["reproduced"]:
        # the choice was made on the ratio; B is a test: the letter's inside its interval
        assert entry["B_ci"][0] <= letter_B <= entry["B_ci"][1]
        assert choice["ratio_ci"][0] <= TARGET_RATIO <= choice["ratio_ci"][1]
    else:
        inside = entry["A_ci"][0] <= letter_A <= entry["A_ci"][1] and entry["B_ci"][0] <= letter_B <= entry["B_ci"][1]
        assert not inside, "the letter's A, B lie inside the intervals: under-resolved, not a miss"
