"""``granular-slip campaign --list`` gives each preset one line under its group; a campaign states
what is left of it and its expected cost before it runs."""
import math
from pathlib import Path

import numpy as np
import pytest

from granular_slip.campaign import PRESET_GROUPS, PRESETS, expected_cost, preset_configs, read_rows, write_rows
from granular_slip.cli import main
from granular_slip.config import estimate_run


def test_list_gives_each_preset_one_line_under_its_group(capsys):
    assert main(["campaign", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    headers = [line.split(":")[0] for line in lines if not line.startswith(" ")]
    assert headers == list(PRESET_GROUPS)
    listed = [line.split()[0] for line in lines if line.startswith(" ")]
    assert sorted(listed) == sorted(PRESETS)
    group = None
    for line in lines:
        if not line.startswith(" "):
            group = line.split(":")[0]
        else:
            name = line.split()[0]
            assert PRESETS[name].group == group
            assert f"{len(preset_configs(name))} runs" in line


def test_the_expected_cost_scales_the_measured_rate_by_grains_steps_and_depth(tmp_path):
    # no finished run of the numerics: every run is left and the cost is unknown
    cost = expected_cost("quick", tmp_path)
    assert cost["left"] == cost["runs"] == len(preset_configs("quick")) and cost["measured"] == 0
    assert math.isnan(cost["core_hours"])
    # five of the six quick runs finished: the sixth costs the median rate of the five
    rows = read_rows(Path(__file__).parents[2] / "data" / "processed" / "quick" / "runs.csv")
    kept, left = rows[:5], rows[5]
    (tmp_path / "processed" / "quick").mkdir(parents=True)
    write_rows(tmp_path / "processed" / "quick" / "runs.csv", kept)
    rate = np.median([r["wall_seconds"] / (r["steps"] * r["n_bodies"] * r["height"]) for r in kept])
    config = preset_configs("quick")[left["name"]]
    estimate = estimate_run(config)
    cost = expected_cost("quick", tmp_path)
    assert cost["left"] == 1 and cost["measured"] == 5
    assert cost["core_hours"] == pytest.approx(rate * estimate.steps * estimate.grains * config.chute.height / 3600,
                                               rel=1e-12)
