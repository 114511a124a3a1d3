"""The gravity and density scaling of the letter: runs at other g and rho_p against the base case.

Reads data/processed/<preset>/runs.csv and profiles/*.npz; writes
figures/out/scaling_collapse.png and .pdf. Runs: the preset's base case and
every run that differs from it only in g or rho_p
(granular_slip.analysis.scaling). In units of d_p, sqrt(d_p / g) and rho_p
they should fall on one curve up to the run-to-run scatter of a chaotic flow.
Panels: (a) v_x / sqrt(g d) against y / d; (b) sigma_yy / (rho_p g d) against
y / d, shaded by its batch-means error (profiles stress_sem), with the base case's weight above
each height, cos(theta) times the integral of phi (the
momentum balance of a steady, fully developed flow); (c) the
dimensionless wall quantities of each run divided by the base case's, the slip number's with
one standard error of the ratio (both runs' batch-means errors, runs.csv slip_number_sem).
"""
import math
import sys

import numpy as np

import common
from granular_slip.analysis.scaling import WALL_DIMENSIONS, dimensionless_wall, scaling_family

STEM = "scaling_collapse"
LABELS = {"slip_number": r"$v_{slip}/(\dot\gamma_w d)$", "v_slip": r"$v_{slip}/\sqrt{gd}$",
          "gamma_dot_wall": r"$\dot\gamma_w\sqrt{d/g}$", "inertial_number_wall": r"$I_w$", "mu_w": r"$\mu_w$",
          "pressure_wall": r"$\sigma_w/(\rho_p g d)$"}


def main():
    case = common.base_case()
    all_rows = common.runs()
    base, others = scaling_family(all_rows, case)
    figure = common.new_figure(width=6.9, height=2.7)
    velocity, normal, wall = figure.subplots(1, 3)
    for k, row in enumerate(([base] if base else []) + others):
        profile = common.profiles(row)
        if profile is None:
            continue
        d, g, rho = common.diameter(row), row["gravity"], row["density"]
        inside = common.in_bed(profile)
        height = profile["y"][inside] / d
        steady = common.is_steady(row)
        style = dict(common.STEADY_LINE if steady else common.EXCLUDED_LINE, color=f"C{k}")
        label = f"g = {g:g} m/s², ρ_p = {rho:g} kg/m³" + ("" if steady else common.EXCLUDED_MARK)
        velocity.plot(profile["velocity"][inside, 0] / math.sqrt(g * d), height, label=label, **style)
        sigma, error = profile["stress"][inside, 1, 1] / (rho * g * d), profile["stress_sem"][inside, 1, 1] / (rho * g * d)
        normal.plot(sigma, height, **style)
        normal.fill_betweenx(height, sigma - error, sigma + error, color=style["color"], alpha=0.2, linewidth=0)
    if base is not None and common.profiles(base) is not None:
        profile = common.profiles(base)
        y, phi = profile["y"] / common.diameter(base), profile["solid_fraction"]
        # the weight of the grains above each slab centre: cos(theta) * integral of phi from y to the top
        above = np.cumsum((phi * np.gradient(y))[::-1])[::-1] - 0.5 * phi * np.gradient(y)
        normal.plot(math.cos(math.radians(case["angle_deg"])) * above, y, ":", color="black", linewidth=0.7,
                    label="weight above")
        normal.legend(loc="upper right")
    if base is not None and others:
        _wall_ratios(wall, base, others)
    velocity.set_xlabel(r"$v_x / \sqrt{g d_p}$")
    normal.set_xlabel(r"$\sigma_{yy} / (\rho_p g d_p)$")
    for axis in (velocity, normal):
        axis.set_ylabel(r"$y / d_p$")
    if base or others:
        figure.legend(*velocity.get_legend_handles_labels(), loc="outside upper center", ncol=3)
    what = (f"base case and {len(others)} runs at other g or rho_p" if others
            else "no run at another g or rho_p in this preset yet")
    common.annotate(figure, all_rows, what + common.EXCLUDED_NOTE)
    common.save(figure, STEM)
    return 0


def _wall_ratios(axis, base, others):
    """Each run's dimensionless wall quantities divided by the base case's, one group per quantity."""
    reference = dimensionless_wall(base)
    width = 0.8 / len(others)
    for k, row in enumerate(others):
        values = dimensionless_wall(row)
        ratios = [values[key] / reference[key] for key in WALL_DIMENSIONS]
        style = {} if common.is_steady(row) else {"hatch": "///", "fill": False}
        positions = np.arange(len(WALL_DIMENSIONS)) + (k - (len(others) - 1) / 2) * width
        axis.bar(positions, ratios, width, color=f"C{k + 1}", edgecolor=f"C{k + 1}", **style)
        slip = list(WALL_DIMENSIONS).index("slip_number")
        axis.errorbar(positions[slip], ratios[slip], yerr=_slip_ratio_error(row, base) * ratios[slip], color="black",
                      elinewidth=0.6, capsize=1.5)
    axis.axhline(1.0, color="black", linewidth=0.5)
    axis.set_xticks(np.arange(len(WALL_DIMENSIONS)), [LABELS[key] for key in WALL_DIMENSIONS], rotation=35,
                    fontsize=5)
    axis.set_ylabel("run / base case")


def _slip_ratio_error(row, base):
    """Relative standard error of a run's slip number over the base case's (both batch-means
    errors, independent runs; 0 when a row has none)."""
    relative = [r.get("slip_number_sem", math.nan) / r["slip_number"] for r in (row, base)]
    return math.hypot(*relative) if all(math.isfinite(x) for x in relative) else 0.0


if __name__ == "__main__":
    sys.exit(main())
