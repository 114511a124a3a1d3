"""What moves the slip law: every convention and simulation setting, fitted and scored against the letter.

Tables from committed processed data (``data/processed/<preset>/runs.csv`` and
``profiles/``):

* :func:`analysis_table`: the paper campaign's published fit sets (regular pentagons, elongated
  ones of the base factor) under every reading of :func:`granular_slip.analysis.conventions.all_conventions`;
* :func:`simulation_table`: the simulation settings (:data:`STUDIES`), each against the paper runs of
  the same grains and mu_pw, under the package's reading and the chosen one;
* :func:`grain_table`: the candidate elongated grains (vertex axis, elliptic factor) at 29 deg, H = 30 d;
* :func:`letter_table`: the preset of the conventions the rule keeps (:data:`LETTER_PRESET`), under each
  reading;
* :func:`cell_table`: the base case in the paper's 20 d cell and in a 40 d one;
* :func:`transient_table` (from run files, not committed data): the windows after the tilt.

The choice follows the decision rule of ``data/README.md``: on the regular pentagons, the reading of
lowest :func:`~granular_slip.analysis.conventions.letter_score` whose wall inertial numbers stay
within the letter's range (upper end :data:`LETTER_MAX_INERTIAL_NUMBER` with a 20 % margin). The
score's floors are the scatter between realisations of the quick campaign's fits
(``processed/quick/replicas.json``).
"""
import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granular_slip.analysis.conventions import (PACKAGE_CONVENTION, Convention, all_conventions, fit_convention,
                                                letter_score, wall_reading)
from granular_slip.analysis.fit import LETTER_SLIP_LAWS, partition_runs
from granular_slip.analysis.transient import transient_readings
from granular_slip.campaign import preset_configs, read_rows
from granular_slip.chute_run import complete_run
from granular_slip.config import RunConfig
from granular_slip.io.runfile import RunFileError, load_run
from granular_slip.io.atomic import atomic_write

#: The letter's wall inertial numbers span 5e-3 to 0.15; the rule allows 20 % over the upper end.
LETTER_MAX_INERTIAL_NUMBER = 0.15
INERTIAL_NUMBER_MARGIN = 1.2
#: The published elongated fit's elliptic factor.
BASE_FACTOR = 1.5


@dataclass(frozen=True)
class Study:
    """A simulation setting: the runs of ``preset`` with ``shape`` and ``elliptic_factor``, against the
    runs of the same grains at the same mu_pw of ``reference``, the preset it changes one setting of
    (the paper campaign, or another study's)."""

    hypothesis: str
    setting: str
    preset: str
    shape: str
    elliptic_factor: float
    reference: str = "paper"


#: The simulation settings of the convention study.
STUDIES = (
    Study("H4", "LMGC90's example numerics (dt √(g/d) 0.05, QM/16 1.666e-3, ≤ 1000 sweeps, alert 0.36 d)",
          "lmgc90-example-numerics", "regular", 1.0),
    Study("H6", "H4 with the flow started cold (zero impulses at the tilt)", "cold-start-at-tilt", "regular", 1.0,
          reference="lmgc90-example-numerics"),
    Study("H7", "H4 with contacts detected at q + (1 - θ) dt v (LMGC90's configuration)", "predicted-contacts",
          "regular", 1.0, reference="lmgc90-example-numerics"),
    Study("H4 + H7", "LMGC90's example numerics and contact configuration together", "predicted-contacts",
          "regular", 1.0),
    Study("H4 + H6 + H7", "LMGC90's example numerics and contact configuration, the flow started cold",
          "cold-start-predicted-contacts", "regular", 1.0),
    Study("H8", "H4 + H7 with LMGC90's face gaps (a clipped face point's gap from its incident vertex)",
          "letter-vertex-gaps", "regular", 1.0, reference="letter-clipped-gaps"),
    Study("H8", "H4 + H7 with LMGC90's face gaps, elongated pentagons of elliptic factor 1.25",
          "letter-vertex-gaps", "elongated", 1.25, reference="letter-clipped-gaps"),
    Study("H3", "vertex 0 on the major axis, elliptic factor 1.5", "major-axis-pentagons", "elongated", 1.5),
    Study("H3", "vertex 0 on the major axis, elliptic factor 1.25", "major-axis-pentagons", "elongated", 1.25),
)


def scatter_floors(replicas_json):
    """(relative sd of A, sd of B) by shape over the quick campaign's realisations.

    Parameters
    ----------
    replicas_json : path
        ``processed/quick/replicas.json`` (:func:`granular_slip.analysis.replicas.replica_table`).

    Returns
    -------
    dict of str to tuple of float
    """
    table = json.loads(Path(replicas_json).read_text())
    return {shape: (entry["A_sd"] / entry["A_mean"], entry["B_sd"]) for shape, entry in table.items()
            if shape in LETTER_SLIP_LAWS}


def load_profiles(processed, rows):
    """The committed profiles of ``rows`` (``processed/profiles/<name>.npz``) that
    :func:`~granular_slip.analysis.conventions.wall_reading` reads, one mapping per row, in order."""
    out = []
    for row in rows:
        with np.load(Path(processed) / "profiles" / f"{row['name']}.npz") as data:
            out.append({key: data[key] for key in ("y", "velocity", "omega", "solid_fraction", "sxy_over_syy")})
    return out


def _record(fit, shape, floors, **columns):
    floor_A, floor_B = floors[shape]
    return {**columns, "shape": shape, "slip_velocity": fit.convention.slip_velocity,
            "shear_rate": fit.convention.shear_rate, "strain_rate": fit.convention.strain_rate,
            "wall_friction": fit.convention.wall_friction,
            "n_runs": fit.n_runs, "n_points": fit.n_points, "A": fit.A, "A_low": fit.A_ci[0], "A_high": fit.A_ci[1],
            "B": fit.B, "B_low": fit.B_ci[0], "B_high": fit.B_ci[1],
            "I_w_min": fit.inertial_number[0], "I_w_max": fit.inertial_number[1],
            "rolling_over_sliding_min": fit.rolling_over_sliding[0],
            "rolling_over_sliding_max": fit.rolling_over_sliding[1],
            "flow_rate_excess_max": fit.flow_rate_excess[1],
            "score": letter_score(fit, shape, floor_A=floor_A, floor_B=floor_B)}


def _fits(directory, rows, conventions, shape, floors, n_bootstrap, *, cost=True, **columns):
    """The :func:`_record` of ``rows`` (of ``directory``'s profiles) under each convention, with
    ``columns`` and, with ``cost``, ``wall_hours`` (the rows' simulation cost)."""
    profiles = load_profiles(directory, rows)
    if cost:
        columns["wall_hours"] = sum(row["wall_seconds"] for row in rows) / 3600
    return [_record(fit_convention(rows, profiles, convention, n_bootstrap=n_bootstrap), shape, floors, **columns)
            for convention in conventions]


def analysis_table(processed_dir, floors, *, n_bootstrap=2000):
    """Every reading of the paper campaign's published fit sets.

    Parameters
    ----------
    processed_dir : path
        ``data/processed`` (holds ``paper/``).
    floors : dict
        :func:`scatter_floors`.
    n_bootstrap : int

    Returns
    -------
    list of dict
        One row per (shape, convention): the columns of :func:`_record`.
    """
    paper = Path(processed_dir) / "paper"
    rows = read_rows(paper / "runs.csv")
    table = []
    for shape, factor in (("regular", 1.0), ("elongated", BASE_FACTOR)):
        fitted = partition_runs(rows, shape=shape, elliptic_factor=factor)[0]
        table += _fits(paper, fitted, all_conventions(), shape, floors, n_bootstrap, cost=False,
                       elliptic_factor=factor)
    return table


def chosen_convention(table):
    """The decision rule's reading: the lowest regular score with I_w within the letter's range.

    Parameters
    ----------
    table : list of dict
        :func:`analysis_table`.

    Returns
    -------
    Convention
    """
    limit = LETTER_MAX_INERTIAL_NUMBER * INERTIAL_NUMBER_MARGIN
    eligible = [row for row in table if row["shape"] == "regular" and math.isfinite(row["score"])
                and row["I_w_max"] <= limit]
    if not eligible:
        raise ValueError(f"chosen_convention: no regular reading keeps I_w <= {limit:g}")
    best = min(eligible, key=lambda row: row["score"])
    return convention_of(best)


def convention_of(row):
    """The :class:`Convention` of a row of :func:`analysis_table` (or of ``decision.json``'s ``chosen``)."""
    return Convention(row["shear_rate"], row["slip_velocity"], row["strain_rate"], row["wall_friction"])


#: Where :func:`build` writes the decision by default, under the data/ directory.
DECISION = Path("processed") / "attribution" / "decision.json"


def decided_convention(data_dir):
    """The reading the decision rule chose, from ``data_dir`` / :data:`DECISION` (Convention), or None
    when :func:`build` has not written it there."""
    path = Path(data_dir) / DECISION
    return convention_of(json.loads(path.read_text())["chosen"]) if path.exists() else None


def simulation_table(processed_dir, floors, conventions, *, studies=STUDIES, n_bootstrap=2000):
    """Each simulation setting beside its reference's runs of the same grains and mu_pw.

    Parameters
    ----------
    processed_dir : path
    floors : dict
        :func:`scatter_floors`.
    conventions : sequence of Convention
        Readings to fit each set under.
    studies : sequence of Study
    n_bootstrap : int

    Returns
    -------
    list of dict
        Per (study, set, convention): ``hypothesis``, ``setting``, ``runs`` ("setting" or
        "reference"), ``reference`` (the reference preset), ``wall_hours`` (the set's simulation
        cost) and the columns of :func:`_record`; a study whose preset has no finished run is left out.
    """
    processed_dir = Path(processed_dir)
    table = []
    for study in studies:
        reference_rows = read_rows(processed_dir / study.reference / "runs.csv")
        csv_path = processed_dir / study.preset / "runs.csv"
        if not csv_path.exists():
            continue
        rows = partition_runs(read_rows(csv_path), shape=study.shape, elliptic_factor=study.elliptic_factor)[0]
        if not rows:
            continue
        mu_pw = {row["mu_pw"] for row in rows}
        reference = [row for row in partition_runs(reference_rows, shape=study.shape,
                                                   elliptic_factor=study.elliptic_factor)[0]
                     if row["mu_pw"] in mu_pw and row["angle_deg"] == rows[0]["angle_deg"]
                     and row["height"] == rows[0]["height"] and row["gravity"] == rows[0]["gravity"]
                     and row["density"] == rows[0]["density"]]
        for label, chosen, directory in (("setting", rows, processed_dir / study.preset),
                                         ("reference", reference, processed_dir / study.reference)):
            table += _fits(directory, chosen, conventions, study.shape, floors, n_bootstrap,
                           hypothesis=study.hypothesis, setting=study.setting, runs=label,
                           reference=study.reference, elliptic_factor=study.elliptic_factor)
    return table


#: The elongated grains the letter's may be: (preset, vertex axis, elliptic factor), the paper
#: campaign's at the package's vertex placement and the major-axis pentagons.
GRAINS = (("paper", "minor", 1.25), ("paper", "minor", 1.5), ("paper", "minor", 2.0),
          ("major-axis-pentagons", "major", 1.25), ("major-axis-pentagons", "major", 1.5))


def grain_table(processed_dir, floors, conventions, *, grains=GRAINS, n_bootstrap=2000):
    """Each candidate elongated grain's slip law at 29 deg and H = 30 d, under each reading.

    Returns
    -------
    list of dict
        Per (grain, convention): ``preset``, ``vertex_axis``, ``wall_hours`` and the columns of
        :func:`_record`; a grain without finished runs is left out.
    """
    processed_dir = Path(processed_dir)
    table = []
    for preset, axis, factor in grains:
        csv_path = processed_dir / preset / "runs.csv"
        if not csv_path.exists():
            continue
        rows = [row for row in partition_runs(read_rows(csv_path), shape="elongated", elliptic_factor=factor)[0]
                if row["angle_deg"] == 29.0 and row["height"] == 30.0 and row["gravity"] == 9.81
                and row["density"] == 1000.0]
        if not rows:
            continue
        table += _fits(processed_dir / preset, rows, conventions, "elongated", floors, n_bootstrap,
                       preset=preset, vertex_axis=axis, elliptic_factor=factor)
    return table


#: The preset of the conventions the rule keeps (H4 + H7 + H8), and its grains (shape, elliptic factor).
LETTER_PRESET = "letter-vertex-gaps"
LETTER_GRAINS = (("regular", 1.0), ("elongated", 1.25))


def letter_table(processed_dir, floors, conventions, *, n_bootstrap=2000):
    """The slip laws of :data:`LETTER_PRESET`'s runs, by grain, under each reading (empty without runs).

    Returns
    -------
    list of dict
        Per (grain, convention): ``wall_hours`` and the columns of :func:`_record`.
    """
    csv_path = Path(processed_dir) / LETTER_PRESET / "runs.csv"
    if not csv_path.exists():
        return []
    table = []
    for shape, factor in LETTER_GRAINS:
        rows = partition_runs(read_rows(csv_path), shape=shape, elliptic_factor=factor)[0]
        if not rows:
            continue
        table += _fits(Path(processed_dir) / LETTER_PRESET, rows, conventions, shape, floors, n_bootstrap,
                       elliptic_factor=factor)
    return table


#: The base case in a 40 d cell at tolerance 1e-4, against the paper's 20 d cell at 1e-3.
CELL_PROBE = "probes/base_L40_tol1e-4"


def cell_table(processed_dir, conventions):
    """The base case's slip number in the paper's cell and in the probe's 40 d cell, under each reading.

    Returns
    -------
    list of dict
        Per (cell, convention): ``cell`` (the processed directory), ``length`` [d], ``tolerance``, the
        reading's names, ``slip_number`` and ``ratio``.
    """
    processed_dir = Path(processed_dir)
    probe = read_rows(processed_dir / CELL_PROBE / "runs.csv")[0]
    paper = [row for row in read_rows(processed_dir / "paper" / "runs.csv") if row["name"] == probe["name"]]
    table = []
    for directory, row in (("paper", paper[0]), (CELL_PROBE, probe)):
        (profile,) = load_profiles(processed_dir / directory, [row])
        for convention in conventions:
            reading = wall_reading(row, profile, convention)
            table.append({"cell": directory, "length": row["length"], "tolerance": row["tolerance"],
                          "slip_velocity": convention.slip_velocity, "shear_rate": convention.shear_rate,
                          "strain_rate": convention.strain_rate, "wall_friction": convention.wall_friction,
                          "slip_number": reading.slip_number, "ratio": reading.ratio})
    return table


def transient_table(data_dir, *, studies=STUDIES):
    """The transient readings (:func:`~granular_slip.analysis.transient.transient_readings`) of every
    complete run file of the studies' presets under ``data_dir/runs/``, under the package's reading and
    the chosen one (``data_dir/processed/attribution/decision.json``, or the package's alone without it).

    Returns
    -------
    list of dict
        The rows of each run, with ``preset`` and ``name`` first.
    """
    data_dir = Path(data_dir)
    chosen = decided_convention(data_dir)
    conventions = [PACKAGE_CONVENTION] + ([] if chosen is None else [chosen])
    table = []
    for preset in dict.fromkeys(study.preset for study in studies):
        for name in preset_configs(preset):
            path = data_dir / "runs" / preset / f"{name}.h5"
            # the configuration the file ran (a lengthened run's is longer than the preset's)
            try:
                config = RunConfig.from_toml(load_run(path).config_toml)
            except RunFileError:
                continue
            if complete_run(path, config) is None:
                continue
            try:
                readings = transient_readings(config, path, conventions)
            except ValueError:      # a copy packed without its snapshots has no transient to read
                continue
            table += [{"preset": preset, "name": name, **row} for row in readings]
    return table


def settings_kept(simulation, chosen):
    """The decision rule on the simulation settings of the regular pentagons: each is kept if, under
    the chosen reading, it scores lower than its reference's runs of the same mu_pw.

    Returns
    -------
    list of dict
        ``setting``, ``score`` (the setting's), ``reference``, ``reference_score``, ``kept``; settings
        of elongated grains are the grain choice's (:func:`best_grain`), not listed.
    """
    out = []
    for setting in dict.fromkeys(row["setting"] for row in simulation if row["shape"] == "regular"):
        rows = {row["runs"]: row for row in simulation if row["setting"] == setting and convention_of(row) == chosen}
        if "setting" in rows and "reference" in rows:
            score, reference_score = rows["setting"]["score"], rows["reference"]["score"]
            out.append({"setting": setting, "score": score, "reference": rows["reference"]["reference"],
                        "reference_score": reference_score, "kept": bool(score < reference_score)})
    return out


def best_grain(grains, chosen):
    """The decision rule's elongated grain: the lowest score under the chosen reading (None without one).

    Returns
    -------
    dict or None
        The :func:`grain_table` row.
    """
    scored = [row for row in grains if convention_of(row) == chosen and math.isfinite(row["score"])]
    return min(scored, key=lambda row: row["score"]) if scored else None


def read_table(path):
    """A table written by :func:`write_table`, numbers and booleans typed back (list of dict)."""
    rows = []
    for row in csv.DictReader(Path(path).open()):
        for key, value in row.items():
            try:
                row[key] = float(value)
            except ValueError:
                row[key] = {"True": True, "False": False}.get(value, value)
        rows.append(row)
    return rows


def write_table(path, table):
    """Write a list of dicts as CSV (columns in first-seen order, floats to the last digit)."""
    columns = list(dict.fromkeys(key for row in table for key in row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in table:
        writer.writerow({key: repr(value) if isinstance(value, float) else value for key, value in row.items()})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as temporary:
        Path(temporary).write_text(buffer.getvalue())


def build(processed_dir, out_dir, *, n_bootstrap=2000):
    """Write ``analysis.csv``, ``simulation.csv``, ``grains.csv``, ``letter.csv``, ``cell.csv`` and
    ``decision.json`` into ``out_dir``.

    Returns
    -------
    dict
        The decision: the chosen reading and its fits of the paper campaign's two shapes, the
        simulation settings kept (:func:`settings_kept`), the elongated grain (:func:`best_grain`) and
        the fits of :data:`LETTER_PRESET` under the chosen reading, by shape.
    """
    processed_dir, out_dir = Path(processed_dir), Path(out_dir)
    floors = scatter_floors(processed_dir / "quick" / "replicas.json")
    analysis = analysis_table(processed_dir, floors, n_bootstrap=n_bootstrap)
    chosen = chosen_convention(analysis)
    simulation = simulation_table(processed_dir, floors, (PACKAGE_CONVENTION, chosen), n_bootstrap=n_bootstrap)
    write_table(out_dir / "analysis.csv", analysis)
    write_table(out_dir / "simulation.csv", simulation)
    write_table(out_dir / "cell.csv", cell_table(processed_dir, (PACKAGE_CONVENTION, chosen)))
    grains = grain_table(processed_dir, floors, (PACKAGE_CONVENTION, chosen), n_bootstrap=n_bootstrap)
    write_table(out_dir / "grains.csv", grains)
    letter = letter_table(processed_dir, floors, (PACKAGE_CONVENTION, chosen), n_bootstrap=n_bootstrap)
    write_table(out_dir / "letter.csv", letter)
    fits = {row["shape"]: row for row in analysis if convention_of(row) == chosen}
    decision = {"chosen": {"shear_rate": chosen.shear_rate, "slip_velocity": chosen.slip_velocity,
                           "strain_rate": chosen.strain_rate, "wall_friction": chosen.wall_friction,
                           "label": chosen.label},
                "inertial_number_limit": LETTER_MAX_INERTIAL_NUMBER * INERTIAL_NUMBER_MARGIN,
                "floors": {shape: {"A_relative": a, "B": b} for shape, (a, b) in floors.items()},
                "fits": fits,
                "settings": settings_kept(simulation, chosen),
                "grain": best_grain(grains, chosen),
                "letter": {row["shape"]: row for row in letter if convention_of(row) == chosen}}
    with atomic_write(out_dir / "decision.json") as temporary:
        Path(temporary).write_text(json.dumps(decision, indent=1, sort_keys=True, default=float) + "\n")
    return decision
