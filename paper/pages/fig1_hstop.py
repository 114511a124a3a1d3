"""Fig. 1 of the page 'Results, figure by figure' (paper/results.md): h_stop(θ) of both protocols,
their fitted laws, and the figure with the stopping protocol's tables (fig1.md)."""
import math

import numpy as np

import paths
from formatting import NOT_AVAILABLE, interval, number
from granular_slip.analysis.hstop import (LAUNCH, MAX_OBSERVATION, MAX_OBSERVATION_AFTER_LAUNCH,
                                          OBSERVATION_AFTER_LAUNCH, SLOWING, VERDICT_WINDOW_AFTER_LAUNCH,
                                          fit_brackets, read_hstop)


def variables(campaign):
    points = read_hstop(paths.HSTOP)
    out = {"hstop_n_angles": str(len(points)), "hstop_n_runs": str(sum(len(p.trials) for p in points)),
           "hstop_n_bracketed": str(sum(p.bracketed for p in points))}
    from_flow = read_hstop(paths.HSTOP_FROM_FLOW)
    out["hstop_from_flow"] = _from_flow_against_rest(from_flow, points)
    out["hstop_not_firm"] = _lower_ends_not_firm({"tilted from rest": (points, MAX_OBSERVATION),
                                                  "from a flowing bed": (from_flow, MAX_OBSERVATION_AFTER_LAUNCH)})
    out["hstop_fit"] = _hstop_fit_text(points)
    out["hstop_fit_from_flow"] = _hstop_fit_text(from_flow)
    out["hstop_law"] = _hstop_law_text(points)
    out["hstop_law_from_flow"] = _hstop_law_text(from_flow)
    return out, {}


def files(campaign, strings):
    return {"fig1.md": fig1_markdown(bool(read_hstop(paths.HSTOP)), strings)}


def _from_flow_against_rest(from_flow, from_rest):
    """At how many of the angles measured both ways the stopping protocol's bracket lies at or below
    the one tilted from rest."""
    if not from_flow:
        return "the stopping protocol is not measured (`make hstop-from-flow` measures it)"
    start = {p.angle_deg: p for p in from_rest}
    both = [(p, start[p.angle_deg]) for p in from_flow if p.angle_deg in start]
    lower = sum(flow.high <= rest.low for flow, rest in both)
    angles = ", ".join(f"{number(p.angle_deg)}°" for p, _ in sorted(both, key=lambda pair: pair[0].angle_deg))
    return (f"its bracket lies at or below the one tilted from rest at {lower} of the {len(both)} angles measured "
            f"both ways ({angles})")


def _hstop_law_text(points):
    """One protocol's fitted h_stop law in one line: θ₁, θ₂ and L with their intervals, or θ₁ and c of
    the h ≫ L form where the fit does not fix L (:func:`_hstop_fit_text` says why)."""
    try:
        law = fit_brackets(points)
    except ValueError:
        return "no fit"
    fit, tail = law.fit, law.asymptote
    if tail is None:
        return (f"θ₁ = {number(fit.theta1_deg)}° {interval(fit.theta1_ci)}, θ₂ = {number(fit.theta2_deg)}° "
                f"{interval(fit.theta2_ci)}, L = {number(fit.length)} d {interval(fit.length_ci)} "
                f"({fit.n_points} angles)")
    return (f"θ₁ = {number(tail.theta1_deg)}° {interval(tail.theta1_ci)}, c = {number(tail.c)} d "
            f"{interval(tail.c_ci)} (tan θ = tan θ₁ + c/h, L not fixed; {tail.n_points} angles)")


def _hstop_fit_text(points):
    """The h_stop law fitted to one protocol's brackets (:func:`fit_brackets`), with its intervals, or
    why there is none."""
    try:
        law = fit_brackets(points)
    except ValueError as exc:
        return f"no fit ({exc})"
    fit, tail = law.fit, law.asymptote
    if tail is None:
        return (f"θ₁ = {number(fit.theta1_deg)}° {interval(fit.theta1_ci)}, "
                f"θ₂ = {number(fit.theta2_deg)}° {interval(fit.theta2_ci)}, L = {number(fit.length)} d {interval(fit.length_ci)}")
    given = f"L = {number(fit.length)} d" + (f" {interval(fit.length_ci)}" if np.isfinite(fit.length_ci[0]) else "")
    return (f"the three-parameter fit does not fix L ({given}: {law.why_asymptote}), so the law's h ≫ L d form tan θ = tan θ₁ + c/h, which fixes only θ₁ and c = (tan θ₂ − tan θ₁) L, "
            f"is fitted: θ₁ = {number(tail.theta1_deg)}° {interval(tail.theta1_ci)}, "
            f"c = {number(tail.c)} d {interval(tail.c_ci)} ({tail.n_points} angles)")


def fig1_markdown(has_hstop, v):
    """The h_stop figure, or the note that stands in for it."""
    if not has_hstop:
        return ("```{note}\nNo h_stop data: `data/processed/hstop/hstop.csv` is missing, so Fig. 1 is not drawn. "
                "Run the protocol with `granular_slip.analysis.hstop.run_hstop_campaign` and rebuild.\n```\n")
    return ("```{figure} ../figures/out/fig1_hstop.png\n:name: fig-hstop\n:width: 80%\n\n"
            f"**Fig. 1.** Ours: h_stop(θ) from {v['hstop_n_runs']} runs at {v['hstop_n_angles']} inclinations; bars: final "
            "bisection brackets; line: the law fitted to them; in colour, the stopping protocol's brackets (below) and the law fitted to them (dashed).\n```\n"
            + from_flow_markdown())


def _bracket(point):
    """An h_stop bracket as the book prints it."""
    if point.bracketed:
        return f"∈ [{number(point.low)}, {number(point.high)}] d"
    return f"> {number(point.low)} d" if math.isinf(point.high) else f"< {number(point.high)} d"


def _lower_ends_not_firm(protocols):
    """The sentence on the bracket lower ends that are beds still slowing after their observation
    (``protocols``: label to its HStopPoints and its longest observation [s])."""
    counts = []
    for label, (points, longest) in protocols.items():
        bracketed = [p for p in points if p.bracketed]
        loose = [p for p in bracketed if not p.low_is_firm]
        if not bracketed:
            continue
        counts.append(f"{len(loose)} of {len(bracketed)} {label}")
        groups = {}  # observation [s] of the lower-end bed -> the angles
        for p in loose:
            groups.setdefault(next(t.observed for t in p.trials if t.height == p.low), []).append(p.angle_deg)
        if groups:
            counts[-1] += " (" + "; ".join(
                f"{', '.join(f'{number(a)}°' for a in angles)} observed {number(observed)} s"
                + (f", short of the protocol's {number(longest)} s" if observed < longest else "")
                for observed, angles in groups.items()) + ")"
    return ("A bed that is still moving and slowing at the end of its observation is observed longer, up to "
            f"{number(MAX_OBSERVATION)} s tilted from rest and {number(MAX_OBSERVATION_AFTER_LAUNCH)} s after a "
            "launch; one still slowing then is counted stopped, and a bracket's lower end set by such a bed is not "
            "firm: it might have settled into a slower flow. Lower ends not firm: " + "; ".join(counts) + ".")


def verdict_label(trial):
    """A trial's verdict as the book prints it."""
    return "still slowing (counted stopped)" if trial.verdict == SLOWING else trial.verdict


def from_flow_markdown():
    """The stopping protocol's brackets beside the start protocol's, and its trials."""
    points = read_hstop(paths.HSTOP_FROM_FLOW)
    if not points:
        return ("\n```{note}\nNo h_stop from flowing beds: `make hstop-from-flow` writes "
                f"`{paths.HSTOP_FROM_FLOW.relative_to(paths.ROOT)}`.\n```\n")
    angle, duration = LAUNCH
    start = {p.angle_deg: p for p in read_hstop(paths.HSTOP)}
    lines = [f"\n**From a flowing bed.** Each bed is first set flowing at {number(angle)}° for {number(duration)} s, "
             f"then observed on its chute for {number(OBSERVATION_AFTER_LAUNCH)} s with the start protocol's verdict over "
             f"the final {number(VERDICT_WINDOW_AFTER_LAUNCH)} s, and longer, up to "
             f"{number(MAX_OBSERVATION_AFTER_LAUNCH)} s, while it is still slowing (`make hstop-from-flow`).\n",
             "| θ [deg] | h_stop, tilted from rest | h_stop, from a flowing bed |", "|---|---|---|"]
    lines += [f"| {number(p.angle_deg)} | {_bracket(start[p.angle_deg]) if p.angle_deg in start else NOT_AVAILABLE} | "
              f"{_bracket(p)} |" for p in points]
    lines += ["", "| θ [deg] | H / d | ⟨v_x⟩ at the end of the launch [m/s] | observed after the launch [s] | "
              f"⟨v_x⟩ over the final {number(VERDICT_WINDOW_AFTER_LAUNCH)} s [m/s] | verdict |", "|---|---|---|---|---|---|"]
    lines += [f"| {number(p.angle_deg)} | {number(t.height)} | {number(t.launch_velocity)} | {number(t.observed)} | "
              f"{number(t.mean_velocity)} | {verdict_label(t)} |" for p in points for t in p.trials]
    return "\n".join(lines) + "\n"
