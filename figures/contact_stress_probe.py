"""Every-step against sampled contact stress: one window of a paper run averaged both ways.

Reads data/processed/probes/contact_stress_every_step/ (bench/contact_stress_accuracy.py; provenance
in data/README.md): the profiles of the same 300 frames with the contact stress of every step of
the window (run.contact_stress = "every_step") and with the sampled steps' only (the default, what
the paper campaign ran). Writes figures/out/contact_stress_probe.{png,pdf}. Panels against y / d_p:
sigma_yy over the weight above each slab centre (rho_p g cos(theta) times the integral of phi, the
momentum balance of a steady flow), sigma_yy / sigma_xx and sigma_xy / sigma_yx; shaded: plus or
minus one batch-means error.
"""
import json
import math
import sys

import numpy as np

import common
import paths
from granular_slip.config import RunConfig

PROBE = paths.PROCESSED / "probes" / "contact_stress_every_step"
STEM = "contact_stress_probe"
WAYS = (("every_step", "every step", "C0"), ("sampled", "sampled steps (the campaign's)", "C3"))


def _weight_above(profile, density, gravity, angle_deg):
    """rho_p g cos(theta) integral_y^top phi at each slab centre, phi uniform within each slab [Pa]."""
    phi = profile["solid_fraction"]
    width = profile["y"][1] - profile["y"][0]
    above = np.cumsum(phi[::-1])[::-1] - 0.5 * phi
    return density * gravity * math.cos(math.radians(angle_deg)) * width * above


def main():
    comparison = json.loads((PROBE / "comparison.json").read_text())
    config = RunConfig.from_toml(comparison["config_toml"])
    figure = common.new_figure(width=6.9, height=2.8)
    axes = figure.subplots(1, 3, sharey=True)
    d = config.particles.diameter
    for way, label, colour in WAYS:
        with np.load(PROBE / f"{way}.npz") as data:
            profile = {name: data[name] for name in data.files if name != "units"}
        inside = common.in_bed(profile)
        height = profile["y"][inside] / d
        weight = _weight_above(profile, config.particles.density, config.chute.gravity, config.chute.angle_deg)[inside]
        panels = ((profile["stress"][inside, 1, 1] / weight, profile["stress_sem"][inside, 1, 1] / weight),
                  (profile["syy_over_sxx"][inside], profile["syy_over_sxx_sem"][inside]),
                  (profile["sxy_over_syx"][inside], profile["sxy_over_syx_sem"][inside]))
        for axis, (values, error) in zip(axes, panels):
            axis.plot(values, height, color=colour, label=label, **common.STEADY_LINE)
            axis.fill_betweenx(height, values - error, values + error, color=colour, alpha=0.2, linewidth=0)
    for axis, label in zip(axes, (r"$\sigma_{yy}$ / weight above", r"$\sigma_{yy}/\sigma_{xx}$",
                                  r"$\sigma_{xy}/\sigma_{yx}$")):
        axis.axvline(1.0, linestyle=":", linewidth=0.7, color="black")
        axis.set_xlabel(label)
    axes[0].set_ylabel(r"$y / d_p$")
    figure.legend(*axes[0].get_legend_handles_labels(), loc="outside upper center", ncol=2)
    common.footer(figure, f"run {comparison['run_id']}: its {comparison['window_frames']} frames over "
                          f"{comparison['flow_s'] - comparison['window_s']:g}–{comparison['flow_s']:g} s of flow, "
                          "averaged both ways")
    common.save(figure, STEM)
    return 0


if __name__ == "__main__":
    sys.exit(main())
