"""Fig. 3 of the letter: flow profiles at theta = 29 deg for several mu_pw, and the mean velocity against mu_pw.

Reads data/processed/<preset>/runs.csv and profiles/*.npz; writes
figures/out/fig3_profiles.png and .pdf. Runs: the preset's base case (shape,
elliptic factor, theta, H, g, rho_p), every mu_pw that has run; the footer names the
configured mu_pw and inclinations that have not. Panels: (a) v_x / sqrt(g d)
against y / d; (b) mean velocity <v_x> / sqrt(g d) against mu_pw (filled) and the
mean velocity of the same profile without its slip, <v_x> Q_no-slip / Q (open),
Q = integral of phi v_x dy, Q_no-slip = integral of phi (v_x - v_slip) dy;
(c) solid fraction; (d) rotation -omega sqrt(d / g) (clockwise positive, the
sense of rolling down the slope). Runs that are not steady and flowing: grey,
dashed, hollow. For ParaView (figures/vtk_out.py): each run's profiles as
figures/out/vtk/fig3_profiles/<name>.vtu, grouped by fig3_profiles.vtm.
"""
import math
import sys

import numpy as np
from matplotlib import colormaps
from matplotlib.ticker import MultipleLocator

import common
import paths
import vtk_out

STEM = "fig3_profiles"


def main():
    case = common.base_case()
    all_rows = common.runs()
    rows = common.matching(all_rows, shape=case["shape"], elliptic_factor=case["elliptic_factor"],
                           angle_deg=case["angle_deg"], height=case["height"], gravity=case["gravity"],
                           density=case["density"])
    rows = sorted(rows, key=lambda row: row["mu_pw"])
    figure = common.new_figure(height=3.6)
    (velocity, mean), (solid, spin) = figure.subplots(2, 2)
    frictions = sorted({row["mu_pw"] for row in rows})
    colours = colormaps["viridis"](np.linspace(0.0, 0.9, max(len(frictions), 1)))
    colour_of = dict(zip(frictions, colours))
    drawn = []
    for row in rows:
        profile = common.profiles(row)
        if profile is None:
            continue
        d = common.diameter(row)
        scale = math.sqrt(row["gravity"] * d)
        inside = common.in_bed(profile)
        drawn.append((row, profile, inside))
        height = profile["y"][inside] / d
        steady = common.is_steady(row)
        style = dict(common.STEADY_LINE if steady else common.EXCLUDED_LINE, color=colour_of[row["mu_pw"]])
        label = rf"$\mu_{{pw}}$ = {row['mu_pw']:g}" + ("" if steady else common.EXCLUDED_MARK)
        velocity.plot(profile["velocity"][inside, 0] / scale, height, label=label, **style)
        solid.plot(profile["solid_fraction"][inside], height, **style)
        spin.plot(-profile["omega"][inside] * d / scale, height, **style)
    _mean_velocity(mean, rows)
    velocity.set_xlabel(r"$v_x / \sqrt{g d_p}$")
    solid.set_xlabel(r"solid fraction $\phi$")
    spin.set_xlabel(r"$-\omega \sqrt{d_p / g}$")
    for axis in (velocity, solid, spin):
        axis.set_ylabel(r"$y / d_p$")
    if rows:
        figure.legend(*velocity.get_legend_handles_labels(), loc="outside upper center", ncol=3)
    what = (rf"theta = {case['angle_deg']:g} deg, {case['shape']} ef {case['elliptic_factor']:g}, "
            f"H = {case['height']:g} d, {len(rows)} runs shown")
    frictions, angles = common.not_run_text(all_rows, ("mu_pw",)), common.not_run_text(all_rows, ("angle_deg",))
    what += f"; the preset's {frictions} not run yet" if frictions else ""
    what += f"; other inclinations not run yet: {angles} (Fig. 2)" if angles else ""
    common.annotate(figure, all_rows, what + common.EXCLUDED_NOTE)
    common.save(figure, STEM)
    vtk_out.profile_lines(paths.VTK_OUT / STEM, drawn)
    return 0


def _mean_velocity(axis, rows):
    """Mean velocity and its no-slip counterpart against mu_pw."""
    for steady in (True, False):
        chosen = [row for row in rows if common.is_steady(row) == steady and row["flow_rate"] != 0]
        if not chosen:
            continue
        mu_pw = np.array([row["mu_pw"] for row in chosen])
        scale = np.array([math.sqrt(row["gravity"] * common.diameter(row)) for row in chosen])
        measured = np.array([row["mean_velocity"] for row in chosen]) / scale
        no_slip = measured * np.array([row["flow_rate_no_slip"] / row["flow_rate"] for row in chosen])
        if steady:
            axis.plot(mu_pw, measured, "o-", color="black", label="measured")
            axis.plot(mu_pw, no_slip, "s--", color="black", mfc="none", label="no slip at the wall")
        else:
            axis.plot(mu_pw, measured, "o", label="measured" + common.EXCLUDED_MARK, **common.EXCLUDED_STYLE)
            axis.plot(mu_pw, no_slip, "s", label="no slip" + common.EXCLUDED_MARK, **common.EXCLUDED_STYLE)
    axis.set_xlabel(r"$\mu_{pw}$")
    axis.set_ylabel(r"$\langle v_x \rangle / \sqrt{g d_p}$")
    axis.xaxis.set_major_locator(MultipleLocator(0.1))
    if rows:  # the points fall from upper left to lower right: the legend goes above them
        axis.legend(loc="upper right", fontsize=5, handlelength=2.5)


if __name__ == "__main__":
    sys.exit(main())
