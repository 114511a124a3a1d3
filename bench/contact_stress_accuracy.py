"""What every-step contact stress changes: one window of a run made with run.contact_stress = "every_step",
averaged both ways over the same trajectory.

The run file keeps, beside each window frame, the mean contact stress of its sampling interval; the
window is summarized with those (every step) and with the frames' own single-step contacts (the
default). Writes ``comparison.json`` (the run's configuration; wall slab against the weight above it, errors, stress ratios)
and the two profiles, ``every_step.npz`` and ``sampled.npz`` (as a campaign's profiles/*.npz), to
OUT_DIR.

Usage: python bench/contact_stress_accuracy.py RUN.h5 OUT_DIR

The RUN.h5 of data/processed/probes/contact_stress_every_step/: the complete paper run elongated
μ_pw 0.65 and its end state copied aside, then ``granular-slip run every_step.toml -o RUN.h5 --resume`` with its
configuration lengthened by one window (10 to 13 s) and ``run.contact_stress = "every_step"``.
"""
import argparse
import json
from pathlib import Path

import numpy as np

from granular_slip.analysis.stress_balance import wall_slab_balance
from granular_slip.campaign import write_profiles
from granular_slip.chute_run import PROFILE_UNITS, summarize
from granular_slip.io.atomic import atomic_write
from granular_slip.io.runfile import load_run
from granular_slip.run_recording import window_indices

#: Slabs of "the bed": centres between 1.5 d and 0.8 H above the base, solid fraction above 0.5.
BED = (1.5, 0.8)
#: Slab centres "near the wall", in diameters (the report's band).
NEAR_WALL = (1.0, 4.0)


def _measures(summary, config, height_over_d):
    profiles, errors = summary["_profiles"], summary["_profile_sem"]
    y = profiles.y / config.particles.diameter
    bed = (profiles.solid_fraction > 0.5) & (y > BED[0]) & (y < BED[1] * height_over_d)
    near = (y >= NEAR_WALL[0]) & (y <= NEAR_WALL[1])
    balance = wall_slab_balance({"y": profiles.y, "solid_fraction": profiles.solid_fraction,
                                 "stress": profiles.stress, "stress_sem": errors["stress_sem"]},
                                config.particles.density, config.chute.gravity, config.chute.angle_deg)
    antisymmetry = profiles.sxy_over_syx[bed] - 1
    return {
        "wall_slab_over_weight": balance.ratio, "wall_slab_error": balance.error,
        "wall_slab_residual": balance.residual,
        "syy_relative_error_bed_median": float(np.median(errors["stress_sem"][bed, 1, 1] / profiles.stress[bed, 1, 1])),
        "syy_over_sxx_error_bed_median": float(np.median(errors["syy_over_sxx_sem"][bed])),
        "syy_over_sxx_wall_slab": float(profiles.syy_over_sxx[0]),
        "syy_over_sxx_near_wall": float(np.mean(profiles.syy_over_sxx[near])),
        "sxy_over_syx_near_wall": float(np.mean(profiles.sxy_over_syx[near])),
        "sxy_over_syx_bed_rms_deviation": float(np.sqrt(np.mean(antisymmetry ** 2))),
        "sxy_over_syx_bed_lag1": float(np.corrcoef(antisymmetry[:-1], antisymmetry[1:])[0, 1]),
        "pressure_wall": summary["pressure_wall"], "inertial_number_wall": summary["inertial_number_wall"],
        "slip_number": summary["slip_number"],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", metavar="RUN.h5")
    parser.add_argument("out", metavar="OUT_DIR", type=Path)
    args = parser.parse_args()
    run = load_run(args.run)
    config, provenance = run.config, run.provenance
    if config.run.contact_stress != "every_step":
        parser.error(f"{args.run}: not a run with run.contact_stress = 'every_step'")
    window = window_indices(run.frames, run.frames[0].time, config)
    series = {name: np.asarray(values) for name, values in run.series.items()}
    cost = {key: provenance[key] for key in ("steps", "unconverged_steps", "iterations_mean")}
    frames = [run.frames[k] for k in window]
    both = {"every_step": summarize(config, series, frames, provenance["bed_height_m"], True, 0.0, cost,
                                    contact_sums=[run.contact_stress[k] for k in window]),
            "sampled": summarize(config, series, frames, provenance["bed_height_m"], True, 0.0, cost)}
    height = provenance["bed_height_m"] / config.particles.diameter
    comparison = {"run_id": run.run_id, "config_toml": run.config_toml, "window_frames": len(frames),
                  "window_s": config.run.averaging_window, "flow_s": config.run.duration,
                  **{name: _measures(summary, config, height) for name, summary in both.items()}}
    args.out.mkdir(parents=True, exist_ok=True)
    for name, summary in both.items():
        profiles = summary["_profiles"]
        write_profiles(args.out / f"{name}.npz", {**{key: np.asarray(getattr(profiles, key)) for key in PROFILE_UNITS},
                                                 **summary["_profile_sem"]})
    with atomic_write(args.out / "comparison.json") as temporary:
        Path(temporary).write_text(json.dumps(comparison, indent=1) + "\n")
    print(json.dumps(comparison, indent=1))


if __name__ == "__main__":
    main()
