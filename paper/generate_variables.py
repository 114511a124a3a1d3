"""Write every number of the report from data/: paper/_generated/variables.json, table.md, fig1.md, presets.md,
scaling.md, quick.md, shear_definitions.md, estimators.md, elliptic_factors.md, runs.md, variations.md.

    python paper/generate_variables.py

``variables.json`` maps names to the strings the book shows (MyST
substitutions, ``{{ name }}``); its ``raw`` entry holds the same quantities as
numbers. ``table.md`` is the table letter vs ours; ``fig1.md`` the h_stop
figure, or a note when there is no h_stop data yet. The letter's own numbers
are quoted once, in :data:`LETTER`, and in
:data:`granular_slip.analysis.fit.LETTER_SLIP_LAWS`.
"""
import inspect
import json
import math
import sys
from pathlib import Path

import numpy as np
import scipy.stats

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "figures"))
import common  # noqa: E402  (figures/common.py: in_bed, the slabs of a flowing bed)
import paths  # noqa: E402  (figures/paths.py: the one module of paths)

from granular_slip.analysis import steady as steady_state  # noqa: E402
from granular_slip.analysis.fit import (CHI2_QUANTILE, CONFIDENCE, FEW_POINTS, LETTER_SLIP_LAWS,  # noqa: E402
                                        LETTER_TOLERANCE_A, LETTER_TOLERANCE_B, TRAJECTORY_COLUMNS, chi_square_bound,
                                        fit_slip_law, fit_table, letter_agreement, normalized_residuals,
                                        partition_runs, reduced_chi_square, slip_law, wall_ratio)
from granular_slip.analysis.hstop import (DECELERATION, FLOW_VELOCITY, HIGH, HSTOP_BASE, LAUNCH, LOW,  # noqa: E402
                                          MAX_BISECTIONS, MAX_OBSERVATION, MAX_OBSERVATION_AFTER_LAUNCH,
                                          OBSERVATION_AFTER_LAUNCH, RESOLUTION, SLOWING, VERDICT_WINDOW,
                                          VERDICT_WINDOW_AFTER_LAUNCH, WINDOW_LOSS, fit_brackets, read_hstop)
from granular_slip.analysis.scaling import diameter, dimensionless_wall, scaling_family  # noqa: E402
from granular_slip.analysis.shear import (SHEAR_RATE_DEFINITIONS, SURFACE_BAND, WALL_BAND,  # noqa: E402
                                          shear_rate_exponent, wall_shear_rates)
from granular_slip.analysis.stress_balance import wall_slab_balance  # noqa: E402
from granular_slip.chute_run import SLIP_BATCHES  # noqa: E402
from granular_slip.campaign import PRESETS, base_columns, preset_configs, read_rows, run_label, run_order  # noqa: E402
from granular_slip.config import RunConfig  # noqa: E402
from granular_slip.io.atomic import atomic_write  # noqa: E402
from granular_slip.presets import SOLVER_PRESETS, measured_setting  # noqa: E402
from granular_slip.sampling import SHEAR_RATE_BAND, WallSlip  # noqa: E402

import attribution_page  # noqa: E402  (paper/attribution_page.py: the page 'What moves the slip law')
from formatting import NOT_AVAILABLE, interval, number, percent  # noqa: E402

#: The letter's claims, as it states them (its slip-law fits are in LETTER_SLIP_LAWS).
LETTER = {
    "flow_excess": 0.50,        # "the real flow rate ... can be 50 % higher than expected from simple Coulomb sliding"
    "rolling_ratio": 0.1,       # "v_slip,rolling < 0.1 v_slip,sliding"
    "inertial_low": 5e-3,       # "I ... in the range 5e-3 - 1.5e-1 at the wall"
    "inertial_high": 1.5e-1,
    "n_simulations": 40,        # "More than 40 simulations were performed"
    "max_particles": 5000,      # "filled with up to 5000 particles"
    "solid_layer": 5,           # solid fraction "increases with y in a 5 d_p wide layer"
    "height_low": 30,           # "flow depth (H/d_p ~ 30, 40, 80, 100)"
    "height_high": 100,
}
#: Heights of the slab centres averaged for the stress ratios "near the wall", in diameters:
#: the band of the wall shear rate (WallSlip's default).
NEAR_WALL = inspect.signature(WallSlip).parameters["band"].default
#: Points needed by the fits of A, B and of theta1, theta2, L.
MIN_FIT_POINTS = 3


def small_percent(value):
    """A fraction as a percentage with two significant digits, "0.17 %"."""
    return NOT_AVAILABLE if value is None or not math.isfinite(value) else f"{number(100 * value, 2)} %"


def _steady(rows):
    return [row for row in rows if row["steady"] is True and row["flowing"] is True]


def _profile_band_means(rows, names):
    """Per run, the mean of each named profile over the slabs whose centres lie in NEAR_WALL."""
    means = {name: [] for name in names}
    for row in rows:
        path = paths.profile_npz(row["name"])
        if not path.exists():
            continue
        with np.load(path) as data:
            y = data["y"] / diameter(row)
            band = (y >= NEAR_WALL[0]) & (y <= NEAR_WALL[1])
            for name in names:
                values = data[name][band]
                values = values[np.isfinite(values)]
                if values.size:
                    means[name].append(float(np.mean(values)))
    return means


def _profile_error_variables(rows):
    """The profiles' batch-means errors over the independent steady runs (partition_runs), and
    sigma_yy of the wall slab against the weight above it (analysis.stress_balance), with a verdict:
    is the scatter of the wall stress its sampling error (chi^2 per run below analysis.fit.chi_square_bound)?"""
    stress_errors, ratio_errors, balances = [], [], []
    for row in partition_runs(rows)[0]:
        profile = common.profiles(row)
        if profile is None or "stress_sem" not in profile:
            continue
        bed = common.in_bed(profile)
        stress_errors.append(float(np.median(profile["stress_sem"][bed, 1, 1] / profile["stress"][bed, 1, 1])))
        ratio_errors.append(float(np.nanmedian(profile["syy_over_sxx_sem"][bed])))
        balances.append(wall_slab_balance(profile, row["density"], row["gravity"], row["angle_deg"]))
    if not balances:
        return {name: NOT_AVAILABLE for name in ("profile_stress_error_median", "syy_over_sxx_error_median",
                                                 "wall_slab_n", "wall_slab_ratio_range", "wall_slab_residual_range",
                                                 "wall_slab_chi2", "wall_slab_verdict")}
    residuals = [b.residual for b in balances]
    chi2 = float(np.mean(np.square(residuals)))
    bound = chi_square_bound(len(residuals))
    verdict = ("That is within the sampling error: the profile stresses carry the weight, and their scatter is "
               "the sampling of single-step forces" if chi2 <= bound else
               "That is beyond the sampling error: the profile stresses miss the weight by more than sampling "
               "explains")
    return {"profile_stress_error_median": percent(float(np.median(stress_errors))),
            "syy_over_sxx_error_median": number(float(np.median(ratio_errors)), 2),
            "wall_slab_n": str(len(balances)),
            "wall_slab_ratio_range": interval((min(b.ratio for b in balances), max(b.ratio for b in balances))),
            "wall_slab_residual_range": f"{min(residuals):+.1f} to {max(residuals):+.1f}",
            "wall_slab_chi2": f"{number(chi2, 2)}, the {percent(CHI2_QUANTILE)} bound {number(bound, 2)}",
            "wall_slab_verdict": verdict}


def _contact_stress_probe_variables():
    """The every-step against sampled contact stress of one paper window
    (data/processed/probes/contact_stress_every_step/comparison.json, bench/contact_stress_accuracy.py)."""
    path = paths.PROCESSED / "probes" / "contact_stress_every_step" / "comparison.json"
    if not path.exists():
        return {"contact_stress_probe": "No probe of the every-step contact stress has been run."}
    probe = json.loads(path.read_text())
    every, sampled = probe["every_step"], probe["sampled"]

    def wall(way):
        return f"{number(way['wall_slab_over_weight'], 4)} ± {number(way['wall_slab_error'], 2)}"

    return {"contact_stress_probe": (
        f"Over the same {probe['window_frames']} frames ({number(probe['flow_s'] - probe['window_s'])}–"
        f"{number(probe['flow_s'])} s of run {probe['run_id']}), σ_yy of the wall slab is {wall(every)} of the "
        f"weight above it from every step, {wall(sampled)} from the sampled steps; the error of σ_yy in the bed "
        f"is {small_percent(every['syy_relative_error_bed_median'])} against "
        f"{small_percent(sampled['syy_relative_error_bed_median'])}, that of σ_yy/σ_xx "
        f"{number(every['syy_over_sxx_error_bed_median'], 2)} against "
        f"{number(sampled['syy_over_sxx_error_bed_median'], 2)}. Near the wall (slab centres 1–4 d) σ_yy/σ_xx is "
        f"{number(every['syy_over_sxx_near_wall'])} from every step ({number(sampled['syy_over_sxx_near_wall'])} "
        f"sampled), σ_xy/σ_yx {number(every['sxy_over_syx_near_wall'])} "
        f"({number(sampled['sxy_over_syx_near_wall'])}); the slip number is the same, "
        f"{number(every['slip_number'])}.")}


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
    """The paper base case in its 20 d cell at `fast` against the 40 d, tolerance 1e-4 probe."""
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


def _fit_variables(table, shape):
    """Strings of our fit of one shape, and a sentence comparing it with the letter's."""
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    entry = table.get(shape)
    out = {f"letter_A_{shape}": number(letter_A), f"letter_B_{shape}": number(letter_B),
           f"n_fit_{shape}": str(entry["n_points"]) if entry else "0",
           f"n_excluded_{shape}": str(entry["n_excluded"]) if entry else "0"}
    if entry is None or entry["A"] is None:
        out.update({f"A_{shape}": NOT_AVAILABLE, f"B_{shape}": NOT_AVAILABLE, f"A_ci_{shape}": "",
                    f"B_ci_{shape}": "", f"chi2_{shape}": NOT_AVAILABLE,
                    f"fit_{shape}": f"no fit ({out[f'n_fit_{shape}']} steady, flowing runs; {MIN_FIT_POINTS} needed)",
                    f"verdict_{shape}": f"With {out[f'n_fit_{shape}']} steady, flowing runs of {shape} pentagons "
                                        f"({MIN_FIT_POINTS} are needed) there is no fit to compare with the "
                                        "letter's yet."})
        return out
    out.update({f"A_{shape}": number(entry["A"]), f"B_{shape}": number(entry["B"]),
                f"A_ci_{shape}": interval(entry["A_ci"]), f"B_ci_{shape}": interval(entry["B_ci"])})
    out[f"fit_{shape}"] = (f"A = {out[f'A_{shape}']} {out[f'A_ci_{shape}']}, "
                           f"B = {out[f'B_{shape}']} {out[f'B_ci_{shape}']}")
    inside = [name for name, value, (low, high) in (("A", letter_A, entry["A_ci"]), ("B", letter_B, entry["B_ci"]))
              if low <= value <= high]
    outside = [name for name in ("A", "B") if name not in inside]
    level = percent(CONFIDENCE)
    if not outside:
        parts = [f"the letter's A and B lie inside our {level} intervals"]
    elif not inside:
        parts = [f"the letter's A and B lie outside our {level} intervals"]
    else:
        parts = [f"the letter's {inside[0]} lies inside our {level} interval", f"its {outside[0]} lies outside"]
    agreement = letter_agreement(shape, entry["A"], entry["B"])
    aim = (f"A is {agreement['A_difference']:+.0%} from the letter's and B {agreement['B_difference']:+.2f} "
           f"(aim: within {percent(LETTER_TOLERANCE_A)} and {LETTER_TOLERANCE_B:g}), so the letter's law is "
           + ("reproduced" if agreement["reproduced"] else "not reproduced"))
    out[f"verdict_{shape}"] = (f"For {shape} pentagons ({out[f'n_fit_{shape}']} runs), " + "; ".join(parts)
                               + f"; {aim}.")
    out[f"reproduced_{shape}"] = "yes" if agreement["reproduced"] else "no"
    out[f"chi2_{shape}"] = _chi2_text(entry)
    return out


def _chi2_text(entry):
    """A fit's chi^2 per degree of freedom over its runs' standard errors, with the bound a law holding
    within them stays below: "9.64 (11 degrees of freedom; the law's 95 % bound 4.8)"."""
    if entry.get("reduced_chi2") is None:
        return NOT_AVAILABLE
    return (f"{number(entry['reduced_chi2'])} ({entry['n_points'] - 2} degrees of freedom; "
            f"the law's {percent(CHI2_QUANTILE)} bound {number(entry['reduced_chi2_bound'], 2)})")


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


def _hstop_variables():
    points = read_hstop(paths.HSTOP)
    base = RunConfig.from_dict(HSTOP_BASE)
    out = {"hstop_low": number(LOW), "hstop_high": number(HIGH), "hstop_resolution": number(RESOLUTION),
           "hstop_max_bisections": str(MAX_BISECTIONS), "hstop_mu_pw": number(base.base.friction),
           "hstop_density": number(base.particles.density), "hstop_length": number(base.chute.length),
           "hstop_observe": number(base.run.duration), "hstop_window": number(VERDICT_WINDOW),
           "hstop_window_after_launch": number(VERDICT_WINDOW_AFTER_LAUNCH),
           "hstop_n_angles": str(len(points)), "hstop_n_runs": str(sum(len(p.trials) for p in points)),
           "hstop_n_bracketed": str(sum(p.bracketed for p in points)),
           "hstop_launch_angle": number(LAUNCH[0]), "hstop_launch_duration": number(LAUNCH[1]),
           "hstop_observe_after_launch": number(OBSERVATION_AFTER_LAUNCH),
           "hstop_max_observe": number(MAX_OBSERVATION),
           "hstop_max_observe_after_launch": number(MAX_OBSERVATION_AFTER_LAUNCH)}
    start = {p.angle_deg: p for p in points}
    from_flow = read_hstop(paths.HSTOP_FROM_FLOW)
    out["hstop_from_flow"] = "; ".join(
        f"h_stop({number(p.angle_deg)}°) {_bracket(p)} from a flowing bed"
        + (f", {_bracket(start[p.angle_deg])} from rest" if p.angle_deg in start else "") for p in from_flow
    ) or "not measured yet (`make hstop-from-flow`)"
    out["hstop_not_firm"] = _lower_ends_not_firm({"tilted from rest": (points, MAX_OBSERVATION),
                                                  "from a flowing bed": (from_flow, MAX_OBSERVATION_AFTER_LAUNCH)})
    out["hstop_fit"] = _hstop_fit_text(points)
    out["hstop_fit_from_flow"] = _hstop_fit_text(from_flow)
    return out, bool(points)


def _configuration_variables(preset):
    """The parameters of the preset's base case and of the campaign."""
    base = RunConfig.from_dict(PRESETS[preset].base)
    p, c, s, r = base.particles, base.chute, base.solver, base.run
    configs = preset_configs(preset).values()
    return {
        "preset": preset, "preset_description": PRESETS[preset].description,
        "n_configurations": str(len(configs)),
        "base_angle": number(c.angle_deg), "base_height": number(c.height), "base_length": number(c.length),
        "base_mu_pw": number(base.base.friction), "base_density": number(p.density), "base_gravity": number(c.gravity),
        "base_elliptic_factor": number(p.elliptic_factor), "n_vertices": str(p.n_vertices),
        "polydispersity": percent(p.polydispersity), "mu_p": number(p.friction), "e_p": number(p.restitution),
        "e_pw": number(base.base.restitution), "diameter_mm": number(p.diameter * 1e3),
        "dt_scaled": number(s.dt_scaled), "theta_scheme": number(s.theta), "tolerance": number(s.tolerance),
        "duration": number(r.duration), "averaging_window": number(r.averaging_window),
        "lengthening": _lengthening_rule(preset),
        "sampling_interval": number(r.sampling_interval), "slab_width": number(r.slab_width),
        "sample_steps": str(round(r.sampling_interval / base.dt())),
        "near_wall_low": number(NEAR_WALL[0]), "near_wall_high": number(NEAR_WALL[1]),
        "mu_pw_values": ", ".join(sorted({number(cfg.base.friction) for cfg in configs}, key=float)),
    }


def _lengthening_rule(preset):
    """A sentence stating how far the preset lengthens a run that is not steady."""
    extensions, run = PRESETS[preset].max_extensions, RunConfig.from_dict(PRESETS[preset].base).run
    if not extensions:
        return f"Runs are not lengthened: the verdict is the one at {number(run.duration)} s."
    return (f"A run that flows but is not steady (below) at its end goes on, bit for bit from its end state, "
            f"one more window at a time, at most {extensions} times "
            f"({number(run.duration + extensions * run.averaging_window)} s), and is averaged over its last "
            f"{number(run.averaging_window)} s: the letter averaged once the flow was steady.")


def _criteria_variables(preset):
    """The thresholds of the preset's steady-state verdict, the flow criterion and the fits."""
    bound = PRESETS[preset].velocity_drift_bound
    return {"steady_velocity_drift": percent(bound), "steady_energy_drift": percent(2 * bound),
            "steady_momentum_balance": percent(steady_state.MOMENTUM_BALANCE),
            "flow_velocity": number(FLOW_VELOCITY), "hstop_deceleration": percent(DECELERATION),
            "hstop_window_loss": percent(WINDOW_LOSS),
            "confidence": percent(CONFIDENCE),
            "n_bootstrap": str(inspect.signature(fit_table).parameters["n_bootstrap"].default)}


def _rolling_by_grain(steady):
    """The range of |v_rolling/v_sliding| over the steady, flowing runs of each grain shape."""
    groups = {}
    for row in steady:
        if row["v_sliding"] != 0:
            key = "regular" if row["shape"] == "regular" else f"elliptic factor {number(row['elliptic_factor'])}"
            groups.setdefault(key, []).append(abs(row["v_rolling"] / row["v_sliding"]))
    if not groups:
        return ""
    return "By grain: " + "; ".join(f"{key} {number(min(values), 2)}–{number(max(values), 2)} ({len(values)} runs)"
                                    for key, values in sorted(groups.items())) + "."


def _claim_verdicts(rolling, raw, inertial):
    """Sentences saying whether the rolling, flow-rate and regime claims hold in our runs."""
    if not rolling:
        return {"verdict_claims": "No steady, flowing run yet tests the rolling, flow-rate and regime claims."}
    sentences = []
    below = sum(value < LETTER["rolling_ratio"] for value in rolling)
    sentences.append(f"v_rolling/v_sliding is below the letter's {number(LETTER['rolling_ratio'])} in {below} of "
                     f"{len(rolling)} steady, flowing runs (at most {number(max(rolling), 2)})"
                     + ("; rolling is not negligible here." if below < len(rolling) else ", as the letter finds."))
    excess = [raw[f"flow_excess_{shape}"] for shape in ("elongated", "regular")
              if raw[f"flow_excess_{shape}"] is not None]
    if excess:
        largest = max(excess)
        relation = "reaches" if largest >= LETTER["flow_excess"] else "stays below"
        sentences.append(f"The largest flow-rate excess over a Coulomb (no-slip) boundary, {percent(largest)}, "
                         f"{relation} the letter's {percent(LETTER['flow_excess'])}.")
    inside = sum(LETTER["inertial_low"] <= value <= LETTER["inertial_high"] for value in inertial)
    sentences.append(f"The inertial number at the wall lies in the letter's range in {inside} of {len(inertial)} "
                     "runs.")
    return {"verdict_claims": " ".join(sentences)}


def _lengthened_runs(rows, preset):
    """A sentence naming the runs flowed longer than their configuration (unsteady at its end)."""
    configs = preset_configs(preset)
    longer = [row for row in rows if row["duration"] > configs[row["name"]].run.duration * (1 + 1e-9)]
    if not longer:
        return "No run has been lengthened so far."
    return ("Lengthened: " + "; ".join(f"{row['name']} to {number(row['duration'])} s "
                                       f"({'steady' if row['steady'] else 'still not steady'})" for row in longer) + ".")


def variables():
    """Every variable of the book: (strings by name, raw numbers by name, has h_stop data)."""
    preset = paths.preset()
    rows = read_rows(paths.runs_csv())
    steady = _steady(rows)
    table = fit_table(paths.DATA, preset)
    out = _configuration_variables(preset)
    out.update(_criteria_variables(preset))
    out.update({f"letter_{k}": number(v) for k, v in LETTER.items() if k not in ("flow_excess",)})
    out["letter_flow_excess"] = percent(LETTER["flow_excess"])
    out.update({"n_runs": str(len(rows)), "n_steady": str(len(steady)),
                "n_excluded": str(len(partition_runs(rows)[1])),
                "max_bodies": str(int(max((row["n_bodies"] for row in rows), default=0)))})
    raw = {"fits": table}
    for shape in ("elongated", "regular"):
        out.update(_fit_variables(table, shape))
        chosen = [row for row in steady if row["shape"] == shape and row["flow_rate_no_slip"] > 0]
        excess = max((row["flow_rate"] / row["flow_rate_no_slip"] - 1 for row in chosen), default=None)
        out[f"flow_excess_{shape}"] = percent(excess)
        raw[f"flow_excess_{shape}"] = excess
    rolling = [abs(row["v_rolling"] / row["v_sliding"]) for row in steady if row["v_sliding"] != 0]
    out["rolling_ratio_max"] = number(max(rolling, default=None), 2)
    out["rolling_ratio_n_below"] = str(sum(value < LETTER["rolling_ratio"] for value in rolling))
    out["rolling_ratio_n"] = str(len(rolling))
    out["rolling_by_grain"] = _rolling_by_grain(steady)
    inertial = [row["inertial_number_wall"] for row in steady if math.isfinite(row["inertial_number_wall"])]
    out["inertial_min"] = number(min(inertial, default=None), 2)
    out["inertial_max"] = number(max(inertial, default=None), 2)
    balance = [row["momentum_balance_error"] for row in steady]
    out["momentum_balance_max"] = percent(max(balance, default=None))
    band = _profile_band_means(steady, ("syy_over_sxx", "sxy_over_syx"))
    for name, values in band.items():
        out[f"{name}_median"] = number(float(np.median(values)) if values else None)
        out[f"{name}_range"] = interval((min(values), max(values)) if values else None)
        raw[name] = values
    out.update(_cell_check_variables())
    at_limit = [(row["mu_w"] / row["mu_pw"], row["wall_sliding_fraction"]) for row in steady
                if math.isfinite(row.get("wall_sliding_fraction", math.nan))]
    out["sliding_fractions"] = (", ".join(f"{number(fraction, 2)} at r = {number(r, 2)}" for r, fraction in sorted(at_limit))
                                if at_limit else NOT_AVAILABLE)
    out["sliding_minus_ratio_max"] = number(max((abs(f - r) for r, f in at_limit), default=None), 2)
    out["lengthened_runs"] = _lengthened_runs(rows, preset)
    failures = read_rows(paths.processed() / "failures.csv")
    out["n_failed"] = str(len(failures))
    out["failed_runs"] = ("; ".join(f"{row['name']}: {row['reason']}" for row in failures) if failures
                          else "none")
    out.update(_collapse_variables(rows, base_columns(preset), table))
    out["slip_batches"] = str(SLIP_BATCHES)
    out["slip_batches_dof"] = str(SLIP_BATCHES - 1)
    out["chi2_expected"] = number((SLIP_BATCHES - 1) / (SLIP_BATCHES - 3), 2)
    out["chi2_confidence"] = percent(CHI2_QUANTILE)
    out.update(_profile_error_variables(rows))
    out.update(_contact_stress_probe_variables())
    errors = [row["slip_number_sem"] / row["slip_number"] for row in steady
              if math.isfinite(row.get("slip_number_sem", math.nan)) and row["slip_number"] > 0]
    out["slip_error_median"] = percent(float(np.median(errors)) if errors else None)
    out["slip_error_range"] = (f"{percent(min(errors))} – {percent(max(errors))}" if errors else NOT_AVAILABLE)
    exponents = _shear_exponents(steady)
    out["shear_exponent_median"] = number(float(np.median(exponents)) if exponents else None, 2)
    out["shear_exponent_range"] = interval((min(exponents), max(exponents)) if exponents else None, 2)
    out["shear_wall_band"], out["shear_surface_band"] = number(WALL_BAND), number(SURFACE_BAND)
    raw["shear_exponents"] = exponents
    out.update(_claim_verdicts(rolling, raw, inertial))
    hours = sum(row["wall_seconds"] for row in rows) / 3600
    out["wall_hours"] = number(hours, 2)
    out["wall_minutes_per_run"] = number(60 * hours / len(rows) if rows else None, 2)
    out["wall_seconds_per_simulated_second"] = number(
        float(np.median([row["wall_seconds_per_simulated_second"] for row in rows])) if rows else None, 2)
    hstop, has_hstop = _hstop_variables()
    out.update(hstop)
    raw.update({"n_runs": len(rows), "n_steady": len(steady), "wall_hours": hours})
    return out, raw, has_hstop


def table_markdown(v):
    """The table letter vs ours, in MyST markdown."""
    def fit(shape):
        fitted = v[f"A_{shape}"] != NOT_AVAILABLE
        return v[f"fit_{shape}"] + (f"; {v[f'n_fit_{shape}']} runs" if fitted else "")

    rows = [
        ("A, B, elongated pentagons", f"A = {v['letter_A_elongated']}, B = {v['letter_B_elongated']}",
         fit("elongated")),
        ("A, B, regular pentagons", f"A = {v['letter_A_regular']}, B = {v['letter_B_regular']}", fit("regular")),
        ("flow rate over Coulomb sliding, max Q/Q<sub>no-slip</sub> − 1", f"up to {v['letter_flow_excess']}",
         f"elongated {v['flow_excess_elongated']}, regular {v['flow_excess_regular']}"),
        ("v<sub>rolling</sub> / v<sub>sliding</sub>", f"< {v['letter_rolling_ratio']}",
         f"max {v['rolling_ratio_max']}; below {v['letter_rolling_ratio']} in {v['rolling_ratio_n_below']} "
         f"of {v['rolling_ratio_n']} runs"),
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
         f"fraction {v['sliding_fractions']}"),
        ("shear-rate exponent n, γ̇ ∝ (h − y)<sup>n</sup>", "\"(H − y)<sup>3/2</sup> behavior\" (Bagnold: n = 1/2, "
         "velocity deficit ∝ (h − y)<sup>3/2</sup>)",
         f"median {v['shear_exponent_median']}, runs {v['shear_exponent_range']} (fit over "
         f"[{v['shear_wall_band']} d, h − {v['shear_surface_band']} d])"),
        ("h<sub>stop</sub> law θ<sub>1</sub>, θ<sub>2</sub>, L", "curve shown, no fit given",
         f"tilted from rest: {v['hstop_fit']}; from a flowing bed: {v['hstop_fit_from_flow']}"),
        ("simulations", f"more than {v['letter_n_simulations']}, up to {v['letter_max_particles']} particles",
         f"{v['n_runs']} runs ({v['n_steady']} steady and flowing), up to {v['max_bodies']} particles"),
        ("cost of the campaign", "not given",
         f"{v['wall_hours']} wall hours, {v['wall_minutes_per_run']} min per run"),
    ]
    lines = [f"| quantity | letter | ours (preset '{v['preset']}') |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines) + "\n"


def fig1_markdown(has_hstop, v):
    """The h_stop figure, or the note that stands in for it."""
    if not has_hstop:
        return ("```{note}\nNo h_stop data yet: `data/processed/hstop/hstop.csv` is missing, so Fig. 1 is not drawn. "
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
                + (", measured before beds were observed longer" if observed < longest else "")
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
        return ("\n```{note}\nNo h_stop from flowing beds yet: `make hstop-from-flow` writes "
                f"`{paths.HSTOP_FROM_FLOW.relative_to(paths.ROOT)}`.\n```\n")
    angle, duration = LAUNCH
    start = {p.angle_deg: p for p in read_hstop(paths.HSTOP)}
    lines = [f"\n**From a flowing bed.** Each bed was first set flowing at {number(angle)}° for {number(duration)} s, "
             f"then observed on its chute for {number(OBSERVATION_AFTER_LAUNCH)} s with the start protocol's verdict over "
             f"the final {number(VERDICT_WINDOW_AFTER_LAUNCH)} s, and longer, up to "
             f"{number(MAX_OBSERVATION_AFTER_LAUNCH)} s, while it was still slowing (`make hstop-from-flow`).\n",
             "| θ [deg] | h_stop, tilted from rest | h_stop, from a flowing bed |", "|---|---|---|"]
    lines += [f"| {number(p.angle_deg)} | {_bracket(start[p.angle_deg]) if p.angle_deg in start else NOT_AVAILABLE} | "
              f"{_bracket(p)} |" for p in points]
    lines += ["", "| θ [deg] | H / d | ⟨v_x⟩ at the end of the launch [m/s] | observed after the launch [s] | "
              f"⟨v_x⟩ over the final {number(VERDICT_WINDOW_AFTER_LAUNCH)} s [m/s] | verdict |", "|---|---|---|---|---|---|"]
    lines += [f"| {number(p.angle_deg)} | {number(t.height)} | {number(t.launch_velocity)} | {number(t.observed)} | "
              f"{number(t.mean_velocity)} | {verdict_label(t)} |" for p in points for t in p.trials]
    return "\n".join(lines) + "\n"


def presets_markdown():
    """The solver presets with their measured cost and errors (data/processed/convergence/steady_front.json)."""
    source = paths.PROCESSED / "convergence" / "steady_front.json"
    if not source.exists():
        return "```{note}\nNo speed/accuracy front yet: run `bench/steady_front.py`.\n```\n"
    study = json.loads(source.read_text())
    settings = study["summary"]["settings"]
    labels = {"slip_number": "v<sub>slip</sub>/(γ̇<sub>w</sub> d)", "mu_w": "μ<sub>w</sub>", "phi_bulk": "bulk φ",
              "syy_over_sxx_bulk": "bulk σ<sub>yy</sub>/σ<sub>xx</sub>"}
    observables = tuple(labels)
    header = ("| preset | dt √(g/d) | tolerance | wall s per simulated s | steps at the cap | mean overlap [d] | "
              + " | ".join(f"error of {labels[name]} ± 2σ" for name in observables) + " |")
    lines = [header, "|" + "---|" * (6 + len(observables))]
    for preset, keys in SOLVER_PRESETS.items():
        measured = measured_setting(study, preset)
        entry = settings.get(measured)
        if entry is None or "errors" not in entry:
            lines.append(f"| {preset} | {keys['dt_scaled']} | {keys['tolerance']:.0e} | not measured |"
                         + " |" * (2 + len(observables)))
            continue
        errors = " | ".join(f"{small_percent(entry['errors'][k]['error'])} ± "
                            f"{small_percent(2 * entry['errors'][k]['uncertainty'])}" for k in observables)
        lines.append(f"| {preset} | {keys['dt_scaled']} | {keys['tolerance']:.0e} "
                     f"| {number(entry['wall_s_per_simulated_s']['mean'])} "
                     f"| {small_percent(entry['unconverged_fraction']['mean'])} | {number(entry['mean_overlap_d']['mean'], 2)} "
                     f"| {errors} |")
    return "\n".join(lines) + "\n"


def scaling_markdown(rows, base):
    """The runs at other g and rho_p beside the base case, in units of d, sqrt(d / g) and rho_p."""
    centre, others = scaling_family(rows, base)
    if centre is None or not others:
        return ("```{note}\nNo g or ρ_p variation of the base case in this preset yet: the scaling is shown "
                "when `data/processed/<preset>/runs.csv` holds the base case and one of them.\n```\n")
    labels = {"slip_number": "v<sub>slip</sub>/(γ̇<sub>w</sub> d)", "v_slip": "v<sub>slip</sub>/√(gd)",
              "gamma_dot_wall": "γ̇<sub>w</sub>√(d/g)", "inertial_number_wall": "I<sub>w</sub>", "mu_w": "μ<sub>w</sub>",
              "pressure_wall": "σ<sub>w</sub>/(ρ<sub>p</sub> g d)"}
    lines = ["| g [m/s²] | ρ<sub>p</sub> [kg/m³] | steady, flowing | " + " | ".join(labels.values()) + " |",
             "|" + "---|" * (3 + len(labels))]
    reference = dimensionless_wall(centre)
    for row in [centre, *others]:
        values = dimensionless_wall(row)
        cells = [number(values[key]) if row is centre else
                 f"{number(values[key])} ({values[key] / reference[key] - 1:+.0%})" for key in labels]
        lines.append(f"| {number(row['gravity'])} | {number(row['density'])} | "
                     f"{'yes' if row['steady'] is True and row['flowing'] is True else 'no'} | " + " | ".join(cells) + " |")
    family = [centre, *others]
    twins = [(a, b) for i, a in enumerate(family) for b in family[i + 1:]
             if all(a[column] == b[column] for column in TRAJECTORY_COLUMNS)]
    note = "".join(
        f" g = {number(a['gravity'])}, ρ<sub>p</sub> = {number(a['density'])} and g = {number(b['gravity'])}, "
        f"ρ<sub>p</sub> = {number(b['density'])} are one trajectory, bit for bit (their slip numbers, μ<sub>w</sub> and "
        "solver iterations are equal): their ρ<sub>p</sub> differ by a power of two and their g by a power of four, "
        "which scale every number "
        "exactly, so the fits count them once." for a, b in twins)
    return "\n".join(lines) + "\n\nIn brackets: the difference from the base case (first row)." + note + "\n"


def quick_markdown():
    """The quick campaign's slip law (the quick-campaign test's) beside the paper campaign's, per shape, from
    their published ``slip_law.json``."""
    laws = {name: paths.processed(name) / "slip_law.json" for name in ("quick", "paper")}
    if not all(path.exists() for path in laws.values()):
        return ("```{note}\nThe quick and paper campaigns' slip laws are compared once both "
                "`data/processed/quick/slip_law.json` and `data/processed/paper/slip_law.json` exist.\n```\n")
    published = {name: json.loads(path.read_text()) for name, path in laws.items()}
    quick = RunConfig.from_dict(PRESETS["quick"].base)
    lines = ["| shape | quick: runs | quick: A | quick: B | paper: runs | paper: A | paper: B | A quick/paper − 1 "
             "| B quick − paper |", "|" + "---|" * 9]
    for shape in ("elongated", "regular"):
        q, w = published["quick"].get(shape), published["paper"].get(shape)
        if q is None or w is None:
            continue
        both = q["A"] is not None and w["A"] is not None
        lines.append(f"| {shape} | {q['n_points']} | {number(q['A'])} {interval(q['A_ci'])} | "
                     f"{number(q['B'])} {interval(q['B_ci'])} | {w['n_points']} | {number(w['A'])} {interval(w['A_ci'])} | "
                     f"{number(w['B'])} {interval(w['B_ci'])} | "
                     + (f"{q['A'] / w['A'] - 1:+.0%} | {q['B'] - w['B']:+.2f} |" if both else "n/a | n/a |"))
    return ("\n".join(lines) + "\n\n" + replicas_markdown()
            + f"\nQuick cell: H = {number(quick.chute.height)} d, L = {number(quick.chute.length)} d, "
            f"θ = {number(quick.chute.angle_deg)}°, {number(quick.run.duration)} s of flow, the last "
            f"{number(quick.run.averaging_window)} s averaged; its runs are judged steady under a velocity drift of "
            f"{percent(PRESETS['quick'].velocity_drift_bound)} (the paper's: {percent(PRESETS['paper'].velocity_drift_bound)}).\n"
            + _few_points_note([campaign[shape]["n_points"] for campaign in published.values()
                                for shape in ("elongated", "regular")
                                if shape in campaign and campaign[shape]["A"] is not None]))


def replicas_markdown():
    """The quick law's scatter between realisations (the tolerance of the quick-campaign test), from
    ``data/processed/quick/replicas.json``: per shape, every seed's A and B, their mean and standard
    deviation, the prediction interval of one more realisation, and the runs left out (jammed)."""
    path = paths.processed("quick") / "replicas.json"
    if not path.exists():
        return ("The scatter between realisations is shown once `make campaign-replicas` has written "
                "`data/processed/quick/replicas.json`.\n")
    table = json.loads(path.read_text())
    lines = ["| shape | realisations | A per seed | A mean ± sd | A interval | B per seed | B mean ± sd "
             "| B interval | left out |", "|" + "---|" * 9]
    for shape in ("elongated", "regular"):
        entry = table[shape]
        fits = entry["fits"]
        cells = [f"{shape} | {entry['n_realisations']}"]
        for key in ("A", "B"):
            cells += [", ".join(number(f[key]) for f in fits),
                      f"{number(entry[key + '_mean'])} ± {number(entry[key + '_sd'])}", interval(entry[key + "_interval"])]
        cells.append("; ".join(f"{name} ({why})" for f in fits for name, why in f["left_out"]) or "none")
        lines.append("| " + " | ".join(cells) + " |")
    confidence = table["elongated"]["confidence"]
    seeds = ", ".join(str(f["seed"]) for f in table["elongated"]["fits"])
    return ("**Scatter between realisations.** The same six runs, deposited from seeds " + seeds
            + " (seed 0 is the quick campaign above; `make campaign-replicas`), each seed fitted on its own. "
            f"The interval is the {confidence:.0%} Student prediction interval of one more realisation: "
            "the quick-campaign test (`tests/validation/test_quick_campaign_slip_law.py`) asserts that a quick campaign run from scratch lands in it.\n\n" + "\n".join(lines) + "\n")


def elliptic_factors_markdown(table, factors):
    """A and B per elliptic factor of the elongated pentagons, from the fit table.

    Parameters
    ----------
    table : dict
        :func:`granular_slip.analysis.fit.fit_table` of the preset.
    factors : iterable of float
        The factors the preset runs (each listed, fitted or not).
    """
    regular = table.get("regular")
    relative = regular is not None and regular["A"] is not None
    letter_ratio = LETTER_SLIP_LAWS["elongated"][0] / LETTER_SLIP_LAWS["regular"][0]
    letter_shift = LETTER_SLIP_LAWS["elongated"][1] - LETTER_SLIP_LAWS["regular"][1]
    lines = ["| elliptic factor | fitted runs | A | B | A / A<sub>regular</sub> | B − B<sub>regular</sub> "
             "| χ² per degree of freedom |", "|---|---|---|---|---|---|---|"]
    for factor in sorted(factors):
        entry = table.get(f"elongated_ef{factor:g}")
        if entry is None or entry["A"] is None:
            count = 0 if entry is None else entry["n_points"]
            lines.append(f"| {number(factor)} | {count} | no fit yet ({MIN_FIT_POINTS} needed) | | | | |")
        else:
            versus = (f"{number(entry['A'] / regular['A'])} | {entry['B'] - regular['B']:+.2f}" if relative
                      else "n/a | n/a")
            lines.append(f"| {number(factor)} | {entry['n_points']} | {number(entry['A'])} {interval(entry['A_ci'])} "
                         f"| {number(entry['B'])} {interval(entry['B_ci'])} | {versus} | {_chi2_text(entry)} |")
    lines.append(f"| letter (factor not given) | | {number(LETTER_SLIP_LAWS['elongated'][0])} "
                 f"| {number(LETTER_SLIP_LAWS['elongated'][1])} | {number(letter_ratio)} | {letter_shift:+.2f} | |")
    fitted = {f: table[f"elongated_ef{f:g}"] for f in factors
              if table.get(f"elongated_ef{f:g}") is not None and table[f"elongated_ef{f:g}"]["A"] is not None}
    closest = ""
    if relative and fitted:
        factor = min(fitted, key=lambda f: abs(math.log(fitted[f]["A"] / regular["A"] / letter_ratio)))
        closest = (f"\nThe factor whose A / A<sub>regular</sub> comes closest to the letter's "
                   f"{number(letter_ratio)} is {number(factor)} ({number(fitted[factor]['A'] / regular['A'])}); "
                   f"its A is still {number(LETTER_SLIP_LAWS['elongated'][0] / fitted[factor]['A'], 2)}× below the "
                   f"letter's, as the regular pentagons' is {number(LETTER_SLIP_LAWS['regular'][0] / regular['A'], 2)}×.\n")
    return "\n".join(lines) + "\n" + closest + _few_points_note([entry["n_points"] for entry in fitted.values()])


def _master_curve_residuals(rows, base, table):
    """The fitted runs of the base grain against its fit: ``(varied, alone)``, lists of
    ``(row, relative residual, residual in standard errors of the row's slip number)``, ``varied``
    for the runs that differ from the base case in more than μ_pw, ``alone`` for the μ_pw series;
    None without a fit of the base grain."""
    entry = table.get(base["shape"])
    if entry is None or entry["A"] is None:
        return None
    varied, alone = [], []
    fitted = partition_runs(rows, shape=base["shape"], elliptic_factor=base["elliptic_factor"])[0]
    for row, z in zip(fitted, normalized_residuals(fitted, entry["A"], entry["B"])):
        item = (row, row["slip_number"] / slip_law(wall_ratio(row), entry["A"], entry["B"]) - 1, float(z))
        differs = any(row[column] != base[column] for column in ("angle_deg", "height", "gravity", "density"))
        (varied if differs else alone).append(item)
    return sorted(varied, key=lambda item: run_order(item[0])), alone


def _rms(values):
    return math.sqrt(np.mean(np.square(values)))


def _collapse_variables(rows, base, table):
    """The table row's summary of :func:`_master_curve_residuals`."""
    residuals = _master_curve_residuals(rows, base, table)
    if residuals is None or not residuals[0]:
        return {"collapse": NOT_AVAILABLE}
    varied, alone = residuals
    each = "; ".join(f"{run_label(row, base).split(', ', 1)[1]} {z:+.1f}" for row, _, z in varied)
    return {"collapse": (f"residual from the fit, in standard errors: {each}; the μ<sub>pw</sub> series: rms "
                         f"{_rms([z for _, _, z in alone]):.1f}")}


def variations_markdown(rows, base, table):
    """Do the runs at other θ, H, g and ρ_p fall on the master curve of the base grain? Each fitted run
    of the base shape and factor that differs from the base case in more than μ_pw, beside the fit's
    value at its r, and the scatter of the μ_pw runs about the same fit for scale."""
    residuals = _master_curve_residuals(rows, base, table)
    if residuals is None:
        return "```{note}\nNo fit of the base grain yet.\n```\n"
    varied, alone = residuals
    if not varied:
        return "```{note}\nNo fitted run of the base grain at another θ, H, g or ρ_p yet.\n```\n"
    entry = table[base["shape"]]
    lines = ["| run | r = μ<sub>w</sub>/μ<sub>pw</sub> | v<sub>slip</sub>/(γ̇<sub>w</sub> d) | fit at r "
             "| relative residual | residual / standard error |", "|---|---|---|---|---|---|"]
    for row, relative, z in varied:
        ratio = wall_ratio(row)
        lines.append(f"| {run_label(row, base)} | {number(ratio)} | {_with_error(row)} "
                     f"| {number(slip_law(ratio, entry['A'], entry['B']))} | {relative:+.0%} | {z:+.1f} |")
    series, z = [relative for _, relative, _ in alone], [z for _, _, z in alone]
    scale = (f"The {len(series)} runs that vary only μ<sub>pw</sub> scatter about the same fit by "
             f"{min(series):+.0%} to {max(series):+.0%} (rms {_rms(series):.0%}), "
             f"{min(z):+.1f} to {max(z):+.1f} standard errors (rms {_rms(z):.1f}). If the fitted form held and "
             f"the errors were the whole scatter, each residual in standard errors would be a t with "
             f"{SLIP_BATCHES - 1} degrees of freedom (the errors are estimates from {SLIP_BATCHES} batches): rms "
             f"{math.sqrt((SLIP_BATCHES - 1) / (SLIP_BATCHES - 3)):.1f}, beyond "
             f"±{scipy.stats.t.ppf(0.975, SLIP_BATCHES - 1):.1f} in 5 % of runs and beyond "
             f"±{scipy.stats.t.ppf(0.995, SLIP_BATCHES - 1):.1f} in 1 %.")
    return (f"Fit: the {base['shape']} grain's ({len(varied) + len(alone)} runs, the ones below included).\n\n"
            + "\n".join(lines) + "\n\n" + scale + "\n")


def runs_markdown(rows, base):
    """Every finished run of the preset: its verdict and wall values, one row each."""
    lines = ["| run | flow [s] | steady (velocity drift) | mean velocity [m/s] | v<sub>slip</sub>/(γ̇<sub>w</sub> d) "
             "| r = μ<sub>w</sub>/μ<sub>pw</sub> | I<sub>w</sub> | flow excess | v<sub>rolling</sub>/v<sub>sliding</sub> "
             "| at the Coulomb limit | wall s |", "|" + "---|" * 11]
    for row in sorted(rows, key=run_order):
        verdict = "yes" if row["steady"] is True else "no"
        verdict += "" if row["flowing"] is True else ", not flowing"
        excess = row["flow_rate"] / row["flow_rate_no_slip"] - 1 if row["flow_rate_no_slip"] > 0 else None
        rolling = row["v_rolling"] / row["v_sliding"] if row["v_sliding"] != 0 else None
        lines.append(f"| {run_label(row, base)} | {number(row['duration'])} | {verdict} ({row['velocity_drift']:.1%}) "
                     f"| {row['mean_velocity']:.3f} | {_with_error(row)} | {number(wall_ratio(row))} "
                     f"| {number(row['inertial_number_wall'])} | {NOT_AVAILABLE if excess is None else f'{excess:.1%}'} "
                     f"| {number(rolling, 2)} "
                     f"| {number(row['wall_sliding_fraction'], 2)} | {number(row['wall_seconds'], 4)} |")
    return "\n".join(lines) + "\n"


def _with_error(row):
    """A row's slip number with its batch-means standard error, "0.516 ± 0.032" (the number alone without one)."""
    error = row.get("slip_number_sem", math.nan)
    return number(row["slip_number"]) + (f" ± {number(error, 2)}" if math.isfinite(error) else "")


def _few_points_note(counts):
    """A warning under a table of fits when one rests on fewer than FEW_POINTS runs ('' otherwise)."""
    few = sorted({n for n in counts if n < FEW_POINTS})
    if not few:
        return ""
    return (f"\nIntervals of fits through {' or '.join(map(str, few))} runs are the spread of fits through subsets "
            f"of the same runs, not {percent(CONFIDENCE)} confidence intervals: they understate the uncertainty "
            f"(below {FEW_POINTS} runs; `granular_slip.analysis.fit`).\n")


def shear_definitions_markdown(rows, base_factor):
    """A and B of each shape's fitted runs under each definition of the wall shear rate
    (:func:`granular_slip.analysis.shear.wall_shear_rates`), from their committed profiles."""
    names = [*SHEAR_RATE_DEFINITIONS, "depth average"]
    bands = {name: f"slab centres in [{number(low)} d, {number(high)} d]" for name, (low, high)
             in SHEAR_RATE_DEFINITIONS.items()}
    bands["depth average"] = "(v<sub>x</sub>(h) − v<sub>slip</sub>)/h, h the free surface"
    lines = ["| shape | γ̇<sub>w</sub> | definition | runs | A | B | median γ̇<sub>w</sub> / ours |", "|" + "---|" * 7]
    for shape, factor in (("elongated", base_factor), ("regular", 1.0)):
        fitted = [row for row in partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
                  if paths.profile_npz(row["name"]).exists()]
        if len(fitted) < MIN_FIT_POINTS:
            continue
        rates = []
        for row in fitted:
            with np.load(paths.profile_npz(row["name"])) as data:
                rates.append(wall_shear_rates(data["y"], data["velocity"][:, 0], data["solid_fraction"],
                                              row["v_slip"], diameter(row)))
        ratios = [wall_ratio(row) for row in fitted]
        for name in names:
            slips = [row["v_slip"] / (rate[name] * diameter(row)) for row, rate in zip(fitted, rates)]
            fit = fit_slip_law(ratios, slips)
            relative = np.median([rate[name] / row["gamma_dot_wall"] for row, rate in zip(fitted, rates)])
            label = f"{name} (ours)" if SHEAR_RATE_DEFINITIONS.get(name) == SHEAR_RATE_BAND else name
            lines.append(f"| {shape} | {label} | {bands[name]} | {len(fitted)} | {number(fit.A)} {interval(fit.A_ci)} "
                         f"| {number(fit.B)} {interval(fit.B_ci)} | {number(relative)} |")
    if len(lines) == 2:
        return "```{note}\nNo shape has three fitted runs with profiles yet.\n```\n"
    return "\n".join(lines) + "\n\nLayer k is the slab between (k − 1) d and k d above the base.\n"


def estimators_markdown(rows, base_factor):
    """A and B of each shape's fitted runs by three least-squares estimators: on y (ours), on log y,
    and on y weighted by the runs' batch-means errors; with each one's chi^2 per degree of freedom."""
    lines, notes = ["| shape | least squares | runs | A | B | χ² per degree of freedom |", "|" + "---|" * 6], []
    for shape, factor in (("elongated", base_factor), ("regular", 1.0)):
        fitted = partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
        if len(fitted) < MIN_FIT_POINTS:
            continue
        errors = [row.get("slip_number_sem", math.nan) for row in fitted]
        estimators = [("on y, unweighted (ours)", {}), ("on log y", {"log_space": True})]
        if all(math.isfinite(error) and error > 0 for error in errors):
            estimators.append(("on y, weighted by 1/σ²", {"errors": errors}))
        spans = []
        for label, options in estimators:
            fit = fit_slip_law([wall_ratio(row) for row in fitted], [row["slip_number"] for row in fitted], **options)
            chi2 = reduced_chi_square(fitted, fit.A, fit.B)
            lines.append(f"| {shape} | {label} | {len(fitted)} | {number(fit.A)} {interval(fit.A_ci)} "
                         f"| {number(fit.B)} {interval(fit.B_ci)} | {NOT_AVAILABLE if chi2 is None else number(chi2)} |")
            spans.append((fit.A, fit.B))
        (A_low, A_high), (B_low, B_high) = [(min(v), max(v)) for v in zip(*spans)]
        letter_A, letter_B = LETTER_SLIP_LAWS[shape]
        notes.append(f"{shape}: A spans {number(A_low)}–{number(A_high)} and B {number(B_low)}–{number(B_high)} "
                     f"over the estimators; the letter's A = {number(letter_A)} is {number(letter_A / A_high, 2)}× "
                     f"the largest, and its B = {number(letter_B)} "
                     + (f"lies {B_low - letter_B:.2f} below the smallest." if letter_B < B_low else
                        f"lies {letter_B - B_high:.2f} above the largest." if letter_B > B_high else
                        "lies inside the span."))
    if len(lines) == 2:
        return "```{note}\nNo shape has three fitted runs yet.\n```\n"
    return "\n".join(lines) + "\n\n" + " ".join(notes) + "\n"


def _write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as temporary:
        Path(temporary).write_text(text)
    print(f"wrote {path}")


def main():
    strings, raw, has_hstop = variables()
    _write(paths.VARIABLES_JSON, json.dumps({**strings, "raw": raw}, indent=1, sort_keys=True) + "\n")
    _write(paths.TABLE_MD, table_markdown(strings))
    _write(paths.GENERATED / "fig1.md", fig1_markdown(has_hstop, strings))
    _write(paths.GENERATED / "presets.md", presets_markdown())
    _write(paths.GENERATED / "quick.md", quick_markdown())
    factors = {c.particles.elliptic_factor for c in preset_configs(paths.preset()).values()
               if c.particles.shape == "elongated"}
    _write(paths.GENERATED / "elliptic_factors.md", elliptic_factors_markdown(raw["fits"], factors))
    rows, base = read_rows(paths.runs_csv()), base_columns(paths.preset())
    _write(paths.GENERATED / "shear_definitions.md", shear_definitions_markdown(rows, base["elliptic_factor"]))
    _write(paths.GENERATED / "estimators.md", estimators_markdown(rows, base["elliptic_factor"]))
    _write(paths.GENERATED / "scaling.md", scaling_markdown(rows, base))
    _write(paths.GENERATED / "runs.md", runs_markdown(rows, base))
    _write(paths.GENERATED / "variations.md", variations_markdown(rows, base, raw["fits"]))
    _write(paths.GENERATED / "attribution.md", attribution_page.markdown(paths.PROCESSED / "attribution"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
