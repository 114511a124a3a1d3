"""The slip law as a continuum's boundary condition: flow rates of a mu(I) chute against the runs'.

Reads data/processed/<preset>/continuum.json (``python -m granular_slip.continuum <preset>``),
runs.csv and profiles/*.npz; writes figures/out/continuum.png and .pdf. Panels: (a) the
velocity profile of the run whose flow most exceeds Coulomb's (measured, dots) and the
continuum's under each boundary condition (granular_slip.continuum.chute_flow with its grain's
parameters); (b) Q_predicted / Q_measured of every steady, flowing run against
r = tan(theta) / mu_pw, one colour per boundary condition, one symbol per grain, each grain's
parameters fitted to all its runs; grey dashes: the letter's flow rate 50 % above Coulomb's,
Q_coulomb / Q = 2/3; (c) the held-out split: the runs away from the base's angle, height, g and
rho_p, predicted from the fits to the mu_pw series. Coulomb's points are no-slip's (hollow on
filled) wherever tan(theta) < mu_pw.
For ParaView (figures/vtk_out.py): figures/out/vtk/continuum.vtu, every flowing run's prediction
as a point at (r, Q_no-slip / Q_measured), with the measured and predicted Q of each case
(NaN without a slip law) and ``held_out`` (1 for the held-out split's).
"""
import math
import sys

import numpy as np

import common
import paths
import vtk_out
from granular_slip.continuum import CASES, Rheology, SlipLaw, chute_flow, read_continuum
from granular_slip.continuum.predictions import continuum_path

STEM = "continuum"
STYLES = {"no-slip": {"color": "C0", "linestyle": "--"}, "coulomb": {"color": "C1", "linestyle": ":"},
          "slip-law": {"color": "C3", "linestyle": "-"},
          "slip-law, package reading": {"color": "C2", "linestyle": "-."}}
LABELS = {"no-slip": "no-slip", "coulomb": "Coulomb sliding at μ_pw", "slip-law": "slip law, letter's reading",
          "slip-law, package reading": "slip law, package's reading"}
MARKERS = ("o", "s", "^", "D", "v")
#: The letter's largest flow rate above Coulomb's, relative (its Fig. 2 and conclusion).
LETTER_EXCESS = 0.5
#: VTK array names of the cases.
FIELDS = {"no-slip": "no_slip", "coulomb": "coulomb", "slip-law": "slip_law",
          "slip-law, package reading": "slip_law_package"}


def main():
    rows = common.runs()
    figure = common.new_figure(width=6.9, height=2.9)
    profile_axis, ratio_axis, held_axis = figure.subplots(1, 3, gridspec_kw={"width_ratios": (1, 1.3, 1.3)})
    path = continuum_path(paths.DATA, paths.preset())
    if not path.exists():
        common.annotate(figure, rows,
                        f"no {path.name} for this preset: python -m granular_slip.continuum {paths.preset()}")
        common.save(figure, STEM)
        return 0
    table = read_continuum(paths.DATA, paths.preset())
    sample, held = table["in_sample"], table["held_out"]
    shown = _profile(profile_axis, sample, {row["name"]: row for row in rows})
    _ratios(ratio_axis, sample["predictions"], sorted(sample["groups"]))
    ratio_axis.axhline(1 / (1 + LETTER_EXCESS), color="0.5", linewidth=0.5, linestyle=(0, (4, 2)),
                       label=f"letter: Q up to {LETTER_EXCESS:.0%} above Coulomb's")
    ratio_axis.set_title("(b) fitted to every run", fontsize=7)
    if held:
        _ratios(held_axis, held["predictions"], sorted(sample["groups"]))
        held_axis.set_title("(c) held out: fitted to the μ_pw series", fontsize=7)
    else:
        held_axis.set_axis_off()
        held_axis.text(0.5, 0.5, "no held-out split:\nevery run at the base's θ, H, g, ρ_p", ha="center",
                       va="center", fontsize=6, transform=held_axis.transAxes)
    handles, labels = (sum(pair, []) for pair in zip(profile_axis.get_legend_handles_labels(),
                                                     ratio_axis.get_legend_handles_labels()))
    figure.legend(handles, labels, loc="outside upper center", ncol=5, fontsize=5.5)
    errors = "; ".join(f"{LABELS[case]} {entry['mean_abs']:.0%}" for case, entry in sample["summary"]["all"].items()
                       if case in CASES and entry)
    common.annotate(figure, rows, f"(a) {shown}; mean |Q error| in sample: {errors}")
    common.save(figure, STEM)
    _vtk(sample, held)
    return 0


def _profile(axis, sample, rows):
    """Panel (a): the run of largest Q_measured / Q_coulomb, measured and predicted; returns its label."""
    flowing = [p for p in sample["predictions"] if p["flowing"] and p["predicted"]["coulomb"]]
    chosen = max(flowing, key=lambda p: p["measured"] / p["predicted"]["coulomb"])
    row, group = rows[chosen["name"]], sample["groups"][chosen["group"]]
    profile = common.profiles(row)
    d = common.diameter(row)
    scale = math.sqrt(row["gravity"] * d)
    inside = common.in_bed(profile)
    axis.plot(profile["velocity"][inside, 0] / scale, profile["y"][inside] / d, ".", color="black", markersize=2.5,
              label="measured profile (a)")
    rheology = Rheology(**group["rheology"]["rheology"])
    for case, (boundary, reading) in CASES.items():
        law = group["slip_laws"][reading] if reading else None
        if chosen["predicted"][case] is None:
            continue
        flow = chute_flow(row["angle_deg"], chosen["height"], row["mu_pw"], diameter=d, gravity=row["gravity"],
                          density=row["density"], rheology=rheology, boundary=boundary,
                          slip=SlipLaw(law["A"], law["B"]) if law else None)
        axis.plot(flow.velocity / scale, flow.y / d, **STYLES[case])
    axis.set_xlabel(r"$v_x / \sqrt{g d_p}$")
    axis.set_ylabel(r"$y / d_p$")
    axis.set_xlim(left=0)
    axis.set_title(f"(a) {chosen['label']}", fontsize=7)
    return f"{chosen['label']}: Q {chosen['measured'] / chosen['predicted']['coulomb'] - 1:+.0%} above Coulomb's"


def _ratios(axis, predictions, groups):
    """Q_predicted / Q_measured of the flowing runs against tan(theta) / mu_pw, by case and grain."""
    flowing = [p for p in predictions if p["flowing"]]
    for case in CASES:
        for group, marker in zip(groups, MARKERS):
            chosen = [p for p in flowing if p["group"] == group and p["predicted"][case] is not None]
            if not chosen:
                continue
            ratio = [math.tan(math.radians(p["angle_deg"])) / p["mu_pw"] for p in chosen]
            axis.plot(ratio, [p["predicted"][case] / p["measured"] for p in chosen], marker,
                      color=STYLES[case]["color"], mfc="none" if case == "coulomb" else STYLES[case]["color"],
                      markersize=3, linestyle="none")
    for case in CASES:
        axis.plot([], [], color=STYLES[case]["color"], linestyle="none", marker="o", markersize=3, label=LABELS[case],
                  mfc="none" if case == "coulomb" else STYLES[case]["color"])
    for group, marker in zip(groups, MARKERS):
        axis.plot([], [], marker, color="0.4", mfc="none", markersize=3, linestyle="none",
                  label=group.replace("_", " "))
    axis.axhline(1.0, color="black", linewidth=0.5)
    axis.set_xlabel(r"$\tan\theta / \mu_{pw}$")
    axis.set_ylabel(r"$Q_{model} / Q_{measured}$")


def _vtk(sample, held):
    """Every flowing run's prediction as a point at (r, Q_no-slip / Q_measured), each case's Q as point data."""
    entries = [(p, 0) for p in sample["predictions"]] + [(p, 1) for p in (held["predictions"] if held else [])]
    entries = [(p, k) for p, k in entries if p["flowing"]]
    coordinates = [(math.tan(math.radians(p["angle_deg"])) / p["mu_pw"], p["predicted"]["no-slip"] / p["measured"])
                   for p, _ in entries]
    data = {"held_out": [k for _, k in entries], "measured": [p["measured"] for p, _ in entries],
            "angle_deg": [p["angle_deg"] for p, _ in entries], "mu_pw": [p["mu_pw"] for p, _ in entries]}
    for case, field in FIELDS.items():
        data[field] = [math.nan if p["predicted"][case] is None else p["predicted"][case] for p, _ in entries]
    vtk_out.point_cloud(paths.VTK_OUT / f"{STEM}.vtu", np.array(coordinates), data)


if __name__ == "__main__":
    sys.exit(main())
