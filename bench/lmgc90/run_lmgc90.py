"""Run the chute flow of a deposit (export_deposit.py) in LMGC90 and record it for compare.py.

    PYTHONPATH=~/lmgc90build python bench/lmgc90/run_lmgc90.py DEPOSIT.npz --duration S --out OUT.npz \
        [--tolerance TOL] [--norm NORM] [--max-sweeps N] [--check-every N] [--alert M]

The scene: each grain a ``pre.rigidPolygon(generation_type='full')`` with the deposit's vertices
turned to its angle at the tilt (LMGC90's rotation then starts at 0, and the angle of a frame is
the deposit's angle plus LMGC90's rotation); a fixed JONCx base whose top is y = 0, longer than the
period; periodic along x with the deposit's length; IQS_CLB laws, mu_p between grains and mu_pw
between grains and base; gravity tilted to the chute's angle. The steps are LMGC90's Moreau-Jean
theta scheme with nonlinear Gauss-Seidel ('Stored_Delassus_Loops', relaxation 1): at most
``--max-sweeps`` sweeps, the convergence checked every ``--check-every`` sweeps in the norm
``--norm``; a step that does not converge goes on. Reactions are recovered from the previous step
by contact identity (LMGC90's ``RECUP Rloc`` without a position tolerance). Defaults: the deposit's
settings, with a check every 5 sweeps (LMGC90's bundled pentagon box, ``DATBOX/COMMAND.DAT``).

Before the first step the masses, inertias and centres LMGC90 computed from its DATBOX are
checked against the deposit's (relative error at most 1e-7; centres relative to the period).

The output archive holds, in the package's conventions (granular_slip.frame.Frame):

* ``series_*`` every ``sampling_interval`` of flow (the deposit's, in whole steps as the package
  counts them): ``time`` [s], ``mean_velocity`` (mass-weighted v_x) [m/s], ``kinetic_energy``
  [J/m], ``base_force`` (n_samples, 2): the base's force on the grains, summed over the base
  contacts and averaged over the interval's steps [N/m], ``sweeps_mean``, ``sweeps_max``,
  ``unconverged_steps``, ``n_contacts``, ``n_base_contacts``, ``wall_seconds`` (of the interval);
* ``step_sweeps``, ``step_converged``, ``step_seconds``: every step's Gauss-Seidel sweeps,
  convergence flag and wall time;
* snapshots every ``snapshot_interval`` and every sample of the final ``averaging_window``, the
  first at the tilt: ``snapshot_time`` [s], ``snapshot_positions`` (n_snapshots, n_bodies, 2),
  ``snapshot_angles``, ``snapshot_velocities``, ``snapshot_omegas``, and their contacts
  concatenated (``snapshot_contact_offsets`` (n_snapshots + 1,)): ``contact_bodies`` (body 0 the
  antagonist, -1 for the base; body 1 the candidate), ``contact_points`` [m], ``contact_normals``
  (from body 0 to body 1), ``contact_impulses`` (normal, tangential along (-n_y, n_x)) [N s/m]
  and ``contact_arms`` [m] from the centres at LMGC90's detection configuration;
* the bodies (``vertex_offsets``, ``local_vertices``, ``masses``, ``inertias``, ``diameters``,
  ``periodic_length``), the settings used (``settings``, JSON), the setup check (``check``, JSON),
  and from the deposit ``config_toml``, ``bed_height``, ``run_id`` and ``source``.

The archive is rewritten every ``--save-every`` steps, so that a run stopped early keeps what it did.
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

#: LMGC90's names of the package's convergence criteria.
NORMS = {"quad": "Quad ", "maxm": "Maxm ", "qm16": "QM/16"}
#: Relative tolerance of the setup check.
CHECK_TOLERANCE = 1e-7
#: Sweeps between convergence checks in LMGC90's bundled pentagon box (5 sweeps, at most 200 checks).
DEFAULT_CHECK_EVERY = 5
SOLVER_TYPE = "Stored_Delassus_Loops"


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("deposit", type=Path, help="deposit archive written by export_deposit.py")
    parser.add_argument("--duration", type=float, required=True, help="flow to run [s]")
    parser.add_argument("--out", type=Path, required=True, help="output archive (.npz)")
    parser.add_argument("--tolerance", type=float, help="Gauss-Seidel tolerance (default: the deposit's)")
    parser.add_argument("--norm", choices=sorted(NORMS), help="convergence norm (default: the deposit's criterion)")
    parser.add_argument("--max-sweeps", type=int, help="sweeps per step at most (default: the deposit's max_iterations)")
    parser.add_argument("--check-every", type=int, default=DEFAULT_CHECK_EVERY,
                        help=f"sweeps between convergence checks (default {DEFAULT_CHECK_EVERY})")
    parser.add_argument("--alert", type=float, help="alert distance [m] (default: the deposit's)")
    parser.add_argument("--case", type=Path, help="LMGC90 working directory (default: OUT without .npz, plus _case)")
    parser.add_argument("--save-every", type=int, default=2000, help="steps between rewrites of the output")
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error(f"--duration must be > 0 [s], got {args.duration!r}")
    if args.check_every < 1:
        parser.error(f"--check-every must be >= 1, got {args.check_every}")
    return args


def import_lmgc90():
    """pylmgc90's chipy and pre, or exit with one line saying how to get them."""
    saved, sys.argv = sys.argv, sys.argv[:1]      # chipy reads the command line of the process
    try:
        from pylmgc90 import chipy, pre
    except ImportError as error:
        sys.exit(f"run_lmgc90: error: pylmgc90 cannot be imported ({error}); build LMGC90 and put its build "
                 "directory on PYTHONPATH (bench/lmgc90/README.md)")
    finally:
        sys.argv = saved
    return chipy, pre


def rotation(angles):
    """Rotation matrices of shape (n, 2, 2)."""
    c, s = np.cos(angles), np.sin(angles)
    return np.stack((np.stack((c, -s), axis=-1), np.stack((s, c), axis=-1)), axis=-2)


def world_shapes(dep):
    """Each body's vertices relative to its centre, turned to its angle at the tilt [m]."""
    offsets, local = dep["vertex_offsets"], dep["local_vertices"]
    turn = rotation(dep["angles"])
    return [local[offsets[b]:offsets[b + 1]] @ turn[b].T for b in range(offsets.shape[0] - 1)]


def write_datbox(pre, dep, alert):
    """Write DATBOX/ in the working directory; returns the number of grains."""
    length = float(dep["periodic_length"])
    shapes = world_shapes(dep)
    bodies, materials, models = pre.avatars(), pre.materials(), pre.models()
    laws, tables = pre.tact_behavs(), pre.see_tables()
    grain_material = pre.material(name="PLEXx", materialType="RIGID", density=float(dep["density"]))
    base_material = pre.material(name="TDURx", materialType="RIGID", density=float(dep["density"]))
    materials.addMaterial(grain_material, base_material)
    model = pre.model(name="rigid", physics="MECAx", element="Rxx2D", dimension=2)
    models.addModel(model)
    positions, velocities, omegas = dep["positions"], dep["velocities"], dep["omegas"]
    for b, vertices in enumerate(shapes):
        x = float(positions[b, 0]) % length
        grain = pre.rigidPolygon(model=model, material=grain_material, center=np.array([x, positions[b, 1]]),
                                 theta=0.0, color="GRAIN", generation_type="full", vertices=np.ascontiguousarray(vertices))
        grain.imposeInitValue(component=[1, 2, 3],
                              value=[float(velocities[b, 0]), float(velocities[b, 1]), float(omegas[b])])
        bodies += grain
    reach = max(float(np.max(np.linalg.norm(v, axis=1))) for v in shapes)
    half_thickness = 0.5 * float(np.min(dep["diameters"]))
    base = pre.rigidJonc(axe1=0.5 * length + 4 * reach, axe2=half_thickness, center=[0.5 * length, -half_thickness],
                         model=model, material=base_material, color="BASEx")
    base.imposeDrivenDof(component=[1, 2, 3], dofty="vlocy")
    bodies += base
    grain_law = pre.tact_behav(name="iqsgg", law="IQS_CLB", fric=float(dep["friction_grain"]))
    base_law = pre.tact_behav(name="iqsgb", law="IQS_CLB", fric=float(dep["friction_base"]))
    laws += grain_law
    laws += base_law
    tables += pre.see_table(CorpsCandidat="RBDY2", candidat="POLYG", colorCandidat="GRAIN", behav=grain_law,
                            CorpsAntagoniste="RBDY2", antagoniste="POLYG", colorAntagoniste="GRAIN", alert=alert)
    tables += pre.see_table(CorpsCandidat="RBDY2", candidat="POLYG", colorCandidat="GRAIN", behav=base_law,
                            CorpsAntagoniste="RBDY2", antagoniste="JONCx", colorAntagoniste="BASEx", alert=alert)
    gravity = dep["gravity"]
    pre.writeDatbox(2, materials, models, bodies, laws, tables, gravy=[float(gravity[0]), float(gravity[1]), 0.0])
    return len(shapes)


def setup_check(chipy, dep, n_grains):
    """Relative errors of LMGC90's masses, inertias and centres against the deposit's."""
    masses = np.array([chipy.RBDY2_GetBodyMass(b + 1) for b in range(n_grains)])
    inertias = np.array([chipy.RBDY2_GetBodyInertia(b + 1) for b in range(n_grains)])
    coordinates = chipy.RBDY2_GetAllBodyVector("Coor_")[:n_grains]
    length = float(dep["periodic_length"])
    shift = coordinates[:, 0] - dep["positions"][:, 0]
    shift -= length * np.round(shift / length)
    centres = np.hypot(shift, coordinates[:, 1] - dep["positions"][:, 1])
    return {"mass": float(np.max(np.abs(masses / dep["masses"] - 1))),
            "inertia": float(np.max(np.abs(inertias / dep["inertias"] - 1))),
            "centre": float(np.max(centres) / length)}, masses, inertias


class Recorder:
    """Samples, snapshots and step costs of a run, in the package's conventions."""

    def __init__(self, chipy, dep, n_grains, masses, inertias, settings, check):
        self.chipy, self.n = chipy, n_grains
        self.dt, self.theta = settings["dt"], settings["theta"]
        self.length = float(dep["periodic_length"])
        self.angles0 = np.asarray(dep["angles"], dtype=np.float64)
        self.masses, self.inertias = masses, inertias
        self.fixed = {"vertex_offsets": dep["vertex_offsets"], "local_vertices": dep["local_vertices"],
                      "masses": masses, "inertias": inertias, "diameters": dep["diameters"],
                      "periodic_length": self.length, "settings": json.dumps(settings), "check": json.dumps(check),
                      "run_id": str(dep["run_id"]), "source": str(dep["source"]),
                      "config_toml": str(dep["config_toml"]), "bed_height": float(dep["bed_height"])}
        self.series = {name: [] for name in ("time", "mean_velocity", "kinetic_energy", "base_force", "sweeps_mean",
                                             "sweeps_max", "unconverged_steps", "n_contacts", "n_base_contacts",
                                             "wall_seconds")}
        self.steps = {"sweeps": [], "converged": [], "seconds": []}
        self.snapshots = {name: [] for name in ("time", "positions", "angles", "velocities", "omegas")}
        self.contacts = {name: [] for name in ("bodies", "points", "normals", "impulses", "arms")}
        self.contact_counts = []
        self._interval_force = np.zeros(2)
        self._interval_steps = []

    def state(self):
        coordinates = self.chipy.RBDY2_GetAllBodyVector("Coor_")[:self.n]
        velocities = self.chipy.RBDY2_GetAllBodyVector("V____")[:self.n]
        return coordinates.copy(), velocities.copy()

    def interactions(self, kind):
        """(rows, idata) of LMGC90's interactions of one kind; rows: coor, t, n, ft, fn, vt, vn, gap."""
        if self.chipy.inter_handler_2D_getNb(kind) == 0:
            return np.zeros((0, 11)), np.zeros((0, 13), dtype=np.int64)
        return (np.asarray(self.chipy.inter_handler_2D_getAll(kind)),
                np.asarray(self.chipy.inter_handler_2D_getAllIdata(kind)))

    def after_step(self, sweeps, converged, seconds):
        rows, _ = self.interactions(self.chipy.PLJCx_ID)
        # LMGC90 keeps forces (reaction impulse / dt); its tangent is (n_y, -n_x), the package's (-n_y, n_x)
        forces = rows[:, 6:7] * rows[:, 2:4] + rows[:, 7:8] * rows[:, 4:6]
        self._interval_force += forces.sum(axis=0)
        self._interval_steps.append((sweeps, converged, seconds))
        self.steps["sweeps"].append(sweeps)
        self.steps["converged"].append(converged)
        self.steps["seconds"].append(seconds)

    def sample(self, flow_step):
        coordinates, velocities = self.state()
        steps = np.array(self._interval_steps, dtype=np.float64)
        n_pl = self.chipy.inter_handler_2D_getNb(self.chipy.PLPLx_ID)
        n_jc = self.chipy.inter_handler_2D_getNb(self.chipy.PLJCx_ID)
        energy = 0.5 * float(self.masses @ np.sum(velocities[:, :2] ** 2, axis=1)
                             + self.inertias @ velocities[:, 2] ** 2)
        row = {"time": flow_step * self.dt,
               "mean_velocity": float(self.masses @ velocities[:, 0] / self.masses.sum()),
               "kinetic_energy": energy, "base_force": self._interval_force / steps.shape[0],
               "sweeps_mean": float(steps[:, 0].mean()), "sweeps_max": float(steps[:, 0].max()),
               "unconverged_steps": float(np.count_nonzero(steps[:, 1] == 0)),
               "n_contacts": float(n_pl + n_jc), "n_base_contacts": float(n_jc),
               "wall_seconds": float(steps[:, 2].sum())}
        for name, value in row.items():
            self.series[name].append(value)
        self._interval_force = np.zeros(2)
        self._interval_steps = []

    def snapshot(self, flow_step, with_contacts=True):
        coordinates, velocities = self.state()
        self.snapshots["time"].append(flow_step * self.dt)
        self.snapshots["positions"].append(coordinates[:, :2])
        self.snapshots["angles"].append(self.angles0 + coordinates[:, 2])
        self.snapshots["velocities"].append(velocities[:, :2])
        self.snapshots["omegas"].append(velocities[:, 2])
        parts = [self._contacts(kind, coordinates, velocities) for kind in
                 ((self.chipy.PLPLx_ID, self.chipy.PLJCx_ID) if with_contacts else ())]
        for name in self.contacts:
            shape = {"bodies": (0, 2), "points": (0, 2), "normals": (0, 2), "impulses": (0, 2), "arms": (0, 2, 2)}[name]
            self.contacts[name].append(np.concatenate([p[name] for p in parts]) if parts else
                                       np.zeros(shape, dtype=np.int64 if name == "bodies" else np.float64))
        self.contact_counts.append(sum(p["bodies"].shape[0] for p in parts))

    def _contacts(self, kind, coordinates, velocities):
        rows, idata = self.interactions(kind)
        candidate = idata[:, 2] - 1
        antagonist = np.where(idata[:, 3] - 1 >= self.n, -1, idata[:, 3] - 1)     # the base is body n + 1
        points, normals = rows[:, 0:2], rows[:, 4:6]
        impulses = np.column_stack((rows[:, 7], -rows[:, 6])) * self.dt
        # the contact geometry is LMGC90's at q + theta dt v of the step start: q_end - theta dt v_end for theta 1/2
        centres = coordinates[:, :2] - self.theta * self.dt * velocities[:, :2]
        arms = np.zeros((rows.shape[0], 2, 2))
        for side, bodies in ((0, antagonist), (1, candidate)):
            real = bodies >= 0
            arm = points[real] - centres[bodies[real]]
            arm[:, 0] -= self.length * np.round(arm[:, 0] / self.length)
            arms[real, side] = arm
        return {"bodies": np.column_stack((antagonist, candidate)).astype(np.int64), "points": points,
                "normals": normals, "impulses": impulses, "arms": arms}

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
    chipy, pre = import_lmgc90()
    dt, theta = float(dep["dt"]), float(dep["theta"])
    norm = NORMS[args.norm or str(dep["criterion"])]
    tolerance = args.tolerance if args.tolerance is not None else float(dep["tolerance"])
    max_sweeps = args.max_sweeps if args.max_sweeps is not None else int(dep["max_iterations"])
    alert = args.alert if args.alert is not None else float(dep["alert"])
    checks = max(1, max_sweeps // args.check_every)
    counts = {name: max(1, round(float(dep[name]) / dt)) for name in ("sampling_interval", "snapshot_interval")}
    flow_steps, window_steps = round(args.duration / dt), round(float(dep["averaging_window"]) / dt)
    settings = {"dt": dt, "theta": theta, "norm": norm, "tolerance": tolerance, "check_every": args.check_every,
                "checks": checks, "max_sweeps": checks * args.check_every, "alert": alert, "solver_type": SOLVER_TYPE,
                "relaxation": 1.0, "recup": "by identity", "duration": args.duration, "flow_steps": flow_steps,
                "sample_every": counts["sampling_interval"], "snapshot_every": counts["snapshot_interval"],
                "window_steps": window_steps}
    out = args.out.resolve()
    case = (args.case or args.out.with_name(args.out.stem + "_case")).resolve()
    case.mkdir(parents=True, exist_ok=True)
    os.chdir(case)
    n_grains = write_datbox(pre, dep, alert)

    chipy.Initialize()
    chipy.checkDirectories()
    chipy.utilities_DisableLogMes()
    chipy.SetDimension(2, 1)
    chipy.TimeEvolution_SetTimeStep(dt)
    chipy.Integrator_InitTheta(theta)
    chipy.ReadDatbox(deformable=False)
    chipy.SetPeriodicCondition(xperiod=float(dep["periodic_length"]))
    chipy.ComputeMass()
    if chipy.RBDY2_GetNbRBDY2() != n_grains + 1:
        sys.exit(f"run_lmgc90: error: LMGC90 read {chipy.RBDY2_GetNbRBDY2()} bodies, expected {n_grains} grains and the base")
    check, masses, inertias = setup_check(chipy, dep, n_grains)
    print("setup check (largest relative errors):", json.dumps(check), flush=True)
    failed = [name for name, error in check.items() if not error <= CHECK_TOLERANCE]
    if failed:
        sys.exit(f"run_lmgc90: error: LMGC90's {', '.join(failed)} differ from the deposit's by more than "
                 f"{CHECK_TOLERANCE:g} (relative): {json.dumps(check)}")
    chipy.nlgs_SetCheckType(norm, tolerance, 1.0)

    recorder = Recorder(chipy, dep, n_grains, masses, inertias, settings, check)
    recorder.snapshot(0, with_contacts=False)
    started = time.perf_counter()
    for flow_step in range(1, flow_steps + 1):
        tick = time.perf_counter()
        chipy.IncrementStep()
        chipy.ComputeFext()
        chipy.ComputeBulk()
        chipy.ComputeFreeVelocity()
        chipy.SelectProxTactors(1)
        chipy.RecupRloc()
        chipy.nlgs_ExPrep(SOLVER_TYPE)
        sweeps, converged = 0, 0
        for _ in range(checks):
            chipy.nlgs_ExIter(args.check_every)
            sweeps += args.check_every
            if chipy.nlgs_AfterIterCheck() == 0:
                converged = 1
                break
        chipy.nlgs_ExPost()
        chipy.UpdateTactBehav()
        chipy.StockRloc()
        chipy.ComputeDof()
        chipy.UpdateStep()
        recorder.after_step(sweeps, converged, time.perf_counter() - tick)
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
    chipy.Finalize()
    steps = recorder.steps
    print(f"{out}: {flow_steps} steps in {time.perf_counter() - started:.0f} s, "
          f"{1e3 * np.mean(steps['seconds']):.1f} ms/step, {np.mean(steps['sweeps']):.1f} sweeps/step, "
          f"{steps['converged'].count(0)} steps unconverged")


if __name__ == "__main__":
    main()
