"""The quick campaign, run from scratch, recovers its published slip law.

Runs the whole ``quick`` preset (6 runs of 153 grains, 10 s of flow each; about 7 minutes on two
cores) into a temporary data/ directory, as ``make campaign-quick`` does, and fits it.

Tolerance. A chaotic flow is reproduced bit for bit only on the same floating-point path: on the
machine and build that made ``data/processed/quick/`` the fit comes back exactly; elsewhere
(another CPU's BLAS kernels, another compiler, another contact alert) each run is another
realisation of the same flow. The tolerance is that run-to-run scatter, measured: the same six
runs were deposited from four other seeds (``make campaign-replicas``), each seed was fitted on its
own, and A and B must lie in the 99 % prediction interval of one more realisation given those
five fits (``data/processed/quick/replicas.json``, :mod:`granular_slip.analysis.replicas`). The
published fit's bootstrap intervals are not that tolerance: with 3 runs per shape they are the
spread of fits through subsets of the same 3 runs, narrower than the scatter between
realisations. Every run must also be steady (under the quick preset's bound) and flowing. How the
quick law compares with the paper campaign's is reported, not asserted here: the cells differ
(H = 15 d at 32 deg against 30 d at 29 deg).
"""
import json
from pathlib import Path

import pytest

from granular_slip.analysis.fit import fit_table
from granular_slip.campaign import preset_configs, read_rows, run_campaign

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "data" / "processed" / "quick" / "slip_law.json"
REPLICAS = ROOT / "data" / "processed" / "quick" / "replicas.json"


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
def test_slip_law_within_the_scatter_of_realisations(from_scratch, shape):
    root, _ = from_scratch
    entry = fit_table(root, "quick")[shape]
    published, scatter = json.loads(PUBLISHED.read_text())[shape], json.loads(REPLICAS.read_text())[shape]
    assert entry["n_points"] == published["n_points"] == 3
    assert scatter["confidence"] == 0.99 and scatter["n_realisations"] >= 4
    low, high = scatter["A_interval"]
    assert low <= entry["A"] <= high, (entry["A"], scatter["A_interval"])
    low, high = scatter["B_interval"]
    assert low <= entry["B"] <= high, (entry["B"], scatter["B_interval"])


@pytest.mark.parametrize("shape", ["elongated", "regular"])
def test_published_fit_is_one_of_the_realisations(shape):
    # seed 0 of the replica table is the quick campaign itself: the two files agree
    published, scatter = json.loads(PUBLISHED.read_text())[shape], json.loads(REPLICAS.read_text())[shape]
    seed0 = next(fit for fit in scatter["fits"] if fit["seed"] == 0)
    assert (seed0["A"], seed0["B"]) == pytest.approx((published["A"], published["B"]), rel=1e-12)
