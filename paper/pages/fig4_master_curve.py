"""Fig. 4 of the page 'Results, figure by figure' (paper/results.md): the slip law of each shape
against the letter's, the wall inertial numbers, the base contacts at the Coulomb limit, and the
errors of the slip numbers."""
import math

import numpy as np

from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.analysis.fit import (CONFIDENCE, LETTER_SLIP_LAWS, LETTER_TOLERANCE_A, LETTER_TOLERANCE_B,
                                        letter_agreement)

from .shared import MIN_FIT_POINTS, SHAPES, chi2_text


def inertial_numbers(steady):
    """The wall inertial number of each steady, flowing run that has one."""
    return [row["inertial_number_wall"] for row in steady if math.isfinite(row["inertial_number_wall"])]


def variables(campaign):
    out = {}
    for shape in SHAPES:
        out.update(_fit_variables(campaign.table, shape))
    inertial = inertial_numbers(campaign.steady)
    out["inertial_min"] = number(min(inertial, default=None), 2)
    out["inertial_max"] = number(max(inertial, default=None), 2)
    out.update(_coulomb_limit_variables(campaign.steady))
    errors = [row["slip_number_sem"] / row["slip_number"] for row in campaign.steady
              if math.isfinite(row.get("slip_number_sem", math.nan)) and row["slip_number"] > 0]
    out["slip_error_median"] = percent(float(np.median(errors)) if errors else None)
    out["slip_error_range"] = (f"{percent(min(errors))} – {percent(max(errors))}" if errors else NOT_AVAILABLE)
    return out, {"fits": campaign.table}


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


def _fit_variables(table, shape):
    """Strings of our fit of one shape, and a sentence comparing it with the letter's."""
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    entry = table.get(shape)
    out = {f"letter_A_{shape}": number(letter_A), f"letter_B_{shape}": number(letter_B),
           f"n_fit_{shape}": str(entry["n_points"]) if entry else "0",
           f"n_excluded_{shape}": str(entry["n_excluded"]) if entry else "0"}
    if entry is None or entry["A"] is None:
        out.update({f"A_{shape}": NOT_AVAILABLE, f"B_{shape}": NOT_AVAILABLE, f"A_ci_{shape}": "",
                    f"B_ci_{shape}": "", f"chi2_{shape}": NOT_AVAILABLE,
                    f"fit_{shape}": f"no fit ({out[f'n_fit_{shape}']} steady, flowing runs; {MIN_FIT_POINTS} needed)",
                    f"verdict_{shape}": f"With {out[f'n_fit_{shape}']} steady, flowing runs of {shape} pentagons "
                                        f"({MIN_FIT_POINTS} are needed) there is no fit to compare with the "
                                        "letter's."})
        return out
    out.update({f"A_{shape}": number(entry["A"]), f"B_{shape}": number(entry["B"]),
                f"A_ci_{shape}": interval(entry["A_ci"]), f"B_ci_{shape}": interval(entry["B_ci"])})
    out[f"fit_{shape}"] = (f"A = {out[f'A_{shape}']} {out[f'A_ci_{shape}']}, "
                           f"B = {out[f'B_{shape}']} {out[f'B_ci_{shape}']}")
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
    out[f"verdict_{shape}"] = (f"For {shape} pentagons ({out[f'n_fit_{shape}']} runs), " + "; ".join(parts)
                               + f"; {aim}.")
    out[f"reproduced_{shape}"] = "yes" if agreement["reproduced"] else "no"
    out[f"chi2_{shape}"] = chi2_text(entry)
    return out
