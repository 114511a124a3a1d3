"""Cost scaling: time per step per body against N at fixed depth, and Gauss-Seidel
sweeps against bed depth H at fixed cell length.

The scene is the engine benchmark's chute (elongated pentagons, elliptic factor
1.5, 29 degrees, mu_pw = 0.8, mu_p = 0.3, dt sqrt(g/d) = 0.01), prepared
cheaply for each size: grains on the lattice, gravity tilted from the start,
0.2 s at tolerance 1e-2, 0.05 s at 1e-3, then 100 steps at the measured
tolerance 1e-4 so that the warm start holds converged impulses. The bed
collapses from the lattice and flows; the measured steps (default solver
settings) start from that flowing state. The preparation is not measured.

* ``width``: fixed H = 24.5 d (the N = 1000 benchmark's depth), L from 20 to
  800 d, N from 500 to 20000;
* ``depth``: fixed L = 20 d, H from 10 to 80 d.

    python bench/scaling.py > data/processed/scaling/cost_scaling.json
    python bench/scaling.py --series width --sizes 500 1000 --steps 10    # a quick look
"""
import argparse
import json
import math
import os
import platform
import sys
import time

from engine import ANGLE, benchmark_chute, measure, run_c_reference
from granular_slip.chute import DEPOSIT_SOLID_FRACTION, chute_simulation, tilted_gravity
from granular_slip.solver import SolverSettings

#: Depth of the width series [d] and length of the depth series [d].
FIXED_HEIGHT = 24.5
FIXED_LENGTH = 20.0
WIDTH_SIZES = (500, 1000, 2000, 5000, 10000, 20000)
DEPTHS = (10.0, 20.0, 40.0, 80.0)
#: Preparation stages: (tolerance, sweep cap, simulated seconds or steps).
PREPARATION = ((1e-2, 2000, 0.2), (1e-3, 5000, 0.05))
FINAL_STEPS = 100


def flowing_checkpoint(config):
    """The checkpoint of a bed collapsed from the lattice and flowing (see module doc)."""
    sim = chute_simulation(config, solver=SolverSettings(tolerance=PREPARATION[0][0],
                                                         max_iterations=PREPARATION[0][1]))
    sim.set_gravity(tilted_gravity(ANGLE, config.chute.gravity))
    stages = [(tol, cap, int(round(seconds / sim.dt))) for tol, cap, seconds in PREPARATION]
    stages.append((1e-4, 20000, FINAL_STEPS))
    for tolerance, cap, n_steps in stages:
        state = sim.checkpoint()
        sim = chute_simulation(config, solver=SolverSettings(tolerance=tolerance, max_iterations=cap))
        sim.restore(state)
        sim.run(n_steps)
    return sim.checkpoint()


def measure_size(height, length, n_steps):
    """One record: the engine benchmark's measurement with the default settings."""
    config = benchmark_chute(height, length)
    tic = time.perf_counter()
    checkpoint = flowing_checkpoint(config)
    preparation = time.perf_counter() - tic
    record = measure(config, checkpoint, SolverSettings(tolerance=1e-4, max_iterations=20000), n_steps)
    record.update({
        "height_requested_d": height,
        "length_d": length,
        "preparation_s": preparation,
        "us_per_step_per_body": 1e3 * record["ms_per_step"] / record["n_bodies"],
        "us_per_sweep_per_contact": 1e3 * record["solver_ms_per_step"]
        / (record["iterations_per_step"] * record["contacts"]),
        "c_sweep_updates_per_s": run_c_reference(record["n_bodies"], int(record["contacts"])),
    })
    return record


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--series", choices=("width", "depth", "both"), default="both")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(WIDTH_SIZES),
                        help="N of the width series (L follows from N at H = 24.5 d)")
    parser.add_argument("--depths", type=float, nargs="+", default=list(DEPTHS), help="H [d] of the depth series")
    parser.add_argument("--steps", type=int, default=20, help="measured steps per size")
    args = parser.parse_args(argv)
    cells = []
    if args.series in ("width", "both"):
        cells += [("width", FIXED_HEIGHT, n * (math.pi / 4) / (DEPOSIT_SOLID_FRACTION * FIXED_HEIGHT))
                  for n in args.sizes]
    if args.series in ("depth", "both"):
        cells += [("depth", h, FIXED_LENGTH) for h in args.depths]
    records = []
    for series, height, length in cells:
        record = {"series": series, **measure_size(height, length, args.steps)}
        records.append(record)
        print(f"{series:5s} N={record['n_bodies']:6d} H={height:5.1f} L={length:6.1f}: "
              f"{record['ms_per_step']:9.1f} ms/step {record['us_per_step_per_body']:7.1f} us/step/body "
              f"{record['iterations_per_step']:6.0f} sweeps {record['converged_fraction']:.2f} converged "
              f"{record['persistent_bytes_per_body']:.0f} B/body (prep {record['preparation_s']:.0f} s)",
              file=sys.stderr, flush=True)
    print(json.dumps({"machine": f"{platform.machine()} {os.cpu_count()} cores, Python {platform.python_version()}",
                      "angle_deg": ANGLE, "steps": args.steps, "records": records}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
