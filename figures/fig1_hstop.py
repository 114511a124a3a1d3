"""Fig. 1 (bottom) of the letter: h_stop(theta) for elongated pentagons, mu_pw = 0.8, rho_p = 1000 kg/m^3.

Reads data/processed/hstop/hstop.csv and trials.csv (granular_slip.analysis.hstop);
writes figures/out/fig1_hstop.png and .pdf. Bars: the final bisection bracket,
point at its midpoint; triangles: angles whose bracket stayed open (h_stop
beyond the start interval); small symbols: every trial (dot flowed, cross
stopped); line: the law tan theta = tan theta1 + (tan theta2 - tan theta1) / (1 + h / L) fitted to the
brackets (its h >> L form tan theta1 + c / h when that fit does not fix L).
In colour, where data/processed/hstop_launch30deg1s/ exists: the brackets of the stopping
protocol (each bed set flowing at 30 deg for 1 s, then lowered to theta), with its own fit (dashed).
The footer counts, for each protocol, the bracket lower ends set by a bed still slowing when its
observation ended (not firm: it might have settled into a slower flow).
h_stop is measured under the package's numerics (granular_slip.analysis.hstop.HSTOP_BASE) whatever the
preset the other figures show, and the footer says so: under the letter's conventions the solver
tolerance decides the onset near the threshold (docs/studies/lmgc90-threshold.md).
Also writes, for ParaView (figures/vtk_out.py), figures/out/vtk/fig1_hstop_shapes.vtu (the grain shape
of every campaign preset, even without h_stop data), fig1_hstop_points.vtu (the brackets of both
protocols) and fig1_hstop_trials.vtu (every trial).
Without h_stop data the script says so and writes no figure.
"""
import math
import sys

import numpy as np

import common
import paths
import vtk_out
from granular_slip.analysis.hstop import HSTOP_BASE, fit_brackets, hstop_height, read_hstop
from granular_slip.campaign import PRESETS, preset_configs
from granular_slip.config import RunConfig
from granular_slip.geometry import elliptic_polygon

STEM = "fig1_hstop"


def main():
    vtk_out.grain_shapes(paths.VTK_OUT / f"{STEM}_shapes.vtu", campaign_shapes())
    points = read_hstop(paths.HSTOP)
    if not points:
        print(f"{STEM}: no h_stop data yet ({paths.HSTOP_CSV.relative_to(paths.ROOT)} is missing): run the h_stop "
              "protocol (granular_slip.analysis.hstop.run_hstop_campaign) first; no figure written")
        return 0
    figure = common.new_figure(height=3.2)
    axis = figure.subplots()
    trials = [t for p in points for t in p.trials]
    flowed = np.array([(t.angle_deg, t.height) for t in trials if t.flowing]).reshape(-1, 2)
    stopped = np.array([(t.angle_deg, t.height) for t in trials if not t.flowing]).reshape(-1, 2)
    axis.plot(*flowed.T, ".", color="0.65", markersize=2.5, label="trial: flowed")
    axis.plot(*stopped.T, "x", color="0.65", markersize=2.5, markeredgewidth=0.6, label="trial: stopped")
    bracketed = [p for p in points if p.bracketed]
    if bracketed:
        angles = np.array([p.angle_deg for p in bracketed])
        mids = np.array([p.h_stop for p in bracketed])
        spans = np.array([[p.h_stop - p.low for p in bracketed], [p.high - p.h_stop for p in bracketed]])
        axis.errorbar(angles, mids, yerr=spans, fmt="o", color="black", capsize=2, label=r"$h_{stop}$ from rest")
    for above, marker, label in ((True, "^", r"$h_{stop}$ above bracket"),
                                 (False, "v", r"$h_{stop}$ below bracket")):
        open_points = [p for p in points if not p.bracketed and math.isinf(p.high) == above]
        if open_points:
            axis.plot([p.angle_deg for p in open_points], [p.low if above else p.high for p in open_points],
                      marker, color="black", mfc="none", linestyle="none", label=label)
    note = _draw_fit(axis, points, "from rest", dict(color="C0", linestyle="-"))
    from_flow = read_hstop(paths.HSTOP_FROM_FLOW)
    if from_flow:
        note += "; " + _draw_fit(axis, from_flow, "from flow", dict(color="C1", linestyle="--"))
        note += _draw_from_flow(axis, from_flow)
    axis.set_xlabel(r"$\theta$ [deg]")
    axis.set_ylabel(r"$h_{stop} / d_p$")
    # room above the trials for the legend, in two columns
    axis.set_ylim(0, 1.7 * max(t.height for p in points + from_flow for t in p.trials))
    axis.legend(loc="upper center", ncol=2, fontsize="x-small", columnspacing=0.8, handlelength=1.6)
    common.footer(figure, f"{len(points)} angles, {len(trials)} runs tilted from rest. Fits, {note}"
                          f"{_not_firm_note('tilted from rest', bracketed)}. {numerics_note()}")
    common.save(figure, STEM)
    protocols = {0: points, 1: from_flow}
    vtk_out.hstop_points(paths.VTK_OUT / f"{STEM}_points.vtu", protocols)
    vtk_out.hstop_trials(paths.VTK_OUT / f"{STEM}_trials.vtu", protocols)
    return 0


def numerics_note():
    """The footer's statement that h_stop is measured under the package's numerics (HSTOP_BASE), whatever
    the preset the other figures show."""
    config = RunConfig.from_dict(HSTOP_BASE)
    p, s = config.particles, config.solver
    return (f"The package's numerics, whatever the preset shown: {p.shape} ef {p.elliptic_factor:g}, "
            f"dt sqrt(g/d) = {s.dt_scaled:g}, Gauss-Seidel to {s.tolerance:g} ('{s.criterion}'). Under the "
            "letter's conventions h_stop has no counterpart: near the threshold the letter-era solver tolerance "
            "decides the onset (docs/studies/lmgc90-threshold.md).")


def campaign_shapes():
    """The grain shape of every configuration of the campaign presets (granular_slip.campaign.PRESETS),
    each once, at its mean diameter: regular first, then by elliptic factor and vertex axis
    (see vtk_out.grain_shapes)."""
    found = set()
    for preset in PRESETS:
        for config in preset_configs(preset).values():
            p = config.particles
            axis = p.vertex_axis or "minor"
            found.add((p.shape != "regular", p.elliptic_factor, axis != "minor", axis, p.n_vertices, p.diameter))
    return [{"vertices": elliptic_polygon(n_vertices, factor, diameter, axis), "shape": "elongated" if elongated
             else "regular", "elliptic_factor": factor, "vertex_axis": axis, "diameter": diameter}
            for elongated, factor, _, axis, n_vertices, diameter in sorted(found)]


def _draw_from_flow(axis, points):
    """The stopping protocol's brackets, beside the start protocol's (slightly to the right); returns the
    footer's note on their lower ends."""
    shift = 0.12  # deg: keeps the two protocols' bars apart at the same angle
    label = r"$h_{stop}$ from flow"
    for p in points:
        if p.bracketed:
            axis.errorbar([p.angle_deg + shift], [p.h_stop], yerr=[[p.h_stop - p.low], [p.high - p.h_stop]], fmt="s",
                          color="C1", capsize=2, label=label)
        else:
            above = math.isinf(p.high)
            axis.plot([p.angle_deg + shift], [p.low if above else p.high], "^" if above else "v", color="C1",
                      mfc="none", linestyle="none", label=label)
        label = None
    return _not_firm_note("from a flowing bed", [p for p in points if p.bracketed])


def _not_firm_note(label, bracketed):
    """The footer's note on the lower ends of ``bracketed`` set by beds still slowing when their longest
    observation ended (not firm: to rest or to a slower flow), empty when there are none."""
    loose = sum(not p.low_is_firm for p in bracketed)
    return f"; {label}, {loose} of {len(bracketed)} lower ends still slowing (not firm)" if loose else ""


def _draw_fit(axis, points, name, style):
    """Draw the law fitted to one protocol's brackets (:func:`fit_brackets`), where it was measured;
    returns the footer's note on the fit, headed by ``name``. ``style``: colour and line of the curve."""
    try:
        law = fit_brackets(points)
    except ValueError as exc:
        return f"{name}: no fit ({exc})"
    fit, tail = law.fit, law.asymptote
    angles = [p.angle_deg for p in points if p.bracketed]
    lo = max(fit.theta1_deg + 1e-3, min(angles) - 1.0)
    hi = min(fit.theta2_deg, max(angles) + 1.0)
    theta = np.linspace(lo, hi, 200)
    if tail is not None:  # L not fixed: only theta1 and c = (tan theta2 - tan theta1) L are
        theta = theta[theta > tail.theta1_deg + 1e-3]
        axis.plot(theta, tail.c / (np.tan(np.radians(theta)) - np.tan(np.radians(tail.theta1_deg))), **style,
                  label=rf"fit, {name}: $\theta_1$={tail.theta1_deg:.1f}°, c={tail.c:.2g} d")
        return (rf"{name}: tan θ = tan θ1 + c/h (L not fixed: {law.why_asymptote}), 95 % intervals "
                rf"θ1 [{tail.theta1_ci[0]:.1f}, {tail.theta1_ci[1]:.1f}]°, c [{tail.c_ci[0]:.2g}, {tail.c_ci[1]:.2g}] d")
    axis.plot(theta, hstop_height(theta, fit.theta1_deg, fit.theta2_deg, fit.length), **style,
              label=rf"fit, {name}: $\theta_1$={fit.theta1_deg:.1f}°, $\theta_2$={fit.theta2_deg:.1f}°, "
                    rf"L={fit.length:.2g}")
    return (rf"{name}: fit, 95 % intervals θ1 [{fit.theta1_ci[0]:.1f}, {fit.theta1_ci[1]:.1f}]°, "
            rf"θ2 [{fit.theta2_ci[0]:.1f}, {fit.theta2_ci[1]:.1f}]°, L [{fit.length_ci[0]:.2g}, {fit.length_ci[1]:.2g}]")


if __name__ == "__main__":
    sys.exit(main())
