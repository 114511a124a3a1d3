"""Solver variants timed in alternation from one flowing state: their ratio on a shared machine.

Each burst steps every variant ``--steps`` steps from the same cached flowing state of the
benchmark chute (``engine.py``), the variants' order alternating from burst to burst, so that a
slow phase of the machine slows all of them alike. Prints, per variant, the median ms per step
over the bursts and the sweeps per step, and the median and quartiles over the bursts of each
variant's time relative to the first one's (above 1: faster).

    python bench/paired.py --size 1000 --variants anderson_3_period_2 anderson_3_period_2_threads_2
"""
import argparse
import json
import time

import numpy as np

from engine import VARIANTS, chute_simulation, flowing_state


def burst(config, checkpoint, settings, n_steps):
    """Seconds per step and sweeps per step of ``n_steps`` steps of ``settings`` from ``checkpoint``."""
    sim = chute_simulation(config, solver=settings)
    sim.restore(checkpoint)
    tic = time.perf_counter()
    stats = sim.run(n_steps)
    return (time.perf_counter() - tic) / n_steps, float(np.mean(stats.iterations))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000, help="grains of the benchmark chute")
    parser.add_argument("--warmup", type=float, default=0.1, help="seconds of flow before measuring")
    parser.add_argument("--steps", type=int, default=10, help="steps per variant and burst")
    parser.add_argument("--bursts", type=int, default=20, help="bursts (each steps every variant once)")
    parser.add_argument("--variants", nargs="+", required=True, choices=list(VARIANTS))
    args = parser.parse_args(argv)
    if len(args.variants) < 2:
        parser.error("--variants: give at least two")
    config, sim = flowing_state(args.size, args.warmup)
    checkpoint = sim.checkpoint()
    seconds = {name: [] for name in args.variants}
    sweeps = {}
    for b in range(args.bursts):
        names = args.variants if b % 2 == 0 else args.variants[::-1]
        for name in names:
            per_step, sweeps[name] = burst(config, checkpoint, VARIANTS[name], args.steps)
            seconds[name].append(per_step)
    first = np.array(seconds[args.variants[0]])
    records = []
    for name in args.variants:
        times = np.array(seconds[name])
        ratio = first / times
        records.append({"variant": name, "n_bodies": sim.n_bodies, "steps": args.steps, "bursts": args.bursts,
                        "ms_per_step_median": 1e3 * float(np.median(times)),
                        "sweeps_per_step": sweeps[name],
                        "speedup_median": float(np.median(ratio)),
                        "speedup_quartiles": [float(q) for q in np.percentile(ratio, [25, 75])]})
    for r in records:
        print(json.dumps(r))


if __name__ == "__main__":
    main()
