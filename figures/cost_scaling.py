"""Cost scaling of the engine: time per step per body against N at fixed depth, and
Gauss-Seidel sweeps per step against the bed depth H.

Reads ``data/processed/scaling/cost_scaling.json`` (made by ``bench/scaling.py``;
provenance in data/README.md) and writes figures/out/cost_scaling.{png,pdf}.
"""
import json
import sys

import numpy as np

import common
import paths

SOURCE = paths.PROCESSED / "scaling" / "cost_scaling.json"


def main():
    if not SOURCE.exists():
        print(f"no cost-scaling data yet ({SOURCE}): run bench/scaling.py; no figure written")
        return 0
    study = json.loads(SOURCE.read_text())
    width = [r for r in study["records"] if r["series"] == "width"]
    depth = [r for r in study["records"] if r["series"] == "depth"]
    figure = common.new_figure(6.75, 2.6)
    left, right = figure.subplots(1, 2)
    if width:
        n = np.array([r["n_bodies"] for r in width])
        left.plot(n, [r["us_per_step_per_body"] for r in width], "o-", label="time per step per body [µs]")
        left.plot(n, [1e3 * r["us_per_sweep_per_contact"] for r in width], "s-",
                  label="solver time per sweep per contact [ns]")
        left.plot(n, [1e9 / r["c_sweep_updates_per_s"] for r in width], "^--", color="0.5",
                  label="plain C sweep per contact update [ns]")
        for record in width:
            left.annotate(f"{record['iterations_per_step']:.0f} sweeps", (record["n_bodies"], record["us_per_step_per_body"]),
                          fontsize=4.5, xytext=(0, 4), textcoords="offset points", ha="center")
        left.set_xscale("log")
        left.margins(x=0.08, y=0.12)
        left.set_yscale("log")
        left.set_xlabel(f"N (H = {width[0]['height_requested_d']:g} d, L = N / (0.8 H) π/4)")
        left.legend(fontsize=5)
    if depth:
        height = np.array([r["height_requested_d"] for r in depth])
        sweeps = np.array([r["iterations_per_step"] for r in depth])
        exponent, log_prefactor = np.polyfit(np.log(height), np.log(sweeps), 1)
        right.plot(height, sweeps, "o", label="measured")
        right.plot(height, np.exp(log_prefactor) * height ** exponent, "-", color="0.5",
                   label=f"fit: {np.exp(log_prefactor):.0f} (H/d)^{exponent:.2f}")
        right.set_xscale("log")
        right.set_yscale("log")
        right.set_xlabel(f"bed depth H / d (L = {depth[0]['length_d']:g} d)")
        right.set_ylabel("Gauss-Seidel sweeps per step")
        right.legend(fontsize=5)
    common.footer(figure, f"flowing chute of elongated pentagons, {study['angle_deg']:g} deg, tolerance 1e-4 "
                          f"(Quad), default solver settings, {study['steps']} measured steps per size; "
                          f"machine: {study['machine']}")
    common.save(figure, "cost_scaling")
    return 0


if __name__ == "__main__":
    sys.exit(main())
