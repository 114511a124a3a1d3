"""Run a deposit archive (export_deposit.py) in granular_slip and record it as run_lmgc90.py does.

    python bench/lmgc90/run_granular_slip.py DEPOSIT.npz --duration S --out OUT.npz
        [--contact-configuration start|predicted] [--sweep-order ORDER] [--alert M]
        [--check-interval N] [--no-skip-zero] [--face-gap clipped|vertex]
        [--wall-points all|two-lowest]
        [--anderson-memory M --anderson-period P] ...

The scene is built from the archive's exact bodies and state at the tilt (not regenerated from the
seed), with the base line y = 0, the archive's frictions and gravity, and the archive's numerics
unless an option overrides them. The output has run_lmgc90.py's layout (series every sampling
interval, snapshots with their contacts, the sweeps, convergence and wall time of every step), so
that compare.py reads the two engines' runs of one deposit the same way; the options make each
candidate convention of the engine a setting measured on the same deposit.
"""
import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from granular_slip import Scene, Simulation
from granular_slip.config import RunConfig
from granular_slip.contact.detection import FACE_GAPS, WALL_POINTS
from granular_slip.simulation import CONTACT_CONFIGURATIONS
from granular_slip.solver import SolverSettings
from granular_slip.solver.nlgs import SWEEP_ORDERS


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("deposit", type=Path, help="deposit archive written by export_deposit.py")
    parser.add_argument("--duration", type=float, required=True, help="flow to run [s]")
    parser.add_argument("--out", type=Path, required=True, help="output archive (.npz)")
    parser.add_argument("--dt", type=float, help="time step [s] (default: the deposit's)")
    parser.add_argument("--tolerance", type=float, help="Gauss-Seidel tolerance (default: the deposit's)")
    parser.add_argument("--criterion", choices=("quad", "maxm", "qm16"), help="default: the deposit's")
    parser.add_argument("--max-sweeps", type=int, help="sweeps per step at most (default: the deposit's)")
    parser.add_argument("--alert", type=float, help="alert distance [m] (default: the deposit's)")
    parser.add_argument("--contact-configuration", choices=CONTACT_CONFIGURATIONS, default="start")
    parser.add_argument("--sweep-order", choices=SWEEP_ORDERS, default=SolverSettings().sweep_order)
    parser.add_argument("--face-gap", choices=FACE_GAPS, default="clipped",
                        help="gap of a clipped face point: the clipped point's or its vertex's (LMGC90)")
    parser.add_argument("--wall-points", choices=WALL_POINTS, default="all",
                        help="a grain's base points: every vertex in the alert, or the two lowest (LMGC90)")
    parser.add_argument("--check-interval", type=int, default=SolverSettings().check_interval,
                        help="sweeps between convergence checks")
    parser.add_argument("--skip-zero", action=argparse.BooleanOptionalAction, default=SolverSettings().skip_zero,
                        help="visit contacts whose impulse stays zero less often (--no-skip-zero: every sweep)")
    parser.add_argument("--anderson-memory", type=int, default=0,
                        help="Anderson extrapolation of the impulses over this many differences (0: plain)")
    parser.add_argument("--anderson-period", type=int, default=1, help="sweeps between two extrapolations")
    parser.add_argument("--threads", type=int, default=1, choices=(1, 2), help="threads of the sweep")
    parser.add_argument("--max-displacement", type=float, default=0.5,
                        help="runaway guard, in smallest diameters per step (default 0.5)")
    parser.add_argument("--save-every", type=int, default=2000, help="steps between rewrites of the output")
    return parser.parse_args(argv)


def build(dep, args):
    """The Simulation of the deposit with the archive's numerics and the options' overrides."""
    scene = Scene(gravity=tuple(dep["gravity"]), periodic_length=float(dep["periodic_length"]))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    offsets, vertices = dep["vertex_offsets"], dep["local_vertices"]
    density = float(dep["density"])
    for b in range(dep["positions"].shape[0]):
        scene.add_polygon(vertices[offsets[b]:offsets[b + 1]], tuple(dep["positions"][b]), angle=float(dep["angles"][b]),
                          velocity=tuple(dep["velocities"][b]), omega=float(dep["omegas"][b]), density=density,
                          material="grain")
    scene.contact_law("grain", "grain", friction=float(dep["friction_grain"]))
    scene.contact_law("grain", "base", friction=float(dep["friction_base"]))
    solver = SolverSettings(
        tolerance=args.tolerance if args.tolerance is not None else float(dep["tolerance"]),
        max_iterations=args.max_sweeps if args.max_sweeps is not None else int(dep["max_iterations"]),
        criterion=args.criterion or str(dep["criterion"]), sweep_order=args.sweep_order,
        check_interval=args.check_interval, skip_zero=args.skip_zero, anderson_memory=args.anderson_memory, anderson_period=args.anderson_period,
        threads=args.threads)
    alert = args.alert if args.alert is not None else float(dep["alert"])
    dt = args.dt if args.dt is not None else float(dep["dt"])
    return Simulation(scene, dt=dt, theta=float(dep["theta"]), solver=solver, alert_distance=alert,
                      max_displacement=args.max_displacement, contact_configuration=args.contact_configuration,
                      face_gap=args.face_gap, wall_contact_points=args.wall_points)


def _with_time_step(config_toml, dt):
    """The deposit's configuration with its [solver] time step set to dt [s] (the run's, which
    compare.py reads its frames' steps by)."""
    data = RunConfig.from_toml(config_toml).to_dict()
    data["solver"] = {**{k: v for k, v in data["solver"].items() if k != "dt_scaled"}, "dt": dt}
    return RunConfig.from_dict(data).to_toml()


class Recorder:
    """Samples, snapshots and step costs in run_lmgc90.py's layout."""

    def __init__(self, sim, dep, settings):
        self.sim, self.dt = sim, sim.dt
        self.length = float(dep["periodic_length"])
        self.fixed = {"vertex_offsets": dep["vertex_offsets"], "local_vertices": dep["local_vertices"],
                      "masses": sim.masses, "inertias": sim.scene.inertias, "diameters": dep["diameters"],
                      "periodic_length": self.length, "settings": json.dumps(settings), "check": json.dumps({}),
                      "run_id": str(dep["run_id"]), "source": str(dep["source"]),
                      "config_toml": _with_time_step(str(dep["config_toml"]), sim.dt),
                      "bed_height": float(dep["bed_height"])}
        self.series = {name: [] for name in ("time", "mean_velocity", "kinetic_energy", "base_force", "sweeps_mean",
                                             "sweeps_max", "unconverged_steps", "n_contacts", "n_base_contacts",
                                             "wall_seconds")}
        self.steps = {"sweeps": [], "converged": [], "seconds": []}
        self.snapshots = {name: [] for name in ("time", "positions", "angles", "velocities", "omegas")}
        self.contacts = {name: [] for name in ("bodies", "points", "normals", "impulses", "arms")}
        self.contact_counts = []
        self._interval_force = np.zeros(2)
        self._interval_steps = []
        self._interval_contacts = (0, 0)

    def after_step(self, report, seconds):
        contacts = self.sim.contacts   # the step's own arrays, not a Frame's copies of the whole state
        base = contacts.bodies[:, 0] == -1
        normals, impulses = contacts.normals[base], self.sim.impulses[base]
        tangents = np.column_stack((-normals[:, 1], normals[:, 0]))
        forces = (impulses[:, :1] * normals + impulses[:, 1:] * tangents) / self.dt
        self._interval_force += forces.sum(axis=0)
        self._interval_steps.append((report.iterations, int(report.converged), seconds))
        self._interval_contacts = (contacts.n_contacts, int(np.count_nonzero(base)))
        self.steps["sweeps"].append(report.iterations)
        self.steps["converged"].append(int(report.converged))
        self.steps["seconds"].append(seconds)

    def sample(self, flow_step):
        sim = self.sim
        steps = np.array(self._interval_steps, dtype=np.float64)
        masses = sim.masses
        row = {"time": flow_step * self.dt, "mean_velocity": float(masses @ sim.velocities[:, 0] / masses.sum()),
               "kinetic_energy": sim.kinetic_energy(), "base_force": self._interval_force / steps.shape[0],
               "sweeps_mean": float(steps[:, 0].mean()), "sweeps_max": float(steps[:, 0].max()),
               "unconverged_steps": float(np.count_nonzero(steps[:, 1] == 0)),
               "n_contacts": float(self._interval_contacts[0]), "n_base_contacts": float(self._interval_contacts[1]),
               "wall_seconds": float(steps[:, 2].sum())}
        for name, value in row.items():
            self.series[name].append(value)
        self._interval_force = np.zeros(2)
        self._interval_steps = []

    def snapshot(self, flow_step, with_contacts=True):
        frame = self.sim.frame()
        self.snapshots["time"].append(flow_step * self.dt)
        for name in ("positions", "angles", "velocities", "omegas"):
            self.snapshots[name].append(getattr(frame, name))
        kept = slice(None) if with_contacts else slice(0, 0)
        for name in self.contacts:
            self.contacts[name].append(getattr(frame, f"contact_{name}")[kept])
        self.contact_counts.append(frame.contact_bodies[kept].shape[0])

    def save(self, path):
        data = dict(self.fixed)
        data.update({f"series_{name}": np.asarray(values) for name, values in self.series.items()})
        data.update({f"step_{name}": np.asarray(values) for name, values in self.steps.items()})
        data.update({f"snapshot_{name}": np.asarray(values) for name, values in self.snapshots.items()})
        data.update({f"contact_{name}": np.concatenate(values) for name, values in self.contacts.items()})
        data["snapshot_contact_offsets"] = np.concatenate(([0], np.cumsum(self.contact_counts))).astype(np.int64)
        temporary = path.with_name(path.name + ".partial.npz")
        np.savez(temporary, **data)
        os.replace(temporary, path)


def main(argv=None):
    args = parse(argv)
    dep = dict(np.load(args.deposit, allow_pickle=False))
    sim = build(dep, args)
    dt = sim.dt
    counts = {name: max(1, round(float(dep[name]) / dt)) for name in ("sampling_interval", "snapshot_interval")}
    flow_steps, window_steps = round(args.duration / dt), round(float(dep["averaging_window"]) / dt)
    s = sim.settings
    settings = {"engine": "granular_slip", "dt": dt, "theta": sim.theta, "norm": s.criterion,
                "tolerance": s.tolerance, "max_sweeps": s.max_iterations, "alert": sim.alert_distance,
                "contact_configuration": sim.contact_configuration, "face_gap": sim.detector.face_gap,
                "wall_contact_points": sim.detector.wall_contact_points,
                "sweep_order": s.sweep_order,
                "check_interval": s.check_interval, "skip_zero": s.skip_zero, "anderson_memory": s.anderson_memory, "anderson_period": s.anderson_period,
                "threads": s.threads, "max_displacement": sim.max_displacement, "duration": args.duration, "flow_steps": flow_steps,
                "sample_every": counts["sampling_interval"], "snapshot_every": counts["snapshot_interval"],
                "window_steps": window_steps}
    out = args.out.resolve()
    recorder = Recorder(sim, dep, settings)
    recorder.snapshot(0, with_contacts=False)
    started = time.perf_counter()
    for flow_step in range(1, flow_steps + 1):
        tick = time.perf_counter()
        report = sim.step()
        recorder.after_step(report, time.perf_counter() - tick)
        if flow_step % settings["sample_every"] == 0:
            recorder.sample(flow_step)
        window_sample = flow_step > flow_steps - window_steps and flow_step % settings["sample_every"] == 0
        if flow_step % settings["snapshot_every"] == 0 or window_sample:
            recorder.snapshot(flow_step)
        if flow_step % args.save_every == 0:
            recorder.save(out)
            recent = recorder.steps
            print(f"t = {flow_step * dt:.3f} s  {1e3 * np.mean(recent['seconds'][-args.save_every:]):.1f} ms/step  "
                  f"{np.mean(recent['sweeps'][-args.save_every:]):.0f} sweeps/step  "
                  f"mean vx {recorder.series['mean_velocity'][-1]:.4f} m/s  "
                  f"elapsed {time.perf_counter() - started:.0f} s", flush=True)
    recorder.save(out)
    steps = recorder.steps
    print(f"{out}: {flow_steps} steps in {time.perf_counter() - started:.0f} s, "
          f"{1e3 * np.mean(steps['seconds']):.1f} ms/step, {np.mean(steps['sweeps']):.1f} sweeps/step, "
          f"{steps['converged'].count(0)} steps unconverged")


if __name__ == "__main__":
    main()
