"""Fig. 2 of the letter: profiles of the stress ratios for mu_pw = 0.8, one curve per inclination.

Reads data/processed/<preset>/runs.csv and profiles/*.npz; writes
figures/out/fig2_stress_ratios.png and .pdf. Panels: |sigma_xy / sigma_yy|,
|mu*| = |tau / p|, sigma_xy / sigma_yx, sigma_yy / sigma_xx against y / d_p, for
the runs of the preset's base case (shape, elliptic factor, H, g, rho_p) at
mu_pw = 0.8, whichever of its inclinations have run (the footer names those that
have not). With compression positive and flow along +x, sigma_xy < 0: the first
two are drawn as magnitudes, as in the letter. Dotted: tan theta
(first two panels) and 1 (last two). Shaded: plus or minus the profiles' batch-means
error (<name>_sem, granular_slip.chute_run.summarize). Runs that are not steady
and flowing are drawn grey and dashed. For ParaView (figures/vtk_out.py): each run's profiles as
figures/out/vtk/fig2_stress_ratios/<name>.vtu, grouped by fig2_stress_ratios.vtm.
"""
import math
import sys

import numpy as np

import common
import paths
import vtk_out

STEM = "fig2_stress_ratios"
#: (profile name, axis label, drawn as magnitude, reference line: "tan" or 1).
PANELS = (
    ("sxy_over_syy", r"$|\sigma_{xy}/\sigma_{yy}|$", True, "tan"),
    ("mu_star", r"$|\mu^*| = |\tau/p|$", True, "tan"),
    ("sxy_over_syx", r"$\sigma_{xy}/\sigma_{yx}$", False, 1.0),
    ("syy_over_sxx", r"$\sigma_{yy}/\sigma_{xx}$", False, 1.0),
)


def main():
    case = common.base_case()
    rows = common.matching(common.runs(), shape=case["shape"], elliptic_factor=case["elliptic_factor"],
                           mu_pw=case["mu_pw"], height=case["height"], gravity=case["gravity"],
                           density=case["density"])
    rows = sorted(rows, key=lambda row: row["angle_deg"])
    figure = common.new_figure(height=3.4)
    axes = figure.subplots(2, 2, sharey=True).ravel()
    colours = {angle: f"C{k}" for k, angle in enumerate(sorted({row["angle_deg"] for row in rows}))}
    missing = 0
    drawn = []
    for row in rows:
        profile = common.profiles(row)
        if profile is None:
            missing += 1
            continue
        d = common.diameter(row)
        inside = common.in_bed(profile)
        drawn.append((row, profile, inside))
        height = profile["y"][inside] / d
        steady = common.is_steady(row)
        style = dict(common.STEADY_LINE if steady else common.EXCLUDED_LINE, color=colours[row["angle_deg"]])
        label = rf"$\theta$ = {row['angle_deg']:g}°" + ("" if steady else common.EXCLUDED_MARK)
        for axis, (name, _, magnitude, reference) in zip(axes, PANELS):
            values = np.abs(profile[name][inside]) if magnitude else profile[name][inside]
            axis.plot(values, height, label=label, **style)
            error = profile[f"{name}_sem"][inside]
            axis.fill_betweenx(height, values - error, values + error, color=style["color"], alpha=0.2, linewidth=0)
            if reference == "tan":
                axis.axvline(math.tan(math.radians(row["angle_deg"])), linestyle=":", linewidth=0.7,
                             color=style["color"])
    for axis, (_, label, _, reference) in zip(axes, PANELS):
        if reference != "tan":
            axis.axvline(reference, linestyle=":", linewidth=0.7, color="black")
        axis.set_xlabel(label)
    for axis in axes[::2]:
        axis.set_ylabel(r"$y / d_p$")
    if rows:
        figure.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=3)
    else:
        figure.suptitle("no runs of the base case yet")
    what = (f"mu_pw = {case['mu_pw']:g}, {case['shape']} ef {case['elliptic_factor']:g}, H = {case['height']:g} d, "
            f"{len(rows)} runs shown")
    others = {key: value for key, value in case.items() if key != "angle_deg"}
    not_run = common.not_run(common.runs(), "angle_deg", **others)
    what += f", {missing} without profiles" if missing else ""
    what += f"; the preset's {common.values_text('angle_deg', not_run)} not run yet" if not_run else ""
    common.annotate(figure, common.runs(), what + common.EXCLUDED_NOTE)
    common.save(figure, STEM)
    vtk_out.profile_lines(paths.VTK_OUT / STEM, drawn)
    return 0


if __name__ == "__main__":
    sys.exit(main())
