"""What the campaign presets hold: the letter's whole study under its conventions, runs shared
between presets by configuration, and one name per run."""
import pytest

from granular_slip import campaign
from granular_slip.campaign import (CHOSEN_ELLIPTIC_FACTOR, DT_STUDY_STEPS, PAPER_MU_PW, PRESETS, Preset,
                                    preset_configs)


def _parameters(config):
    p, c = config.particles, config.chute
    return (p.shape, p.elliptic_factor, config.base.friction, c.angle_deg, c.height, c.gravity, p.density)


def test_letter_holds_every_configuration_of_paper_but_its_guessed_factors():
    paper = {_parameters(c) for c in preset_configs("paper").values()}
    letter = preset_configs("letter")
    guessed = {p for p in paper if p[0] == "elongated" and p[1] in (1.25, 2.0)}
    expected = {(p[0], CHOSEN_ELLIPTIC_FACTOR if p[0] == "elongated" else 1.0, *p[2:]) for p in paper - guessed}
    assert {_parameters(c) for c in letter.values()} == expected
    assert len(letter) == len(paper) - len(guessed)
    base = preset_configs("letter-vertex-gaps")
    for config in letter.values():  # the numerics and contact conventions the rules keep
        assert config.solver == next(iter(base.values())).solver
        if config.particles.shape == "elongated":
            assert config.particles.vertex_axis == "major"


def test_letter_shares_its_regular_series_with_letter_vertex_gaps_run_for_run():
    regular = {c.run_id() for c in preset_configs("letter-vertex-gaps").values() if c.particles.shape == "regular"}
    letter = {c.run_id() for c in preset_configs("letter").values()
              if c.particles.shape == "regular" and c.base.friction in PAPER_MU_PW}
    assert len(regular) == len(PAPER_MU_PW) and letter == regular


def test_every_preset_names_each_run_once_and_a_set_step_is_in_the_name():
    for preset in PRESETS:
        configs = preset_configs(preset)
        assert len(configs) == len(PRESETS[preset].variations), preset
    names = preset_configs("dt-study")
    for dt in DT_STUDY_STEPS:
        assert sum(name.endswith(f"_dt{dt:g}") for name in names) >= 6


def test_two_variations_of_one_name_are_refused(monkeypatch):
    monkeypatch.setitem(PRESETS, "twice", Preset(description="two runs of one name", base=PRESETS["quick"].base,
                                                 variations=({"chute": {"length": 10.0}}, {"chute": {"length": 12.0}})))
    with pytest.raises(ValueError, match="preset 'twice': two variations are both named"):
        campaign.preset_configs("twice")
