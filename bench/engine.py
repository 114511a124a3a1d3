"""Engine benchmark: a periodic chute of elongated pentagons tilted 29 degrees.

Base friction 0.8, grain friction 0.3, dt sqrt(g/d) = 0.01, tolerance 1e-4 on
LMGC90's 'Quad' norm. For each N the bed is deposited, tilted and let flow for a
warm-up (cached in bench/.cache as a checkpoint), then the same flowing state is
stepped with each solver variant. Reports steps/s, contacts, Gauss-Seidel
sweeps per step, converged fraction, contact updates per second in the sweep,
detection time per body (with the relative-motion field it is computed from) and
traced peak memory per body (from a replay of the same steps: tracing is kept out of
the times); and beside it the
plain C sweep of ../shared/bench/nsgs_sweep_limit.c on a network of the same
size, run in the same process tree, for the ratio.

    python bench/engine.py                 # table
    python bench/engine.py --json          # one JSON line: a list of records
    python bench/engine.py --sizes 1000 --steps 100
"""
import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from granular_slip.chute import chute_simulation, tilted_gravity, at_rest
from granular_slip.config import RunConfig
from granular_slip.io.checkpoint import load_checkpoint, save_checkpoint
from granular_slip.solver import SolverSettings
from granular_slip.solver.nlgs import iterate

HERE = Path(__file__).resolve().parent
CACHE = HERE / ".cache"
#: LMGC90's ms per converged step at the same criterion on this machine's chutes of N grains, one core
#: (bench/RESULTS.md, "Targets"; ../shared/lmgc90/README.md for the 407-grain chute: 54.7 and 56.6 ms)
LMGC90_MS_PER_STEP = {407: 55.7, 1000: 250.0}
C_SWEEP = HERE.parent.parent / "shared" / "bench" / "nsgs_sweep_limit.c"
ANGLE = 29.0
LENGTH = {407: 20, 1000: 40, 5000: 100, 500: 30, 2000: 50, 10000: 140, 20000: 200}

_CAP = dict(tolerance=1e-4, max_iterations=20000)
_PLAIN = dict(_CAP, skip_zero=False, check_interval=1)
VARIANTS = {
    # the defaults: top-down forward sweeps, warm start, zero-impulse skipping, norms every 10 sweeps
    "default": SolverSettings(**_CAP),
    "default_capped_200": SolverSettings(tolerance=1e-4, max_iterations=200),
    "default_sor_1.2": SolverSettings(**_CAP, relaxation=1.2),
    "default_maxm": SolverSettings(**_CAP, criterion="maxm"),
    # plain Gauss-Seidel (every contact every sweep, norms every sweep), then one change at a time
    "plain": SolverSettings(**_PLAIN),
    "plain_capped_200": SolverSettings(**dict(_PLAIN, max_iterations=200)),
    "plain_no_warm_start": SolverSettings(**_PLAIN, warm_start=False),
    "plain_detection_order": SolverSettings(**_PLAIN, sweep_order="detection"),
    "plain_bottom_up_order": SolverSettings(**_PLAIN, sweep_order="gravity_up"),
    "plain_symmetric_sweeps": SolverSettings(**_PLAIN, symmetric=True),
    "plain_sor_1.2": SolverSettings(**_PLAIN, relaxation=1.2),
    "plain_skip_zero": SolverSettings(**dict(_PLAIN, skip_zero=True)),
    "plain_check_every_10": SolverSettings(**dict(_PLAIN, check_interval=10)),
    # Anderson extrapolation between sweeps (memory, sweeps between extrapolations)
    "anderson_2": SolverSettings(**_CAP, anderson_memory=2),
    "anderson_3": SolverSettings(**_CAP, anderson_memory=3),
    "anderson_5": SolverSettings(**_CAP, anderson_memory=5),
    "anderson_3_period_2": SolverSettings(**_CAP, anderson_memory=3, anderson_period=2),
    "anderson_2_period_3": SolverSettings(**_CAP, anderson_memory=2, anderson_period=3),
    "anderson_3_period_2_check_every_5": SolverSettings(**_CAP, anderson_memory=3, anderson_period=2,
                                                         check_interval=5),
    # the sweep on two threads (two strips of the chute at once, then the contacts between them)
    "anderson_3_period_2_threads_2": SolverSettings(**_CAP, anderson_memory=3, anderson_period=2, threads=2),
    "default_threads_2": SolverSettings(**_CAP, threads=2),
}


def persistent_bytes(sim):
    """Bytes of every NumPy array the simulation, its detector and solver hold."""
    total = 0
    for owner in (sim, sim.detector, sim.solver, sim.scene):
        for value in vars(owner).values():
            if isinstance(value, np.ndarray):
                total += value.nbytes
    return total


def chute_config(n_bodies):
    """The benchmark chute sized for about ``n_bodies`` grains (L from LENGTH)."""
    length = LENGTH.get(n_bodies, round(math.sqrt(n_bodies * 1.6)))
    return benchmark_chute(n_bodies * (math.pi / 4) / (0.80 * length), length)


def benchmark_chute(height, length):
    """The benchmark chute (elongated pentagons, ANGLE, mu_pw = 0.8, mu_p = 0.3) of depth
    ``height`` and length ``length`` [d]."""
    return RunConfig.from_dict({
        "particles": {"shape": "elongated", "elliptic_factor": 1.5, "friction": 0.3},
        "base": {"friction": 0.8},
        "chute": {"angle_deg": ANGLE, "height": height, "length": length},
        "solver": {"dt_scaled": 0.01, "tolerance": 1e-4, "max_iterations": 20000},
        "run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01, "snapshot_interval": 0.1},
    })


def flowing_state(n_bodies, warmup):
    """The benchmark chute of ``n_bodies`` grains after ``warmup`` s of flow
    (cached); see :func:`prepared_flow`."""
    config = chute_config(n_bodies)
    return config, prepared_flow(config, warmup, CACHE / f"flowing_{n_bodies}_{warmup:g}.h5")


def prepared_flow(config, warmup, path):
    """A deposited bed of ``config`` tilted to its chute angle after ``warmup`` seconds of
    flow, cached as the checkpoint ``path``; returns the Simulation.

    Preparation only: the deposit and the first part of the flow use a loose
    tolerance (1e-2, then 1e-3); the last 100 steps run at the measured
    tolerance 1e-4 so that the warm-start impulses are converged ones.
    """
    sim = chute_simulation(config)
    if path.exists():
        state = load_checkpoint(path)
        state["statistics"] = np.zeros((0, 6))  # the history of the preparation is not measured
        sim.restore(state)
        return sim
    stages = [(SolverSettings(tolerance=1e-2, max_iterations=2000), None),
              (SolverSettings(tolerance=1e-3, max_iterations=5000), int(round(warmup / sim.dt))),
              (SolverSettings(tolerance=1e-4, max_iterations=20000), 100)]
    for settings, n_steps in stages:
        state = sim.checkpoint()
        sim = chute_simulation(config, solver=settings)
        sim.restore(state)
        if n_steps is None:
            while not (sim.time > 0.2 and at_rest(sim)) and sim.time < 1.0:
                sim.run(200)
            sim.set_gravity(tilted_gravity(config.chute.angle_deg, config.chute.gravity))
        else:
            sim.run(n_steps)
    path.parent.mkdir(exist_ok=True)
    save_checkpoint(path, sim.checkpoint())
    return sim


#: One more sweep over every contact with the convergence norms: the check of a solved step.
RESIDUAL_CHECK = SolverSettings(tolerance=1e-300, max_iterations=1, skip_zero=False, check_interval=1)


def step_residual(sim):
    """LMGC90's two 'Quad' norms of the step just solved, measured by one more sweep on a copy
    of its contacts and end-of-step velocities (the same check for every solver variant)."""
    rows = sim.solver.rows.copy()
    return iterate(RESIDUAL_CHECK, rows, sim.solver.pair, sim._state.copy(), sim._inverse_mass,
                   np.arange(rows.shape[0], dtype=np.int64)).norms


def measure(config, checkpoint, settings, n_steps):
    """Times of ``n_steps`` steps of ``settings`` from ``checkpoint``, then the traced memory of the
    same steps replayed from it (tracing slows every allocation, so it is kept out of the times),
    and the residual of each step (:func:`step_residual`) from a third, untimed replay."""
    sim = chute_simulation(config, solver=settings)
    sim.restore(checkpoint)
    sim.timings = {"detection": 0.0, "solver": 0.0}
    tic = time.perf_counter()
    stats = sim.run(n_steps)
    wall = time.perf_counter() - tic
    replay = chute_simulation(config, solver=settings)
    replay.restore(checkpoint)
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    replay.run(n_steps)
    peak = tracemalloc.get_traced_memory()[1] - before
    tracemalloc.stop()
    checked = chute_simulation(config, solver=settings)
    checked.restore(checkpoint)
    residuals = []
    checked.run(n_steps, callback=lambda s: residuals.append(step_residual(s)))
    residuals = np.array(residuals)
    updates = float(np.sum(stats.updates))
    mean_vx = float(np.mean(sim.velocities[:, 0]))
    return {
        "n_bodies": sim.n_bodies,
        "steps": n_steps,
        "ms_per_step": 1e3 * wall / n_steps,
        "steps_per_s": n_steps / wall,
        "contacts": float(np.mean(stats.n_contacts)),
        "iterations_per_step": float(np.mean(stats.iterations)),
        "iterations_max": int(np.max(stats.iterations)),
        "converged_fraction": float(np.mean(stats.converged)),
        "contact_updates_per_s": updates / sim.timings["solver"],
        "solver_ms_per_step": 1e3 * sim.timings["solver"] / n_steps,
        "detection_us_per_body": 1e6 * sim.timings["detection"] / n_steps / sim.n_bodies,
        "peak_traced_bytes_per_body": peak / sim.n_bodies,
        "persistent_bytes_per_body": persistent_bytes(sim) / sim.n_bodies,
        "residual_quad_mean": float(np.mean(residuals[:, 0])),
        "residual_quad_max": float(np.max(residuals[:, 0])),
        "residual_second_mean": float(np.mean(residuals[:, 1])),
        "mean_vx_after": mean_vx,
    }


def run_c_reference(n_bodies, n_contacts, sweeps=300):
    """Contact updates per second of the plain C sweep on a network of this size."""
    binary = CACHE / "nsgs_sweep_limit"
    if not binary.exists():
        CACHE.mkdir(exist_ok=True)
        subprocess.run(["gcc", "-O3", "-march=native", "-o", str(binary), str(C_SWEEP), "-lm"], check=True)
    out = subprocess.run([str(binary), str(n_bodies), str(n_contacts), str(sweeps)], check=True,
                         capture_output=True, text=True).stdout
    return float(re.search(r"([\d.]+) M contact-updates/s", out).group(1)) * 1e6


def _against_lmgc90(record):
    """LMGC90's ms per step over the record's (nan for a size LMGC90 was not measured at)."""
    return LMGC90_MS_PER_STEP.get(record["n_bodies"], float("nan")) / record["ms_per_step"]


def markdown_table(records):
    """The records of one or more runs as a Markdown table; "× default" is the speed-up over the
    first 'default' record of the same N (measured side by side in the same run), "× LMGC90" over
    LMGC90's measured time per step (``LMGC90_MS_PER_STEP``; another run, so only indicative)."""
    lines = ["| N | variant | ms/step | × default | × LMGC90 | contacts | sweeps/step | converged "
             "| Quad residual (mean, max) | M updates/s | C sweep M/s | ratio | detection µs/body | held B/body "
             "| peak B/body per step | mean v_x after [m/s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    default = {}
    for r in records:
        if r["variant"] == "default":
            default.setdefault(r["n_bodies"], r["ms_per_step"])
    for r in records:
        speedup = default[r["n_bodies"]] / r["ms_per_step"] if r["n_bodies"] in default else float("nan")
        residual = (f"{r['residual_quad_mean']:.1e}, {r['residual_quad_max']:.1e}" if "residual_quad_mean" in r
                    else "–")
        lines.append(f"| {r['n_bodies']} | {r['variant']} | {r['ms_per_step']:.1f} | {speedup:.2f} "
                     f"| {_against_lmgc90(r):.1f} | {r['contacts']:.0f} | {r['iterations_per_step']:.0f} | {r['converged_fraction']:.2f} "
                     f"| {residual} | {r['contact_updates_per_s'] / 1e6:.1f} | {r['c_sweep_updates_per_s'] / 1e6:.1f} "
                     f"| {r['ratio_to_c_sweep']:.2f} | {r['detection_us_per_body']:.2f} "
                     f"| {r['persistent_bytes_per_body']:.0f} | {r['peak_traced_bytes_per_body']:.0f} "
                     f"| {r['mean_vx_after']:.5f} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000])
    parser.add_argument("--steps", type=int, default=30, help="measured steps per variant")
    parser.add_argument("--warmup", type=float, default=0.1, help="seconds of flow before measuring")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    parser.add_argument("--markdown", metavar="JSON", help="print the table of a saved --json output and exit")
    args = parser.parse_args(argv)
    if args.markdown:
        print(markdown_table(json.loads(Path(args.markdown).read_text())))
        return 0
    records = []
    for n in args.sizes:
        config, sim = flowing_state(n, args.warmup)
        checkpoint = sim.checkpoint()
        for name in args.variants:
            record = {"variant": name, **measure(config, checkpoint, VARIANTS[name], args.steps)}
            record["c_sweep_updates_per_s"] = run_c_reference(record["n_bodies"], int(record["contacts"]))
            record["ratio_to_c_sweep"] = record["contact_updates_per_s"] / record["c_sweep_updates_per_s"]
            record["machine"] = f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}"
            records.append(record)
            if not args.json:
                print(f"N={record['n_bodies']:6d} {name:16s} {record['ms_per_step']:8.1f} ms/step "
                      f"({_against_lmgc90(record):.1f}x LMGC90) "
                      f"{record['contacts']:7.0f} contacts {record['iterations_per_step']:7.0f} sweeps "
                      f"conv {record['converged_fraction']:.2f} "
                      f"{record['contact_updates_per_s'] / 1e6:5.1f} M upd/s (C {record['c_sweep_updates_per_s'] / 1e6:5.1f}) "
                      f"det {record['detection_us_per_body']:.2f} us/body "
                      f"mem {record['persistent_bytes_per_body']:.0f} B/body held, "
                      f"{record['peak_traced_bytes_per_body']:.0f} B/body peak per step", flush=True)
    if args.json:
        print(json.dumps(records))


if __name__ == "__main__":
    sys.exit(main())
