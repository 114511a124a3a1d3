"""What moves the slip law: the A-B plane of every reading and simulation setting against the letter.

Reads data/processed/attribution/analysis.csv and simulation.csv (``granular-slip attribution``);
writes figures/out/attribution.png and .pdf. Left: the regular pentagons, right: the elongated
ones. Stars: the letter's (A, B); a filled circle: the package's reading of the paper campaign;
grey points: every other reading (95 % bootstrap intervals), the decision rule's choice ringed;
squares: the simulation settings under the package's reading (open) and the chosen one (filled),
each beside the paper runs of the same mu_pw (crosses); diamonds: the preset of the conventions
the rule keeps (``LETTER_PRESET``) under the two readings; triangles: the elongated grains of the
elliptic-factor band (``data/processed/elliptic-factor-band/choice.json``) under the chosen reading,
labelled with their factor, the rule's choice ringed. A is on a log axis. A reading with a positive
slip number in fewer than half of the runs is not drawn.
"""
import json
import math
import sys

import common
import paths
from granular_slip.analysis.attribution import LETTER_PRESET, read_table
from granular_slip.analysis.elliptic_factor import BAND_PRESET, CHOICE
from granular_slip.analysis.fit import LETTER_SLIP_LAWS

STEM = "attribution"
ATTRIBUTION = paths.PROCESSED / "attribution"
SETTING_COLOURS = ("C1", "C2", "C4", "C5", "C6", "C7", "C8", "C9")


def _rows(name):
    path = ATTRIBUTION / name
    return read_table(path) if path.exists() and path.stat().st_size > 1 else []


def _is_package(row):
    return (row["shear_rate"] == "layers 2-4" and row["slip_velocity"] == "base grains" and not row["strain_rate"]
            and row["wall_friction"] == "base traction")


#: A reading whose slip number is positive in fewer than this fraction of the runs is not drawn.
MIN_POINT_FRACTION = 0.5


def _point(axes, row, **style):
    if not (math.isfinite(row["A"]) and math.isfinite(row["B"])) or row["n_points"] < MIN_POINT_FRACTION * row["n_runs"]:
        return
    error_A = [[row["A"] - row["A_low"]], [row["A_high"] - row["A"]]]
    error_B = [[row["B"] - row["B_low"]], [row["B_high"] - row["B"]]]
    axes.errorbar([row["A"]], [row["B"]], xerr=error_A, yerr=error_B, elinewidth=0.5, capsize=0, **style)


def _band(axes):
    """The elliptic-factor band under the chosen reading (``choice.json``), each point labelled with its
    factor, the rule's choice ringed, and the chosen grain at dt sqrt(g/d) = 0.01."""
    path = paths.PROCESSED / BAND_PRESET / CHOICE.name
    if not path.exists():
        return
    choice = json.loads(path.read_text())
    band = [entry for entry in choice["band"] if entry["A"] is not None]
    axes.plot([e["A"] for e in band], [e["B"] for e in band], "-", color="C0", lw=0.6, zorder=2)
    for entry in band:
        row = {"A": entry["A"], "B": entry["B"], "A_low": entry["A_ci"][0], "A_high": entry["A_ci"][1],
               "B_low": entry["B_ci"][0], "B_high": entry["B_ci"][1], "n_points": 1, "n_runs": 1}
        _point(axes, row, fmt="v", color="C0", ms=4, zorder=3,
               label="elliptic factor f, vertex 0 on the major axis (chosen reading)")
        axes.annotate(f"{entry['elliptic_factor']:g}", (entry["A"], entry["B"]), xytext=(3, -7),
                      textcoords="offset points", fontsize=4.5, color="C0")
        if entry["elliptic_factor"] == choice["choice"]["elliptic_factor"]:
            axes.plot([entry["A"]], [entry["B"]], "o", mfc="none", color="C0", ms=9, mew=1.0, zorder=4,
                      label="the factor the rule chooses")
    fine = choice["check"].get("elongated")
    if fine is not None:
        row = {"A": fine["A"], "B": fine["B"], "A_low": fine["A_ci"][0], "A_high": fine["A_ci"][1],
               "B_low": fine["B_ci"][0], "B_high": fine["B_ci"][1], "n_points": 1, "n_runs": 1}
        _point(axes, row, fmt="^", color="C9", ms=5, zorder=3, label="the chosen factor at dt √(g/d) = 0.01")


def main():
    analysis, simulation, letter = _rows("analysis.csv"), _rows("simulation.csv"), _rows("letter.csv")
    if not analysis:
        print(f"{ATTRIBUTION / 'analysis.csv'} is missing: run granular-slip attribution first", file=sys.stderr)
        return 1
    chosen = json.loads((ATTRIBUTION / "decision.json").read_text())["chosen"]
    figure = common.new_figure(width=6.9, height=5.4)
    panels = figure.subplots(1, 2)
    for axes, shape in zip(panels, ("regular", "elongated")):
        rows = [row for row in analysis if row["shape"] == shape]
        for row in rows:
            if _is_package(row):
                _point(axes, row, fmt="o", color="k", ms=5, zorder=4, label="package reading")
            elif all(row[key] == chosen[key] for key in ("shear_rate", "slip_velocity", "strain_rate", "wall_friction")):
                _point(axes, row, fmt="o", color="C3", mfc="none", ms=8, mew=1.2, zorder=4,
                       label="chosen reading (decision rule)")
            else:
                _point(axes, row, fmt=".", color="0.65", ms=3, zorder=1)
        settings = sorted({row["setting"] for row in simulation if row["shape"] == shape})
        if len(settings) > len(SETTING_COLOURS):
            raise ValueError(f"{len(settings)} {shape} settings, colours for {len(SETTING_COLOURS)}")
        for colour, setting in zip(SETTING_COLOURS, settings):
            for row in simulation:
                if row["setting"] != setting or row["shape"] != shape:
                    continue
                package = _is_package(row)
                if row["runs"] == "reference":
                    _point(axes, row, fmt="x", color=colour, ms=5, zorder=3)
                else:
                    _point(axes, row, fmt="s", color=colour, mfc="none" if package else colour, ms=5, zorder=3,
                           label=f"{row['hypothesis']}: {setting}" if package else None)
        for row in letter:
            if row["shape"] == shape:
                package = _is_package(row)
                _point(axes, row, fmt="D", color="C3", mfc="none" if package else "C3", ms=6, zorder=4,
                       label=f"preset {LETTER_PRESET} ({'package' if package else 'chosen'} reading)")
        if shape == "elongated":
            _band(axes)
        A, B = LETTER_SLIP_LAWS[shape]
        axes.plot([A], [B], "*", color="C3", ms=12, zorder=5, label=f"letter (A = {A:g}, B = {B:g})")
        axes.set_xscale("log")
        axes.set_xlabel("A")
        axes.set_ylabel("B")
        axes.set_title(f"{shape} pentagons", fontsize=8)
    # one legend for both panels, above them: the points fill the panels
    entries = {}
    for axes in panels:
        for handle, label in zip(*axes.get_legend_handles_labels()):
            entries.setdefault(label, handle)
    figure.legend(entries.values(), entries.keys(), loc="outside upper center", ncol=2, fontsize=4.2, frameon=False)
    common.footer(figure, "Grey: every reading of γ̇ and v_slip (granular_slip.analysis.conventions) of the paper "
                          "campaign's fitted runs. Squares: simulation settings (open: package reading, filled: "
                          "chosen reading); crosses: the paper runs of the same μ_pw under the same two readings. "
                          "Bars: 95 % bootstrap intervals. Readings positive in fewer than half of the runs (a bulk "
                          "profile extended to the wall below zero) are not drawn.")
    common.save(figure, STEM)
    return 0


if __name__ == "__main__":
    sys.exit(main())
