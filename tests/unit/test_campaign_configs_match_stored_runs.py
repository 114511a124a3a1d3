"""Every processed run in data/processed/PRESET/runs.csv has the run id of its preset's configuration:
a change of the presets' numerics (e.g. the solver presets) cannot silently orphan stored runs."""
from pathlib import Path

import pytest

from granular_slip.campaign import PRESETS, preset_configs, read_rows

PROCESSED = Path(__file__).resolve().parents[2] / "data" / "processed"


@pytest.mark.parametrize("preset", sorted(p for p in PRESETS if (PROCESSED / p / "runs.csv").exists()))
def test_stored_runs_have_the_run_ids_of_their_preset_configurations(preset):
    configs = preset_configs(preset)
    rows = read_rows(PROCESSED / preset / "runs.csv")
    assert rows
    for row in rows:
        assert row["name"] in configs, f"{preset}: {row['name']} is no longer a configuration of the preset"
        assert configs[row["name"]].run_id() == row["run_id"], f"{preset}: {row['name']} has another run id"


def test_the_campaigns_run_plain_gauss_seidel():
    for preset in PRESETS:
        for config in preset_configs(preset).values():
            assert not config.solver.anderson_memory
