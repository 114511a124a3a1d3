"""Fig. 4 of the page 'Results, figure by figure' (paper/results.md): the slip law of each shape
against the letter's, under the letter's reading and the package's, the wall inertial numbers, the
base contacts at the Coulomb limit, and the errors of the slip numbers."""
import math

import numpy as np

from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.analysis.fit import (CONFIDENCE, LETTER_SLIP_LAWS, LETTER_TOLERANCE_A, LETTER_TOLERANCE_B,
                                        letter_agreement)

from .shared import MIN_FIT_POINTS, SHAPES, chi2_text


def inertial_numbers(steady):
    """The wall inertial number of each steady, flowing run that has one."""
    return [row["inertial_number_wall"] for row in steady if math.isfinite(row["inertial_number_wall"])]


#: The suffix of the letter's reading's substitutions (``fit_elongated_letter_reading``, ...).
LETTER_READING = "_letter_reading"


def variables(campaign):
    out = {"reading_label_letter": campaign.letter_label}
    for shape in SHAPES:
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        out.update({f"letter_A_{shape}": number(letter_A), f"letter_B_{shape}": number(letter_B)})
        out.update(_fit_variables(campaign.table, shape, "", "the package's reading"))
        out.update(_fit_variables(campaign.letter_table or {}, shape, LETTER_READING, "the letter's reading"))
    inertial = inertial_numbers(campaign.steady)
    out["inertial_min"] = number(min(inertial, default=None), 2)
    out["inertial_max"] = number(max(inertial, default=None), 2)
    out.update(_coulomb_limit_variables(campaign.steady))
    errors = [row["slip_number_sem"] / row["slip_number"] for row in campaign.steady
              if math.isfinite(row.get("slip_number_sem", math.nan)) and row["slip_number"] > 0]
    out["slip_error_median"] = percent(float(np.median(errors)) if errors else None)
    out["slip_error_range"] = (f"{percent(min(errors))} – {percent(max(errors))}" if errors else NOT_AVAILABLE)
    return out, {"fits": campaign.table, "fits" + LETTER_READING: campaign.letter_table}


def files(campaign, strings):
    return {}


def _coulomb_limit_variables(steady):
    """The fraction of the base contact points at the Coulomb limit over the steady, flowing runs: its
    median and range, the range of r = μ_w/μ_pw they span, and how far the fraction lies from r."""
    at_limit = [(row["mu_w"] / row["mu_pw"], row["wall_sliding_fraction"]) for row in steady
                if math.isfinite(row.get("wall_sliding_fraction", math.nan))]
    if not at_limit:
        return {name: NOT_AVAILABLE for name in ("sliding_n", "sliding_fraction_median", "sliding_fraction_range",
                                                 "sliding_ratio_range", "sliding_minus_ratio_median",
                                                 "sliding_minus_ratio_range")}
    ratios, fractions = zip(*at_limit)
    offsets = [fraction - r for r, fraction in at_limit]
    return {"sliding_n": str(len(at_limit)),
            "sliding_fraction_median": number(float(np.median(fractions)), 2),
            "sliding_fraction_range": interval((min(fractions), max(fractions)), 2),
            "sliding_ratio_range": interval((min(ratios), max(ratios)), 2),
            "sliding_minus_ratio_median": f"{float(np.median(offsets)):+.2f}",
            "sliding_minus_ratio_range": f"[{min(offsets):+.2f}, {max(offsets):+.2f}]"}


def _fit_variables(table, shape, suffix, reading):
    """Strings of the fit of one shape under one reading (named with ``suffix``), and a sentence
    comparing it with the letter's law."""
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    entry = table.get(shape)
    n_fit, n_excluded = (str(entry["n_points"]), str(entry["n_excluded"])) if entry else ("0", "0")
    out = {f"n_fit_{shape}{suffix}": n_fit, f"n_excluded_{shape}{suffix}": n_excluded}
    if entry is None or entry["A"] is None:
        out.update({f"A_{shape}{suffix}": NOT_AVAILABLE, f"B_{shape}{suffix}": NOT_AVAILABLE,
                    f"A_ci_{shape}{suffix}": "", f"B_ci_{shape}{suffix}": "", f"chi2_{shape}{suffix}": NOT_AVAILABLE,
                    f"fit_{shape}{suffix}": f"no fit ({n_fit} steady, flowing runs; {MIN_FIT_POINTS} needed)",
                    f"verdict_{shape}{suffix}": f"Under {reading}, with {n_fit} fitted runs of {shape} pentagons "
                                                f"({MIN_FIT_POINTS} are needed) there is no fit to compare with the "
                                                "letter's."})
        return out
    A, B, A_ci, B_ci = number(entry["A"]), number(entry["B"]), interval(entry["A_ci"]), interval(entry["B_ci"])
    out.update({f"A_{shape}{suffix}": A, f"B_{shape}{suffix}": B, f"A_ci_{shape}{suffix}": A_ci,
                f"B_ci_{shape}{suffix}": B_ci, f"fit_{shape}{suffix}": f"A = {A} {A_ci}, B = {B} {B_ci}"})
    inside = [name for name, value, (low, high) in (("A", letter_A, entry["A_ci"]), ("B", letter_B, entry["B_ci"]))
              if low <= value <= high]
    outside = [name for name in ("A", "B") if name not in inside]
    level = percent(CONFIDENCE)
    if not outside:
        parts = [f"the letter's A and B lie inside our {level} intervals"]
    elif not inside:
        parts = [f"the letter's A and B lie outside our {level} intervals"]
    else:
        parts = [f"the letter's {inside[0]} lies inside our {level} interval", f"its {outside[0]} lies outside"]
    agreement = letter_agreement(shape, entry["A"], entry["B"])
    aim = (f"A is {agreement['A_difference']:+.0%} from the letter's and B {agreement['B_difference']:+.2f} "
           f"(aim: within {percent(LETTER_TOLERANCE_A)} and {LETTER_TOLERANCE_B:g}), so the letter's law is "
           + ("reproduced" if agreement["reproduced"] else "not reproduced"))
    out[f"verdict_{shape}{suffix}"] = (f"Under {reading}, for {shape} pentagons ({n_fit} runs), " + "; ".join(parts)
                                       + f"; {aim}.")
    out[f"reproduced_{shape}{suffix}"] = "yes" if agreement["reproduced"] else "no"
    out[f"chi2_{shape}{suffix}"] = chi2_text(entry)
    return out
