"""The spread of the slip-law fit over realisations: per-seed fits, the prediction interval, the table."""
import doctest
import json

import numpy as np
import pytest

from granular_slip.analysis import replicas as module_under_test
from granular_slip.analysis.fit import slip_law
from granular_slip.analysis.replicas import fits_by_seed, prediction_interval, replica_table
from granular_slip.campaign import PARAMETER_COLUMNS, RESULT_COLUMNS, write_rows
from granular_slip.cli import main

RATIOS = (0.6, 0.7, 0.8)


def _row(name, shape, factor, ratio, seed, *, A, B, flowing=True):
    row = {column: 0.0 for column in (*PARAMETER_COLUMNS, *RESULT_COLUMNS)}
    row.update(name=name, run_id=name, shape=shape, elliptic_factor=factor, mu_pw=0.8, mu_w=ratio * 0.8, seed=seed,
               slip_number=float(slip_law(ratio, A, B)), steady=True, flowing=flowing, settled_at_rest=True)
    return row


def _realisation(seed, A, B, *, jammed=()):
    """Three elongated and three regular runs of one seed, on the exact laws (A, B) and (2 A, B / 2)."""
    rows = [_row(f"e{k}_seed{seed}", "elongated", 1.5, r, seed, A=A, B=B) for k, r in enumerate(RATIOS)]
    rows += [_row(f"r{k}_seed{seed}", "regular", 1.0, r, seed, A=2 * A, B=B / 2, flowing=k not in jammed)
             for k, r in enumerate(RATIOS)]
    return rows


def test_doctests():
    assert doctest.testmod(module_under_test).failed == 0


def test_each_seed_is_fitted_on_its_own_and_a_jammed_run_is_named():
    rows = _realisation(0, 0.2, 1.0) + _realisation(3, 0.25, 0.9, jammed=(1,))
    elongated = fits_by_seed(rows, shape="elongated", elliptic_factor=1.5)
    assert [e["seed"] for e in elongated] == [0, 3]
    assert [e["A"] for e in elongated] == pytest.approx([0.2, 0.25], abs=1e-9)
    assert [e["B"] for e in elongated] == pytest.approx([1.0, 0.9], abs=1e-9)
    regular = fits_by_seed(rows, shape="regular", elliptic_factor=1.0)
    assert regular[0]["A"] == pytest.approx(0.4, abs=1e-9)
    # two runs left: no fit, and the jammed one says why
    assert regular[1]["A"] is None and regular[1]["n_points"] == 2
    assert regular[1]["left_out"] == [["r1_seed3", "not flowing"]]


def test_prediction_interval_covers_one_more_draw_at_its_confidence():
    # normal draws: the interval of 5 covers a 6th with probability 0.99; over 20 000 trials the
    # binomial standard deviation of the rate is 7e-4, so 0.99 +- 0.003 is a 4-sigma band
    rng = np.random.default_rng(0)
    draws = rng.normal(3.0, 0.5, size=(20_000, 6))
    covered = 0
    for sample in draws:
        low, high = prediction_interval(sample[:5])
        covered += low <= sample[5] <= high
    assert covered / draws.shape[0] == pytest.approx(0.99, abs=0.003)


@pytest.mark.parametrize("values, confidence", [([1.0], 0.99), ([1.0, np.nan], 0.99), ([1.0, 2.0], 1.0),
                                                ([1.0, 2.0], 0.0)])
def test_prediction_interval_rejects_bad_input(values, confidence):
    with pytest.raises(ValueError, match="prediction_interval"):
        prediction_interval(values, confidence=confidence)


def _data(tmp_path):
    laws = {0: (0.20, 1.00), 1: (0.22, 0.95), 2: (0.18, 1.05), 3: (0.21, 1.02)}
    for preset in ("quick", "quick-replicas"):
        (tmp_path / "processed" / preset).mkdir(parents=True)
    write_rows(tmp_path / "processed" / "quick" / "runs.csv", _realisation(0, *laws[0]))
    replica_rows = [row for seed in (1, 2, 3) for row in _realisation(seed, *laws[seed], jammed=(0,) * (seed == 2))]
    write_rows(tmp_path / "processed" / "quick-replicas" / "runs.csv", replica_rows)
    return laws


def test_table_spreads_the_fits_of_every_realisation(tmp_path):
    laws = _data(tmp_path)
    table = replica_table(tmp_path, ["quick", "quick-replicas"])
    A = np.array([laws[seed][0] for seed in range(4)])
    elongated = table["elongated"]
    assert elongated["n_realisations"] == 4
    assert elongated["A_mean"] == pytest.approx(A.mean(), abs=1e-9)
    assert elongated["A_sd"] == pytest.approx(A.std(ddof=1), abs=1e-9)
    assert elongated["A_interval"] == pytest.approx(prediction_interval(A), abs=1e-9)
    # seed 2's regular fit has a jammed run: three realisations are spread
    regular = table["regular"]
    assert regular["n_realisations"] == 3
    assert regular["B_mean"] == pytest.approx(np.mean([laws[seed][1] / 2 for seed in (0, 1, 3)]), abs=1e-9)


def test_table_rejects_unknown_presets(tmp_path):
    with pytest.raises(ValueError, match="presets must be some of"):
        replica_table(tmp_path, ["quick", "nonsense"])
    with pytest.raises(ValueError, match="presets must be some of"):
        replica_table(tmp_path, [])


def test_command_writes_the_table_and_names_missing_runs(tmp_path, capsys):
    _data(tmp_path)
    output = tmp_path / "replicas.json"
    assert main(["replicas", "quick", "quick-replicas", "--data", str(tmp_path), "-o", str(output)]) == 0
    written = json.loads(output.read_text())
    assert written["elongated"]["n_realisations"] == 4
    assert written == json.loads(json.dumps(replica_table(tmp_path, ["quick", "quick-replicas"])))
    (tmp_path / "processed" / "quick-replicas" / "runs.csv").unlink()
    assert main(["replicas", "quick", "quick-replicas", "--data", str(tmp_path)]) == 2
    assert "no processed runs of quick-replicas" in capsys.readouterr().err
