"""Does a chute cell start flowing from rest? One short run per deposit seed.

Each probe is the quick preset's run with the cell, shape and mu_pw given, deposited from one seed,
tilted, and run for ``--duration`` seconds of flow (the last half averaged); it prints one JSON line
per seed with the window's mean velocity [m/s]. A deposit that the tilt does not set flowing stays
at rest (a mean velocity of 1e-4 m/s or less); one that starts is at some tenths of a metre per
second after 1 s. This is how the quick cell's angle was chosen (docs/studies/quick-campaign.md).

Usage: python bench/start_probe.py --angle 32 --height 15 --length 10 --shape regular --mu-pw 0.65 --seeds 0-7
"""
import argparse
import json
import tempfile
import time
from pathlib import Path

from granular_slip.campaign import PRESETS, _merge
from granular_slip.chute_run import run_chute
from granular_slip.config import RunConfig


def seeds(text):
    """'0-7' or '1,4,7' as a list of ints."""
    if "-" in text:
        low, high = map(int, text.split("-"))
        return list(range(low, high + 1))
    return [int(seed) for seed in text.split(",")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--angle", type=float, default=30.0, help="chute angle [deg]")
    parser.add_argument("--height", type=float, default=15.0, help="H/d")
    parser.add_argument("--length", type=float, default=10.0, help="L/d")
    parser.add_argument("--shape", choices=("elongated", "regular"), default="regular")
    parser.add_argument("--mu-pw", type=float, default=0.65, help="base friction")
    parser.add_argument("--seeds", type=seeds, default=seeds("0-7"), help="deposit seeds, e.g. 0-7 or 1,4")
    parser.add_argument("--duration", type=float, default=1.0, help="flow time [s]")
    args = parser.parse_args()
    factor = 1.5 if args.shape == "elongated" else 1.0
    for seed in args.seeds:
        change = {"particles": {"shape": args.shape, "elliptic_factor": factor}, "base": {"friction": args.mu_pw},
                  "chute": {"angle_deg": args.angle, "height": args.height, "length": args.length},
                  "run": {"seed": seed, "duration": args.duration, "averaging_window": args.duration / 2}}
        config = RunConfig.from_dict(_merge(PRESETS["quick"].base, change))
        started = time.perf_counter()
        with tempfile.TemporaryDirectory() as directory:
            summary = run_chute(config, str(Path(directory) / "probe.h5"))
        print(json.dumps({"angle_deg": args.angle, "height": args.height, "length": args.length, "shape": args.shape,
                          "mu_pw": args.mu_pw, "seed": seed, "duration": args.duration,
                          "mean_velocity": summary["mean_velocity"], "bodies": summary["n_bodies"],
                          "wall_s": round(time.perf_counter() - started, 1)}), flush=True)


if __name__ == "__main__":
    main()
