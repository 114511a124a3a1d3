"""The figures' footers name the preset's configured runs that have no row yet.

``figures/common.py`` reads the configurations of the preset (granular_slip.campaign.preset_configs);
here the rows are every configuration but some, and the note must name exactly those left out.
"""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "figures"))
import common  # noqa: E402

sys.path.pop(0)

from granular_slip.campaign import base_columns, preset_configs  # noqa: E402


@pytest.fixture
def letter(monkeypatch):
    monkeypatch.setenv("GRANULAR_SLIP_PRESET", "letter")
    return [{"name": name} for name in preset_configs("letter")]


def test_every_run_present_leaves_nothing_to_name(letter):
    assert common.not_run_note(letter) == ""
    assert common.not_run_text(letter, common.VARIED_COLUMNS) == ""


def test_the_runs_left_out_are_named_by_their_variation(letter):
    base = base_columns("letter")
    configs = common.configured()
    angles = [c for c in common.configured(**{k: v for k, v in base.items() if k != "angle_deg"})
              if c["angle_deg"] != base["angle_deg"]]
    regular = common.configured(shape="regular")
    left_out = {c["name"] for c in angles[:2] + regular[:3]}
    rows = [row for row in letter if row["name"] not in left_out]
    assert common.not_run(rows, "angle_deg", **{k: v for k, v in base.items() if k != "angle_deg"}) == sorted(
        c["angle_deg"] for c in angles[:2])
    note = common.not_run_note(rows)
    assert note.startswith(f"5 of {len(configs)} configured runs not run yet: ")
    assert common.values_text("angle_deg", sorted(c["angle_deg"] for c in angles[:2])) in note
    assert note.endswith("; 3 runs of other grains")
    assert "μ_pw" not in note and "H =" not in note
