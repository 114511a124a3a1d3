"""Speed against accuracy on a short horizon of the flowing benchmark chute.

From the same flowing state of ``bench/engine.py`` (N = 1000 elongated
pentagons, 29 degrees, mu_pw = 0.8, H ~ 25 d), each setting advances the same
simulated time T and is compared with the tightest setting (tolerance 1e-6,
dt sqrt(g/d) = 0.005): cost (wall seconds per simulated second) and the
errors of the mean velocity, of the base stress ratio mu_w averaged over T, of
the base normal stress averaged over T, and the mean / max interpenetration.
A short horizon keeps the chaotic divergence of granular trajectories small
next to the numerical error; it does not replace the steady-flow front of
bench/steady_front.py (v_slip, gamma_dot_w, phi profiles).

    python bench/convergence.py [--horizon 0.02] > bench/convergence.json
"""
import argparse
import json
import math
import sys
import time

import numpy as np

from engine import ANGLE, flowing_state
from granular_slip.chute import chute_simulation
from granular_slip.solver import SolverSettings

SETTINGS = {
    # name: (dt_scaled, theta, tolerance, max_iterations)
    "reference tol 1e-6 dt 0.005": (0.005, 0.5, 1e-6, 50000),
    "tol 1e-6": (0.01, 0.5, 1e-6, 50000),
    "tol 1e-5": (0.01, 0.5, 1e-5, 50000),
    "tol 1e-4 (default)": (0.01, 0.5, 1e-4, 50000),
    "tol 1e-3": (0.01, 0.5, 1e-3, 50000),
    "tol 1e-2": (0.01, 0.5, 1e-2, 50000),
    "tol 1e-4 cap 200": (0.01, 0.5, 1e-4, 200),
    "tol 1e-4 theta 1": (0.01, 1.0, 1e-4, 50000),
    "tol 1e-4 dt 0.005": (0.005, 0.5, 1e-4, 50000),
    "tol 1e-4 dt 0.02": (0.02, 0.5, 1e-4, 50000),
    "tol 1e-4 dt 0.04": (0.04, 0.5, 1e-4, 50000),
}


def advance(config, checkpoint, dt_scaled, theta, tolerance, max_iterations, horizon):
    g, d = config.chute.gravity, config.particles.diameter
    dt = dt_scaled * math.sqrt(d / g)
    cfg = config.__class__.from_dict({**config.to_dict(), "solver": {
        "dt": dt, "theta": theta, "tolerance": tolerance, "max_iterations": max_iterations}})
    sim = chute_simulation(cfg, solver=SolverSettings(tolerance=tolerance, max_iterations=max_iterations))
    state = dict(checkpoint)
    state["step_count"] = 0  # time restarts at the flowing state; positions and velocities are kept
    state["statistics"] = np.zeros((0, 6))
    sim.restore(state)
    length = config.chute.length * d
    normal, shear, overlaps, max_overlap = [], [], [], 0.0
    n_steps = int(round(horizon / dt))
    tic = time.perf_counter()
    for _ in range(n_steps):
        sim.step()
        base = sim.contacts.bodies[:, 0] < 0
        normal.append(sim.impulses[base, 0].sum() / (dt * length))
        shear.append(sim.impulses[base, 1].sum() / (dt * length))
        gaps = sim.contacts.gaps
        overlaps.append(float(np.mean(np.maximum(-gaps, 0.0))) if gaps.size else 0.0)
        max_overlap = max(max_overlap, float(np.max(-gaps, initial=0.0)))
    wall = time.perf_counter() - tic
    stats = sim.statistics
    return {
        "wall_s_per_simulated_s": wall / (n_steps * dt),
        "mean_velocity": float(sim.masses @ sim.velocities[:, 0] / sim.masses.sum()),
        "mu_w": float(np.sum(shear) / np.sum(normal)),
        "base_normal_stress": float(np.mean(normal)),
        "mean_overlap_d": float(np.mean(overlaps)) / d,
        "max_overlap_d": max_overlap / d,
        "sweeps_per_step": float(np.mean(stats.iterations)),
        "unconverged_fraction": float(np.mean(~stats.converged)),
        "kinetic_energy": sim.kinetic_energy(),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizon", type=float, default=0.02, help="simulated seconds per setting")
    args = parser.parse_args(argv)
    config, sim = flowing_state(1000, 0.1)
    checkpoint = sim.checkpoint()
    records = {}
    for name, setting in SETTINGS.items():
        records[name] = advance(config, checkpoint, *setting, args.horizon)
        print(name, json.dumps(records[name]), file=sys.stderr, flush=True)
    ref = records["reference tol 1e-6 dt 0.005"]
    weight = ref["base_normal_stress"]
    for record in records.values():
        record["error_mean_velocity"] = abs(record["mean_velocity"] / ref["mean_velocity"] - 1)
        record["error_mu_w"] = abs(record["mu_w"] - ref["mu_w"]) / ref["mu_w"]
        record["error_base_normal_stress"] = abs(record["base_normal_stress"] - weight) / weight
        record["error_kinetic_energy"] = abs(record["kinetic_energy"] / ref["kinetic_energy"] - 1)
    print(json.dumps({"horizon_s": args.horizon, "angle_deg": ANGLE, "records": records}))


if __name__ == "__main__":
    sys.exit(main())
