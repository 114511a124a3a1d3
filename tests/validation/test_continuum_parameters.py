"""Refitting data/ gives the continuum's committed parameters and predictions.

``data/processed/<preset>/continuum.json`` is written by ``python -m granular_slip.continuum
paper letter-vertex-gaps`` from the committed runs.csv, profiles, the decision of the letter's
reading and the h_stop brackets of the stopping protocol. Refitting must give it back to the
least-squares solvers' tolerance (the bootstrap is seeded). The slip laws it uses are those
``granular-slip fit`` publishes under each reading, and the flows' own mu_s agrees with the
h_stop law's tan(theta1) that closes the single-angle fits.
"""
import math
from pathlib import Path

import pytest

from granular_slip.analysis.fit import campaign_rows
from granular_slip.analysis.readings import reading_table
from granular_slip.continuum import continuum_table, read_continuum
from granular_slip.continuum.predictions import json_ready

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"
PRESETS = ("paper", "letter-vertex-gaps")
#: As tests/validation/test_paper_slip_law.py: curve_fit stops at a relative step of 1.5e-8.
REFIT_TOLERANCE = 1e-6


@pytest.fixture(scope="module", params=PRESETS)
def tables(request):
    return request.param, json_ready(continuum_table(DATA, request.param)), read_continuum(DATA, request.param)


def assert_same(got, committed, where):
    if isinstance(committed, dict):
        assert set(got) == set(committed), where
        for key in committed:
            assert_same(got[key], committed[key], f"{where}.{key}")
    elif isinstance(committed, list):
        assert len(got) == len(committed), where
        for k, (a, b) in enumerate(zip(got, committed)):
            assert_same(a, b, f"{where}[{k}]")
    elif isinstance(committed, float) and not isinstance(committed, bool):
        assert got == pytest.approx(committed, rel=REFIT_TOLERANCE, abs=1e-12), where
    else:
        assert got == committed, where


def test_refit_gives_the_committed_file(tables):
    preset, refit, committed = tables
    assert_same(refit, committed, preset)


def test_slip_laws_are_the_published_fits(tables):
    preset, _, committed = tables
    for reading in ("package", "letter"):
        published = reading_table(DATA, preset, reading)
        for name, group in committed["in_sample"]["groups"].items():
            mine, theirs = group["slip_laws"][reading], published[name]
            assert mine["n_points"] == theirs["n_points"], (name, reading)
            for key in ("A", "B", "A_ci", "B_ci"):
                assert mine[key] == (None if theirs[key] is None else pytest.approx(theirs[key], rel=REFIT_TOLERANCE))


def test_free_mu_s_agrees_with_the_hstop_closure(tables):
    _, _, committed = tables
    free = [g["rheology"] for g in committed["in_sample"]["groups"].values() if not g["rheology"]["fixed"]]
    if not free:
        pytest.skip("every grain's runs lie at fewer than 3 angles: mu_s is the closure's")
    for fit in free:
        low, high = fit["intervals"]["mu_s"]
        assert low <= committed["closure"]["mu_s"] <= high


def test_every_steady_run_is_predicted(tables):
    preset, _, committed = tables
    steady = {row["name"]: row for row in campaign_rows(DATA, preset) if row["steady"] is True}
    predictions = committed["in_sample"]["predictions"]
    assert sorted(p["name"] for p in predictions) == sorted(steady)
    for p in predictions:
        assert p["measured"] == steady[p["name"]]["flow_rate"]
        assert p["predicted"]["coulomb"] == p["predicted"]["no-slip"]  # tan(theta) < mu_pw in every run
        assert math.isfinite(p["predicted"]["no-slip"])
