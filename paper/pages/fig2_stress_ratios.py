"""Fig. 2 of the page 'Results, figure by figure' (paper/results.md): the stress ratios near the
wall, the momentum balance, the sampling error of the profile stresses, and the inclinations drawn."""
import numpy as np

import common
import paths
from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.analysis.fit import CHI2_QUANTILE, chi_square_bound, partition_runs
from granular_slip.analysis.scaling import diameter
from granular_slip.analysis.stress_balance import wall_slab_balance

from .shared import NEAR_WALL


def variables(campaign):
    balance = [row["momentum_balance_error"] for row in campaign.steady]
    out = {"momentum_balance_max": percent(max(balance, default=None))}
    raw = {}
    for name, values in _profile_band_means(campaign.steady, ("syy_over_sxx", "sxy_over_syx")).items():
        out[f"{name}_median"] = number(float(np.median(values)) if values else None)
        out[f"{name}_range"] = interval((min(values), max(values)) if values else None)
        raw[name] = values
    out.update(_profile_error_variables(campaign.rows))
    out.update(_angle_variables(campaign.rows, campaign.base))
    return out, raw


def _angle_variables(rows, base):
    """The inclinations of Fig. 2's runs (the base case but θ) that have run and those that have not."""
    others = {key: value for key, value in base.items() if key != "angle_deg"}
    run = sorted({row["angle_deg"] for row in common.matching(rows, **others)})
    not_run = common.not_run(rows, "angle_deg", **others)
    return {"angles_run": common.values_text("angle_deg", run) if run else "none",
            "angles_not_run": common.values_text("angle_deg", not_run) if not_run else "none"}


def files(campaign, strings):
    return {}


def _profile_band_means(rows, names):
    """Per run, the mean of each named profile over the slabs whose centres lie in NEAR_WALL."""
    means = {name: [] for name in names}
    for row in rows:
        path = paths.profile_npz(row["name"])
        if not path.exists():
            continue
        with np.load(path) as data:
            y = data["y"] / diameter(row)
            band = (y >= NEAR_WALL[0]) & (y <= NEAR_WALL[1])
            for name in names:
                values = data[name][band]
                values = values[np.isfinite(values)]
                if values.size:
                    means[name].append(float(np.mean(values)))
    return means


def _profile_error_variables(rows):
    """The profiles' batch-means errors over the independent steady runs (partition_runs), and
    sigma_yy of the wall slab against the weight above it (analysis.stress_balance), with a verdict:
    is the scatter of the wall stress its sampling error (chi^2 per run below analysis.fit.chi_square_bound)?"""
    stress_errors, ratio_errors, balances = [], [], []
    for row in partition_runs(rows)[0]:
        profile = common.profiles(row)
        if profile is None or "stress_sem" not in profile:
            continue
        bed = common.in_bed(profile)
        stress_errors.append(float(np.median(profile["stress_sem"][bed, 1, 1] / profile["stress"][bed, 1, 1])))
        ratio_errors.append(float(np.nanmedian(profile["syy_over_sxx_sem"][bed])))
        balances.append(wall_slab_balance(profile, row["density"], row["gravity"], row["angle_deg"]))
    if not balances:
        return {name: NOT_AVAILABLE for name in ("profile_stress_error_median", "syy_over_sxx_error_median",
                                                 "wall_slab_n", "wall_slab_ratio_range", "wall_slab_residual_range",
                                                 "wall_slab_chi2", "wall_slab_verdict")}
    residuals = [b.residual for b in balances]
    chi2 = float(np.mean(np.square(residuals)))
    bound = chi_square_bound(len(residuals))
    verdict = ("That is within the sampling error: the profile stresses carry the weight, and their scatter is "
               "the sampling of single-step forces" if chi2 <= bound else
               "That is beyond the sampling error: the profile stresses miss the weight by more than sampling "
               "explains")
    return {"profile_stress_error_median": percent(float(np.median(stress_errors))),
            "syy_over_sxx_error_median": number(float(np.median(ratio_errors)), 2),
            "wall_slab_n": str(len(balances)),
            "wall_slab_ratio_range": interval((min(b.ratio for b in balances), max(b.ratio for b in balances))),
            "wall_slab_residual_range": f"{min(residuals):+.1f} to {max(residuals):+.1f}",
            "wall_slab_chi2": f"{number(chi2, 2)}, the {percent(CHI2_QUANTILE)} bound {number(bound, 2)}",
            "wall_slab_verdict": verdict}
