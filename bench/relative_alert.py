"""Cost of a step of a campaign run resumed from its checkpoint, with the engine that runs this script.

Copies a paper run's file and checkpoint to a scratch folder, resumes it, and times ``--steps``
steps; prints one JSON object: bodies, mean contacts handed to the solver, mean Gauss-Seidel
iterations, wall ms per step (detection, solver), the fastest body and the largest relative speed
(:mod:`~granular_slip.contact.relative_motion`). Run it with two engines' environments on the same
checkpoint to compare their contact alerts: the checkpoint is only read. With ``--audit REACH``
each step is also checked for missed contacts (:mod:`~granular_slip.contact.audit`): the points
within REACH d_min that the step left out, and the smallest of their predicted end gaps. The
first step is also taken a second time from the same state with the absolute alert of earlier
engines (4 dt times the fastest vertex speed, for every pair): the largest difference of the two
end velocities, against the largest relative speed, says whether the contacts the relative alert
leaves out matter.

Usage: python bench/relative_alert.py --run elongated_ef1.5_mupw0.8_th29_H80_g9.81_rho1000 [--steps 200]
"""
import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from granular_slip.campaign import preset_configs
from granular_slip.chute_run import ChuteRun
from granular_slip.contact import ContactDetector
from granular_slip.contact.audit import audited_step
from granular_slip.contact.relative_motion import relative_motion


def first_step_difference(sim, twin):
    """One step of ``sim`` (relative alert) and of its identical ``twin`` with the absolute alert
    max(alert, 4 dt max vertex speed); both are then rewound to the start state."""
    n = sim.n_bodies
    v = twin._state[:n]
    saved = sim.checkpoint()
    alert = max(twin.alert_distance, 4.0 * twin.dt * float(np.max(np.hypot(v[:, 0], v[:, 1])
                                                                      + np.abs(v[:, 2]) * twin.detector.radii)))
    twin.alert_distance = alert
    sim.step()
    twin.step()
    difference = float(np.max(np.abs(sim._state[:n] - twin._state[:n])[:, :2]))
    contacts = int(twin.contacts.n_contacts)
    sim.restore(saved)
    return {"alert": alert, "contacts": contacts, "velocity": difference}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True, help="paper run name")
    parser.add_argument("--runs", type=Path, default=Path("data/runs/paper"), help="folder of the run files")
    parser.add_argument("--steps", type=int, default=200, help="steps timed")
    parser.add_argument("--audit", type=float, default=0.0, help="audit reach [d_min], 0 for none (untimed)")
    args = parser.parse_args()
    config = preset_configs("paper")[args.run]
    source = args.runs / f"{args.run}.h5"
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / source.name
        shutil.copy(source, path)
        shutil.copy(f"{source}.checkpoint", f"{path}.checkpoint")
        twin = ChuteRun(config, path, resume=True).sim
        run = ChuteRun(config, path, resume=True)
        sim = run.sim
        absolute_alert_difference = first_step_difference(sim, twin)
        v = sim._state[: sim.n_bodies]
        motion = relative_motion(sim.positions, v, sim.detector.radii, layer=sim.flow_layer)
        before = dict(sim.timings)
        started = time.perf_counter()
        audit = []
        if args.audit:
            wide = ContactDetector(sim.scene.local_vertices, sim.scene.vertex_offsets, sim.scene.wall_points,
                                   sim.scene.wall_normals, sim.scene.periodic_length)
            reach = args.audit * float(np.min(sim.scene.diameters))
            audit = [audited_step(sim, wide, reach) for _ in range(args.steps)]
        else:
            sim.run(args.steps)
        wall = time.perf_counter() - started
        stats = sim.statistics
        contacts, iterations = stats.n_contacts[-args.steps:], stats.iterations[-args.steps:]
    print(json.dumps({
        "run": args.run, "flow_time": sim.step_count * sim.dt, "bodies": sim.n_bodies, "steps": args.steps,
        "contacts_mean": float(np.mean(contacts)), "iterations_mean": float(np.mean(iterations)),
        "unconverged": int(np.count_nonzero(~stats.converged[-args.steps:].astype(bool))), "step_ms": 1e3 * wall / args.steps,
        "detection_ms": 1e3 * (sim.timings["detection"] - before["detection"]) / args.steps,
        "solver_ms": 1e3 * (sim.timings["solver"] - before["solver"]) / args.steps,
        "fastest_body": float(np.max(np.hypot(v[:, 0], v[:, 1]))),
        "largest_relative_speed": float(np.max(motion.speeds)), "flow_shear": motion.shear,
        "absolute_alert_m": absolute_alert_difference["alert"],
        "absolute_alert_contacts": absolute_alert_difference["contacts"],
        "first_step_velocity_difference": absolute_alert_difference["velocity"],
        **({"audit_reach_d_min": args.audit, "left_out_points": int(sum(a.size for a in audit)),
            "smallest_left_out_gap_d_min": float(min(a.min() for a in audit)) / float(np.min(sim.scene.diameters)),
            "missed": int(sum(np.count_nonzero(a < 0) for a in audit))} if audit else {}),
    }, indent=1))


if __name__ == "__main__":
    main()
