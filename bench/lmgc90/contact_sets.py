"""One step of both engines from one flowing state: their contact sets, impulses and velocities.

    python bench/lmgc90/contact_sets.py restate DEPOSIT.npz RUN.npz --time T --out STATE.npz
    python bench/lmgc90/run_granular_slip.py STATE.npz --duration DT --out package.npz [options]
    python bench/lmgc90/run_lmgc90.py STATE.npz --duration DT --out lmgc90.npz [options]
    python bench/lmgc90/contact_sets.py compare package.npz lmgc90.npz [--json OUT.json]

``restate`` writes the deposit archive with the state (positions, angles, velocities, omegas) of
the snapshot of a run archive (either engine's) nearest to ``--time``, sampled and kept at every
step, so that a run of a few steps records the contacts of each. ``compare`` matches the contacts
of the first step of two archives pair by pair (a pair's points by nearest position; a pair's
bodies in index order, the normal turned with them) and prints: contacts and pairs found by one
engine only and how much impulse they carry, the shared pairs where each engine has more points,
the normal impulse of the pairs with as many points in both (in all, and the median ratio of a
pair's second to first), the base's points (all, pressing), grains and normal impulse, the distances between matched points
(in smallest diameters), the angles between their normals, the differences of their impulses, and
the velocities after the step: the mean difference of v_x over the grains (a bias) and the
root-mean-square differences of v and omega, against the velocity change of the step.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np


def restate(deposit_path, run_path, time_s, out):
    """The deposit with the state of the run's snapshot nearest to ``time_s``, written to ``out``."""
    dep = dict(np.load(deposit_path, allow_pickle=False))
    run = np.load(run_path, allow_pickle=False)
    k = int(np.argmin(np.abs(run["snapshot_time"] - time_s)))
    for name in ("positions", "angles", "velocities", "omegas"):
        dep[name] = run[f"snapshot_{name}"][k]
    dt = float(dep["dt"])
    dep.update(sampling_interval=dt, snapshot_interval=dt, averaging_window=dt, duration=dt,
               tilt_time=float(dep["tilt_time"]) + float(run["snapshot_time"][k]))
    np.savez(out, **dep)
    return float(run["snapshot_time"][k])


def first_step_contacts(run):
    """Contacts of the first step after the start: bodies (m, 2) in index order (the base -1
    first), points (m, 2), normals (m, 2) from body 0 to body 1, impulses (m, 2)."""
    offsets = run["snapshot_contact_offsets"]
    rows = slice(int(offsets[1]), int(offsets[2]))
    bodies = run["contact_bodies"][rows].astype(np.int64)
    normals = run["contact_normals"][rows].copy()
    swap = bodies[:, 0] > bodies[:, 1]
    bodies[swap] = bodies[swap][:, ::-1]
    normals[swap] *= -1.0  # r_n n + r_t t on body 1 keeps its components with n and t turned
    return bodies, run["contact_points"][rows], normals, run["contact_impulses"][rows]


def _periodic(dx, length):
    return dx - length * np.round(dx / length)


def compare(first_path, second_path):
    """The comparison of the first steps of two run archives (module docstring), as a dict."""
    runs = [np.load(path, allow_pickle=False) for path in (first_path, second_path)]
    length = float(runs[0]["periodic_length"])
    d_min = float(np.min(runs[0]["diameters"]))
    sets = [first_step_contacts(run) for run in runs]
    pairs = []
    for bodies, points, normals, impulses in sets:
        table = {}
        for k, key in enumerate(map(tuple, bodies)):
            table.setdefault(key, []).append(k)
        pairs.append(table)
    shared = sorted(set(pairs[0]) & set(pairs[1]))
    only = [sorted(set(pairs[a]) - set(pairs[1 - a])) for a in (0, 1)]
    distances, angles, dn, dt_, scale = [], [], [], [], []
    more = [0, 0]
    pair_sums = []
    for key in shared:
        a, b = pairs[0][key], pairs[1][key]
        if len(a) != len(b):
            more[int(len(b) > len(a))] += 1
        else:
            pair_sums.append((sets[0][3][a, 0].sum(), sets[1][3][b, 0].sum()))
        pa, pb = sets[0][1][a], sets[1][1][b]
        for i, k in enumerate(a):
            gap = np.hypot(_periodic(pb[:, 0] - pa[i, 0], length), pb[:, 1] - pa[i, 1])
            j = b[int(np.argmin(gap))]
            distances.append(float(gap.min()) / d_min)
            cosine = float(np.clip(sets[0][2][k] @ sets[1][2][j], -1.0, 1.0))
            angles.append(float(np.degrees(np.arccos(cosine))))
            dn.append(float(sets[1][3][j, 0] - sets[0][3][k, 0]))
            dt_.append(float(sets[1][3][j, 1] - sets[0][3][k, 1]))
            scale.append(float(max(sets[0][3][k, 0], sets[1][3][j, 0])))
    carried = [float(sum(sets[a][3][k, 0] for key in only[a] for k in pairs[a][key])) for a in (0, 1)]
    total = [float(np.sum(s[3][:, 0])) for s in sets]
    v0, v1 = (run["snapshot_velocities"] for run in runs)
    w0, w1 = (run["snapshot_omegas"] for run in runs)
    change = np.sqrt(np.mean(np.sum((v0[1] - v0[0]) ** 2, axis=1)))
    masses = runs[0]["masses"]
    scale = np.array(scale)
    base = [s[0][:, 0] < 0 for s in sets]
    return {
        "contacts": [int(s[0].shape[0]) for s in sets], "pairs": [len(p) for p in pairs],
        "base_points": [int(b.sum()) for b in base],
        "base_points_pressing": [int(np.sum(s[3][b, 0] > 0)) for s, b in zip(sets, base)],
        "base_grains": [len(set(s[0][b, 1].tolist())) for s, b in zip(sets, base)],
        "base_normal_impulse": [float(s[3][b, 0].sum()) for s, b in zip(sets, base)],
        "base_pairs_with_more_points": [sum(len(pairs[a][k]) > len(pairs[1 - a][k]) for k in shared if k[0] < 0)
                                        for a in (0, 1)],
        "pairs_shared": len(shared), "pairs_only": [len(o) for o in only],
        "normal_impulse_of_pairs_only_share": [carried[a] / total[a] for a in (0, 1)],
        "shared_pairs_with_more_points": more,
        "same_count_pairs_normal_impulse": [float(x) for x in np.sum(pair_sums, axis=0)],
        "same_count_pairs_impulse_ratio_median": float(np.median([y / x for x, y in pair_sums if x > 0])),
        "first_step_sweeps": [int(run["step_sweeps"][0]) for run in runs],
        "first_step_converged": [bool(run["step_converged"][0]) for run in runs],
        "point_distance_d_min": {"median": float(np.median(distances)), "max": float(np.max(distances))},
        "normal_angle_deg": {"median": float(np.median(angles)), "max": float(np.max(angles))},
        "normal_impulse_difference_relative_rms": float(np.sqrt(np.sum(np.square(dn)) / np.sum(scale ** 2))),
        "tangential_impulse_difference_relative_rms": float(np.sqrt(np.sum(np.square(dt_)) / np.sum(scale ** 2))),
        "total_normal_impulse": total,
        "velocity_change_rms": float(change),
        "mean_vx_difference": float(masses @ (v1[1, :, 0] - v0[1, :, 0]) / masses.sum()),
        "velocity_difference_rms": float(np.sqrt(np.mean(np.sum((v1[1] - v0[1]) ** 2, axis=1)))),
        "omega_difference_rms": float(np.sqrt(np.mean((w1[1] - w0[1]) ** 2))),
        "start_state_difference": float(np.max(np.abs(v1[0] - v0[0]))),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    one = commands.add_parser("restate", help="a deposit archive with a run snapshot's state")
    one.add_argument("deposit", type=Path)
    one.add_argument("run", type=Path, help="run archive (run_granular_slip.py or run_lmgc90.py output)")
    one.add_argument("--time", type=float, required=True, help="flow time of the snapshot [s]")
    one.add_argument("--out", type=Path, required=True)
    two = commands.add_parser("compare", help="the first steps of two run archives")
    two.add_argument("first", type=Path)
    two.add_argument("second", type=Path)
    two.add_argument("--json", type=Path, help="also write the numbers here")
    args = parser.parse_args(argv)
    if args.command == "restate":
        taken = restate(args.deposit, args.run, args.time, args.out)
        print(f"{args.out}: the state of {args.run} at {taken:g} s of flow")
        return
    result = compare(args.first, args.second)
    print(json.dumps(result, indent=1))
    if args.json:
        args.json.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    sys.exit(main())
