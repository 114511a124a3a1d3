"""Compare groups of independent realisations (engines or settings) by their scatter.

    python bench/lmgc90/realisations.py LABEL=RUN[,RUN...] LABEL=RUN[,RUN...] ... \
        --window START:END [--json OUT.json]

Each group is one engine or setting, each RUN one realisation of it (a run_lmgc90.py or
run_granular_slip.py archive, or a complete run file), measured over the window by compare.py's
``measure``. For every quantity the table gives each group's mean, the standard deviation between
its realisations and their number; then, for each group against the first, the difference of the
means, its standard error and the smallest difference the design resolves
(`granular_slip.analysis.realisations`: Welch's test at 95 %). The errors are those of the scatter
between realisations, not of batches of one run.
"""
import argparse
import json
import sys
from pathlib import Path

from granular_slip.analysis.realisations import group, welch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare import ROWS, _finite, load, measure, window_spec  # noqa: E402

#: The compared quantities: compare.py's rows of one value per realisation, (key, label, format).
QUANTITIES = tuple(row for row in ROWS if row[0] in {
    "mean_velocity", "v_slip", "omega_base", "gamma_dot_wall", "mu_w", "rolling_over_sliding", "slip_number",
    "slip_number_bagnold", "wall_points_per_grain", "sweeps_per_step"})


def table(groups, measured):
    """Markdown: per quantity each group's mean ± sd (n), then each group's difference from the first."""
    labels = list(groups)
    head = ["quantity"] + [f"{label}: mean ± sd (n)" for label in labels]
    head += [f"{label} − {labels[0]}: difference ± error, resolvable" for label in labels[1:]]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---|" * (len(head) - 1)]
    for key, name, form in QUANTITIES:
        summary = {label: group([r[key] for r in measured[label]]) for label in labels}
        cells = [f"{form.format(g.mean)} ± {form.format(g.sd)} ({g.n})" for g in summary.values()]
        for label in labels[1:]:
            d = welch(summary[labels[0]], summary[label])
            mark = " **resolved**" if d.resolved else ""
            cells.append(f"{form.format(d.difference)} ± {form.format(d.error)}, {form.format(d.resolvable)}{mark}")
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
