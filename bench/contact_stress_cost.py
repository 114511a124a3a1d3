"""The cost of run.contact_stress = "every_step": coarse-graining one step's contact stress against the step.

Deposits the paper campaign's base chute (611 elongated pentagons, H = 30 d, L = 20 d, 29 degrees,
the `fast` solver preset), lets it flow ``--flow`` seconds, then times ``--steps`` steps, each
followed by the every-step contact stress sums of its state (what a chute run adds per step of its
window). Prints one JSON object.

Usage: python bench/contact_stress_cost.py [--flow 0.3] [--steps 300]
"""
import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from granular_slip.campaign import PRESETS
from granular_slip.chute_run import ChuteRun
from granular_slip.config import RunConfig
from granular_slip.sampling.profiles import contact_stress_sums


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flow", type=float, default=0.3, help="flow before timing [s]")
    parser.add_argument("--steps", type=int, default=300, help="steps timed")
    args = parser.parse_args()
    base = PRESETS["paper"].base
    config = RunConfig.from_dict({**base, "run": {**base["run"], "duration": args.flow + 1.0, "averaging_window": 0.5}})
    with tempfile.TemporaryDirectory() as directory:
        run = ChuteRun(config, Path(directory) / "bench.h5")
        sim = run.sim
        while run.phase == "settle" or sim.step_count - run.tilt_step < round(args.flow / sim.dt):
            run._after_step(sim.step())
        width = config.run.slab_width * config.particles.diameter
        step_seconds, stress_seconds, contacts = [], [], []
        for _ in range(args.steps):
            started = time.perf_counter()
            sim.step()
            stepped = time.perf_counter()
            contact_stress_sums(sim.frame(), width)
            step_seconds.append(stepped - started)
            stress_seconds.append(time.perf_counter() - stepped)
            contacts.append(sim.contacts.n_contacts)
    step, stress = float(np.mean(step_seconds)), float(np.mean(stress_seconds))
    print(json.dumps({
        "bodies": sim.n_bodies, "contacts_mean": float(np.mean(contacts)), "steps": args.steps,
        "step_ms": 1e3 * step, "contact_stress_ms": 1e3 * stress, "ratio": stress / step,
        # a paper run coarse-grains every step of its window only: the ratio times the window's share
        "paper_run_overhead": stress / step * base["run"]["averaging_window"] / base["run"]["duration"],
    }, indent=1))


if __name__ == "__main__":
    main()
