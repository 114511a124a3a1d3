"""The generated part of the report page "Against LMGC90" (paper/lmgc90.md).

Reads the realisation comparisons of ``bench/lmgc90/results/`` (``bench/lmgc90/realisations.py
--json``): for each, every group's mean, the standard deviation between its realisations and their
number, and the difference of every group from the first by Welch's test
(:mod:`granular_slip.analysis.realisations`). Returns Markdown.
"""
import json
import math
from pathlib import Path

from formatting import number
from granular_slip.analysis.realisations import group, welch

#: (key, label) of the compared quantities, in the order of the tables.
QUANTITIES = (
    ("mean_velocity", "mean v_x [m/s]"),
    ("v_slip", "v_slip [m/s]"),
    ("omega_base", "ω of the base grains [rad/s]"),
    ("gamma_dot_wall", "γ̇_w [1/s]"),
    ("mu_w", "μ_w"),
    ("rolling_over_sliding", "v_rolling/v_sliding"),
    ("slip_number", "slip number v_slip/(γ̇_w d)"),
    ("slip_number_bagnold", "slip number, Bagnold at the wall"),
    ("sweeps_per_step", "Gauss–Seidel sweeps per step"),
)
#: The comparisons the page shows: (file in bench/lmgc90/results/, title).
COMPARISONS = (("h4_regular_mupw0.63_realisations.json",
                "Regular pentagons, H = 30 d, μ_pw 0.63, LMGC90's example numerics, both engines from zero "
                "impulses at the tilt"),
               ("readme_elongated_realisations.json",
                "Elongated pentagons (ef 1.5), H = L = 20 d, μ_pw 0.8, dt 1e-4 s, 'Quad' 1e-4, from zero "
                "impulses at the tilt: the package's conventions, with and without Anderson extrapolation, and LMGC90's"))


def _value(value, digits=3):
    return number(value, digits) if value is not None else number(math.nan)


def comparison_markdown(record, title):
    """One comparison: the groups' statistics, then the difference of every group from the first."""
    start, end = record["window"]
    labels = list(record["groups"])
    stats = {label: {key: group([math.nan if r[key] is None else r[key] for r in record["groups"][label]["realisations"]])
                     for key, _ in QUANTITIES} for label in labels}
    lines = [f"**{title}**, window {number(start, 4)}–{number(end, 4)} s after the tilt; mean ± standard "
             "deviation between realisations (their number).", "",
             "| quantity | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for key, name in QUANTITIES:
        cells = [f"{_value(stats[label][key].mean)} ± {_value(stats[label][key].sd, 2)} ({stats[label][key].n})"
                 for label in labels]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    pairs = [(labels[0], b) for b in labels[1:]]
    lines += ["", f"Each group against the first ({labels[0]}): the difference of the means ± its standard error; "
              "the smallest difference this design resolves (Welch, 95 %); resolved or not.", "",
              "| quantity | " + " | ".join(f"{b} − {a}" for a, b in pairs) + " |", "|---|" + "---|" * len(pairs)]
    for key, name in QUANTITIES:
        cells = []
        for a, b in pairs:
            d = welch(stats[a][key], stats[b][key])
            verdict = {True: "**resolved**", False: "not resolved", None: "no scatter to test"}[d.resolved]
            cells.append(f"{_value(d.difference)} ± {_value(d.error, 2)}; {_value(d.resolvable, 2)}; {verdict}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def markdown(results_dir):
    """The page's generated tables from ``results_dir`` (bench/lmgc90/results)."""
    parts = []
    for name, title in COMPARISONS:
        path = Path(results_dir) / name
        if not path.exists():
            parts.append(f"```{{note}}\nNo comparison recorded yet: `{name}`.\n```\n")
            continue
        parts.append(comparison_markdown(json.loads(path.read_text()), title))
    return "\n".join(parts)
