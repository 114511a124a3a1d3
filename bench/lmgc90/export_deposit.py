"""Write the deposit of a complete granular_slip run file as a plain NumPy archive for LMGC90.

    python bench/lmgc90/export_deposit.py RUN.h5 OUT.npz [--perturb SEED [--amplitude V]] [--angle DEG]

The first frame of a run file is the state at the tilt (the end of the deposit); the run's
configuration is stored inside the file. The archive holds what another engine needs to start
the same flow from the same state, in SI units:

* the bodies: ``vertex_offsets`` (n_bodies + 1,), ``local_vertices`` (n_vertices, 2) [m] in the
  body frame (centroid at the origin), ``positions`` (n_bodies, 2) [m], ``angles`` [rad],
  ``velocities`` (n_bodies, 2) [m/s], ``omegas`` [rad/s], ``masses`` [kg/m], ``inertias`` [kg m],
  ``diameters`` [m] and ``density`` [kg/m^3];
* the chute: ``periodic_length`` [m], ``angle_deg``, ``gravity`` (2,) [m/s^2] at the tilt angle,
  ``friction_grain`` (mu_p) and ``friction_base`` (mu_pw), the base being the line y = 0;
* the numerics: ``dt`` [s], ``theta``, ``tolerance``, ``criterion``, ``max_iterations``,
  ``alert`` [m] (``alert_scaled`` times the smallest diameter) and ``alert_scaled``;
* the sampling of the run: ``duration``, ``averaging_window``, ``sampling_interval``,
  ``snapshot_interval`` [s], ``slab_width`` [d];
* its identity: ``config_toml``, ``run_id``, ``source`` (the run file's path), ``tilt_time`` [s]
  and ``bed_height`` [m]; ``perturbation_seed`` (-1 for none) and ``perturbation_amplitude`` [m/s].

``--perturb SEED`` adds ``--amplitude`` (default 1e-6 m/s) times a standard normal draw of
``numpy.random.default_rng(SEED)`` to the v_x of every grain: another realisation of the same flow,
the same for every engine that reads the archive (the flows diverge within a fraction of a second).
``--angle DEG`` tilts the same deposit to another angle: a deposit settles under gravity normal to
the base, so the state at the tilt does not depend on the angle, and one deposit serves a bracket
of angles.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from granular_slip.chute import tilted_gravity
from granular_slip.io.runfile import RunFileError, load_run

#: The package's default alert distance in smallest diameters (``solver.alert_scaled`` unset).
DEFAULT_ALERT_SCALED = 0.02


def deposit(run):
    """The deposit of a loaded complete run as a dict of arrays and scalars (module docstring)."""
    config = run.config
    first = run.frames[0]
    solver, chute = config.solver, config.chute
    alert_scaled = solver.alert_scaled if solver.alert_scaled is not None else DEFAULT_ALERT_SCALED
    return {
        "vertex_offsets": first.vertex_offsets, "local_vertices": first.local_vertices,
        "positions": first.positions, "angles": first.angles,
        "velocities": first.velocities, "omegas": first.omegas,
        "masses": first.masses, "inertias": first.inertias, "diameters": first.diameters,
        "density": config.particles.density,
        "periodic_length": first.periodic_length, "angle_deg": chute.angle_deg,
        "gravity": np.array(tilted_gravity(chute.angle_deg, chute.gravity)),
        "friction_grain": config.particles.friction, "friction_base": config.base.friction,
        "dt": config.dt(), "theta": solver.theta, "tolerance": solver.tolerance, "criterion": solver.criterion,
        "max_iterations": solver.max_iterations, "alert_scaled": alert_scaled,
        "alert": alert_scaled * float(first.diameters.min()),
        "duration": config.run.duration, "averaging_window": config.run.averaging_window,
        "sampling_interval": config.run.sampling_interval, "snapshot_interval": config.run.snapshot_interval,
        "slab_width": config.run.slab_width,
        "config_toml": run.config_toml, "run_id": run.run_id, "source": str(run.path),
        "tilt_time": first.time, "bed_height": run.provenance["bed_height_m"],
    }


def perturbed(data, seed, amplitude):
    """The deposit with amplitude [m/s] times a standard normal draw added to every grain's v_x."""
    velocities = np.array(data["velocities"], dtype=np.float64)
    velocities[:, 0] += amplitude * np.random.default_rng(seed).standard_normal(velocities.shape[0])
    return {**data, "velocities": velocities, "perturbation_seed": seed, "perturbation_amplitude": amplitude}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a complete granular_slip run file (.h5)")
    parser.add_argument("out", type=Path, help="the deposit archive to write (.npz)")
    parser.add_argument("--perturb", type=int, metavar="SEED", help="another realisation: perturb v_x with this seed")
    parser.add_argument("--amplitude", type=float, default=1e-6, help="the perturbation's scale [m/s] (default 1e-6)")
    parser.add_argument("--angle", type=float, metavar="DEG", help="tilt to this angle instead of the run's (0 < DEG < 90)")
    args = parser.parse_args(argv)
    if args.angle is not None and not 0 < args.angle < 90:
        sys.exit(f"export_deposit: error: --angle must be in (0, 90) degrees, got {args.angle}")
    if args.perturb is not None and args.perturb < 0:
        sys.exit(f"export_deposit: error: --perturb must be a seed >= 0, got {args.perturb}")
    if not args.amplitude > 0:
        sys.exit(f"export_deposit: error: --amplitude must be > 0 m/s, got {args.amplitude}")
    try:
        run = load_run(args.run)
    except RunFileError as error:
        sys.exit(f"export_deposit: error: {error}")
    if run.provenance.get("status") != "complete":
        sys.exit(f"export_deposit: error: {args.run} is not a complete run (status {run.provenance.get('status')!r})")
    if run.frames[0].periodic_length is None or not math.isfinite(run.frames[0].periodic_length):
        sys.exit(f"export_deposit: error: {args.run} is not periodic along x")
    data = {**deposit(run), "perturbation_seed": -1, "perturbation_amplitude": 0.0}
    if args.angle is not None:
        data.update(angle_deg=args.angle, gravity=np.array(tilted_gravity(args.angle, run.config.chute.gravity)))
    if args.perturb is not None:
        data = perturbed(data, args.perturb, args.amplitude)
    np.savez(args.out, **data)
    print(f"{args.out}: {data['positions'].shape[0]} bodies, L = {data['periodic_length']:.6g} m, "
          f"dt = {data['dt']:.6g} s, mu_p {data['friction_grain']:g}, mu_pw {data['friction_base']:g}, "
          f"{data['angle_deg']:g} deg, from run {data['run_id']}")


if __name__ == "__main__":
    main()
