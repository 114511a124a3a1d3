"""What differs by construction, on the page 'The letter against us' (paper/comparison.md): the slip
law refitted under other definitions of the wall shear rate (shear_definitions.md) and by other
least-squares estimators (estimators.md)."""
import math

import numpy as np

import paths
from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.analysis.fit import (LETTER_SLIP_LAWS, LETTER_TOLERANCE_A, LETTER_TOLERANCE_B, fit_slip_law,
                                        letter_agreement, partition_runs, reduced_chi_square, wall_ratio)
from granular_slip.analysis.scaling import diameter
from granular_slip.analysis.shear import SHEAR_RATE_DEFINITIONS, wall_shear_rates
from granular_slip.sampling import SHEAR_RATE_BAND

from .shared import MIN_FIT_POINTS


def variables(campaign):
    return {}, {}


def files(campaign, strings):
    factor = campaign.base["elliptic_factor"]
    return {"shear_definitions.md": shear_definitions_markdown(campaign.rows, factor),
            "estimators.md": estimators_markdown(campaign.rows, factor)}


def shear_definitions_markdown(rows, base_factor):
    """A and B of each shape's fitted runs under each definition of the wall shear rate
    (:func:`granular_slip.analysis.shear.wall_shear_rates`), from their committed profiles, and
    under which of them the letter's law is reproduced (:func:`granular_slip.analysis.fit.letter_agreement`)."""
    names = [*SHEAR_RATE_DEFINITIONS, "depth average"]
    bands = {name: f"slab centres in [{number(low)} d, {number(high)} d]" for name, (low, high)
             in SHEAR_RATE_DEFINITIONS.items()}
    bands["depth average"] = "(v<sub>x</sub>(h) − v<sub>slip</sub>)/h, h the free surface"
    lines = ["| shape | γ̇<sub>w</sub> | definition | runs | A | B | median γ̇<sub>w</sub> / ours |", "|" + "---|" * 7]
    reproduced = []
    for shape, factor in (("elongated", base_factor), ("regular", 1.0)):
        fitted = [row for row in partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
                  if paths.profile_npz(row["name"]).exists()]
        if len(fitted) < MIN_FIT_POINTS:
            continue
        rates = []
        for row in fitted:
            with np.load(paths.profile_npz(row["name"])) as data:
                rates.append(wall_shear_rates(data["y"], data["velocity"][:, 0], data["solid_fraction"],
                                              row["v_slip"], diameter(row)))
        ratios = [wall_ratio(row) for row in fitted]
        for name in names:
            slips = [row["v_slip"] / (rate[name] * diameter(row)) for row, rate in zip(fitted, rates)]
            fit = fit_slip_law(ratios, slips)
            relative = np.median([rate[name] / row["gamma_dot_wall"] for row, rate in zip(fitted, rates)])
            label = f"{name} (ours)" if SHEAR_RATE_DEFINITIONS.get(name) == SHEAR_RATE_BAND else name
            if letter_agreement(shape, fit.A, fit.B)["reproduced"]:
                reproduced.append(f"{shape}, {name}")
            lines.append(f"| {shape} | {label} | {bands[name]} | {len(fitted)} | {number(fit.A)} {interval(fit.A_ci)} "
                         f"| {number(fit.B)} {interval(fit.B_ci)} | {number(relative)} |")
    if len(lines) == 2:
        return "```{note}\nNo shape has three fitted runs with profiles.\n```\n"
    verdict = (f"The letter's law (A within {percent(LETTER_TOLERANCE_A)}, B within {LETTER_TOLERANCE_B:g}) is "
               + (f"reproduced under: {'; '.join(reproduced)}." if reproduced else
                  "reproduced under none of these definitions: the choice moves A and B, but not to the letter's."))
    return ("\n".join(lines) + "\n\nLayer k is the slab between (k − 1) d and k d above the base. " + verdict + "\n")


def estimators_markdown(rows, base_factor):
    """A and B of each shape's fitted runs by three least-squares estimators: on y (ours), on log y,
    and on y weighted by the runs' batch-means errors; with each one's chi^2 per degree of freedom."""
    lines, notes = ["| shape | least squares | runs | A | B | χ² per degree of freedom |", "|" + "---|" * 6], []
    for shape, factor in (("elongated", base_factor), ("regular", 1.0)):
        fitted = partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
        if len(fitted) < MIN_FIT_POINTS:
            continue
        errors = [row.get("slip_number_sem", math.nan) for row in fitted]
        estimators = [("on y, unweighted (ours)", {}), ("on log y", {"log_space": True})]
        if all(math.isfinite(error) and error > 0 for error in errors):
            estimators.append(("on y, weighted by 1/σ²", {"errors": errors}))
        spans = []
        for label, options in estimators:
            fit = fit_slip_law([wall_ratio(row) for row in fitted], [row["slip_number"] for row in fitted], **options)
            chi2 = reduced_chi_square(fitted, fit.A, fit.B)
            lines.append(f"| {shape} | {label} | {len(fitted)} | {number(fit.A)} {interval(fit.A_ci)} "
                         f"| {number(fit.B)} {interval(fit.B_ci)} | {NOT_AVAILABLE if chi2 is None else number(chi2)} |")
            spans.append((fit.A, fit.B))
        (A_low, A_high), (B_low, B_high) = [(min(v), max(v)) for v in zip(*spans)]
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        notes.append(f"{shape}: A spans {number(A_low)}–{number(A_high)} and B {number(B_low)}–{number(B_high)} "
                     f"over the estimators; the letter's A = {number(letter_A)} is {number(letter_A / A_high, 2)}× "
                     f"the largest, and its B = {number(letter_B)} "
                     + (f"lies {B_low - letter_B:.2f} below the smallest." if letter_B < B_low else
                        f"lies {letter_B - B_high:.2f} above the largest." if letter_B > B_high else
                        "lies inside the span."))
    if len(lines) == 2:
        return "```{note}\nNo shape has three fitted runs.\n```\n"
    return "\n".join(lines) + "\n\n" + " ".join(notes) + "\n"
