"""The quick campaign against the paper campaign, on the page 'The letter against us'
(paper/comparison.md): their published slip laws and the quick law's scatter between
realisations (quick.md)."""
import json

import paths
from formatting import interval, number, percent
from granular_slip.campaign import PRESETS
from granular_slip.config import RunConfig

from .shared import SHAPES, few_points_note


def variables(campaign):
    return {}, {}


def files(campaign, strings):
    return {"quick.md": quick_markdown()}


def quick_markdown():
    """The quick campaign's slip law (the quick-campaign test's) beside the paper campaign's, per shape, from
    their published ``slip_law.json``."""
    laws = {name: paths.processed(name) / "slip_law.json" for name in ("quick", "paper")}
    if not all(path.exists() for path in laws.values()):
        return ("```{note}\nThe quick and paper campaigns' slip laws are compared once both "
                "`data/processed/quick/slip_law.json` and `data/processed/paper/slip_law.json` exist.\n```\n")
    published = {name: json.loads(path.read_text()) for name, path in laws.items()}
    quick = RunConfig.from_dict(PRESETS["quick"].base)
    lines = ["| shape | quick: runs | quick: A | quick: B | paper: runs | paper: A | paper: B | A quick/paper − 1 "
             "| B quick − paper |", "|" + "---|" * 9]
    for shape in SHAPES:
        q, w = published["quick"].get(shape), published["paper"].get(shape)
        if q is None or w is None:
            continue
        both = q["A"] is not None and w["A"] is not None
        lines.append(f"| {shape} | {q['n_points']} | {number(q['A'])} {interval(q['A_ci'])} | "
                     f"{number(q['B'])} {interval(q['B_ci'])} | {w['n_points']} | {number(w['A'])} {interval(w['A_ci'])} | "
                     f"{number(w['B'])} {interval(w['B_ci'])} | "
                     + (f"{q['A'] / w['A'] - 1:+.0%} | {q['B'] - w['B']:+.2f} |" if both else "n/a | n/a |"))
    return ("\n".join(lines) + "\n\n" + replicas_markdown()
            + f"\nQuick cell: H = {number(quick.chute.height)} d, L = {number(quick.chute.length)} d, "
            f"θ = {number(quick.chute.angle_deg)}°, {number(quick.run.duration)} s of flow, the last "
            f"{number(quick.run.averaging_window)} s averaged; its runs are judged steady under a velocity drift of "
            f"{percent(PRESETS['quick'].velocity_drift_bound)} (the paper's: {percent(PRESETS['paper'].velocity_drift_bound)}).\n"
            + few_points_note([campaign[shape]["n_points"] for campaign in published.values()
                               for shape in SHAPES if shape in campaign and campaign[shape]["A"] is not None]))


def replicas_markdown():
    """The quick law's scatter between realisations (the tolerance of the quick-campaign test), from
    ``data/processed/quick/replicas.json``: per shape, every seed's A and B, their mean and standard
    deviation, the prediction interval of one more realisation, and the runs left out (jammed)."""
    path = paths.processed("quick") / "replicas.json"
    if not path.exists():
        return ("The scatter between realisations is shown once `make campaign-replicas` has written "
                "`data/processed/quick/replicas.json`.\n")
    table = json.loads(path.read_text())
    lines = ["| shape | realisations | A, range over the seeds | A mean ± sd | A interval "
             "| B, range over the seeds | B mean ± sd | B interval | left out |", "|" + "---|" * 9]
    for shape in SHAPES:
        entry = table[shape]
        fits = entry["fits"]
        cells = [f"{shape} | {entry['n_realisations']}"]
        for key in ("A", "B"):
            cells += [f"{number(min(f[key] for f in fits))}–{number(max(f[key] for f in fits))}",
                      f"{number(entry[key + '_mean'])} ± {number(entry[key + '_sd'])}", interval(entry[key + "_interval"])]
        cells.append("; ".join(f"{name} ({why})" for f in fits for name, why in f["left_out"]) or "none")
        lines.append("| " + " | ".join(cells) + " |")
    confidence = table["elongated"]["confidence"]
    seeds = ", ".join(str(f["seed"]) for f in table["elongated"]["fits"])
    return ("**Scatter between realisations.** The same six runs, deposited from seeds " + seeds
            + " (seed 0 is the quick campaign above; `make campaign-replicas`), each seed fitted on its own. "
            f"The interval is the {confidence:.0%} Student prediction interval of one more realisation: "
            "the quick-campaign test (`tests/validation/test_quick_campaign_slip_law.py`) asserts that a quick campaign run from scratch lands in it.\n\n" + "\n".join(lines) + "\n")
