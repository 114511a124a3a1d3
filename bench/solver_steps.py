"""Solver variants on captured steps: each step of a flowing chute solved alone, from the same start.

The benchmark chute of ``engine.py`` (N grains, its cached flowing state) is stepped with the
default solver while every ``--stride``-th contact problem (contact rows after the warm start,
velocities, inverse masses, sweep order) is kept; each variant then solves every kept problem
with the compiled kernel alone, from the same start. Prints, per variant, the sweeps of each
problem, their total, whether all converged and the best of ``--repeat`` total solve times.

    python bench/solver_steps.py --size 407 --steps 300 --stride 15
"""
import argparse
import sys
import time

import numpy as np

from engine import _CAP, VARIANTS, chute_simulation, flowing_state
from granular_slip.solver import SolverSettings, nlgs
from granular_slip.solver.nlgs import iterate

#: name: (settings, whether the captured order is visited bottom-up instead of top-down)
SOLVES = {
    "default": (VARIANTS["default"], False),
    "plain": (SolverSettings(**_CAP, skip_zero=False), False),  # norms every 10 sweeps, as the others
    "anderson_3_period_2": (VARIANTS["anderson_3_period_2"], False),
    "anderson_3_period_2_no_skip": (SolverSettings(**_CAP, anderson_memory=3, anderson_period=2,
                                                   skip_zero=False), False),
    "anderson_3": (VARIANTS["anderson_3"], False),
    "anderson_6_period_2": (SolverSettings(**_CAP, anderson_memory=6, anderson_period=2), False),
    "anderson_3_period_2_sor_1.2": (SolverSettings(**_CAP, anderson_memory=3, anderson_period=2,
                                                   relaxation=1.2), False),
    "anderson_3_period_2_symmetric": (SolverSettings(**_CAP, anderson_memory=3, anderson_period=2,
                                                     symmetric=True), False),
    "anderson_3_period_2_bottom_up": (VARIANTS["anderson_3_period_2"], True),
}


def captured_problems(size, n_steps, stride):
    """Every ``stride``-th contact problem of ``n_steps`` default steps of the flowing chute (the
    settings of engine.py's variants: 'Quad' 1e-4, cap 20000)."""
    config, sim = flowing_state(size, 0.1)
    checkpoint = sim.checkpoint()
    sim = chute_simulation(config, solver=VARIANTS["default"])
    sim.restore(checkpoint)
    problems, solve, count = [], nlgs._nlgs.solve, [0]

    def keep(rows, pair, velocities, inverse_mass, order, *rest):
        if count[0] % stride == 0:
            problems.append(tuple(np.array(a) for a in (rows, pair, velocities, inverse_mass, order)))
        count[0] += 1
        return solve(rows, pair, velocities, inverse_mass, order, *rest)

    nlgs._nlgs.solve = keep
    try:
        sim.run(n_steps)
    finally:
        nlgs._nlgs.solve = solve
    return problems


def solve_all(problems, variant, repeat):
    """(sweeps of each problem, all converged, best total seconds) of one variant."""
    settings, bottom_up = SOLVES[variant]
    best = np.inf
    for _ in range(repeat):
        sweeps, converged, seconds = [], True, 0.0
        for rows0, pair, velocities0, inverse_mass, order in problems:
            rows, velocities = rows0.copy(), velocities0.copy()
            tic = time.perf_counter()
            report = iterate(settings, rows, pair, velocities, inverse_mass, order[::-1].copy() if bottom_up else order)
            seconds += time.perf_counter() - tic
            sweeps.append(report.iterations)
            converged &= report.converged
        best = min(best, seconds)
    return sweeps, converged, best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=407, help="grains of the benchmark chute")
    parser.add_argument("--steps", type=int, default=300, help="default steps run to capture problems")
    parser.add_argument("--stride", type=int, default=15, help="keep every this many steps' problem")
    parser.add_argument("--repeat", type=int, default=3, help="timings per variant (the best is kept)")
    parser.add_argument("--variants", nargs="+", default=list(SOLVES), choices=list(SOLVES))
    args = parser.parse_args(argv)
    problems = captured_problems(args.size, args.steps, args.stride)
    print(f"N = {args.size}: {len(problems)} problems, 'Quad' 1e-4, cap 20000")
    for variant in args.variants:
        sweeps, converged, seconds = solve_all(problems, variant, args.repeat)
        print(f"{variant:32s} {sum(sweeps):7d} sweeps  converged {converged}  {1e3 * seconds:7.0f} ms  {sweeps}",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
