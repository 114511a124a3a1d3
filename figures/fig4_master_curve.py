"""Fig. 4 of the letter: the master curve v_slip / (gamma_dot d_p) against r / (1 - r), r = mu_w / mu_pw
(the letter plots it against r; on these axes the law is a line of slope B).

Reads data/processed/<preset>/runs.csv and profiles/*.npz, and the reading the decision rule
chose (data/processed/attribution/decision.json); writes figures/out/fig4_master_curve.png and
.pdf. On log-log axes the law A (r / (1 - r))^B is a line of slope B.

Left, the main panel: the letter's reading, v_slip and gamma_dot of the Bagnold profile fitted
to the bulk, at the wall (granular_slip.analysis.conventions.wall_reading of each run's profiles;
fits: granular_slip.analysis.readings.reading_table), without error bars (the runs' batch-means
errors are those of the package's slip numbers). Right: the package's reading, the ``slip_number``
and ``mu_w`` of runs.csv (fits: granular_slip.analysis.fit.fit_table), error bars one batch-means
standard error of each run's slip number (the fits do not weight by it). In both: filled symbols,
elongated pentagons; open, regular; one marker per variation family of the base case (the mu_pw
series, then the runs at another theta, H, g or rho_p, as in the letter every one a point of the
master curve); other elongated elliptic factors in other colours; hollow grey, runs left out of the
fits (not steady, not flowing, or outside 0 < mu_w / mu_pw < 1) where they can be drawn. Solid
lines: the fits (95 % bootstrap intervals in the legend), dotted for other elliptic factors;
dashed: the letter's laws (granular_slip.analysis.fit.LETTER_SLIP_LAWS). Lower panels: relative
residuals of the fitted points. The footer names the configured runs not run yet.

For ParaView (figures/vtk_out.py): figures/out/vtk/fig4_master_curve.vtu, the fitted runs as points
at (mu_w / mu_pw, slip number) with ``mu_w_over_mu_pw``, the letter's reading
(``letter_reading_ratio``, ``letter_reading_slip_number``; NaN without it) and every numeric runs.csv
column.
"""
import math
import sys

import numpy as np
from matplotlib.container import ErrorbarContainer
from matplotlib.ticker import FuncFormatter, LogLocator

import common
import paths
import vtk_out
from granular_slip.analysis.attribution import load_profiles
from granular_slip.analysis.conventions import wall_reading
from granular_slip.analysis.fit import (LETTER_SLIP_LAWS, SAME_TRAJECTORY, fit_groups, fit_table, partition_runs,
                                        slip_law, wall_ratio)
from granular_slip.analysis.readings import reading_convention, reading_table

STEM = "fig4_master_curve"
COLOURS = {"elongated": "C0", "regular": "C3"}
#: Colours of the elongated elliptic factors other than the preset's base one.
OTHER_FACTOR_COLOURS = ("C2", "C4", "C1", "C5", "C6")
#: Marker of each variation family: the runs that differ from the base case in mu_pw alone, or in that column.
FAMILY_MARKERS = {"mu_pw": "o", "angle_deg": "^", "height": "s", "gravity": "D", "density": "v"}
FAMILY_LABELS = {"mu_pw": r"$\mu_{pw}$ series", "angle_deg": r"$\theta$", "height": "$H$", "gravity": "$g$",
                 "density": r"$\rho_p$"}
EXCLUDED_MARKERS = {"elongated": "D", "regular": "s"}
#: The range of r / (1 - r) the laws are drawn over, as factors below and above the points drawn.
LINE_MARGIN = 2.0


def main():
    rows = common.runs()
    package = fit_table(paths.DATA, paths.preset())
    letter, convention, unavailable = _letter_reading(rows)
    figure = common.new_figure(width=6.9, height=4.4)
    (letter_curve, package_curve), (letter_residual, package_residual) = figure.subplots(
        2, 2, sharex="col", gridspec_kw={"height_ratios": (3, 1)})
    letter_points = _letter_points(rows, convention) if convention is not None else {}
    if letter is None:
        letter_curve.text(0.5, 0.5, f"no letter's reading:\n{unavailable}", transform=letter_curve.transAxes,
                          ha="center", va="center", fontsize=6)
        letter_curve.set_axis_off()
        letter_residual.set_axis_off()
        notes = [f"left: no letter's reading ({unavailable})"]
    else:
        off = _panel(letter_curve, letter_residual, rows, letter, lambda row: letter_points[row["name"]],
                     f"(a) letter's reading: {convention.label}")
        notes = ["left: the letter's reading (decision rule), no error bars"
                 + (f"; {off} run(s) off the axes (a reading not positive, or r outside (0, 1))" if off else "")]
    off = _panel(package_curve, package_residual, rows, package, _package_point,
                 "(b) package's reading: v_slip base grains / γ̇ layers 2-4")
    notes.append("right: the package's reading (runs.csv), bars one batch-means standard error"
                 + (f"; {off} run(s) off the axes" if off else ""))
    twins = sum(reason.startswith(SAME_TRAJECTORY) for _, reason in partition_runs(rows)[1])
    if twins:
        notes.append(f"{twins} run(s) the same trajectory as another (rho_p x 2^k or g x 4^k), drawn once")
    missing = common.not_run_note(rows)
    common.annotate(figure, rows, "; ".join(notes + ([missing] if missing else [])))
    common.save(figure, STEM)
    _write_vtk(rows, letter_points)
    return 0


def _letter_reading(rows):
    """``(table, convention, None)`` of the letter's reading of ``rows`` (the preset's runs);
    ``(None, convention, why)`` while a run's profiles are not written yet, ``(None, None, why)`` without a
    decision of the reading."""
    try:
        convention = reading_convention(paths.DATA, "letter")
    except ValueError as exc:
        return None, None, str(exc)
    waiting = sum(not paths.profile_npz(row["name"]).exists() for row in rows)
    if waiting:
        return None, convention, f"the profiles of {waiting} run(s) are not written yet"
    return reading_table(paths.DATA, paths.preset(), "letter"), convention, None


def _letter_points(rows, convention):
    """The letter's reading of every run with profiles, by name: ``(ratio, slip number, nan)``; NaN for a run
    without profiles."""
    points = {}
    for row in rows:
        if paths.profile_npz(row["name"]).exists():
            reading = wall_reading(row, load_profiles(paths.processed(), [row])[0], convention)
            points[row["name"]] = (reading.ratio, reading.slip_number, math.nan)
        else:
            points[row["name"]] = (math.nan, math.nan, math.nan)
    return points


def _package_point(row):
    """The package's reading of a run: ``(mu_w / mu_pw, slip number, its batch-means error)``."""
    return wall_ratio(row), row["slip_number"], row.get("slip_number_sem", math.nan)


def _panel(curve, residual, rows, table, point, title):
    """Draw one reading's master curve: the fitted runs by group and variation family, the fits, the
    letter's laws, the left-out runs and the residuals; returns the number of runs that cannot be drawn."""
    groups, off = [], 0
    for shape, factor, colour, key in _groups(rows, table):
        families = {}
        for family, members in _families(partition_runs(rows, shape=shape, elliptic_factor=factor)[0]).items():
            ratio, slip, error = np.array([point(row) for row in members], dtype=float).reshape(-1, 3).T
            shown = np.isfinite(slip) & (slip > 0) & (ratio > 0) & (ratio < 1)
            off += int(np.count_nonzero(~shown))
            families[family] = (ratio[shown], slip[shown], error[shown])
        groups.append((shape, factor, colour, key, families))
    line = _line([value for *_, families in groups for ratio, _, _ in families.values() for value in _odds(ratio)])
    for shape, factor, colour, key, families in groups:
        entry = table[key]
        grain = "regular" if shape == "regular" else f"ef {factor:g}"
        for family, (ratio, slip, error) in families.items():
            if not len(ratio):
                continue
            style = dict(fmt=FAMILY_MARKERS[family], color=colour, mfc=colour if shape == "elongated" else "none",
                         elinewidth=0.5, capsize=0)
            curve.errorbar(_odds(ratio), slip, yerr=error, **style,
                           label=f"{grain}, {FAMILY_LABELS[family]} ({len(ratio)})")
            if entry["A"] is not None:
                fit = slip_law(ratio, entry["A"], entry["B"])
                residual.errorbar(_odds(ratio), (slip - fit) / fit, yerr=error / fit, **style)
        if entry["A"] is not None:
            curve.plot(line, slip_law(_ratio(line), entry["A"], entry["B"]), "-" if key == shape else ":",
                       color=colour, linewidth=1.0 if key == shape else 0.7, label=_fit_label(grain, entry))
    for shape, (A, B) in LETTER_SLIP_LAWS.items():
        curve.plot(line, slip_law(_ratio(line), A, B), "--", color=COLOURS[shape], linewidth=0.8,
                   label=f"letter, {shape}: A={A:g} B={B:g}")
    off += _left_out(curve, rows, point)
    curve.set_xscale("log")
    curve.set_yscale("log")
    for axis in (curve.xaxis, curve.yaxis):
        _plain_log_ticks(axis)
    curve.set_ylabel(r"$v_{slip} / (\dot\gamma d_p)$")
    # the legend above the panel, outside the data: the points first, then the lines
    handles, labels = curve.get_legend_handles_labels()
    order = sorted(range(len(handles)), key=lambda k: not isinstance(handles[k], ErrorbarContainer))
    curve.legend([handles[k] for k in order], [labels[k] for k in order], loc="lower center",
                 bbox_to_anchor=(0.5, 1.02), ncol=2, fontsize=4.5, title=title, title_fontsize=5.5)
    residual.axhline(0.0, color="black", linewidth=0.5)
    residual.set_xlabel(r"$r / (1 - r)$, $r = \mu_w / \mu_{pw}$")
    residual.set_ylabel("rel. residual")
    return off


def _left_out(curve, rows, point):
    """Draw the runs left out of the fits (twins of another run aside) in grey where the reading puts them
    inside 0 < r < 1 with a positive slip number; returns how many cannot be drawn."""
    off = 0
    for shape in COLOURS:
        excluded = [row for row, reason in partition_runs(rows, shape=shape)[1]
                    if not reason.startswith(SAME_TRAJECTORY)]
        if not excluded:
            continue
        ratio, slip, _ = np.array([point(row) for row in excluded], dtype=float).reshape(-1, 3).T
        shown = np.isfinite(slip) & (slip > 0) & (ratio > 0) & (ratio < 1)
        off += int(np.count_nonzero(~shown))
        curve.plot(_odds(ratio[shown]), slip[shown], EXCLUDED_MARKERS[shape], label=f"{shape}, left out",
                   **common.EXCLUDED_STYLE)
    return off


def _groups(rows, table):
    """``(shape, elliptic factor, colour, table key)`` of each group drawn: the base grain, the regular
    pentagons, then the other elongated factors (granular_slip.analysis.fit.fit_groups)."""
    groups = fit_groups(rows, paths.preset())
    base = groups.get("elongated")
    others = [key for key, group in groups.items() if key.startswith("elongated_ef") and group != base]
    colours = dict(COLOURS, **dict(zip(others, OTHER_FACTOR_COLOURS)))
    return [(*groups[key], colours[key], key) for key in ("elongated", "regular", *others)
            if key in groups and key in table]


def _families(rows):
    """The rows by variation family of the base case (:data:`FAMILY_MARKERS`): ``"mu_pw"`` for those that
    differ from it in mu_pw alone, else the first column in which they differ."""
    case = common.base_case()
    families = {}
    for row in rows:
        family = next((column for column in FAMILY_MARKERS if column != "mu_pw" and row[column] != case[column]),
                      "mu_pw")
        families.setdefault(family, []).append(row)
    return {family: families[family] for family in FAMILY_MARKERS if family in families}


def _plain_log_ticks(axis):
    """A log axis ticked at 1, 2 and 5 times the powers of ten, labelled as plain numbers."""
    axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(FuncFormatter(lambda value, _: ""))


def _odds(ratio):
    """r / (1 - r)."""
    return ratio / (1.0 - ratio)


def _ratio(odds):
    """r of r / (1 - r)."""
    return odds / (1.0 + odds)


def _line(drawn):
    """The r / (1 - r) the laws are drawn at: the points' range widened by LINE_MARGIN (0.1-10 without points)."""
    low, high = (min(drawn) / LINE_MARGIN, max(drawn) * LINE_MARGIN) if drawn else (0.1, 10.0)
    return np.geomspace(low, high, 200)


def _fit_label(grain, entry):
    """The legend of a fitted line, with its 95 % bootstrap intervals (two lines)."""
    (a_low, a_high), (b_low, b_high) = entry["A_ci"], entry["B_ci"]
    return f"fit, {grain}: A={entry['A']:.3g} [{a_low:.3g},{a_high:.3g}]\nB={entry['B']:.3g} [{b_low:.3g},{b_high:.3g}]"


def _write_vtk(rows, letter_points):
    """The fitted runs (package's reading) with the letter's reading beside, as figures/out/vtk/<STEM>.vtu."""
    fitted = []
    for shape in COLOURS:
        for factor in sorted({row["elliptic_factor"] for row in rows if row["shape"] == shape}):
            fitted += partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
    if not fitted:
        return
    points = [{**row, "mu_w_over_mu_pw": wall_ratio(row),
               "letter_reading_ratio": letter_points.get(row["name"], (math.nan,))[0],
               "letter_reading_slip_number": letter_points.get(row["name"], (math.nan, math.nan))[1]}
              for row in fitted]
    vtk_out.runs_points(paths.VTK_OUT / f"{STEM}.vtu", points,
                        [(row["mu_w_over_mu_pw"], row["slip_number"]) for row in points])


if __name__ == "__main__":
    sys.exit(main())
