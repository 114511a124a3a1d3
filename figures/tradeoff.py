"""Speed against accuracy: cost of each solver setting against its error.

Reads ``data/processed/convergence/short_horizon.json`` (made by
``bench/convergence.py``; provenance in data/README.md) and writes
figures/out/tradeoff.{png,pdf}: wall seconds per simulated second against the
relative error of the mean velocity and of mu_w after the same short horizon,
each against the tightest setting.
"""
import json
import sys

import common
import paths

SOURCE = paths.PROCESSED / "convergence" / "short_horizon.json"


def main():
    if not SOURCE.exists():
        print(f"no speed/accuracy data yet ({SOURCE}): run bench/convergence.py; no figure written")
        return 0
    study = json.loads(SOURCE.read_text())
    records = {name: r for name, r in study["records"].items() if not name.startswith("reference")}
    figure = common.new_figure(6.75, 2.8)
    axes = figure.subplots(1, 2, sharey=True)
    for ax, key, label in zip(axes, ("error_mean_velocity", "error_mu_w"),
                              ("|mean velocity / reference - 1|", r"|$\mu_w$ / reference - 1|")):
        for name, record in records.items():
            error = max(record[key], 1e-9)  # an exact match is drawn at the floor
            marker = "x" if record["unconverged_fraction"] > 0 else "o"
            ax.plot(error, record["wall_s_per_simulated_s"], marker, color="C0" if marker == "o" else "C3")
            ax.annotate(name, (error, record["wall_s_per_simulated_s"]), fontsize=4.5,
                        xytext=(2, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
    axes[0].set_ylabel("wall s per simulated s")
    common.footer(figure, f"N = 1000 flowing chute, {study['angle_deg']:g} deg, horizon {study['horizon_s']:g} s "
                          "from the same state; reference: tolerance 1e-6, dt sqrt(g/d) = 0.005; "
                          "x: some steps not converged")
    common.save(figure, "tradeoff")
    return 0


if __name__ == "__main__":
    sys.exit(main())
