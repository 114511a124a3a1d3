"""The page 'Method' (paper/method.md): the preset's parameters, the steady-state and flow criteria,
the fits' settings, the h_stop protocol, and the table of elliptic factors (elliptic_factors.md)."""
import inspect
import math

from formatting import interval, number, percent
from granular_slip.analysis import steady as steady_state
from granular_slip.analysis.fit import CHI2_QUANTILE, CONFIDENCE, LETTER_SLIP_LAWS, fit_table
from granular_slip.analysis.hstop import (DECELERATION, FLOW_VELOCITY, HIGH, HSTOP_BASE, LAUNCH, LOW,
                                          MAX_BISECTIONS, MAX_OBSERVATION, MAX_OBSERVATION_AFTER_LAUNCH,
                                          OBSERVATION_AFTER_LAUNCH, RESOLUTION, VERDICT_WINDOW,
                                          VERDICT_WINDOW_AFTER_LAUNCH, WINDOW_LOSS)
from granular_slip.campaign import CHOSEN_ELLIPTIC_FACTOR, PRESETS, preset_configs
from granular_slip.chute_run import SLIP_BATCHES
from granular_slip.config import RunConfig

from .shared import MIN_FIT_POINTS, NEAR_WALL, chi2_text, few_points_note


#: How each convergence criterion of ``solver.criterion`` reads in the text; ``{}`` is the tolerance.
CRITERIA = {"quad": "LMGC90's quadratic-mean norms of the impulse change fall below the tolerance {}",
            "maxm": "LMGC90's maximum norms of the impulse change fall below the tolerance {}",
            "qm16": "LMGC90's 'QM/16' holds (the quadratic-mean norms of the impulse change below the tolerance {} "
                    "and the maximum norms below 16.666 times it)"}
#: Where each ``solver.contact_configuration`` detects a step's contacts.
CONTACT_CONFIGURATIONS = {"start": "at the configuration q<sub>i</sub>",
                          "predicted": "at the configuration q<sub>i</sub> + (1 − θ) Δt v<sub>i</sub>, LMGC90's"}
#: The gap of a face point clipped to the reference face under each ``solver.face_gap``.
FACE_GAPS = {"clipped": "the clipped point's own", "vertex": "its incident vertex's, LMGC90's shadow overlap"}
#: The columns a preset's configurations may vary, as the text names them.
VARIED = {"mu_pw": "μ_pw", "shape": "the shape", "elliptic_factor": "the elliptic factor", "angle_deg": "θ",
          "height": "H", "gravity": "g", "density": "ρ_p"}


def variables(campaign):
    out = _configuration_variables(campaign.preset)
    out.update(_numerics_variables(campaign.preset))
    out.update(_elliptic_factor_variables(campaign.preset))
    out.update(_criteria_variables(campaign.preset))
    out.update(_hstop_protocol_variables())
    out["lengthened_runs"] = _lengthened_runs(campaign.rows, campaign.preset)
    out["slip_batches"] = str(SLIP_BATCHES)
    out["slip_batches_dof"] = str(SLIP_BATCHES - 1)
    out["chi2_expected"] = number((SLIP_BATCHES - 1) / (SLIP_BATCHES - 3), 2)
    out["chi2_confidence"] = percent(CHI2_QUANTILE)
    return out, {}


def files(campaign, strings):
    factors = {c.particles.elliptic_factor for c in preset_configs(campaign.preset).values()
               if c.particles.shape == "elongated"}
    letter = (elliptic_factors_markdown(campaign.letter_table, factors, chi2=False) if campaign.letter_table is not None
              else f"No fits under the letter's reading: {campaign.letter_label}.\n")
    return {"elliptic_factors.md": "Under the package's reading:\n\n" + elliptic_factors_markdown(campaign.table, factors)
            + "\nUnder the letter's reading:\n\n" + letter}


def _configuration_variables(preset):
    """The parameters of the preset's base case and of the campaign."""
    base = RunConfig.from_dict(PRESETS[preset].base)
    p, c, s, r = base.particles, base.chute, base.solver, base.run
    configs = preset_configs(preset).values()
    return {
        "base_angle": number(c.angle_deg), "base_height": number(c.height), "base_length": number(c.length),
        "base_mu_pw": number(base.base.friction), "base_density": number(p.density), "base_gravity": number(c.gravity),
        "base_elliptic_factor": number(p.elliptic_factor, 4), "n_vertices": str(p.n_vertices),
        "polydispersity": percent(p.polydispersity), "mu_p": number(p.friction), "e_p": number(p.restitution),
        "e_pw": number(base.base.restitution), "diameter_mm": number(p.diameter * 1e3),
        "dt_scaled": number(s.dt_scaled), "theta_scheme": number(s.theta), "tolerance": number(s.tolerance),
        "duration": number(r.duration), "averaging_window": number(r.averaging_window),
        "lengthening": _lengthening_rule(preset),
        "sampling_interval": number(r.sampling_interval), "slab_width": number(r.slab_width),
        "sample_steps": str(round(r.sampling_interval / base.dt())),
        "near_wall_low": number(NEAR_WALL[0]), "near_wall_high": number(NEAR_WALL[1]),
        "mu_pw_values": ", ".join(sorted({number(cfg.base.friction) for cfg in configs}, key=float)),
        "varied_parameters": _varied(configs),
        "contact_stress_setting": ("averages the contact forces of every step" if r.contact_stress == "every_step"
                                   else "runs without it"),
    }


def _varied(configs):
    """What the preset's configurations vary, "μ_pw, the shape, θ, H, g and ρ_p"."""
    values = {"mu_pw": {c.base.friction for c in configs}, "shape": {c.particles.shape for c in configs},
              "elliptic_factor": {c.particles.elliptic_factor for c in configs if c.particles.shape == "elongated"},
              "angle_deg": {c.chute.angle_deg for c in configs}, "height": {c.chute.height for c in configs},
              "gravity": {c.chute.gravity for c in configs}, "density": {c.particles.density for c in configs}}
    varied = [VARIED[name] for name, found in values.items() if len(found) > 1]
    if not varied:
        return "nothing"
    return varied[0] if len(varied) == 1 else ", ".join(varied[:-1]) + " and " + varied[-1]


def _numerics_variables(preset):
    """The preset's contact detection, face gaps and convergence criterion, as the text states them."""
    solver = RunConfig.from_dict(PRESETS[preset].base).solver
    return {"contact_configuration": CONTACT_CONFIGURATIONS[solver.contact_configuration or "start"],
            "face_gap": FACE_GAPS[solver.face_gap or "clipped"],
            "convergence": CRITERIA[solver.criterion].format(number(solver.tolerance, 4)),
            "max_iterations": str(solver.max_iterations)}


def _elliptic_factor_variables(preset):
    """The preset's elongated grain: its factor and vertex placement, and how the factor was chosen."""
    particles = RunConfig.from_dict(PRESETS[preset].base).particles
    axis = particles.vertex_axis or "minor"
    grain = (f"elliptic factor {number(particles.elliptic_factor, 4)}, vertex 0 on the {axis} axis"
             + (" (LMGC90's rigidOvoidPolygon)" if axis == "major" else ""))
    chosen = particles.elliptic_factor == CHOSEN_ELLIPTIC_FACTOR and axis == "major"
    if chosen:
        letter_ratio = LETTER_SLIP_LAWS["elongated"][0] / LETTER_SLIP_LAWS["regular"][0]
        how = ("the factor the decision rule of `data/processed/elliptic-factor-band/decision_rule.md` chooses, fixed "
               "before its runs: the one whose A over the regular pentagons' A, under the letter's reading, matches "
               f"the letter's {number(LETTER_SLIP_LAWS['elongated'][0])} / {number(LETTER_SLIP_LAWS['regular'][0])} = "
               f"{number(letter_ratio)} (the page 'The elongated grain')")
    else:
        guessed = [c for c in preset_configs("paper").values() if c.particles.shape == "elongated"]
        factors = sorted({c.particles.elliptic_factor for c in guessed})
        others = sorted({c.base.friction for c in guessed if c.particles.elliptic_factor != factors[len(factors) // 2]})
        how = (f"chosen before any run as the middle of the factors {', '.join(number(f) for f in factors)} that preset "
               f"'paper' runs (the others at μ_pw = {', '.join(number(m) for m in others)}), so that the others bracket "
               "how much the unknown choice moves A and B (their fits are drawn dotted in Fig. 4), and kept because "
               "the θ, H, g and ρ_p variations are run at it")
    return {"elongated_grain": grain, "elliptic_factor_choice": how}


def _lengthening_rule(preset):
    """A sentence stating how far the preset lengthens a run that is not steady."""
    extensions, run = PRESETS[preset].max_extensions, RunConfig.from_dict(PRESETS[preset].base).run
    if not extensions:
        return f"Runs are not lengthened: the verdict is the one at {number(run.duration)} s."
    return (f"A run that flows but is not steady (below) at its end goes on, bit for bit from its end state, "
            f"one more window at a time, at most {'once' if extensions == 1 else f'{extensions} times'} "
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


def _hstop_protocol_variables():
    """The settings of both h_stop protocols (granular_slip.analysis.hstop)."""
    base = RunConfig.from_dict(HSTOP_BASE)
    numerics = (f"elliptic factor {number(base.particles.elliptic_factor)} with vertex 0 on the "
                f"{base.particles.vertex_axis or 'minor'} axis, dt √(g/d) = {number(base.solver.dt_scaled)}, "
                f"Gauss–Seidel until {CRITERIA[base.solver.criterion].format(number(base.solver.tolerance))}, "
                f"contacts detected {CONTACT_CONFIGURATIONS[base.solver.contact_configuration or 'start']}")
    return {"hstop_numerics": numerics, "hstop_low": number(LOW), "hstop_high": number(HIGH),
            "hstop_resolution": number(RESOLUTION),
            "hstop_max_bisections": str(MAX_BISECTIONS), "hstop_mu_pw": number(base.base.friction),
            "hstop_density": number(base.particles.density), "hstop_length": number(base.chute.length),
            "hstop_observe": number(base.run.duration), "hstop_window": number(VERDICT_WINDOW),
            "hstop_window_after_launch": number(VERDICT_WINDOW_AFTER_LAUNCH),
            "hstop_launch_angle": number(LAUNCH[0]), "hstop_launch_duration": number(LAUNCH[1]),
            "hstop_observe_after_launch": number(OBSERVATION_AFTER_LAUNCH),
            "hstop_max_observe": number(MAX_OBSERVATION),
            "hstop_max_observe_after_launch": number(MAX_OBSERVATION_AFTER_LAUNCH)}


def _lengthened_runs(rows, preset):
    """A sentence counting the runs flowed longer than their configuration (unsteady at its end), the
    durations they reach, and naming those still not steady (each run's flow time is on the page 'Every run')."""
    configs = preset_configs(preset)
    longer = [row for row in rows if row["duration"] > configs[row["name"]].run.duration * (1 + 1e-9)]
    if not longer:
        return "No run is lengthened."
    durations = [row["duration"] for row in longer]
    unsteady = [row["name"] for row in longer if not row["steady"]]
    reached = (number(min(durations)) if min(durations) == max(durations)
               else f"{number(min(durations))}–{number(max(durations))}")
    return (f"{len(longer)} of the {len(rows)} runs are lengthened, to {reached} s; {len(longer) - len(unsteady)} of them are steady at their end"
            + (f", {len(unsteady)} are not ({', '.join(unsteady)})." if unsteady else "."))


def elliptic_factors_markdown(table, factors, *, chi2=True):
    """A and B per elliptic factor of the elongated pentagons, from the fit table.

    Parameters
    ----------
    table : dict
        The preset's fits under one reading: :func:`granular_slip.analysis.fit.fit_table` or
        :func:`granular_slip.analysis.readings.reading_table`.
    factors : iterable of float
        The factors the preset runs (each listed, fitted or not).
    chi2 : bool
        Give each fit's χ² per degree of freedom (a reading whose points carry no errors has none).
    """
    regular = table.get("regular")
    relative = regular is not None and regular["A"] is not None
    letter_ratio = LETTER_SLIP_LAWS["elongated"][0] / LETTER_SLIP_LAWS["regular"][0]
    letter_shift = LETTER_SLIP_LAWS["elongated"][1] - LETTER_SLIP_LAWS["regular"][1]
    columns = 7 if chi2 else 6
    lines = ["| elliptic factor | fitted runs | A | B | A / A<sub>regular</sub> | B − B<sub>regular</sub> |"
             + (" χ² per degree of freedom |" if chi2 else ""), "|" + "---|" * columns]
    for factor in sorted(factors):
        entry = table.get(f"elongated_ef{factor:g}")
        if entry is None or entry["A"] is None:
            count = 0 if entry is None else entry["n_points"]
            lines.append(f"| {number(factor, 4)} | {count} | no fit ({MIN_FIT_POINTS} needed) |" + " |" * (columns - 3))
        else:
            versus = (f"{number(entry['A'] / regular['A'])} | {entry['B'] - regular['B']:+.2f}" if relative
                      else "n/a | n/a")
            lines.append(f"| {number(factor, 4)} | {entry['n_points']} | {number(entry['A'])} {interval(entry['A_ci'])} "
                         f"| {number(entry['B'])} {interval(entry['B_ci'])} | {versus} |"
                         + (f" {chi2_text(entry)} |" if chi2 else ""))
    lines.append(f"| letter (factor not given) | | {number(LETTER_SLIP_LAWS['elongated'][0])} "
                 f"| {number(LETTER_SLIP_LAWS['elongated'][1])} | {number(letter_ratio)} | {letter_shift:+.2f} |"
                 + (" |" if chi2 else ""))
    fitted = {f: table[f"elongated_ef{f:g}"] for f in factors
              if table.get(f"elongated_ef{f:g}") is not None and table[f"elongated_ef{f:g}"]["A"] is not None}
    closest = ""
    if relative and len(fitted) > 1:
        factor = min(fitted, key=lambda f: abs(math.log(fitted[f]["A"] / regular["A"] / letter_ratio)))
        closest = (f"\nThe factor whose A / A<sub>regular</sub> comes closest to the letter's "
                   f"{number(letter_ratio)} is {number(factor, 4)} ({number(fitted[factor]['A'] / regular['A'])}); "
                   f"the letter's A is {number(LETTER_SLIP_LAWS['elongated'][0] / fitted[factor]['A'], 2)}× its A, "
                   f"and the letter's regular A {number(LETTER_SLIP_LAWS['regular'][0] / regular['A'], 2)}× the "
                   "regular pentagons'.\n")
    return "\n".join(lines) + "\n" + closest + few_points_note([entry["n_points"] for entry in fitted.values()])
