"""Compare groups of independent realisations (engines or settings) by their scatter.

    python bench/lmgc90/realisations.py LABEL=RUN[,RUN...] LABEL=RUN[,RUN...] ... \
        --window START:END [--json OUT.json]

Each group is one engine or setting, each RUN one realisation of it (a run_lmgc90.py or
run_granular_slip.py archive, or a complete run file), measured over the window by compare.py's
``measure``. For every quantity the table gives each group's mean, the standard deviation between
its realisations and their number; then, for each group against the first, the difference of the
means, its standard error sqrt(s1^2/n1 + s2^2/n2) and Welch's t. A difference is resolved when
|t| exceeds the two-sided 95 % quantile of Student's t at Welch's degrees of freedom; the smallest
difference the design resolves is that quantile times the standard error. The errors are those of
the scatter between realisations, not of batches of one run.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare import _finite, load, measure, window_spec  # noqa: E402

#: (key, label, format) of the compared quantities.
QUANTITIES = (
    ("mean_velocity", "mean vx [m/s]", "{:.4f}"),
    ("v_slip", "v_slip [m/s]", "{:.4f}"),
    ("omega_base", "ω of base grains [rad/s]", "{:.2f}"),
    ("gamma_dot_wall", "γ̇_w [1/s]", "{:.2f}"),
    ("mu_w", "μ_w", "{:.4f}"),
    ("rolling_over_sliding", "v_rolling/v_sliding", "{:.3f}"),
    ("slip_number", "slip number v_slip/(γ̇_w d)", "{:.3f}"),
    ("slip_number_bagnold", "slip number, Bagnold at the wall", "{:.3f}"),
    ("wall_points_per_grain", "base contact points per grain", "{:.3f}"),
    ("sweeps_per_step", "sweeps per step", "{:.1f}"),
)


def group_statistics(values):
    """(mean, sd, n) of a group's realisations; sd is NaN for one realisation."""
    values = np.asarray(values, dtype=np.float64)
    return float(values.mean()), float(values.std(ddof=1)) if values.size > 1 else math.nan, int(values.size)


def welch(first, second):
    """Difference second - first of two groups' means, its standard error, Welch's t, the 95 %
    two-sided quantile at Welch's degrees of freedom, and whether the difference is resolved."""
    (m1, s1, n1), (m2, s2, n2) = first, second
    if n1 < 2 or n2 < 2:
        return {"difference": m2 - m1, "error": math.nan, "t": math.nan, "quantile": math.nan, "resolved": None}
    v1, v2 = s1 ** 2 / n1, s2 ** 2 / n2
    error = math.sqrt(v1 + v2)
    freedom = (v1 + v2) ** 2 / (v1 ** 2 / (n1 - 1) + v2 ** 2 / (n2 - 1)) if v1 + v2 > 0 else n1 + n2 - 2
    quantile = float(stats.t.ppf(0.975, freedom))
    t = (m2 - m1) / error if error > 0 else math.inf
    return {"difference": m2 - m1, "error": error, "t": t, "quantile": quantile, "resolved": bool(abs(t) > quantile)}


def table(groups, measured):
    """Markdown: per quantity each group's mean ± sd (n), then each group's difference from the first."""
    labels = list(groups)
    head = ["quantity"] + [f"{label}: mean ± sd (n)" for label in labels]
    head += [f"{label} − {labels[0]}: difference ± error, resolvable" for label in labels[1:]]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---|" * (len(head) - 1)]
    for key, name, form in QUANTITIES:
        summary = {label: group_statistics([r[key] for r in measured[label]]) for label in labels}
        cells = [f"{form.format(m)} ± {form.format(s)} ({n})" for m, s, n in summary.values()]
        for label in labels[1:]:
            w = welch(summary[labels[0]], summary[label])
            mark = {True: " **resolved**", False: "", None: ""}[w["resolved"]]
            cells.append(f"{form.format(w['difference'])} ± {form.format(w['error'])}, "
                         f"{form.format(w['quantile'] * w['error'])}{mark}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("groups", nargs="+", help="LABEL=RUN[,RUN...]: the realisations of one engine or setting")
    parser.add_argument("--window", type=window_spec, required=True, help="START:END flow time [s]")
    parser.add_argument("--json", type=Path, help="write every realisation's numbers and the statistics here")
    args = parser.parse_args(argv)
    groups = {}
    for spec in args.groups:
        label, sep, paths = spec.partition("=")
        if not sep or not label or not paths:
            sys.exit(f"realisations: error: a group is LABEL=RUN[,RUN...], got {spec!r}")
        groups[label] = paths.split(",")
    start, end = args.window
    measured = {}
    for label, paths in groups.items():
        try:
            sources = [load(f"{label} {k}={path}") for k, path in enumerate(paths)]
        except (OSError, ValueError) as error:
            sys.exit(f"realisations: error: {error}")
        short = [path for source, path in zip(sources, paths) if source.duration < end - 0.5 * source.config.dt()]
        if short:
            sys.exit(f"realisations: error: the window ends after the flow of {', '.join(short)}")
        measured[label] = [measure(source, start, end) for source in sources]
    print(f"\nwindow {start:g}-{end:g} s of flow after the tilt\n")
    print(table(groups, measured))
    if args.json:
        record = {"window": [start, end], "groups": {label: {"paths": groups[label], "realisations": measured[label]}
                                                     for label in groups}}
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(_finite(record), indent=1) + "\n")


if __name__ == "__main__":
    main()
