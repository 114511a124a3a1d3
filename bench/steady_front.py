"""Speed against accuracy on the letter's observables: the front the presets are chosen on.

The benchmark chute: elongated pentagons (elliptic factor 1.5), mu_pw = 0.8,
mu_p = 0.3, 29 degrees, H = 30 d, in a cell L = 20 d long. The bed is
deposited and let flow ``--warmup`` seconds (prepared as in bench/engine.py and
cached in bench/.cache). From that one state, each setting of :data:`SETTINGS`
advances ``--window`` seconds; frames sampled every ``--sample`` seconds give
the window averages of the letter's wall and bulk quantities:

* v_slip, gamma_dot_w, mu_w and the slip number v_slip / (gamma_dot_w d);
* the bulk solid fraction phi and stress ratio syy/sxx (medians over the
  slabs between 20 % and 60 % of the bed top);
* the mean and the largest interpenetration over every step;
* the energy balance: the fraction D / W_g of the work of gravity W_g
  dissipated in the contacts, D = W_g - (change of kinetic energy);

and the cost, wall seconds per simulated second.

A window average of a granular flow is a chaotic quantity: a perturbation of
the positions by 1e-9 d changes v_slip by tens of percent within 0.3 s in this
cell. So each setting is run ``--replicas`` times, unperturbed and from the
state with every position moved by at most 1e-9 d (seeds 1, 2, ...); its
observables are the replicas' means, and each is compared with the tightest
setting ("reference"). The replica-to-replica scatter, pooled over all
settings, gives every mean its standard error; an error is resolved when it
exceeds twice the combined standard error (see :func:`statistics`). A setting
whose run stops with SimulationError (the runaway guard at a large time step)
is recorded as failed, with the message.

Resumable: runs already in the output JSON are kept; the file is rewritten
atomically after each run, replica by replica across the settings (every
setting gets its first run before any gets its second).

    python bench/steady_front.py data/processed/convergence/steady_front.json
    python bench/steady_front.py data/processed/convergence/steady_front.json --markdown

The tolerances of the solver presets, plain and extrapolated, against plain Gauss-Seidel at 1e-5:

    python bench/steady_front.py data/processed/convergence/presets_front.json --replicas 3 \
        --reference "tol 1e-5" --settings "tol 1e-3" "tol 1e-4, dt 0.01 (default)" "tol 1e-5" \
        "tol 1e-3, Anderson" "tol 1e-4, Anderson" "tol 1e-5, Anderson"
"""
import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from engine import CACHE, benchmark_chute, prepared_flow
from granular_slip.chute import chute_simulation
from granular_slip.config import RunConfig
from granular_slip.io.atomic import atomic_write
from granular_slip.presets import ANDERSON
from granular_slip.sampling import SlabGrid, WallSlip
from granular_slip.simulation import SimulationError

REFERENCE = "reference: tol 1e-6, dt 0.005"


def _plain(dt_scaled, theta, tolerance, cap):
    """The [solver] keys of a plain Gauss-Seidel setting."""
    return {"dt_scaled": dt_scaled, "theta": theta, "tolerance": tolerance, "max_iterations": cap}


#: name: the [solver] keys it sets, in the order they are run (the reference after the plain settings).
SETTINGS = {
    "tol 1e-4, dt 0.01 (default)": _plain(0.01, 0.5, 1e-4, 20000),
    "tol 1e-2": _plain(0.01, 0.5, 1e-2, 20000),
    "tol 1e-3": _plain(0.01, 0.5, 1e-3, 20000),
    "cap 200 sweeps": _plain(0.01, 0.5, 1e-4, 200),
    "theta 1": _plain(0.01, 1.0, 1e-4, 20000),
    "dt 0.02": _plain(0.02, 0.5, 1e-4, 20000),
    "dt 0.04": _plain(0.04, 0.5, 1e-4, 20000),
    "tol 1e-3, dt 0.02": _plain(0.02, 0.5, 1e-3, 20000),
    "tol 1e-3, dt 0.04": _plain(0.04, 0.5, 1e-3, 20000),
    "tol 1e-2, dt 0.02": _plain(0.02, 0.5, 1e-2, 20000),
    "dt 0.005": _plain(0.005, 0.5, 1e-4, 20000),
    "dt 0.03": _plain(0.03, 0.5, 1e-4, 20000),
    "tol 1e-3, dt 0.03": _plain(0.03, 0.5, 1e-3, 20000),
    "dt 0.0025": _plain(0.0025, 0.5, 1e-4, 20000),
    "tol 1e-5": _plain(0.01, 0.5, 1e-5, 50000),
    "tol 1e-6": _plain(0.01, 0.5, 1e-6, 50000),
    REFERENCE: _plain(0.005, 0.5, 1e-6, 50000),
    "tol 1e-3, Anderson": {**_plain(0.01, 0.5, 1e-3, 20000), **ANDERSON},
    "tol 1e-4, Anderson": {**_plain(0.01, 0.5, 1e-4, 20000), **ANDERSON},
    "tol 1e-5, Anderson": {**_plain(0.01, 0.5, 1e-5, 50000), **ANDERSON},
}
#: Observables compared with the reference: relative errors (relative=True) or absolute differences.
OBSERVABLES = {"v_slip": True, "gamma_dot_wall": True, "mu_w": True, "slip_number": True, "phi_bulk": True,
               "syy_over_sxx_bulk": True, "dissipated_fraction": False}
PERTURBATION_D = 1e-9


def front_config():
    """The chute of the study: the benchmark chute at H = 30 d, L = 20 d."""
    return benchmark_chute(30.0, 20.0)


def bulk_median(profiles, values):
    """Median of a profile over the slabs between 20 % and 60 % of the bed top."""
    phi, y = profiles.solid_fraction, profiles.y
    top = y[np.flatnonzero(phi > 0)[-1]]
    band = (y > 0.2 * top) & (y < 0.6 * top) & np.isfinite(values)
    return float(np.median(values[band]))


def advance(config, checkpoint, setting, window, sample, seed):
    """Window averages and cost of one setting from the common flowing state,
    its positions perturbed by up to PERTURBATION_D d with ``seed`` (0: not perturbed)."""
    d = config.particles.diameter
    cfg = RunConfig.from_dict({**config.to_dict(), "solver": setting})
    dt = cfg.dt()
    sim = chute_simulation(cfg)
    state = dict(checkpoint, step_count=0, statistics=np.zeros((0, 6)))
    if seed:
        rng = np.random.default_rng(seed)
        state["positions"] = state["positions"] + rng.uniform(-1, 1, state["positions"].shape) * PERTURBATION_D * d
    sim.restore(state)
    n_steps = int(round(window / dt))
    sample_every = max(1, int(round(sample / dt)))
    frames, overlap_sum, overlap_max, gravity_work = [], 0.0, 0.0, 0.0
    energy_before = sim.kinetic_energy()
    tic = time.perf_counter()
    for step in range(1, n_steps + 1):
        before = sim.velocities.copy()
        sim.step()
        gravity_work += dt * float(sim.masses @ (0.5 * (before + sim.velocities)) @ sim.gravity)
        overlap = np.maximum(-sim.contacts.gaps, 0.0)
        if overlap.size:
            overlap_sum += float(overlap.mean())
            overlap_max = max(overlap_max, float(overlap.max()))
        if step % sample_every == 0:
            frames.append(sim.frame())
    wall_seconds = time.perf_counter() - tic
    grid = SlabGrid(config.run.slab_width * d, max(float(np.max(f.positions[:, 1])) for f in frames) + 2 * d)
    slip = WallSlip(grid, config.particles.density).compute(frames)
    profiles = slip.profiles
    stats = sim.statistics
    return {
        **setting, "perturbation_seed": seed, "steps": n_steps, "frames": len(frames),
        "wall_s_per_simulated_s": wall_seconds / (n_steps * dt),
        "sweeps_per_step": float(np.mean(stats.iterations)),
        "unconverged_fraction": float(np.mean(~stats.converged)),
        "v_slip": slip.v_slip, "gamma_dot_wall": slip.shear_rate, "mu_w": slip.mu_w,
        "slip_number": slip.v_slip / (slip.shear_rate * d),
        "phi_bulk": bulk_median(profiles, profiles.solid_fraction),
        "syy_over_sxx_bulk": bulk_median(profiles, profiles.syy_over_sxx),
        "mean_overlap_d": overlap_sum / n_steps / d, "max_overlap_d": overlap_max / d,
        "dissipated_fraction": 1.0 - (sim.kinetic_energy() - energy_before) / gravity_work,
        "mean_velocity_end": float(sim.masses @ sim.velocities[:, 0] / sim.masses.sum()),
    }


def state_fingerprint(checkpoint):
    """SHA-256 of the flowing state (positions, angles, velocities, warm-start impulses): the
    replicas of a study share one state, and a state prepared by another engine build is another
    realisation of the flow."""
    digest = hashlib.sha256()
    for key in ("positions", "angles", "state", "warm_impulses"):
        digest.update(np.ascontiguousarray(checkpoint[key], dtype=np.float64).tobytes())
    return digest.hexdigest()


def replica_key(name, seed):
    """The key of one replica of a setting in the output's records."""
    return f"{name} #{seed}"


#: Quantities averaged over the replicas besides OBSERVABLES.
COSTS = ("wall_s_per_simulated_s", "sweeps_per_step", "unconverged_fraction", "mean_overlap_d", "max_overlap_d",
         "mean_velocity_end")


def replica_runs(records, name):
    """The finished replicas of a setting, by seed."""
    prefix = f"{name} #"
    return [run for key, run in sorted(records.items()) if key.startswith(prefix)]


def statistics(records, reference=REFERENCE):
    """Per setting: the replicas' means, their standard errors and the errors against the
    setting ``reference``.

    The replica-to-replica scatter is chaotic noise of the flow, the same for
    every setting; its standard deviation per run is pooled over every setting
    with two replicas or more (``noise_per_run``), and a setting's mean of n
    replicas has the standard error noise_per_run / sqrt(n). The error of an
    observable is |mean - reference mean| (relative to the reference mean when
    OBSERVABLES says so); its uncertainty combines the two standard errors; an
    error is resolved when it exceeds twice its uncertainty.

    Returns
    -------
    dict
        ``{"noise_per_run": {observable: std}, "settings": {name: entry}}``.
    """
    runs = {name: replica_runs(records, name) for name in SETTINGS}
    runs = {name: found for name, found in runs.items() if found}
    settings = {}
    for name, found in runs.items():
        failures = [run["failed"] for run in found if "failed" in run]
        if failures:
            settings[name] = {"replicas": len(found), "failed": failures[0]}
            continue
        entry = {"replicas": len(found)}
        for key in (*OBSERVABLES, *COSTS):
            entry[key] = {"mean": float(np.mean([run[key] for run in found]))}
        entry["max_overlap_d"]["max"] = max(run["max_overlap_d"] for run in found)
        settings[name] = entry
    noise = {}
    for key in OBSERVABLES:
        squares, dof = 0.0, 0
        for name, found in runs.items():
            if "failed" in settings[name] or len(found) < 2:
                continue
            values = np.array([run[key] for run in found])
            squares += float(np.sum((values - values.mean()) ** 2))
            dof += len(values) - 1
        noise[key] = math.sqrt(squares / dof) if dof else math.nan
    for entry in settings.values():
        if "failed" not in entry:
            for key in OBSERVABLES:
                entry[key]["standard_error"] = noise[key] / math.sqrt(entry["replicas"])
    reference = settings.get(reference)
    if reference is not None and "failed" not in reference:
        for entry in (e for e in settings.values() if "failed" not in e):
            errors = {}
            for key, relative in OBSERVABLES.items():
                mine, theirs = entry[key], reference[key]
                scale = abs(theirs["mean"]) if relative else 1.0
                uncertainty = math.hypot(mine["standard_error"], theirs["standard_error"]) / scale
                error = abs(mine["mean"] - theirs["mean"]) / scale
                errors[key] = {"error": error, "uncertainty": uncertainty, "resolved": bool(error > 2 * uncertainty)}
            entry["errors"] = errors
    return {"noise_per_run": noise, "settings": settings}


def markdown_table(study):
    """The summary of a study as a Markdown table: cost, convergence, overlap, errors (+- 2 sigma)."""
    summary = study["summary"]["settings"]
    keys = list(OBSERVABLES)
    lines = ["| setting | replicas | wall s / simulated s | sweeps/step | steps at the cap | mean / max overlap [d] | "
             + " | ".join(keys) + " |", "|" + "---|" * (6 + len(keys))]
    for name, entry in summary.items():
        if "failed" in entry:
            lines.append(f"| {name} | {entry['replicas']} | failed: {entry['failed'].split(' (t =')[0]} |"
                         + " |" * (3 + len(keys)))
            continue
        errors = entry.get("errors", {})
        cells = [f"{errors[k]['error']:.3f} ± {2 * errors[k]['uncertainty']:.3f}{' *' if errors[k]['resolved'] else ''}"
                 if k in errors else "–" for k in keys]
        lines.append(f"| {name} | {entry['replicas']} | {entry['wall_s_per_simulated_s']['mean']:.0f} "
                     f"| {entry['sweeps_per_step']['mean']:.0f} | {100 * entry['unconverged_fraction']['mean']:.2f} % "
                     f"| {entry['mean_overlap_d']['mean']:.1e} / {entry['max_overlap_d']['max']:.1e} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path, help="the JSON to write (kept and extended if it exists)")
    parser.add_argument("--warmup", type=float, default=1.0, help="seconds of flow before the window")
    parser.add_argument("--window", type=float, default=0.3, help="simulated seconds per setting")
    parser.add_argument("--sample", type=float, default=0.005, help="seconds between frames")
    parser.add_argument("--replicas", type=int, default=4,
                        help="runs per setting: unperturbed, then perturbed with seeds 1, 2, ...")
    parser.add_argument("--settings", nargs="+", choices=list(SETTINGS), default=list(SETTINGS))
    parser.add_argument("--reference", choices=list(SETTINGS), default=REFERENCE,
                        help="the setting the errors are measured against")
    parser.add_argument("--prepare-only", action="store_true", help="only prepare (and cache) the flowing state")
    parser.add_argument("--markdown", action="store_true", help="print the table of the output's summary and exit")
    args = parser.parse_args(argv)
    if args.markdown:
        print(markdown_table(json.loads(args.output.read_text())))
        return 0
    config = front_config()
    checkpoint = prepared_flow(config, args.warmup, CACHE / f"front_L20_H30_{args.warmup:g}.h5").checkpoint()
    if args.prepare_only:
        return 0
    study = json.loads(args.output.read_text()) if args.output.exists() else {}
    expected = {"window_s": args.window, "sample_s": args.sample, "warmup_s": args.warmup,
                "perturbation_d": PERTURBATION_D, "state_sha256": state_fingerprint(checkpoint),
                "reference": args.reference}
    if study and {k: study.get(k) for k in expected} != expected:
        raise SystemExit(f"{args.output} holds another study ({ {k: study.get(k) for k in expected} }); "
                         "choose another output")
    study.update(expected, chute=config.to_dict(), n_bodies=int(checkpoint["positions"].shape[0]),
                 settings=SETTINGS)
    records = study.setdefault("records", {})
    # replica by replica: every setting gets its first run before any gets its second
    for seed in range(args.replicas):
        for name in args.settings:
            key = replica_key(name, seed)
            if key in records:
                continue
            try:
                records[key] = advance(config, checkpoint, SETTINGS[name], args.window, args.sample, seed)
            except SimulationError as exc:  # e.g. the runaway guard at a large time step: a result too
                records[key] = {"failed": str(exc)}
            print(f"{key}: {json.dumps(records[key])}", file=sys.stderr, flush=True)
            study["summary"] = statistics(records, args.reference)
            args.output.parent.mkdir(parents=True, exist_ok=True)
            with atomic_write(args.output) as temporary:
                Path(temporary).write_text(json.dumps(study, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
