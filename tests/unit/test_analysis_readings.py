"""A campaign's slip law under the package's reading and the letter's: the fits of fit_table and of
fit_convention under the decision's reading, the reading named in the table, the JSON and the
printed output of ``granular-slip fit``, a bad reading refused."""
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from granular_slip.analysis.attribution import convention_of
from granular_slip.analysis.conventions import PACKAGE_CONVENTION, fit_convention
from granular_slip.analysis.fit import fit_table, partition_runs
from granular_slip.analysis.readings import READINGS, reading_table
from granular_slip.campaign import read_rows
from granular_slip.cli import FIT_READINGS, main

DATA = Path(__file__).resolve().parents[2] / "data"
DECISION = json.loads((DATA / "processed" / "attribution" / "decision.json").read_text())
LETTER = convention_of(DECISION["chosen"])


def test_the_command_line_offers_the_readings():
    assert FIT_READINGS == READINGS == ("package", "letter")


def test_the_package_reading_is_the_fit_table():
    table = reading_table(DATA, "quick", "package", n_bootstrap=50)
    assert table == {name: {**entry, "reading": "package", "reading_label": PACKAGE_CONVENTION.label}
                     for name, entry in fit_table(DATA, "quick", n_bootstrap=50).items()}


@pytest.mark.parametrize("preset", ["quick", "paper"])
def test_the_letter_reading_is_the_fit_of_the_decisions_convention(preset):
    table = reading_table(DATA, preset, "letter", n_bootstrap=50)
    processed = DATA / "processed" / preset
    rows = read_rows(processed / "runs.csv")
    assert set(table) >= {"elongated", "regular"}
    for entry in table.values():
        fitted, excluded = partition_runs(rows, shape=entry["shape"], elliptic_factor=entry["elliptic_factor"])
        profiles = [dict(np.load(processed / "profiles" / f"{row['name']}.npz")) for row in fitted]
        fit = fit_convention(fitted, profiles, LETTER, n_bootstrap=50)
        assert (entry["reading"], entry["reading_label"]) == ("letter", LETTER.label)
        assert entry["n_points"] == fit.n_points and entry["n_points"] + entry["n_excluded"] == len(fitted) + len(excluded)
        if math.isnan(fit.A):
            assert entry["A"] is None and entry["B"] is None and entry["n_points"] < 3
        else:
            assert (entry["A"], entry["B"]) == (fit.A, fit.B)
            assert entry["A_ci"] == list(fit.A_ci) and entry["B_ci"] == list(fit.B_ci)
        assert entry["reduced_chi2"] is None


def test_the_letter_reading_of_the_paper_campaign_gives_the_decisions_fits():
    # the decision's fits of the published sets, and of the grain it chose (elliptic factor 1.25), to
    # the tolerance of a refit on another numpy and scipy (REFIT_TOLERANCE of test_paper_slip_law.py)
    table = reading_table(DATA, "paper", "letter")
    for name, published in (("regular", DECISION["fits"]["regular"]), ("elongated", DECISION["fits"]["elongated"]),
                            ("elongated_ef1.25", DECISION["grain"])):
        entry = table[name]
        assert entry["n_points"] == published["n_points"]
        assert [entry["A"], entry["B"]] == pytest.approx([published["A"], published["B"]], rel=1e-6)
        assert entry["A_ci"] + entry["B_ci"] == pytest.approx(
            [published["A_low"], published["A_high"], published["B_low"], published["B_high"]], rel=1e-6)


@pytest.mark.parametrize("reading", READINGS)
def test_the_command_line_names_the_reading_it_fits(tmp_path, capsys, reading):
    output = tmp_path / "fit.json"
    assert main(["fit", "--preset", "quick", "--data", str(DATA), "--reading", reading, "-o", str(output)]) == 0
    assert f"fit ({reading} reading) written to {output}" in capsys.readouterr().out
    written = json.loads(output.read_text())
    assert written == json.loads(json.dumps(reading_table(DATA, "quick", reading)))
    assert {entry["reading"] for entry in written.values()} == {reading}
    assert main(["fit", "--preset", "quick", "--data", str(DATA), "--reading", reading]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == f"reading: {reading} ({written['regular']['reading_label']})"


def test_the_package_reading_is_the_default(capsys):
    assert main(["fit", "--preset", "quick", "--data", str(DATA), "--json"]) == 0
    assert {entry["reading"] for entry in json.loads(capsys.readouterr().out).values()} == {"package"}


def test_a_bad_reading_is_refused(capsys):
    assert main(["fit", "--preset", "quick", "--data", str(DATA), "--reading", "bagnold"]) == 2
    assert "argument --reading: invalid choice: 'bagnold'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="reading = 'bagnold' must be one of 'package', 'letter'"):
        reading_table(DATA, "quick", "bagnold")


def test_the_letter_reading_needs_the_decision(tmp_path, capsys):
    shutil.copytree(DATA / "processed" / "quick", tmp_path / "processed" / "quick")
    assert main(["fit", "--preset", "quick", "--data", str(tmp_path), "--reading", "letter"]) == 2
    assert "no decision of the letter's reading: run 'granular-slip attribution' first" in capsys.readouterr().err
