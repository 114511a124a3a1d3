"""Speed against accuracy: cost of each solver setting against its error.

Reads ``data/processed/convergence/steady_front.json`` (``bench/steady_front.py``)
and ``data/processed/convergence/short_horizon.json`` (``bench/convergence.py``);
provenance in data/README.md. Writes figures/out/tradeoff.{png,pdf}:

* top row, the letter's observables averaged over a window of the H = 30 d
  chute, from one flowing state, each setting replicated: cost (wall seconds
  per simulated second) against the error of the replicas' mean relative to
  the tightest setting, with its 2-sigma uncertainty as a bar; hollow markers
  are errors not resolved (below twice the uncertainty); the presets of
  granular_slip.presets without their extrapolation are circled (the
  presets themselves: data/processed/convergence/presets_front.json);
* bottom row, the short-horizon study: cost against the error of the mean
  velocity and of mu_w after 0.02 s from the same state.
"""
import json
import sys

import common
import paths
from granular_slip.presets import SOLVER_PRESETS, measured_setting

FRONT = paths.PROCESSED / "convergence" / "steady_front.json"
SHORT = paths.PROCESSED / "convergence" / "short_horizon.json"
FRONT_PANELS = (("slip_number", r"$v_{slip}/(\dot\gamma_w d)$"), ("mu_w", r"$\mu_w$"),
                ("phi_bulk", r"bulk $\phi$"), ("syy_over_sxx_bulk", r"bulk $\sigma_{yy}/\sigma_{xx}$"))
#: Share of steps at the sweep cap above which a setting is drawn red (the presets' rule).
MAX_UNCONVERGED = 0.005
#: Errors drawn at this floor when they are exactly zero (log axes).
FLOOR = 1e-9


def preset_settings(study):
    """The presets' names by the name of the front's setting with their keys less extrapolation."""
    return {measured_setting(study, preset, extrapolated=False): preset for preset in SOLVER_PRESETS}


def draw_front(axes, study):
    summary = study["summary"]["settings"]
    presets = preset_settings(study)
    for ax, (key, label) in zip(axes, FRONT_PANELS):
        for name, entry in summary.items():
            if "errors" not in entry or name.startswith("reference"):
                continue
            error = entry["errors"][key]
            cost = entry["wall_s_per_simulated_s"]["mean"]
            colour = "C3" if entry["unconverged_fraction"]["mean"] > MAX_UNCONVERGED else "C0"
            ax.errorbar(max(error["error"], FLOOR), cost, xerr=[[0], [2 * error["uncertainty"]]], fmt="o",
                        color=colour, mfc=colour if error["resolved"] else "none", markersize=3, elinewidth=0.5)
            ax.annotate(name, (max(error["error"], FLOOR), cost), fontsize=4, xytext=(2, 2),
                        textcoords="offset points")
            if name in presets:
                ax.plot(max(error["error"], FLOOR), cost, "o", mfc="none", mec="k", markersize=7)
                ax.annotate(f"{presets[name]}, plain", (max(error["error"], FLOOR), cost), fontsize=5, weight="bold",
                            xytext=(2, -7), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"|error| of {label}")
    axes[0].set_ylabel("wall s per simulated s")


def draw_short(axes, study):
    records = {name: r for name, r in study["records"].items() if not name.startswith("reference")}
    for ax, key, label in zip(axes, ("error_mean_velocity", "error_mu_w"),
                              ("mean velocity", r"$\mu_w$")):
        for name, record in records.items():
            error = max(record[key], FLOOR)
            colour = "C3" if record["unconverged_fraction"] > 0 else "C0"
            ax.plot(error, record["wall_s_per_simulated_s"], "x" if colour == "C3" else "o", color=colour,
                    markersize=3)
            ax.annotate(name, (error, record["wall_s_per_simulated_s"]), fontsize=4, xytext=(2, 2),
                        textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"relative error of {label}\nafter {study['horizon_s']:g} s")
    axes[0].set_ylabel("wall s per simulated s")


def main():
    if not FRONT.exists() and not SHORT.exists():
        print(f"no speed/accuracy data yet ({FRONT}, {SHORT}): run bench/steady_front.py; no figure written")
        return 0
    figure = common.new_figure(6.75, 5.0)
    grid = figure.add_gridspec(2, 4)
    notes = []
    if FRONT.exists():
        front = json.loads(FRONT.read_text())
        draw_front([figure.add_subplot(grid[0, k]) for k in range(4)], front)
        notes.append(f"top: {front['n_bodies']} grains, 29 deg, H = 30 d, L = 20 d; {front['window_s']:g} s "
                     "windows from one flowing state, replicas perturbed by 1e-9 d; error of the replicas' mean "
                     "against the tightest setting (tolerance 1e-6, dt sqrt(g/d) = 0.005), bar: 2 sigma, hollow: "
                     "not resolved; red: > 0.5 % of steps at the sweep cap; circled: the presets")
    if SHORT.exists():
        short = json.loads(SHORT.read_text())
        draw_short([figure.add_subplot(grid[1, k]) for k in range(2)], short)
        notes.append(f"bottom: N = 1000 flowing chute, {short['horizon_s']:g} s from the same state")
    common.footer(figure, "; ".join(notes))
    common.save(figure, "tradeoff")
    return 0


if __name__ == "__main__":
    sys.exit(main())
