"""The page 'The letter against us' (paper/comparison.md): the table letter against ours
(table.md), the verdicts on the letter's claims, the cell check (of preset 'paper'), the LMGC90
conventions the preset takes, its runaway bound and the campaign's cost."""
import inspect

import numpy as np

import paths
from formatting import NOT_AVAILABLE, interval, number, percent
from granular_slip.analysis.fit import partition_runs
from granular_slip.analysis.scaling import diameter, scaling_family
from granular_slip.analysis.shear import SURFACE_BAND, WALL_BAND, shear_rate_exponent
from granular_slip.campaign import PRESETS, base_columns, read_rows
from granular_slip.config import RunConfig
from granular_slip.simulation import Simulation

from .fig3_profiles import flow_excess, rolling_ratios
from .fig4_master_curve import LETTER_READING, inertial_numbers
from .shared import LETTER, SHAPES


def variables(campaign):
    rows, steady = campaign.rows, campaign.steady
    out = {"n_excluded": str(len(partition_runs(rows)[1])),
           "max_bodies": str(int(max((row["n_bodies"] for row in rows), default=0)))}
    out.update(_cell_check_variables())
    exponents = _shear_exponents(steady)
    out["shear_exponent_median"] = number(float(np.median(exponents)) if exponents else None, 2)
    out["shear_exponent_range"] = interval((min(exponents), max(exponents)) if exponents else None, 2)
    out["shear_wall_band"], out["shear_surface_band"] = number(WALL_BAND), number(SURFACE_BAND)
    out.update(_claim_verdicts(steady))
    out["engine_conventions"] = _engine_conventions(campaign.preset)
    bound = RunConfig.from_dict(PRESETS[campaign.preset].base).solver.max_displacement
    out["runaway_bound"] = number(inspect.signature(Simulation).parameters["max_displacement"].default
                                  if bound is None else bound)
    hours = sum(row["wall_seconds"] for row in rows) / 3600
    out["wall_hours"] = number(hours, 2)
    out["wall_minutes_per_run"] = number(60 * hours / len(rows) if rows else None, 2)
    out["wall_seconds_per_simulated_second"] = number(
        float(np.median([row["wall_seconds_per_simulated_second"] for row in rows])) if rows else None, 2)
    return out, {"shear_exponents": exponents, "wall_hours": hours}


def files(campaign, strings):
    return {"table.md": table_markdown(strings)}


def _shear_exponents(rows):
    """Per run with profiles, the exponent n of gamma_dot ~ (h - y)^n (granular_slip.analysis.shear)."""
    exponents = []
    for row in rows:
        path = paths.profile_npz(row["name"])
        if not path.exists():
            continue
        with np.load(path) as data:
            fit = shear_rate_exponent(data["y"] / diameter(row), data["solid_fraction"], data["shear_rate"])
        exponents.append(fit.exponent)
    return exponents


def _cell_check_variables():
    """The paper base case in its 20 d cell at tolerance 1e-3 (the campaigns' solver) against the
    40 d, tolerance 1e-4 probe."""
    probe = read_rows(paths.PROCESSED / "probes" / "base_L40_tol1e-4" / "runs.csv")
    small, _ = scaling_family(read_rows(paths.runs_csv("paper")), base_columns("paper"))
    keys = ("length_small", "tolerance_small", "length_large", "tolerance_large", "cost_ratio", "slip_small",
            "slip_large", "slip_difference", "velocity_small", "velocity_large")
    if not probe or small is None:
        return {f"check_{key}": NOT_AVAILABLE for key in keys}
    large = probe[0]
    return {"check_length_small": number(small["length"]), "check_tolerance_small": number(small["tolerance"]),
            "check_length_large": number(large["length"]), "check_tolerance_large": number(large["tolerance"]),
            "check_cost_ratio": number(large["wall_seconds"] / small["wall_seconds"], 2),
            "check_slip_small": number(small["slip_number"]), "check_slip_large": number(large["slip_number"]),
            "check_slip_difference": f"{small['slip_number'] / large['slip_number'] - 1:+.0%}",
            "check_velocity_small": number(small["mean_velocity"]), "check_velocity_large": number(large["mean_velocity"])}


def _engine_conventions(preset):
    """A sentence on which of LMGC90's conventions the preset's numerics take (contact configuration,
    face gaps, convergence criterion)."""
    solver = RunConfig.from_dict(PRESETS[preset].base).solver
    taken = [name for name, value, lmgc90 in (("contact configuration", solver.contact_configuration, "predicted"),
                                             ("face gaps", solver.face_gap, "vertex"),
                                             ("convergence criterion ('QM/16')", solver.criterion, "qm16"))
             if value == lmgc90]
    if not taken:
        return (f"Preset '{preset}' keeps the package's own contact configuration (contacts at the step's start), "
                "face gaps and convergence criterion.")
    listed = taken[0] if len(taken) == 1 else ", ".join(taken[:-1]) + " and " + taken[-1]
    return f"Preset '{preset}' takes LMGC90's {listed} (`docs/studies/lmgc90-conventions.md`)."


def _claim_verdicts(steady):
    """Sentences saying whether the rolling, flow-rate and regime claims hold in our runs."""
    rolling = rolling_ratios(steady)
    if not rolling:
        return {"verdict_claims": "No steady, flowing run tests the rolling, flow-rate and regime claims."}
    sentences = []
    below = sum(value < LETTER["rolling_ratio"] for value in rolling)
    sentences.append(f"v_rolling/v_sliding is below the letter's {number(LETTER['rolling_ratio'])} in {below} of "
                     f"{len(rolling)} steady, flowing runs (at most {number(max(rolling), 2)})"
                     + ("; rolling is not negligible here." if below < len(rolling) else ", as the letter finds."))
    excess = [value for value in (flow_excess(steady, shape) for shape in SHAPES) if value is not None]
    if excess:
        largest = max(excess)
        relation = "reaches" if largest >= LETTER["flow_excess"] else "stays below"
        sentences.append(f"The largest flow-rate excess over a Coulomb (no-slip) boundary, {percent(largest)}, "
                         f"{relation} the letter's {percent(LETTER['flow_excess'])}.")
    inertial = inertial_numbers(steady)
    inside = sum(LETTER["inertial_low"] <= value <= LETTER["inertial_high"] for value in inertial)
    sentences.append(f"The inertial number at the wall lies in the letter's range in {inside} of {len(inertial)} "
                     "runs.")
    return {"verdict_claims": " ".join(sentences)}


def table_markdown(v):
    """The table letter vs ours, in MyST markdown."""
    def fit(shape, reading=""):
        fitted = v[f"A_{shape}{reading}"] != NOT_AVAILABLE
        return v[f"fit_{shape}{reading}"] + (f"; {v[f'n_fit_{shape}{reading}']} runs" if fitted else "")

    rows = [
        ("A, B, elongated pentagons, the letter's reading", f"A = {v['letter_A_elongated']}, B = {v['letter_B_elongated']}",
         fit("elongated", LETTER_READING)),
        ("A, B, regular pentagons, the letter's reading", f"A = {v['letter_A_regular']}, B = {v['letter_B_regular']}",
         fit("regular", LETTER_READING)),
        ("A, B, elongated pentagons, the package's reading", f"A = {v['letter_A_elongated']}, "
         f"B = {v['letter_B_elongated']}", fit("elongated")),
        ("A, B, regular pentagons, the package's reading", f"A = {v['letter_A_regular']}, B = {v['letter_B_regular']}",
         fit("regular")),
        ("flow rate over Coulomb sliding, max Q/Q<sub>no-slip</sub> − 1", f"up to {v['letter_flow_excess']}",
         f"elongated {v['flow_excess_elongated']}, regular {v['flow_excess_regular']}"),
        ("v<sub>rolling</sub> / v<sub>sliding</sub>", f"< {v['letter_rolling_ratio']}",
         f"median {v['rolling_ratio_median']}, max {v['rolling_ratio_max']}; below {v['letter_rolling_ratio']} in "
         f"{v['rolling_ratio_n_below']} of {v['rolling_ratio_n']} runs"),
        ("one master curve across θ, H, g, ρ<sub>p</sub>", "\"the results from the simulations shape a monotonic "
         "master curve\"", v["collapse"]),
        ("inertial number I at the wall", f"{v['letter_inertial_low']} – {v['letter_inertial_high']}",
         f"{v['inertial_min']} – {v['inertial_max']}"),
        (f"σ<sub>yy</sub>/σ<sub>xx</sub>, y ∈ [{v['near_wall_low']}, {v['near_wall_high']}] d",
         "rather strong deviation from 1", f"median {v['syy_over_sxx_median']}, runs {v['syy_over_sxx_range']}"),
        (f"σ<sub>xy</sub>/σ<sub>yx</sub>, y ∈ [{v['near_wall_low']}, {v['near_wall_high']}] d",
         "deviates only slightly from 1", f"median {v['sxy_over_syx_median']}, runs {v['sxy_over_syx_range']}"),
        ("base contact points at the Coulomb limit (sliding: r<sub>t</sub> = ±μ<sub>pw</sub> r<sub>n</sub>)",
         "not measured; slip below the sliding threshold, μ<sub>w</sub> < μ<sub>pw</sub>",
         f"median {v['sliding_fraction_median']}, runs {v['sliding_fraction_range']} ({v['sliding_n']} runs, "
         f"r ∈ {v['sliding_ratio_range']}); fraction − r: median {v['sliding_minus_ratio_median']}, "
         f"runs {v['sliding_minus_ratio_range']}"),
        ("shear-rate exponent n, γ̇ ∝ (h − y)<sup>n</sup>", "\"(H − y)<sup>3/2</sup> behavior\" (Bagnold: n = 1/2, "
         "velocity deficit ∝ (h − y)<sup>3/2</sup>)",
         f"median {v['shear_exponent_median']}, runs {v['shear_exponent_range']} (fit over "
         f"[{v['shear_wall_band']} d, h − {v['shear_surface_band']} d])"),
        ("h<sub>stop</sub> law (Pouliquen: θ<sub>1</sub>, θ<sub>2</sub>, L)", "curve shown, no fit given",
         f"tilted from rest: {v['hstop_law']}<br>from a flowing bed: {v['hstop_law_from_flow']}"),
        ("simulations", f"more than {v['letter_n_simulations']}, up to {v['letter_max_particles']} particles",
         f"{v['n_runs']} runs ({v['n_steady']} steady and flowing), up to {v['max_bodies']} particles"),
        ("cost of the campaign", "not given",
         f"{v['wall_hours']} wall hours, {v['wall_minutes_per_run']} min per run"),
    ]
    lines = [f"| quantity | letter | ours (preset '{v['preset']}') |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines) + "\n"
