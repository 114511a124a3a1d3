"""The section 'One master curve across θ, H, g and ρ_p?' of the page 'Results, figure by figure'
(paper/results.md): each run of the base grain at another θ, H, g or ρ_p against the fit
(variations.md), the summary the comparison table gives of it, and the variations not run yet."""
import math

import numpy as np
import scipy.stats

import common
from formatting import number
from granular_slip.analysis.fit import normalized_residuals, partition_runs, slip_law, wall_ratio
from granular_slip.campaign import run_label, run_order
from granular_slip.chute_run import SLIP_BATCHES

from .shared import with_error


def variables(campaign):
    out = _collapse_variables(campaign.rows, campaign.base, campaign.table)
    out["variations_not_run"] = _not_run(campaign.rows)
    return out, {}


def _not_run(rows):
    """The θ, H, g and ρ_p of the base case the preset configures that have not run, "θ = 26, 27°; H = 40 d"."""
    return common.not_run_text(rows, ("angle_deg", "height", "gravity", "density")) or "none"


def files(campaign, strings):
    return {"variations.md": variations_markdown(campaign.rows, campaign.base, campaign.table)}


def _master_curve_residuals(rows, base, table):
    """The fitted runs of the base grain against its fit: ``(varied, alone)``, lists of
    ``(row, relative residual, residual in standard errors of the row's slip number)``, ``varied``
    for the runs that differ from the base case in more than μ_pw, ``alone`` for the μ_pw series;
    None without a fit of the base grain."""
    entry = table.get(base["shape"])
    if entry is None or entry["A"] is None:
        return None
    varied, alone = [], []
    fitted = partition_runs(rows, shape=base["shape"], elliptic_factor=base["elliptic_factor"])[0]
    for row, z in zip(fitted, normalized_residuals(fitted, entry["A"], entry["B"])):
        item = (row, row["slip_number"] / slip_law(wall_ratio(row), entry["A"], entry["B"]) - 1, float(z))
        differs = any(row[column] != base[column] for column in ("angle_deg", "height", "gravity", "density"))
        (varied if differs else alone).append(item)
    return sorted(varied, key=lambda item: run_order(item[0])), alone


def _rms(values):
    return math.sqrt(np.mean(np.square(values)))


def _collapse_variables(rows, base, table):
    """The table row's summary of :func:`_master_curve_residuals`: the range, median and rms of the
    varied runs' residuals in standard errors, the largest named, beside the rms of the μ_pw series."""
    residuals = _master_curve_residuals(rows, base, table)
    if residuals is None:
        return {"collapse": "no fit of the base grain"}
    if not residuals[0]:
        return {"collapse": "no fitted run at another θ, H, g or ρ<sub>p</sub>"}
    varied, alone = residuals
    z, series = [value for _, _, value in varied], [value for _, _, value in alone]
    largest = max(varied, key=lambda item: abs(item[2]))[0]
    return {"collapse": (f"{len(varied)} runs at another θ, H, g or ρ<sub>p</sub>: residual from the fit "
                         f"{min(z):+.1f} to {max(z):+.1f} standard errors, median {float(np.median(z)):+.1f}, rms "
                         f"{_rms(z):.1f} (largest: {run_label(largest, base).split(', ', 1)[1]}); the "
                         f"{len(alone)} runs of the μ<sub>pw</sub> series: rms {_rms(series):.1f}")}


def variations_markdown(rows, base, table):
    """Do the runs at other θ, H, g and ρ_p fall on the master curve of the base grain? Each fitted run
    of the base shape and factor that differs from the base case in more than μ_pw, beside the fit's
    value at its r, and the scatter of the μ_pw runs about the same fit for scale."""
    residuals = _master_curve_residuals(rows, base, table)
    if residuals is None:
        return "```{note}\nNo fit of the base grain.\n```\n"
    varied, alone = residuals
    if not varied:
        return "```{note}\nNo fitted run of the base grain at another θ, H, g or ρ_p.\n```\n"
    entry = table[base["shape"]]
    lines = ["| run | r = μ<sub>w</sub>/μ<sub>pw</sub> | v<sub>slip</sub>/(γ̇<sub>w</sub> d) | fit at r "
             "| relative residual | residual / standard error |", "|---|---|---|---|---|---|"]
    for row, relative, z in varied:
        ratio = wall_ratio(row)
        lines.append(f"| {run_label(row, base)} | {number(ratio)} | {with_error(row)} "
                     f"| {number(slip_law(ratio, entry['A'], entry['B']))} | {relative:+.0%} | {z:+.1f} |")
    series, z = [relative for _, relative, _ in alone], [z for _, _, z in alone]
    scale = (f"The {len(series)} runs that vary only μ<sub>pw</sub> scatter about the same fit by "
             f"{min(series):+.0%} to {max(series):+.0%} (rms {_rms(series):.0%}), "
             f"{min(z):+.1f} to {max(z):+.1f} standard errors (rms {_rms(z):.1f}). If the fitted form held and "
             f"the errors were the whole scatter, each residual in standard errors would be a t with "
             f"{SLIP_BATCHES - 1} degrees of freedom (the errors are estimates from {SLIP_BATCHES} batches): rms "
             f"{math.sqrt((SLIP_BATCHES - 1) / (SLIP_BATCHES - 3)):.1f}, beyond "
             f"±{scipy.stats.t.ppf(0.975, SLIP_BATCHES - 1):.1f} in 5 % of runs and beyond "
             f"±{scipy.stats.t.ppf(0.995, SLIP_BATCHES - 1):.1f} in 1 %.")
    return (f"Fit: the {base['shape']} grain's ({len(varied) + len(alone)} runs, the ones below included).\n\n"
            + "\n".join(lines) + "\n\n" + scale + "\n")
