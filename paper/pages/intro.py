"""The page 'Slip velocity in dense granular flows: a reproduction' (paper/intro.md): the letter's
claims and which data the build shows."""
from formatting import number, percent
from granular_slip.campaign import PRESETS, preset_configs

from .shared import LETTER


def variables(campaign):
    """The preset, its run counts and the letter's stated numbers."""
    out = {f"letter_{k}": number(v) for k, v in LETTER.items() if k != "flow_excess"}
    out["letter_flow_excess"] = percent(LETTER["flow_excess"])
    out.update({"preset": campaign.preset, "preset_description": PRESETS[campaign.preset].description,
                "n_configurations": str(len(preset_configs(campaign.preset))),
                "n_runs": str(len(campaign.rows)), "n_steady": str(len(campaign.steady))})
    return out, {"n_runs": len(campaign.rows), "n_steady": len(campaign.steady)}


def files(campaign, strings):
    return {}
