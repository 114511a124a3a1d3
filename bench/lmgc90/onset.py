"""Onset statistics of groups of realisations near the flow threshold, from either engine's archives.

    python bench/lmgc90/onset.py LABEL=RUN.npz,RUN.npz,... LABEL=... [--speed 0.1] [--window 1.5:3.0]
        [--json OUT.json]

A realisation takes off when the mean v_x of its series first exceeds ``--speed`` [m/s]; its onset
time is the time of that sample (after the tilt), and a realisation that never does stalls (its
onset time is censored at the end of its series). Per group: the fraction taking off with its 95 %
Clopper–Pearson interval, the onset times, the mean v_x over the window with the standard deviation
between realisations; per group after the first: Fisher's exact test of its take-off fraction
against the first group's and Welch's t test of its window mean v_x at 95 %
(``granular_slip.analysis.realisations``). The groups' archives must
cover the same flow time (the deadline is the shortest series' end).
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy import stats

from granular_slip.analysis.realisations import group, welch


def onset(path, speed, window):
    """(onset time or None, window mean v_x, series end) of one archive."""
    run = np.load(path, allow_pickle=False)
    time, vx = run["series_time"], run["series_mean_velocity"]
    above = np.nonzero(vx > speed)[0]
    inside = (time >= window[0]) & (time <= window[1])
    if not inside.any():
        raise ValueError(f"{path}: no sample in the window {window[0]}:{window[1]} s")
    return (float(time[above[0]]) if above.size else None), float(vx[inside].mean()), float(time[-1])


def group_summary(paths, speed, window, deadline):
    """The take-off fraction, onset times and window velocities of one group (a dict)."""
    rows = [onset(p, speed, window) for p in paths]
    times = [t if t is not None and t <= deadline else None for t, _, _ in rows]
    n, k = len(rows), sum(t is not None for t in times)
    interval = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    velocities = np.array([v for _, v, _ in rows])
    return {"paths": [str(p) for p in paths], "n": n, "taken_off": k, "fraction": k / n,
            "fraction_interval": [float(interval.low), float(interval.high)],
            "onset_times": times, "median_onset": float(np.median([t if t is not None else np.inf for t in times])),
            "window_velocities": velocities.tolist(), "mean_velocity": float(velocities.mean()),
            "velocity_sd": float(velocities.std(ddof=1)) if n > 1 else float("nan")}


def against(first, other):
    """Fisher's exact test of the take-off fractions and Welch's t test of the window velocities."""
    table = [[other["taken_off"], other["n"] - other["taken_off"]], [first["taken_off"], first["n"] - first["taken_off"]]]
    d = welch(group(first["window_velocities"]), group(other["window_velocities"]))
    return {"fraction_p": float(stats.fisher_exact(table).pvalue), "velocity_difference": d.difference,
            "velocity_difference_se": d.error, "velocity_resolvable": d.resolvable, "velocity_resolved": d.resolved}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("groups", nargs="+", metavar="LABEL=RUN,RUN...", help="a group of realisations")
    parser.add_argument("--speed", type=float, default=0.1, help="take-off speed of the mean v_x [m/s] (default 0.1)")
    parser.add_argument("--window", default="1.5:3.0", help="START:END of the window mean v_x [s] (default 1.5:3.0)")
    parser.add_argument("--json", type=Path, help="write the table as JSON")
    args = parser.parse_args(argv)
    if not args.speed > 0:
        sys.exit(f"onset: error: --speed must be > 0 m/s, got {args.speed}")
    try:
        window = tuple(float(x) for x in args.window.split(":"))
        assert len(window) == 2 and 0 <= window[0] < window[1]
    except (ValueError, AssertionError):
        sys.exit(f"onset: error: --window must be START:END with 0 <= START < END, got {args.window!r}")
    groups = {}
    for spec in args.groups:
        label, sep, paths = spec.partition("=")
        if not sep or not paths:
            sys.exit(f"onset: error: a group is LABEL=RUN,RUN..., got {spec!r}")
        groups[label] = [Path(p) for p in paths.split(",")]
    missing = [p for ps in groups.values() for p in ps if not p.exists()]
    if missing:
        sys.exit(f"onset: error: no such archive: {missing[0]}")
    series = [np.load(p)["series_time"] for ps in groups.values() for p in ps]
    deadline = min(float(t[-1]) for t in series)
    if deadline + max(float(t[1] - t[0]) for t in series) < window[1]:
        sys.exit(f"onset: error: the shortest series ends at {deadline:.3g} s, before the window's end {window[1]:g} s")
    table = {label: group_summary(paths, args.speed, window, deadline) for label, paths in groups.items()}
    first = next(iter(table.values()))
    print(f"take-off: mean v_x above {args.speed:g} m/s before {deadline:.2f} s; window {window[0]:g}-{window[1]:g} s\n")
    print("| group | n | taken off | 95 % interval | onset times [s] | mean v_x [m/s] | vs first: fraction p | "
          "v_x difference | resolvable | resolved |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, row in table.items():
        if row is not first:
            row["against_first"] = against(first, row)
        vs = row.get("against_first")
        times = ", ".join("-" if t is None else f"{t:.2f}" for t in sorted(row["onset_times"], key=lambda t: t or 99))
        lo, hi = row["fraction_interval"]
        print(f"| {label} | {row['n']} | {row['taken_off']} | {lo:.2f}-{hi:.2f} | {times} | "
              f"{row['mean_velocity']:.3f} ± {row['velocity_sd']:.3f} | "
              + (f"{vs['fraction_p']:.3f} | {vs['velocity_difference']:+.3f} ± {vs['velocity_difference_se']:.3f} | "
                 f"{vs['velocity_resolvable']:.3f} | {'yes' if vs['velocity_resolved'] else 'no'} |"
                 if vs else "| | | |"))
    if args.json:
        args.json.write_text(json.dumps({"speed": args.speed, "window": window, "deadline": deadline,
                                         "groups": table}, indent=1))


if __name__ == "__main__":
    main()
