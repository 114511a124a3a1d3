"""The generated part of the report page "What moves the slip law" (paper/attribution.md).

Reads data/processed/attribution/ (``granular-slip attribution``): analysis.csv, simulation.csv,
decision.json, grains.csv, letter.csv, cell.csv and, when present, transient.csv; returns the page's tables and verdicts as Markdown.
"""
import json
import math
from pathlib import Path

from formatting import interval, number, percent
from granular_slip.analysis.attribution import LETTER_PRESET, read_table
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, LETTER_TOLERANCE_A, LETTER_TOLERANCE_B, fit_slip_law

#: Readings listed per shape besides the package's and the chosen one: the best by score.
BEST_READINGS = 6
SHAPES = ("regular", "elongated")


def _optional(path):
    """The rows of a table that may be missing or empty ([] then)."""
    return read_table(path) if path.exists() and path.stat().st_size > 1 else []


def _reading(row):
    rate = f"D_xy of {row['shear_rate']}" if row["strain_rate"] else row["shear_rate"]
    friction = "" if row["wall_friction"] == "base traction" else f"; μ_w {row['wall_friction']}"
    return f"{row['slip_velocity']} / {rate}{friction}"


def _same(row, chosen):
    return all(row[key] == chosen[key] for key in ("shear_rate", "slip_velocity", "strain_rate", "wall_friction"))


def _is_package(row):
    return _same(row, {"shear_rate": "layers 2-4", "slip_velocity": "base grains", "strain_rate": False,
                       "wall_friction": "base traction"})


def _fit_cells(row):
    return (f"{number(row['A'])} {interval((row['A_low'], row['A_high']))} | "
            f"{number(row['B'])} {interval((row['B_low'], row['B_high']))}")


def _row_cells(row):
    """runs fitted | A | B | I_w | rolling | flow-rate excess | score."""
    return (f"{int(row['n_points'])} of {int(row['n_runs'])} | {_fit_cells(row)} | {_claims_cells(row)} | "
            f"{number(row['score'], 2)}")


def _claims_cells(row):
    return (f"{number(row['I_w_min'], 2)}–{number(row['I_w_max'], 2)} | "
            f"{number(row['rolling_over_sliding_min'], 2)}–{number(row['rolling_over_sliding_max'], 2)} | "
            f"{percent(row['flow_rate_excess_max'])}")


def verdict(shape, row):
    """One sentence: how a fit of ``shape`` compares with the letter's (A within 15 %, B within 0.05)."""
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    if not (math.isfinite(row["A"]) and math.isfinite(row["B"])):
        return f"{shape}: no fit ({int(row['n_points'])} of {int(row['n_runs'])} runs have a positive slip number)."
    off_A, off_B = row["A"] / letter_A - 1, row["B"] - letter_B
    within = abs(off_A) <= LETTER_TOLERANCE_A and abs(off_B) <= LETTER_TOLERANCE_B
    ratio = row["A"] / letter_A
    miss_A = (f"A {'+' if off_A >= 0 else '−'}{percent(abs(off_A))}" if 0.5 <= ratio <= 2
              else f"A {number(ratio, 2)}× the letter's")
    return (f"{shape}: A = {number(row['A'])}, B = {number(row['B'])} against the letter's {number(letter_A)} and "
            f"{number(letter_B)}: {miss_A}, B "
            f"{'+' if off_B >= 0 else '−'}{number(abs(off_B), 2)}, "
            + ("within the reproduction tolerance (15 % on A, 0.05 on B)." if within else
               "outside the reproduction tolerance (15 % on A, 0.05 on B)."))


def analysis_markdown(analysis, chosen):
    """Per shape: the package's reading, the chosen one and the best :data:`BEST_READINGS` by score."""
    lines = ["| shape | v_slip / γ̇ | runs fitted | A | B | I_w | v_rolling/v_sliding | flow-rate excess (max) "
             "| score |", "|" + "---|" * 9]
    for shape in SHAPES:
        rows = [row for row in analysis if row["shape"] == shape]
        ranked = sorted((row for row in rows if math.isfinite(row["score"])), key=lambda row: row["score"])
        shown = [row for row in rows if _is_package(row) or _same(row, chosen)]
        shown += [row for row in ranked if row not in shown][:BEST_READINGS]
        for row in sorted(shown, key=lambda row: (not _is_package(row), not _same(row, chosen),
                                                  row["score"] if math.isfinite(row["score"]) else math.inf)):
            tag = " (package)" if _is_package(row) else " (chosen)" if _same(row, chosen) else ""
            lines.append(f"| {shape} | {_reading(row)}{tag} | {_row_cells(row)} |")
    return "\n".join(lines) + "\n"


#: The columns of :func:`_row_cells`.
FIT_COLUMNS = ("runs fitted", "A", "B", "I_w", "v_rolling/v_sliding", "flow-rate excess (max)", "score")


def _fits_markdown(rows, lead_header, lead, tail_header=(), tail=lambda row: ()):
    """A table of fits, one row each: ``lead(row)`` cells, the reading, :func:`_row_cells`, ``tail(row)``."""
    header = [*lead_header, "reading", *FIT_COLUMNS, *tail_header]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        reading = "package" if _is_package(row) else "chosen"
        lines.append("| " + " | ".join([*lead(row), reading, _row_cells(row), *tail(row)]) + " |")
    return "\n".join(lines) + "\n"


def _wall_hours(row):
    return (number(row["wall_hours"], 2),)


def simulation_markdown(simulation):
    """Each simulation setting and its reference's runs of the same mu_pw, under both readings."""
    if not simulation:
        return "```{note}\nNo simulation setting of the study has finished runs.\n```\n"
    return _fits_markdown(simulation, ("hypothesis", "setting", "runs"),
                          lambda row: (row["hypothesis"], row["setting"],
                                       "the setting" if row["runs"] == "setting"
                                       else f"`{row['reference']}`, same μ_pw"),
                          ("wall hours",), _wall_hours)


def transient_markdown(transient):
    """A and B of each 1 s window after the tilt, by preset and reading (runs of one grain per preset)."""
    if not transient:
        return "```{note}\nNo transient readings: `granular-slip attribution --transient` reads them from run files.\n```\n"
    groups = {}
    for row in transient:
        key = (row["preset"], _reading(row))
        groups.setdefault(key, {}).setdefault(row["window_end"], []).append(row)
    ends = sorted({row["window_end"] for row in transient})
    header = "| preset | v_slip / γ̇ | " + " | ".join(f"{number(end - 1)}–{number(end)} s" for end in ends) + " |"
    lines = [header, "|" + "---|" * (2 + len(ends))]
    for (preset, reading), by_end in sorted(groups.items()):
        cells = []
        for end in ends:
            points = [(row["ratio"], row["slip_number"]) for row in by_end.get(end, [])
                      if math.isfinite(row["slip_number"]) and 0 < row["ratio"] < 1]
            if len(points) >= 3:
                fit = fit_slip_law(*zip(*points), n_bootstrap=0)
                cells.append(f"{number(fit.A, 2)}, {number(fit.B, 2)} ({len(points)})")
            else:
                cells.append(f"{len(points)} run{'s' if len(points) != 1 else ''}")
        lines.append(f"| `{preset}` | {reading} | " + " | ".join(cells) + " |")
    return ("\n".join(lines) + "\n\nEach cell: A, B of the law fitted to the preset's runs over that 1 s window "
            "(their number in brackets; fewer than 3: no fit), from the snapshots (every 0.1 s) before the "
            "final averaging window and every sample in it; the fits above use the final 3 s window.\n")


def grains_markdown(grains):
    """Each candidate elongated grain under the package's and the chosen reading."""
    if not grains:
        return ""
    return _fits_markdown(grains, ("vertex 0 on the", "elliptic factor", "runs"),
                          lambda row: (f"{row['vertex_axis']} axis", number(row["elliptic_factor"]),
                                       f"`{row['preset']}`"))


def decision_markdown(decision):
    """The decision rule's steps after the reading: the simulation settings kept, the elongated grain."""
    lines = []
    for entry in decision.get("settings", []):
        lines.append(f"* {entry['setting']}: score {number(entry['score'], 2)} against "
                     f"{number(entry['reference_score'], 2)} for the runs of `{entry['reference']}` at the same "
                     f"μ_pw, under the chosen reading: "
                     + ("**kept** (closer to the letter)." if entry["kept"] else "**not kept** (farther from the letter)."))
    grain = decision.get("grain")
    if grain:
        lines.append(f"* The elongated grain of lowest score under the chosen reading: vertex 0 on the "
                     f"**{grain['vertex_axis']} axis, elliptic factor {number(grain['elliptic_factor'])}** "
                     f"(score {number(grain['score'], 2)}). " + verdict("elongated", grain))
    return "\n".join(lines) + "\n" if lines else ""


def letter_markdown(letter, decision):
    """The slip laws of the letter's conventions (``LETTER_PRESET``), by grain and reading, and the verdict
    under the chosen one."""
    if not letter:
        return (f"```{{note}}\nThe preset `{LETTER_PRESET}` has no finished run: "
                f"`granular-slip campaign {LETTER_PRESET}`.\n```\n")
    table = _fits_markdown(letter, ("grains",),
                           lambda row: ("regular" if row["shape"] == "regular"
                                        else f"elongated, ef {number(row['elliptic_factor'])}",),
                           ("wall hours",), _wall_hours)
    verdicts = " ".join(verdict(shape, row) for shape, row in sorted(decision.get("letter", {}).items()))
    return table + "\nUnder the chosen reading: " + verdicts + "\n"


#: The cross-check of the LMGC90-example numerics in LMGC90 itself (bench/lmgc90/).
LMGC90_CHECK = Path(__file__).resolve().parents[1] / "bench" / "lmgc90" / "results" / "h4_regular_mupw0.63.json"


def lmgc90_markdown(path=LMGC90_CHECK):
    """Both engines from one deposit under LMGC90's example numerics (regular pentagons, mu_pw 0.63)."""
    if not Path(path).exists():
        return ""
    windows = json.loads(Path(path).read_text())["windows"]
    lines = ["| window | engine | mean v_x [m/s] | v_slip [m/s] | γ̇_w [1/s] | μ_w | slip number (package) "
             "| slip number (chosen) | sweeps per step |", "|" + "---|" * 9]
    for window, engines in windows.items():
        for engine in ("granular_slip", "LMGC90"):
            row = engines[engine]
            lines.append(f"| {window} | {engine} | {number(row['mean_velocity'])} | {number(row['v_slip'])} | "
                         f"{number(row['gamma_dot_wall'])} | {number(row['mu_w'])} | {number(row['slip_number'])} | "
                         f"{number(row['slip_number_bagnold'])} | {number(row['sweeps_per_step'])} |")
    return ("\nThe same deposit (regular pentagons, μ_pw 0.63) run in LMGC90 under the same numerics "
            "(`bench/lmgc90/`, one realisation each, neither flow steady by 6 s):\n\n" + "\n".join(lines) + "\n")


def cell_markdown(cell):
    """The base case's slip number in the paper's 20 d cell and in a 40 d cell, under both readings."""
    if not cell:
        return ""
    lines = ["| cell | length | tolerance | v_slip / γ̇ | slip number |", "|" + "---|" * 5]
    for row in cell:
        lines.append(f"| `{row['cell']}` | {number(row['length'])} d | {number(row['tolerance'])} | {_reading(row)} "
                     f"| {number(row['slip_number'])} |")
    return "\n".join(lines) + "\n"


def markdown(directory):
    """The generated Markdown of the page, from ``directory`` (data/processed/attribution)."""
    directory = Path(directory)
    if not (directory / "analysis.csv").exists():
        return "```{note}\nNo attribution data: `granular-slip attribution` writes it.\n```\n"
    analysis = read_table(directory / "analysis.csv")
    simulation = _optional(directory / "simulation.csv")
    decision = json.loads((directory / "decision.json").read_text())
    chosen = decision["chosen"]
    transient, cell = _optional(directory / "transient.csv"), _optional(directory / "cell.csv")
    grains, letter = _optional(directory / "grains.csv"), _optional(directory / "letter.csv")
    floors = decision["floors"]
    parts = [
        "## The readings of the paper campaign\n",
        f"The decision rule's reading is **{_reading(chosen)}**: of the readings whose wall inertial numbers "
        f"stay at or below {number(decision['inertial_number_limit'])} (the letter's 0.15 and a 20 % margin), "
        "the one closest to the letter's regular law. Score: the larger of |A − A_L| and |B − B_L| in units of "
        "the fit's half interval, the interval widened to at least the scatter between realisations "
        + ", ".join(f"({shape}: A {percent(f['A_relative'])}, B {number(f['B'], 2)})" for shape, f in sorted(floors.items()))
        + ". Every reading is in `data/processed/attribution/analysis.csv`.\n",
        analysis_markdown(analysis, chosen),
        "\n" + " ".join(verdict(shape, decision["fits"][shape]) for shape in SHAPES if shape in decision["fits"]) + "\n",
        "\n## The simulation settings\n",
        simulation_markdown(simulation),
        lmgc90_markdown(),
        "\n## The elongated grain\n",
        "Under the chosen reading, at 29° and H = 30 d (the μ_pw series of each grain):\n",
        grains_markdown(grains),
        "\n## The decision\n",
        decision_markdown(decision),
        f"\n## The letter's conventions: the preset `{LETTER_PRESET}`\n",
        letter_markdown(letter, decision),
        "\n## The transient after the tilt, and the cell\n",
        transient_markdown(transient),
        "\nThe base case (elongated pentagons, μ_pw 0.8) in the paper campaign's 20 d cell at tolerance 1e-3 "
        "and in a 40 d cell at 1e-4:\n",
        cell_markdown(cell),
    ]
    return "\n".join(parts)
