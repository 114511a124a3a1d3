"""The generated part of the report page "The elongated grain" (paper/elongated.md).

Reads ``data/processed/elliptic-factor-band/choice.json`` (``python -m
granular_slip.analysis.elliptic_factor``: the band, the rule's choice, its check at dt 0.01), the fits of
the irregular grains (preset ``irregular-grains``) and of the whole ``letter`` campaign, and the
rolling-share readings of ``rolling_readings.json``. Returns Markdown.
"""
import json
import math
from pathlib import Path

from formatting import interval, number, percent
from granular_slip.analysis.elliptic_factor import (BAND_PRESET, CHECK_TOLERANCE_A, CHOICE, TARGET_RATIO, letter_fit,
                                                    ratio_interval)
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, campaign_rows, letter_agreement
from granular_slip.campaign import read_rows
from granular_slip.analysis.rolling_readings import ROLLING_READINGS

#: The presets whose rolling shares the page reads, beside the band.
ROLLING_PRESETS = (BAND_PRESET, "elliptic-factor-band-dt0.01", "irregular-grains")


def _fit_cells(entry):
    return (f"{number(entry['A'])} {interval(entry['A_ci'])}", f"{number(entry['B'])} {interval(entry['B_ci'])}")


def band_markdown(choice):
    """The band's table: per factor, the fit and its ratio to the regular A."""
    regular = choice["regular"]
    lines = ["| grain | runs fitted | A | B | A / A_regular |", "|---|---|---|---|---|",
             f"| regular (calibration) | {regular['n_points']} | " + " | ".join(_fit_cells(regular)) + " | 1 |"]
    for entry in choice["band"]:
        if entry["A"] is None:
            lines.append(f"| ef {number(entry['elliptic_factor'], 4)} | {entry['n_points']} | no law (fewer than 3 "
                         "runs) | | |")
            continue
        lines.append(f"| ef {number(entry['elliptic_factor'], 4)} | {entry['n_points']} | " + " | ".join(_fit_cells(entry))
                     + f" | {number(entry['ratio'])} {interval(entry['ratio_ci'])} |")
    return "\n".join(lines) + "\n"


def choice_markdown(choice):
    """The rule applied: the crossing, the full series, the choice, and its tests."""
    c = choice["choice"]
    entry = next(e for e in choice["band"] if e["elliptic_factor"] == c["elliptic_factor"])
    A_L, B_L = LETTER_SLIP_LAWS["elongated"]
    claims = c["claims"]
    agreement = letter_agreement("elongated", entry["A"], entry["B"])
    b_inside = entry["B_ci"][0] <= B_L <= entry["B_ci"][1]
    lines = [
        f"The band's ln A crosses the target ratio {number(TARGET_RATIO)} at elliptic factor "
        f"{number(choice['interpolated_factor'], 4)}; the full series runs at "
        f"{number(choice['full_series_factor'], 4)}. **The rule chooses elliptic factor "
        f"{number(c['elliptic_factor'], 4)}** ({c['how']}): A / A_regular = {number(c['ratio'])} "
        f"{interval(c['ratio_ci'])} against the letter's {number(TARGET_RATIO)} "
        f"({'inside' if c['holds_target'] else 'outside'} the interval, a miss of {number(c['miss'], 2)}).",
        "",
        "What the choice then predicts, the letter's claims as tests (under the letter's reading):",
        "",
        f"* B = {number(entry['B'])} {interval(entry['B_ci'])} against the letter's {number(B_L)}: "
        + ("within 0.05" if abs(entry["B"] - B_L) <= 0.05 else f"{number(entry['B'] - B_L, 2)} from it")
        + (", the letter's value inside the interval." if b_inside else ", the letter's value outside the interval."),
        f"* A = {number(entry['A'])} against the letter's {number(A_L)} ({percent(agreement['A_difference'])}), "
        + ("A and B within the letter's tolerance (15 %, 0.05): the letter's elongated law is reproduced."
           if agreement["reproduced"] else "not both within the letter's tolerance (15 %, 0.05)."),
        f"* v_rolling / v_sliding {interval(claims['rolling_over_sliding'], 2)} over the runs, against the "
        "letter's < 0.1.",
        f"* flow-rate excess over a Coulomb wall {percent(claims['flow_rate_excess'][0])} to "
        f"{percent(claims['flow_rate_excess'][1])}, against the letter's \"up to 50 %\".",
        f"* I_w at the wall {interval(claims['inertial_number'], 2)}, against the letter's 5e-3 to 0.15.",
    ]
    return "\n".join(lines) + "\n"


def check_markdown(choice, data_dir):
    """The chosen grain at dt sqrt(g/d) = 0.01."""
    check = choice["check"]
    if check["state"] == "not run":
        path = Path(data_dir) / "processed" / "elliptic-factor-band-dt0.01" / "runs.csv"
        done = len(read_rows(path)) if path.exists() else 0
        return (f"The check at dt √(g/d) = 0.01 (preset `elliptic-factor-band-dt0.01`) has {done} of its 8 runs: "
                "no law of the chosen grain yet (a fit needs three).\n")
    lines = ["| dt √(g/d) | grain | runs fitted | A | B |", "|---|---|---|---|---|"]
    c = choice["choice"]
    entry = next(e for e in choice["band"] if e["elliptic_factor"] == c["elliptic_factor"])
    lines.append(f"| 0.05 | ef {number(c['elliptic_factor'], 4)} | {entry['n_points']} | " + " | ".join(_fit_cells(entry)) + " |")
    lines.append(f"| 0.01 | ef {number(c['elliptic_factor'], 4)} | {check['elongated']['n_points']} | "
                 + " | ".join(_fit_cells(check["elongated"])) + " |")
    if "regular" not in check:
        return "\n".join(lines) + (f"\n\nWithout the regular law at dt 0.01 ({check['state']}), A of the grain moves by "
                                    f"{percent(check['A_change'])} and B by {number(check['B_change'], 2)}.\n")
    lines.append(f"| 0.05 | regular | {choice['regular']['n_points']} | " + " | ".join(_fit_cells(choice["regular"])) + " |")
    lines.append(f"| 0.01 | regular | {check['regular']['n_points']} | " + " | ".join(_fit_cells(check["regular"])) + " |")
    ratio_holds = abs(check["ratio_change"]) <= CHECK_TOLERANCE_A or (
        check["ratio_ci"][0] <= c["ratio"] <= check["ratio_ci"][1])
    regular_b = check["regular"]["B"] - choice["regular"]["B"]
    verdict = (f"The ratio at dt 0.01 is {number(check['ratio'])} {interval(check['ratio_ci'])}, "
               f"{percent(check['ratio_change'])} from the ratio at 0.05: the factor "
               + ("holds" if ratio_holds else "does not hold") + " at the converged step. B moves by "
               f"{number(check['B_change'], 2)} (the regular pentagons' by {number(regular_b, 2)}): ")
    verdict += ("within the letter's 0.05, so the law holds at the converged step." if check["holds"] else
                "beyond the letter's 0.05, so the letter's exponents hold at the letter-era step only.")
    return "\n".join(lines) + "\n\n" + verdict + "\n"


#: The beds of the irregular grains: (label, whether a run belongs to it by its name).
IRREGULAR_BEDS = (("vertex phase drawn per grain", lambda name: "_phaseRandom" in name and "_efs" not in name),
                  ("vertex phase and factor (±10 %) drawn per grain", lambda name: "_efs" in name))


def _claims_cells(fit):
    return (interval(fit["rolling_over_sliding"], 2), f"{percent(fit['flow_rate_excess'][1])}",
            interval(fit["inertial_number"], 2))


def irregular_markdown(data_dir, choice):
    """H10: the chosen factor with the vertex phase, and the factor, drawn per grain, beside the chosen grain."""
    rows = campaign_rows(data_dir, "irregular-grains") if (Path(data_dir) / "processed" / "irregular-grains"
                                                             / "runs.csv").exists() else []
    c = choice["choice"]
    chosen = next(e for e in choice["band"] if e["elliptic_factor"] == c["elliptic_factor"])
    regular = choice["regular"]
    lines = ["| bed | runs fitted | A | B | A / A_regular | v_rolling / v_sliding | flow-rate excess (max) | I_w |",
             "|---|---|---|---|---|---|---|---|",
             f"| one pentagon, vertex 0 on the major axis | {chosen['n_points']} | " + " | ".join(_fit_cells(chosen))
             + f" | {number(chosen['ratio'])} {interval(chosen['ratio_ci'])} | " + " | ".join(_claims_cells(c["claims"])) + " |"]
    verdicts = []
    for label, member in IRREGULAR_BEDS:
        fit = letter_fit(data_dir, "irregular-grains", [row for row in rows if member(row["name"])])
        if fit["A"] is None:
            lines.append(f"| {label} | {fit['n_points']} | no law yet (fewer than 3 runs) | | | | | |")
            continue
        ratio_ci = ratio_interval(fit["A"], fit["A_ci"], regular["A"], regular["A_ci"])
        lines.append(f"| {label} | {fit['n_points']} | " + " | ".join(_fit_cells(fit))
                     + f" | {number(fit['A'] / regular['A'])} {interval(ratio_ci)} | " + " | ".join(_claims_cells(fit)) + " |")
        matters = not ratio_ci[0] <= chosen["ratio"] <= ratio_ci[1] or abs(fit["B"] - chosen["B"]) > 0.05
        verdicts.append(f"{label}: irregularity {'matters' if matters else 'does not matter'} by the rule")
    return "\n".join(lines) + "\n" + ("\n" + "; ".join(verdicts) + ".\n" if verdicts else "")


def master_curve_markdown(data_dir, choice):
    """H11: the letter's fit over all its simulations (theta, H, g, rho_p and the mu_pw series of the
    ``letter`` campaign) against the fit of the mu_pw series alone, for the chosen grain."""
    path = Path(data_dir) / "processed" / "letter" / "runs.csv"
    if not path.exists():
        return "The `letter` campaign has no finished runs yet.\n"
    factor = choice["choice"]["elliptic_factor"]
    rows = [row for row in campaign_rows(data_dir, "letter")
            if row["shape"] == "elongated" and row["elliptic_factor"] == factor]
    series = [row for row in rows if (row["angle_deg"], row["height"], row["gravity"], row["density"])
              == (29.0, 30.0, 9.81, 1000.0)]
    others = len(rows) - len(series)
    lines = ["| fit | runs fitted | A | B | v_rolling / v_sliding | flow-rate excess (max) | I_w |",
             "|---|---|---|---|---|---|---|"]
    for label, chosen in (("the μ_pw series (θ 29°, H 30 d)", series),
                          (f"every simulation of the campaign ({others} more: θ, H, g, ρ_p)", rows)):
        fit = letter_fit(data_dir, "letter", chosen)
        if fit["A"] is None:
            lines.append(f"| {label} | {fit['n_points']} | no law | | | | |")
            continue
        lines.append(f"| {label} | {fit['n_points']} | " + " | ".join(_fit_cells(fit)) + " | "
                     + " | ".join(_claims_cells(fit)) + " |")
    return "\n".join(lines) + "\n"


def cost_markdown(data_dir):
    """The wall hours of each part (sums of runs.csv's wall_seconds, on the machine of bench/RESULTS.md)."""
    parts = (("the band and the full series", BAND_PRESET), ("the check at dt 0.01", "elliptic-factor-band-dt0.01"),
             ("the irregular grains", "irregular-grains"))
    cells = []
    for label, preset in parts:
        path = Path(data_dir) / "processed" / preset / "runs.csv"
        rows = read_rows(path) if path.exists() else []
        cells.append(f"{label} {number(sum(r['wall_seconds'] for r in rows) / 3600, 2)} core-hours ({len(rows)} runs)")
    return "Cost: " + "; ".join(cells) + ".\n"


def _cell_text(text):
    """A description as a Markdown table cell: no pipes or angle brackets."""
    return text.replace("<", "⟨").replace(">", "⟩").replace("|omega|", "abs(ω)").replace("omega", "ω")


def rolling_markdown(data_dir, choice):
    """H12: the rolling share under each reading of the letter's words, per grain and step (min–max over
    the runs whose run files were read)."""
    factor = choice["choice"]["elliptic_factor"]
    groups = {}
    for preset in ROLLING_PRESETS:
        path = Path(data_dir) / "processed" / preset / "rolling_readings.json"
        if not path.exists():
            continue
        step = "dt 0.01" if preset.endswith("dt0.01") else "dt 0.05"
        for name, run in json.loads(path.read_text()).items():
            if run["shape"] == "elongated" and run["elliptic_factor"] != factor:
                continue
            grain = "regular" if run["shape"] == "regular" else f"ef {number(factor, 4)}"
            if preset == "irregular-grains":
                grain += ", irregular"
            groups.setdefault(f"{grain}, {step}", []).append(run)
    if not groups:
        return "No rolling readings yet (`python -m granular_slip.analysis.rolling_readings PRESET`).\n"
    labels = sorted(groups)
    lines = ["| reading | " + " | ".join(f"{label} ({len(groups[label])} runs)" for label in labels) + " |",
             "|---|" + "---|" * len(labels)]
    for key, what in ROLLING_READINGS.items():
        cells = []
        for label in labels:
            ratios = [r["readings"][key]["ratio"] for r in groups[label] if math.isfinite(r["readings"][key]["ratio"])]
            cells.append(f"{number(min(ratios), 2)}–{number(max(ratios), 2)}" if ratios else "n/a")
        lines.append(f"| `{key}`: {_cell_text(what)} | " + " | ".join(cells) + " |")
    below = sum(r["readings"][key]["ratio"] < 0.1 for runs in groups.values() for r in runs for key in ROLLING_READINGS)
    return ("v_rolling / v_sliding, min–max over the runs, against the letter's < 0.1; readings below 0.1: "
            f"{below}.\n\n" + "\n".join(lines) + "\n")


def markdown(data_dir):
    """The generated Markdown of the page, from ``data_dir`` (the repository's ``data/``)."""
    path = Path(data_dir) / CHOICE
    if not path.exists():
        return "```{note}\nNo choice yet: `python -m granular_slip.analysis.elliptic_factor` writes it.\n```\n"
    choice = json.loads(path.read_text())
    return "\n".join([
        "## The band\n", band_markdown(choice),
        "## The choice\n", choice_markdown(choice),
        "## At the converged step\n", check_markdown(choice, data_dir),
        "## Irregular grains\n", irregular_markdown(data_dir, choice),
        "## The master curve of all the letter's simulations\n", master_curve_markdown(data_dir, choice),
        "## The rolling share\n", rolling_markdown(data_dir, choice),
        cost_markdown(data_dir),
    ])
