"""The page 'Speed against accuracy' (paper/tradeoff.md): the solver presets on the measured front
(presets.md) and the every-step against sampled contact stress of one window."""
import json

import paths
from formatting import number
from granular_slip.presets import SOLVER_PRESETS, measured_setting

from .shared import small_percent


def variables(campaign):
    return _contact_stress_probe_variables(), {}


def files(campaign, strings):
    return {"presets.md": presets_markdown()}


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


def presets_markdown():
    """The solver presets and their tolerances without extrapolation, with their measured cost and
    errors against plain Gauss-Seidel at 1e-5 (data/processed/convergence/presets_front.json)."""
    source = paths.PROCESSED / "convergence" / "presets_front.json"
    if not source.exists():
        return "```{note}\nNo measurement of the presets: `bench/steady_front.py` measures it.\n```\n"
    study = json.loads(source.read_text())
    settings = study["summary"]["settings"]
    labels = {"slip_number": "v<sub>slip</sub>/(γ̇<sub>w</sub> d)", "mu_w": "μ<sub>w</sub>", "phi_bulk": "bulk φ",
              "syy_over_sxx_bulk": "bulk σ<sub>yy</sub>/σ<sub>xx</sub>"}
    observables = tuple(labels)
    header = ("| preset | dt √(g/d) | tolerance | wall s per simulated s | sweeps per step | steps at the cap "
              "| mean overlap [d] | " + " | ".join(f"error of {labels[name]} ± 2σ" for name in observables) + " |")
    lines = [header, "|" + "---|" * (7 + len(observables))]
    rows = [(preset, keys, measured_setting(study, preset)) for preset, keys in SOLVER_PRESETS.items()]
    rows += [(f"{preset} without extrapolation", keys, measured_setting(study, preset, extrapolated=False))
             for preset, keys in SOLVER_PRESETS.items()]
    for preset, keys, measured in rows:
        entry = settings.get(measured)
        if entry is None or "errors" not in entry:
            lines.append(f"| {preset} | {keys['dt_scaled']} | {keys['tolerance']:.0e} | not measured |"
                         + " |" * (3 + len(observables)))
            continue
        errors = " | ".join(f"{small_percent(entry['errors'][k]['error'])} ± "
                            f"{small_percent(2 * entry['errors'][k]['uncertainty'])}" for k in observables)
        lines.append(f"| {preset} | {keys['dt_scaled']} | {keys['tolerance']:.0e} "
                     f"| {number(entry['wall_s_per_simulated_s']['mean'])} | {entry['sweeps_per_step']['mean']:.0f} "
                     f"| {small_percent(entry['unconverged_fraction']['mean'])} "
                     f"| {number(entry['mean_overlap_d']['mean'], 2)} "
                     f"| {errors} |")
    return "\n".join(lines) + "\n"
