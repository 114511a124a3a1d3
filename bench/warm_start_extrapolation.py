"""Better starting points? Each contact's warm start extrapolated from its last two steps.

From the flowing 407-grain state of bench/engine.py, runs STEPS steps with the
warm start r_n + alpha (r_n - r_{n-1}) (normal part clipped at zero) for the
contact points found in both previous steps, and reports the mean sweeps per step
and the share of a step's contact points found in the previous step (the only
ones any warm start can help). alpha = 0 is the package's warm start.

    python bench/warm_start_extrapolation.py --alphas 0 0.5 1 --memory 0
    python bench/warm_start_extrapolation.py --alphas 0 0.5 --memory 3
"""
import argparse

import numpy as np

from engine import flowing_state
from granular_slip.chute import chute_simulation
from granular_slip.solver import SolverSettings, nlgs


class ExtrapolatedWarmStart(nlgs.GaussSeidel):
    """GaussSeidel whose warm start extrapolates each contact's impulse linearly in time."""

    alpha = 0.0

    def _warm_start(self, keys):
        last = super()._warm_start(keys)
        found_last = np.isin(keys, self.keys)
        self.found.append(float(found_last.mean()) if keys.size else 1.0)
        if self.alpha and self.older is not None:
            older_keys, older_impulses = self.older
            both = found_last & np.isin(keys, older_keys)
            order = np.argsort(older_keys, kind="stable")
            where = order[np.searchsorted(older_keys[order], keys[both])]
            last[both] += self.alpha * (last[both] - older_impulses[where])
            last[:, 0] = np.maximum(last[:, 0], 0.0)
        self.older = (self.keys.copy(), self.impulses.copy())
        return last


def measure(alpha, memory, steps):
    """Mean sweeps per step, steps not converged and the found share of one run."""
    config, prepared = flowing_state(407, 0.1)
    settings = SolverSettings(tolerance=1e-4, max_iterations=20000, anderson_memory=memory, anderson_period=2)
    sim = chute_simulation(config, solver=settings)
    sim.restore(prepared.checkpoint())
    solver = ExtrapolatedWarmStart(settings, sim.gravity)
    solver.alpha, solver.older, solver.found = alpha, None, []
    solver.restore(sim.solver.keys, sim.solver.impulses)
    sim.solver = solver
    stats = sim.run(steps)
    return float(np.mean(stats.iterations)), int(stats.n_unconverged), float(np.mean(solver.found[1:]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--alphas", type=float, nargs="+", default=[0.0, 0.5, 1.0])
    parser.add_argument("--memory", type=int, default=0, help="Anderson memory (every 2nd sweep; 0: plain)")
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args(argv)
    for alpha in args.alphas:
        sweeps, unconverged, found = measure(alpha, args.memory, args.steps)
        print(f"alpha {alpha:g}, memory {args.memory}: {sweeps:.1f} sweeps/step, {unconverged} not converged, "
              f"{100 * found:.1f} % of the contact points found in the previous step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
