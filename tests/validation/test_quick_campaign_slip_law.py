"""Issue 4, test (b): the quick campaign, run from scratch, recovers its published slip law.

Runs the whole ``quick`` preset (6 runs of 153 grains, 10 s of flow each; about 12 minutes on two
cores) into a temporary data/ directory, as ``make campaign-quick`` does, and fits it.

Tolerance. A chaotic flow is reproduced bit for bit only on the same floating-point path: on the
machine and build that made ``data/processed/quick/`` the fit comes back exactly; elsewhere (another
CPU's BLAS kernels, another compiler) each run is another realisation of the same flow. The stated
tolerance is therefore statistical and wider than test (a)'s refit to rounding: every run must be
steady (under the quick preset's bound) and flowing, and A and B must lie inside the published 95 %
bootstrap intervals (``data/processed/quick/slip_law.json``), the spread of the fit over resamplings
of runs of this scatter. With 3 runs per shape those intervals are the spread of the fits through
subsets of the 3 runs (``FEW_POINTS`` in granular_slip.analysis.fit): narrower than a 95 % confidence
interval, so on another platform this test is strict rather than lax. How the quick law compares with the paper campaign's is reported, not
asserted here: the cells differ (H = 15 d at 30 deg against 30 d at 29 deg).
"""
import json
from pathlib import Path

import pytest

from granular_slip.analysis.fit import fit_table
from granular_slip.campaign import preset_configs, read_rows, run_campaign

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "data" / "processed" / "quick" / "slip_law.json"


@pytest.fixture(scope="module")
def from_scratch(tmp_path_factory):
    root = tmp_path_factory.mktemp("data")
    done = run_campaign("quick", root=root, jobs=2, progress=False)
    return root, done


def test_every_run_finishes_steady_and_flowing(from_scratch):
    root, done = from_scratch
    assert sorted(done) == sorted(preset_configs("quick"))
    rows = read_rows(root / "processed" / "quick" / "runs.csv")
    unsteady = [(row["name"], row["velocity_drift"]) for row in rows
                if not (row["steady"] is True and row["flowing"] is True)]
    assert not unsteady, f"not steady and flowing (name, velocity drift): {unsteady}"


@pytest.mark.parametrize("shape", ["elongated", "regular"])
def test_slip_law_within_the_published_intervals(from_scratch, shape):
    root, _ = from_scratch
    entry = fit_table(root, "quick")[shape]
    published = json.loads(PUBLISHED.read_text())[shape]
    assert entry["n_points"] == published["n_points"] == 3
    low, high = published["A_ci"]
    assert low <= entry["A"] <= high, (entry["A"], published["A_ci"])
    low, high = published["B_ci"]
    assert low <= entry["B"] <= high, (entry["B"], published["B_ci"])
