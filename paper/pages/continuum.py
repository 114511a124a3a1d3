"""The page 'The slip law as a boundary condition' (paper/continuum.md): the mu(I) continuum's fitted
parameters (continuum_parameters.md), its flow-rate errors (continuum_errors.md), the measured flow
above Coulomb's (continuum_excess.md) and the output of ``granular-slip predict`` (continuum_predict.md),
from the committed ``data/processed/<preset>/continuum.json`` of every preset that has one."""
import contextlib
import io
import json
import math

import paths
from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.campaign import PRESETS, base_columns
from granular_slip.cli import PREDICT_PRESET, main
from granular_slip.continuum import CASES
from granular_slip.continuum.calibration import MIN_ANGLES, SURFACE_BAND, WALL_BAND
from granular_slip.continuum.predictions import continuum_path
from granular_slip.continuum.query import LABELS

from .shared import LETTER, small_percent

#: How the held-out split and the in-sample fit are named in the tables.
SPLITS = {"in_sample": "in sample", "held_out": "held out"}
#: The readings of the slip law, as the tables name them.
READINGS = {"letter": "letter's (Bagnold profile at the wall)", "package": "package's (base grains, layers 2–4)"}


def tables():
    """The committed continuum.json of every preset that has one, by preset, in the order of PRESETS."""
    return {preset: json.loads(continuum_path(paths.DATA, preset).read_text()) for preset in PRESETS
            if continuum_path(paths.DATA, preset).exists()}


def grain(group):
    """A group's grain as the tables name it: "regular" or "ef 1.5"."""
    return "regular" if group["shape"] == "regular" else f"ef {number(group['elliptic_factor'])}"


def signed(value):
    """A signed percentage of two significant digits, "+4.7 %" or "−37 %"."""
    if value is None:
        return NOT_AVAILABLE
    return ("+" if value >= 0 else "−") + small_percent(abs(value))


def predict_argv():
    """The arguments of the page's example: the base case of ``predict``'s default preset."""
    base = base_columns(PREDICT_PRESET)
    return ["predict", "--angle", number(base["angle_deg"]), "--height", number(base["height"]),
            "--mu-pw", number(base["mu_pw"]), "--grain", base["shape"]]


def variables(campaign):
    found = tables()
    strings = {"continuum_bulk": f"from {number(WALL_BAND)} d above the base to {number(SURFACE_BAND)} d below "
                                 "the free surface",
               "continuum_min_angles": number(MIN_ANGLES),
               "continuum_default_preset": PREDICT_PRESET,
               "continuum_closure": closure_text(found),
               "continuum_held_out": held_out_sentence(found),
               "continuum_coulomb": coulomb_sentence(found),
               "continuum_claim": claim_sentence(found)}
    raw = {"continuum": {preset: {split: table[split]["summary"] if table[split] else None for split in SPLITS}
                         for preset, table in found.items()}}
    return strings, raw


def files(campaign, strings):
    found = tables()
    return {"continuum_parameters.md": parameters_markdown(found), "continuum_errors.md": errors_markdown(found),
            "continuum_excess.md": excess_markdown(found), "continuum_predict.md": predict_markdown()}


def closure_text(found):
    """mu_s and mu_2 of the h_stop law the fits hold them at (one law for every preset)."""
    if not found:
        return NOT_AVAILABLE
    closure = next(iter(found.values()))["closure"]
    return f"μ<sub>s</sub> = {number(closure['mu_s'])}, μ<sub>2</sub> = {number(closure['mu_2'])}"


def _with_interval(value, pair, digits=3):
    return f"{number(value, digits)} {interval(pair, digits)}"


def parameters_markdown(found):
    """Each preset's and grain's rheology, then its slip law under both readings, with 95 % intervals."""
    if not found:
        return "```{note}\nNo `continuum.json` yet: `make continuum` writes them.\n```\n"
    rheology = ["| preset | grain | runs (angles) | μ<sub>s</sub> | μ<sub>2</sub> | I<sub>0</sub> | φ<sub>max</sub> "
                "| φ<sub>min</sub> (I = 1) |", "|" + "---|" * 8]
    laws = ["| preset | grain | slip law, reading | runs | A | B |", "|" + "---|" * 6]
    for preset, table in found.items():
        for group in table["in_sample"]["groups"].values():
            entry, values = group["rheology"], group["rheology"]["rheology"]
            cells = [f"{number(values[name])} (h<sub>stop</sub>)" if name in entry["fixed"]
                     else _with_interval(values[name], entry["intervals"][name]) for name in ("mu_s", "mu_2", "I_0")]
            cells.append(_with_interval(values["phi_max"], entry["intervals"]["phi_max"], 4))
            cells.append(_with_interval(values["phi_min"], entry["intervals"]["phi_min"], 4) if entry["phi_trend"]
                         else "= φ<sub>max</sub>")
            rheology.append(f"| {preset} | {grain(group)} | {entry['n_runs']} ({entry['n_angles']}) | "
                            + " | ".join(cells) + " |")
            for reading, law in group["slip_laws"].items():
                fit = (f"{_with_interval(law['A'], law['A_ci'])} | {_with_interval(law['B'], law['B_ci'])}"
                       if law["A"] is not None else "no law (3 runs needed) |")
                laws.append(f"| {preset} | {grain(group)} | {READINGS[reading]} | {law['n_points']} | {fit} |")
    note = ("h<sub>stop</sub>: held at tan θ<sub>1</sub>, tan θ<sub>2</sub> of the stopping protocol's "
            "h<sub>stop</sub> law. The rheology's runs count each trajectory once.")
    return "\n".join(rheology) + "\n\n" + note + "\n\n" + "\n".join(laws) + "\n"


def _error_cell(entry, n_runs):
    """Mean |error| (worst), no-break spaces inside: "18 % (−41 %)", with the runs where they are fewer."""
    if entry is None:
        return NOT_AVAILABLE
    cell = f"{small_percent(entry['mean_abs'])} ({signed(entry['worst'])})"
    return (cell + (f", {entry['n_runs']} runs" if entry["n_runs"] != n_runs else "")).replace(" ", "\u00a0")


def errors_markdown(found):
    """Q_model / Q_measured − 1 per preset, split and grain: mean |error| (worst) by case."""
    if not found:
        return ""
    lines = ["| preset, fit | grain (runs) | " + " | ".join(LABELS[case] for case in CASES) + " |",
             "|" + "---|" * (2 + len(CASES))]
    for preset, table in found.items():
        for split, label in SPLITS.items():
            if table[split] is None:
                continue
            groups, summaries = table[split]["groups"], table[split]["summary"]
            if len(summaries) == 2:  # one grain: its row is that of all the runs
                summaries = {name: summary for name, summary in summaries.items() if name != "all"}
            for name, summary in summaries.items():
                n_runs = summary["no-slip"]["n_runs"] if summary["no-slip"] else 0
                shown = "all" if name == "all" else grain(groups[name])
                lines.append(f"| {preset}, {label} | {shown} ({n_runs}) | "
                             + " | ".join(_error_cell(summary[case], n_runs) for case in CASES) + " |")
    return ("\n".join(lines) + "\n\nMean |Q<sub>model</sub>/Q<sub>measured</sub> − 1| over the steady, flowing runs; "
            "in brackets, the error of largest magnitude.\n")


def excess_markdown(found):
    """Per preset and split: the largest measured Q above the continuum's Coulomb prediction and above each run's
    own profile less its slip."""
    if not found:
        return ""
    lines = ["| preset | fitted | Q<sub>measured</sub>/Q<sub>Coulomb</sub> − 1, largest (the continuum's Coulomb) "
             "| Q/Q<sub>no-slip</sub> − 1, largest (each run's profile less its slip) |", "|" + "---|" * 4]
    for preset, table in found.items():
        for split, label in SPLITS.items():
            if table[split] is not None:
                summary = table[split]["summary"]["all"]
                lines.append(f"| {preset} | {label} | {signed(summary['excess_over_coulomb_max'])} | "
                             f"{signed(summary['excess_over_own_no_slip_max'])} |")
    return "\n".join(lines) + "\n"


def _ratios(table):
    return [math.tan(math.radians(p["angle_deg"])) / p["mu_pw"] for p in table["in_sample"]["predictions"]]


def coulomb_sentence(found):
    """Whether Coulomb's base slides in any run, and what that makes of its prediction."""
    ratios = [r for table in found.values() for r in _ratios(table)]
    if not ratios:
        return ""
    if max(ratios) < 1:
        return (f"In every run tan θ < μ<sub>pw</sub> (tan θ/μ<sub>pw</sub> ≤ {number(max(ratios), 2)}): "
                "the Coulomb base sticks, and its prediction is the no-slip one.")
    return (f"{sum(r >= 1 for r in ratios)} runs have tan θ ≥ μ<sub>pw</sub>: there the Coulomb base slides and "
            "has no steady flow.")


def held_out_sentence(found):
    """Which runs each preset holds out, or why it holds none."""
    parts = []
    for preset, table in found.items():
        held = table["held_out"]
        if held is None:
            parts.append(f"{preset}: none, every run is at the base case's θ, H, g and ρ<sub>p</sub>")
        else:
            flowing = sum(p["flowing"] for p in held["predictions"])
            parts.append(f"{preset}: {flowing} flowing runs at another θ, H, g or ρ<sub>p</sub>, predicted from the "
                         f"{len(held['training'])} runs of the μ<sub>pw</sub> series")
    return "; ".join(parts) or NOT_AVAILABLE


def claim_sentence(found):
    """The largest measured excess over the continuum's Coulomb prediction and over each run's profile less its
    slip, in sample, against the letter's."""
    letter = LETTER["flow_excess"]
    excess = {preset: table["in_sample"]["summary"]["all"] for preset, table in found.items()}
    excess = {preset: (summary["excess_over_coulomb_max"], summary["excess_over_own_no_slip_max"])
              for preset, summary in excess.items() if None not in (summary["excess_over_coulomb_max"],
                                                                    summary["excess_over_own_no_slip_max"])}
    if not excess:
        return NOT_AVAILABLE

    def against(values):
        above = [value > letter for value in values]
        return (f"beyond the letter's {percent(letter)}" if all(above) else
                f"short of its {percent(letter)}" if not any(above) else f"either side of the letter's {percent(letter)}")

    presets = " and ".join(excess)
    model, own = zip(*excess.values())
    return (f"The measured flow rate exceeds the continuum's Coulomb prediction by up to "
            f"{' and '.join(map(percent, model))} ({presets}), {against(model)}; it exceeds each run's own profile "
            f"less its slip, the letter's comparison, by up to {' and '.join(map(percent, own))}, {against(own)}. "
            "The first holds the rheology's own error as well (the no-slip errors above), the second the slip alone.")


def predict_markdown():
    """The output of the page's example of ``granular-slip predict``, as a code block."""
    if not continuum_path(paths.DATA, PREDICT_PRESET).exists():
        return f"```{{note}}\nNo `continuum.json` of {PREDICT_PRESET} yet: `make continuum` writes it.\n```\n"
    printed = io.StringIO()
    # from the repository's root, so that the output names data/ as a user there sees it
    with contextlib.chdir(paths.ROOT), contextlib.redirect_stdout(printed):
        code = main([*predict_argv(), "--data", "data"])
    if code != 0:
        raise RuntimeError(f"granular-slip {' '.join(predict_argv())}: exit {code}")
    return "```text\n$ granular-slip " + " ".join(predict_argv()) + "\n" + printed.getvalue() + "```\n"
