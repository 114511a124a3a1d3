"""Fig. 4 of the letter: the master curve v_slip / (gamma_dot_w d_p) against mu_w / mu_pw.

Reads data/processed/<preset>/runs.csv; writes figures/out/fig4_master_curve.png
and .pdf. Filled symbols: elongated pentagons (one symbol per elliptic factor),
open: regular pentagons; hollow grey: runs left out of the fits (not steady,
not flowing, or outside 0 < mu_w / mu_pw < 1), drawn where they can be. Solid
lines: our fits A (r / (1 - r))^B (granular_slip.analysis.fit.fit_table, 95 %
bootstrap intervals in the legend); dashed: the letter's A = 2.2, B = 0.42
(elongated) and A = 4.23, B = 0.33 (regular). Lower panel: relative residuals
of the fitted points. Error bars: one standard error of each run's slip number
by batch means (runs.csv ``slip_number_sem``; the fits do not weight by it). For ParaView
(figures/vtk_out.py): figures/out/vtk/fig4_master_curve.vtu, the fitted runs as points at
(mu_w / mu_pw, slip number) with ``mu_w_over_mu_pw`` and every numeric runs.csv column.
"""
import math
import sys

import numpy as np

import common
import paths
import vtk_out
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, SAME_TRAJECTORY, fit_table, partition_runs, slip_law, wall_ratio

STEM = "fig4_master_curve"
COLOURS = {"elongated": "C0", "regular": "C3"}
#: Symbols of the elongated elliptic factors, the preset's base factor first.
ELONGATED_MARKERS = ("o", "s", "^", "D", "v")
EXCLUDED_MARKERS = {"elongated": "D", "regular": "s"}
#: The lower end of the slip-number axis, as a fraction of the lowest point drawn.
BELOW_LOWEST_POINT = 0.2


def main():
    rows = common.runs()
    table = fit_table(paths.DATA, paths.preset())
    figure = common.new_figure(height=3.9)
    curve, residual = figure.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": (3, 1)})
    ratio = np.linspace(0.005, 0.995, 400)
    hidden = twins = 0
    drawn = []  # slip numbers of every point drawn, for the axis range
    fitted_rows = []
    for shape in ("elongated", "regular"):
        colour = COLOURS[shape]
        groups = _groups(table, shape)
        for (key, entry), marker in zip(groups, ELONGATED_MARKERS if shape == "elongated" else ("o",)):
            fitted = partition_runs(rows, shape=shape, elliptic_factor=entry["elliptic_factor"])[0]
            fitted_rows += [{**row, "mu_w_over_mu_pw": wall_ratio(row)} for row in fitted]
            x = np.array([wall_ratio(row) for row in fitted])
            y = np.array([row["slip_number"] for row in fitted])
            error = np.array([row.get("slip_number_sem", math.nan) for row in fitted], dtype=float)
            face = colour if shape == "elongated" else "none"
            name = shape if shape == "regular" else f"elongated ef {entry['elliptic_factor']:g}"
            curve.errorbar(x, y, yerr=error, fmt=marker, color=colour, mfc=face, elinewidth=0.5, capsize=0,
                           label=f"{name} ({len(x)} runs)")
            drawn.extend(y)
            if entry["A"] is None:
                continue
            main_fit = key == shape
            curve.plot(ratio, slip_law(ratio, entry["A"], entry["B"]), "-" if main_fit else ":", color=colour,
                       linewidth=1.0 if main_fit else 0.7, label=_fit_label(entry, main_fit))
            fit = slip_law(x, entry["A"], entry["B"])
            residual.errorbar(x, (y - fit) / fit, yerr=error / fit, fmt=marker, color=colour, mfc=face,
                              elinewidth=0.5, capsize=0)
        A, B = LETTER_SLIP_LAWS[shape]
        curve.plot(ratio, slip_law(ratio, A, B), "--", color=colour, linewidth=0.8,
                   label=f"letter: A={A:g} B={B:g}")
        left_out = partition_runs(rows, shape=shape)[1]
        excluded = [row for row, reason in left_out if not reason.startswith(SAME_TRAJECTORY)]
        twins += len(left_out) - len(excluded)
        x = np.array([wall_ratio(row) for row in excluded])
        y = np.array([row["slip_number"] for row in excluded])
        drawable = np.isfinite(x) & np.isfinite(y) & (y > 0)
        hidden += int(np.count_nonzero(~drawable))
        if excluded:
            curve.plot(x[drawable], y[drawable], EXCLUDED_MARKERS[shape], label=f"{shape}, left out",
                       **common.EXCLUDED_STYLE)
            drawn.extend(y[drawable])
    curve.set_yscale("log")
    if drawn:  # the laws fall without bound as r -> 0, where no run lies: the axis ends a little below the runs
        curve.set_ylim(bottom=BELOW_LOWEST_POINT * min(drawn))
    curve.set_xlim(0, 1)
    curve.set_ylabel(r"$v_{slip} / (\dot\gamma_w d_p)$")
    figure.legend(*curve.get_legend_handles_labels(), loc="outside upper center", ncol=2, fontsize=4.5)
    residual.axhline(0.0, color="black", linewidth=0.5)
    residual.set_xlabel(r"$\mu_w / \mu_{pw}$")
    residual.set_ylabel("rel. residual")
    what = "left out of fits: not steady, not flowing, or mu_w/mu_pw outside (0, 1)"
    what += f"; {hidden} left-out runs off the axes" if hidden else ""
    what += f"; {twins} run(s) the same trajectory as another (rho_p x 2^k or g x 4^k), drawn once" if twins else ""
    common.annotate(figure, rows, what)
    common.save(figure, STEM)
    if fitted_rows:
        vtk_out.runs_points(paths.VTK_OUT / f"{STEM}.vtu", fitted_rows,
                            [(row["mu_w_over_mu_pw"], row["slip_number"]) for row in fitted_rows])
    return 0


def _groups(table, shape):
    """The fit-table entries whose points are drawn for a shape: the main group first, then other factors."""
    if shape == "regular":
        return [("regular", table["regular"])] if "regular" in table else []
    groups = [("elongated", table["elongated"])] if "elongated" in table else []
    base = table["elongated"]["elliptic_factor"] if groups else math.nan
    return groups + [(key, entry) for key, entry in table.items()
                     if key.startswith("elongated_ef") and entry["elliptic_factor"] != base]


def _fit_label(entry, main_fit):
    """The legend of a fitted line: the main group's with its intervals (two lines), another
    elliptic factor's (dotted) with its values only."""
    if not main_fit:
        return f"ours, ef {entry['elliptic_factor']:g}: A={entry['A']:.3g} B={entry['B']:.3g}"
    (a_low, a_high), (b_low, b_high) = entry["A_ci"], entry["B_ci"]
    return (f"ours: A={entry['A']:.3g} [{a_low:.3g},{a_high:.3g}]\n"
            f"B={entry['B']:.3g} [{b_low:.3g},{b_high:.3g}]")


if __name__ == "__main__":
    sys.exit(main())
