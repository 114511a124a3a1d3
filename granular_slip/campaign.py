"""Parameter sweeps of chute runs: the letter's campaign and a quick preset.

A campaign is a named list of configurations (:data:`PRESETS`), written as
TOML files to ``data/configs/<preset>/`` and run resumably:

* a run whose processed row (same ``run_id``) is already in
  ``data/processed/<preset>/runs.csv`` is skipped;
* a run's ``steady`` column is the verdict of :func:`granular_slip.analysis.steady.is_steady`
  under the preset's ``velocity_drift_bound`` (5 % unless the preset says otherwise);
* a run that flows but is not steady is lengthened by one averaging window at a time, up to
  the preset's ``max_extensions``, until it is (the letter averages once the flow is steady);
  the row's ``duration`` is the flow time simulated, and a row left unsteady with extensions
  to spare (a campaign stopped in between, or a preset that now allows more) is pending;
* a crashed or interrupted run restarts from its checkpoint
  (``data/runs/<preset>/<name>.h5.checkpoint``);
* a run whose simulation fails (:class:`~granular_slip.SimulationError`: a
  runaway velocity, a non-finite state) is written to ``failures.csv`` with the
  message and skipped by later calls (it would fail again, the run being
  deterministic; remove its row to retry); the other runs go on;
* runs execute in local processes (``jobs``) or on a Dask cluster
  (``scheduler``, needs the ``campaign`` extra: dask.distributed);
* after each run, its wall scalars are added to ``runs.csv`` and its profiles
  written to ``profiles/<name>.npz`` with their batch-means errors (both atomically), so the processed
  results can be committed as they arrive;
* several campaign processes may share one data/ directory: a run is taken by
  one process at a time (a lock file beside its run file, the others skip it)
  and rows are merged into ``runs.csv`` under a lock, so none is lost. Raw run files stay in
  ``data/runs/`` (not committed).
"""
import csv
import fcntl
import io
import math
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from granular_slip.analysis.steady import VELOCITY_DRIFT, is_steady
from granular_slip.chute_run import (PROFILE_ERROR_UNITS, PROFILE_UNITS, WALL_UNITS, checkpoint_path, lengthened,
                                     resume_point, run_chute, saved_flow_time)
from granular_slip.io.checkpoint import load_checkpoint
from granular_slip.simulation import SimulationError
from granular_slip.config import RunConfig, estimate_run, load_config
from granular_slip.io.atomic import atomic_write
from granular_slip.presets import CAMPAIGN_SOLVER

#: Columns of runs.csv: the parameters of the run, then its results.
PARAMETER_COLUMNS = ("name", "run_id", "shape", "elliptic_factor", "mu_pw", "mu_p", "angle_deg", "height",
                     "length", "gravity", "density", "dt_scaled", "tolerance", "seed")
#: Columns of failures.csv: a run whose simulation failed (SimulationError), skipped by later calls.
FAILURE_COLUMNS = ("name", "run_id", "reason")
RESULT_COLUMNS = ("duration", "n_bodies", "bed_height_over_d", *sorted(set(WALL_UNITS) - {"mu_pw"}), "settled_at_rest",
                  "steps", "unconverged_steps", "iterations_mean", "wall_seconds",
                  "wall_seconds_per_simulated_second")


@dataclass(frozen=True)
class Preset:
    """A campaign: its base parameters, the list of variations, the velocity-drift bound
    its runs are judged steady by (dimensionless, see :mod:`granular_slip.analysis.steady`),
    how many averaging windows a flowing run that is not steady may be lengthened by, and its
    group in ``granular-slip campaign --list`` (:data:`PRESET_GROUPS`)."""

    description: str
    base: dict
    variations: tuple
    velocity_drift_bound: float = VELOCITY_DRIFT
    max_extensions: int = 0
    group: str = "study"


#: Base configuration of the letter's campaign (every variation changes some of it).
#:
#: * Flow time: the base case, run 4 s first (data/processed/probes/base_4s), was still
#:   accelerating, its mean velocity relaxing with a time constant of about 2 s towards ~1 m/s;
#:   10 s with the last 3 s averaged leaves it a few percent of drift in the window.
#: * Cell and solver: a 20 d cell and plain Gauss-Seidel at tolerance 1e-3 (CAMPAIGN_SOLVER). The 40 d cell
#:   at tolerance 1e-4 costs 1.8 core-hours per H = 30 d run (data/processed/probes/base_L40_tol1e-4),
#:   which puts the 41 runs out of reach; the 20 d cell halves the bodies, and on the
#:   convergence front (bench/steady_front.py) tolerance 1e-3 costs half of 1e-4 with no trend of the slip
#:   number, phi or the stress ratio beyond the run-to-run scatter. The base case is run both ways
#:   and compared in docs/studies/paper-campaign.md, so the choice is a measurement, not an assumption.
PAPER_BASE = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5},
    "base": {"friction": 0.8},
    "chute": {"angle_deg": 29.0, "height": 30.0, "length": 20.0},
    "solver": dict(CAMPAIGN_SOLVER),
    "run": {"duration": 10.0, "settle_duration": 0.5, "averaging_window": 3.0,
            "sampling_interval": 0.01, "snapshot_interval": 0.1, "checkpoint_interval": 2000},
}


def _gravity_variation(base, gravity):
    """Gravity changed, and every time of [run] scaled by sqrt(g0 / g): the same run in units of
    d_p, sqrt(d_p / g) and rho_p, at the same cost in steps."""
    config = RunConfig.from_dict(base)
    return {"chute": {"gravity": gravity},
            "run": config.run.times_scaled(math.sqrt(config.chute.gravity / gravity))}


#: The letter's mu_pw series.
PAPER_MU_PW = (0.63, 0.65, 0.67, 0.7, 0.8, 0.9, 1.0, 1.03, 1.05, 1.07, 1.08)


def _paper_variations():
    runs = []
    for shape, factor in (("elongated", 1.5), ("regular", 1.0)):
        runs += [{"particles": {"shape": shape, "elliptic_factor": factor}, "base": {"friction": m}}
                 for m in PAPER_MU_PW]
    for factor in (1.25, 2.0):
        runs += [{"particles": {"shape": "elongated", "elliptic_factor": factor}, "base": {"friction": m}}
                 for m in (0.7, 0.8, 0.9, 1.0)]
    runs += [{"chute": {"angle_deg": a}} for a in (26.0, 27.0, 28.0, 30.0)]
    runs += [{"chute": {"height": h}} for h in (40.0, 80.0, 100.0)]
    runs += [_gravity_variation(PAPER_BASE, g) for g in (19.62, 98.1)]
    runs += [{"particles": {"density": rho}} for rho in (5000.0, 10000.0)]
    return tuple(runs)


def _quick_variations():
    mu_pw = (0.65, 0.7, 0.8)
    return tuple({"particles": {"shape": shape, "elliptic_factor": factor}, "base": {"friction": m}}
                 for shape, factor in (("elongated", 1.5), ("regular", 1.0)) for m in mu_pw)


#: Seeds of the quick preset's replicas (the quick preset itself is seed 0).
REPLICA_SEEDS = (1, 2, 3, 4)


def _replica_variations():
    return tuple({**change, "run": {"seed": seed}} for seed in REPLICA_SEEDS for change in _quick_variations())


PRESETS = {
    # Lengthening: over the first 16 runs, the 3 s windows ending at 8-9.5 s drift by +4.0 % on
    # average (rms 5.5 %), and 2 runs ended above the 5 % bound (5.4 %, 6.0 %); a run not steady
    # at 10 s goes on for up to two more windows (16 s, the time constant of the transient being ~2 s).
    "paper": Preset(
        description="the letter's simulations under the package's own numerics: mu_pw, H, theta, g, rho_p "
                    "and shape variations",
        base=PAPER_BASE,
        variations=_paper_variations(),
        max_extensions=2,
        group="reproduction",
    ),
    # The quick cell's 153 grains fluctuate: over 3 s windows on the plateaus of its flows at 30 deg
    # (6-14 s of flow, 24 windows of elongated mu_pw 0.65, 0.7, 0.8 and regular 0.65) the velocity
    # drift of a flow that has stopped accelerating scatters with an rms of 0.055, so the paper's 5 %
    # bound is a coin toss. Its runs are judged by 15 % (2.7 rms: a stationary flow exceeds it
    # with a probability below 1 % if the drift is Gaussian); a true creep under that bound moves a
    # window average by at most half of it.
    #
    # The angle: a deposit tilted to 30 deg does not always start flowing. Deposited from seeds 0-7
    # and tilted, regular pentagons on mu_pw = 0.65 are at rest 1 s later in 4 of 8 deposits,
    # and on mu_pw = 0.7 in 1 of 5; at 32 deg
    # all 8 started (1.2-1.5 m/s at 3 s for the slowest two), and at 30 deg with H = 20 d one of 8
    # had hardly started after 1 s. A test that runs the preset on another machine meets another
    # deposit, so the cell must start whatever the deposit: 32 deg.
    "quick": Preset(
        description="a shallow, short cell (H = 15 d, L = 10 d, theta = 32 deg), 10 s of flow, three mu_pw per shape",
        base={
            "particles": {"shape": "elongated", "elliptic_factor": 1.5},
            "base": {"friction": 0.8},
            "chute": {"angle_deg": 32.0, "height": 15.0, "length": 10.0},
            "solver": dict(CAMPAIGN_SOLVER),
            "run": {"duration": 10.0, "settle_duration": 0.3, "averaging_window": 3.0,
                    "sampling_interval": 0.01, "snapshot_interval": 0.1, "checkpoint_interval": 2000},
        },
        variations=_quick_variations(),
        velocity_drift_bound=0.15,
        group="test",
    ),
}
# Other realisations of the quick runs: the same cells, deposited from other seeds. Their spread
# is the run-to-run scatter that the quick-campaign test states its tolerance by.
PRESETS["quick-replicas"] = Preset(
    description="the quick preset's runs deposited from seeds " + ", ".join(map(str, REPLICA_SEEDS)),
    base=PRESETS["quick"].base,
    variations=_replica_variations(),
    velocity_drift_bound=PRESETS["quick"].velocity_drift_bound,
    group="test",
)


def _merge(base, change):
    merged = {section: dict(values) for section, values in base.items()}
    for section, values in change.items():
        merged.setdefault(section, {}).update(values)
    return merged


#: The mu_pw of the convention studies: four points of the paper's span, enough for A and B with intervals.
CONVENTION_MU_PW = (0.63, 0.7, 0.9, 1.08)
#: The numerics of LMGC90's bundled periodic box of pentagons (examples/RIGID_2D/500PL_PerioBoxJC,
#: its DATBOX input): dt sqrt(g / d) = 0.05, 'QM/16' at tolerance 1.666e-3, at most 1000 sweeps, an
#: alert of about 0.36 d.
LMGC90_EXAMPLE_SOLVER = {"dt_scaled": 0.05, "theta": 0.5, "tolerance": 1.666e-3, "max_iterations": 1000,
                         "criterion": "qm16", "alert_scaled": 0.36}


def _convention_base(particles, solver=None):
    """The paper's base case with other grains and, optionally, other [solver] keys."""
    base = _merge(PAPER_BASE, {"particles": particles})
    if solver is not None:
        base["solver"] = dict(solver)
    return base


PRESETS["lmgc90-example-numerics"] = Preset(
    description="regular pentagons at the paper's mu_pw under the numerics of LMGC90's bundled pentagon box "
                "(dt sqrt(g/d) 0.05, QM/16 at 1.666e-3, at most 1000 sweeps, alert 0.36 d)",
    base=_convention_base({"shape": "regular", "elliptic_factor": 1.0}, LMGC90_EXAMPLE_SOLVER),
    variations=tuple({"base": {"friction": m}} for m in PAPER_MU_PW),
    max_extensions=1,
)


def _lmgc90_variant(description, solver):
    """The regular runs of lmgc90-example-numerics at CONVENTION_MU_PW with other [solver] keys."""
    return Preset(description="the runs of lmgc90-example-numerics with " + description,
                  base=_convention_base({"shape": "regular", "elliptic_factor": 1.0},
                                        {**LMGC90_EXAMPLE_SOLVER, **solver}),
                  variations=tuple({"base": {"friction": m}} for m in CONVENTION_MU_PW),
                  max_extensions=1)


PRESETS["cold-start-at-tilt"] = _lmgc90_variant(
    "the flow's first solve from zero impulses, as an engine restarted from a deposit's positions and "
    "velocities alone", {"start_at_tilt": "cold"})
PRESETS["predicted-contacts"] = _lmgc90_variant(
    "contacts detected at q + (1 - theta) dt v, LMGC90's configuration", {"contact_configuration": "predicted"})
PRESETS["cold-start-predicted-contacts"] = _lmgc90_variant(
    "both the flow started from zero impulses and contacts at LMGC90's configuration",
    {"start_at_tilt": "cold", "contact_configuration": "predicted"})
PRESETS["major-axis-pentagons"] = Preset(
    description="elongated pentagons with vertex 0 on the major axis (LMGC90's rigidOvoidPolygon), elliptic "
                "factors 1.25 and 1.5, four mu_pw",
    base=_convention_base({"shape": "elongated", "elliptic_factor": 1.5, "vertex_axis": "major"}),
    variations=tuple({"particles": {"elliptic_factor": f}, "base": {"friction": m}}
                     for f in (1.5, 1.25) for m in CONVENTION_MU_PW),
    max_extensions=1,
)
#: The simulation conventions of the rule of data/README.md before LMGC90's face gaps
#: (data/processed/attribution/decision.json): LMGC90's example numerics with its contact
#: configuration, and for the elongated grains the elliptic factor 1.25 with vertex 0 on the minor
#: axis; the paper campaign's mu_pw series of both shapes. Its slip laws are read with the chosen
#: reading (v_slip and gamma_dot of the Bagnold profile fitted to the bulk, at the wall).
PRESETS["letter-clipped-gaps"] = Preset(
    description="LMGC90's example numerics and contact configuration with the package's clipped face gaps, "
                "regular pentagons and elongated ones of elliptic factor 1.25 (minor axis), the paper's mu_pw series",
    base=_convention_base({"shape": "regular", "elliptic_factor": 1.0},
                          {**LMGC90_EXAMPLE_SOLVER, "contact_configuration": "predicted"}),
    variations=tuple({"particles": {"shape": shape, "elliptic_factor": factor}, "base": {"friction": m}}
                     for shape, factor in (("regular", 1.0), ("elongated", 1.25)) for m in PAPER_MU_PW),
    max_extensions=1,
)

#: The ``letter-clipped-gaps`` preset with LMGC90's face gaps as well: the gap of a face point clipped to the
#: reference face is its incident vertex's (``solver.face_gap = "vertex"``, LMGC90's shadow
#: overlap), with which one step of the two engines from one state is the same
#: (``bench/lmgc90/contact_sets.py``). The runaway guard allows a whole smallest diameter per step:
#: at dt sqrt(g/d) = 0.05 half of one is a speed of about 10 sqrt(g d) relative to the flow, which
#: grains thrown off the surface reach (at 0.5 it stops two of the first four regular runs).
PRESETS["letter-vertex-gaps"] = Preset(
    description="the conventions the rule keeps (letter-clipped-gaps with LMGC90's face gaps: a clipped face "
                "point's gap from its incident vertex), regular and ef 1.25 minor-axis pentagons, the paper's mu_pw",
    base=_merge(PRESETS["letter-clipped-gaps"].base, {"solver": {"face_gap": "vertex", "max_displacement": 1.0}}),
    variations=PRESETS["letter-clipped-gaps"].variations,
    max_extensions=PRESETS["letter-clipped-gaps"].max_extensions,
)


#: The elliptic factor the decision rule of data/processed/elliptic-factor-band/ chooses for the
#: letter's elongated grain (vertex 0 on the major axis).
CHOSEN_ELLIPTIC_FACTOR = 1.175
#: The mu_pw a full series adds to CONVENTION_MU_PW (seven of the letter's list).
FULL_SERIES_MU_PW = (0.65, 0.8, 1.0)

#: The band of elliptic factors between the regular pentagon and the factor 1.25, with vertex 0 on
#: the major axis (LMGC90's rigidOvoidPolygon), under the conventions of ``letter-vertex-gaps``: the
#: coarse pass of the elongated grain's decision rule (data/processed/elliptic-factor-band/) and the
#: full series of the factor it chooses.
PRESETS["elliptic-factor-band"] = Preset(
    description="elongated pentagons of elliptic factors 1.05 to 1.25 (vertex 0 on the major axis) "
                "under the conventions of letter-vertex-gaps, four mu_pw, seven at 1.15 and 1.175",
    base=_merge(PRESETS["letter-vertex-gaps"].base,
                {"particles": {"shape": "elongated", "elliptic_factor": 1.1, "vertex_axis": "major"}}),
    variations=tuple({"particles": {"elliptic_factor": f}, "base": {"friction": m}}
                     for f in (1.05, 1.1, 1.15, 1.2, 1.25) for m in CONVENTION_MU_PW)
    + tuple({"particles": {"elliptic_factor": 1.15}, "base": {"friction": m}} for m in FULL_SERIES_MU_PW)
    + tuple({"particles": {"elliptic_factor": 1.175}, "base": {"friction": m}}
            for m in sorted(CONVENTION_MU_PW + FULL_SERIES_MU_PW)),
    max_extensions=1,
)
#: The chosen elongated grain and the regular pentagons at dt sqrt(g/d) = 0.01, otherwise under the
#: conventions of ``letter-vertex-gaps``: the check that the grain's law does not rest on the
#: letter-era step alone.
PRESETS["elliptic-factor-band-dt0.01"] = Preset(
    description="the chosen elongated grain and the regular pentagons under letter-vertex-gaps at "
                "dt sqrt(g/d) = 0.01, four mu_pw",
    base=_merge(PRESETS["elliptic-factor-band"].base, {"particles": {"elliptic_factor": CHOSEN_ELLIPTIC_FACTOR},
                                                        "solver": {"dt_scaled": 0.01}}),
    variations=tuple({"particles": particles, "base": {"friction": m}}
                     for particles in ({"shape": "elongated", "elliptic_factor": CHOSEN_ELLIPTIC_FACTOR},
                                       {"shape": "regular", "elliptic_factor": 1.0, "vertex_axis": None})
                     for m in CONVENTION_MU_PW),
    max_extensions=1,
)


#: Irregular grains at the chosen factor, under the conventions of ``letter-vertex-gaps``: each
#: grain's vertex phase on its ellipse drawn in [0, 2 pi / 5), and with it each grain's factor drawn
#: within +-10 % of the chosen one (data/processed/elliptic-factor-band/decision_rule.md, H10).
IRREGULAR_SPREAD = 0.1
PRESETS["irregular-grains"] = Preset(
    description="elongated pentagons of the chosen factor, each its own pentagon: the vertex phase drawn per "
                "grain, and the factor drawn per grain within +-10 %, under letter-vertex-gaps, four mu_pw",
    base=_merge(PRESETS["elliptic-factor-band"].base,
                {"particles": {"elliptic_factor": CHOSEN_ELLIPTIC_FACTOR, "vertex_axis": None,
                               "vertex_phase": "random"}}),
    variations=tuple({"particles": particles, "base": {"friction": m}}
                     for particles in ({}, {"elliptic_factor_spread": IRREGULAR_SPREAD}) for m in CONVENTION_MU_PW),
    max_extensions=1,
)
#: The elongated grain of the letter under the rules' choices: vertex 0 on the major axis, the
#: chosen elliptic factor.
LETTER_GRAIN = {"shape": "elongated", "elliptic_factor": CHOSEN_ELLIPTIC_FACTOR, "vertex_axis": "major"}
#: The letter's two grains as [particles] variations: the chosen elongated one and the regular pentagon.
LETTER_GRAINS = (LETTER_GRAIN, {"shape": "regular", "elliptic_factor": 1.0, "vertex_axis": None})
#: The base case of ``letter``: the conventions of ``letter-vertex-gaps`` with the chosen grain.
LETTER_BASE = _merge(PRESETS["letter-vertex-gaps"].base, {"particles": LETTER_GRAIN})


def _letter_variations():
    """The paper campaign's configurations with the chosen grain: both shapes' mu_pw series and the
    theta, H, g and rho_p variations of the base case."""
    runs = [{"particles": grain, "base": {"friction": m}} for grain in LETTER_GRAINS for m in PAPER_MU_PW]
    runs += [{"chute": {"angle_deg": a}} for a in (26.0, 27.0, 28.0, 30.0)]
    runs += [{"chute": {"height": h}} for h in (40.0, 80.0, 100.0)]
    runs += [_gravity_variation(LETTER_BASE, g) for g in (19.62, 98.1)]
    runs += [{"particles": {"density": rho}} for rho in (5000.0, 10000.0)]
    return tuple(runs)


#: The letter's whole study under the conventions the rules keep: the numerics, contact
#: configuration and face gaps of ``letter-vertex-gaps`` (data/README.md), the elongated grain of
#: the rule of data/processed/elliptic-factor-band/, every configuration of ``paper`` but the
#: package's guessed factors 1.25 and 2. Runs another preset has made with the same configuration
#: are taken from it (:func:`adopt_shared_runs`).
PRESETS["letter"] = Preset(
    description="the letter's whole study under the conventions the rules keep: both shapes' mu_pw series, "
                "theta, H, g and rho_p, the chosen elongated grain",
    base=LETTER_BASE,
    variations=_letter_variations(),
    max_extensions=1,
    group="reproduction",
)
#: The time steps and mu_pw of the time-step study (data/processed/dt-study/decision_rule.md), and the
#: deposit seeds of its realisations at the two ends of the dt range.
DT_STUDY_STEPS = (0.05, 0.025, 0.01, 0.005)
DT_STUDY_MU_PW = (0.63, 0.8, 1.08)
DT_STUDY_SEEDS = (1, 2)


def _dt_study_variations():
    """Both shapes at DT_STUDY_MU_PW and every step; other deposits at the two extreme steps."""
    runs = [{"particles": grain, "base": {"friction": m}, "solver": {"dt_scaled": dt}}
            for dt in DT_STUDY_STEPS for grain in LETTER_GRAINS for m in DT_STUDY_MU_PW]
    runs += [{"particles": grain, "base": {"friction": m}, "solver": {"dt_scaled": dt}, "run": {"seed": seed}}
             for seed in DT_STUDY_SEEDS for dt in (DT_STUDY_STEPS[0], DT_STUDY_STEPS[-1])
             for grain in LETTER_GRAINS for m in DT_STUDY_MU_PW]
    return tuple(runs)


#: The time step under LMGC90's contact conventions (those of ``letter``) and under the package's
#: (contacts at the step's start, clipped face gaps), the rest of the numerics the letter's.
PRESETS["dt-study"] = Preset(
    description="both shapes at three mu_pw and dt sqrt(g/d) 0.05, 0.025, 0.01, 0.005 under the letter's "
                "conventions, three deposits at the two extreme steps",
    base=LETTER_BASE,
    variations=_dt_study_variations(),
    max_extensions=1,
)
PRESETS["dt-study-package-contacts"] = Preset(
    description="the runs of dt-study with the package's contact conventions (contacts at the step's start, "
                "clipped face gaps)",
    base=_merge(LETTER_BASE, {"solver": {"contact_configuration": "start", "face_gap": "clipped"}}),
    variations=_dt_study_variations(),
    max_extensions=1,
)
#: The groups of ``granular-slip campaign --list``, in its order.
PRESET_GROUPS = {"reproduction": "the letter's study", "study": "studies of one question each",
                 "test": "small campaigns the tests and the quick report run"}


def launch_tag(angle_deg, duration):
    """The name of a launch (``chute.launch_angle_deg``, ``chute.launch_duration``) in file and
    directory names: ``launch<angle>deg<duration>s``."""
    return f"launch{float(angle_deg):g}deg{float(duration):g}s"


def run_name(config):
    """A readable file name of a configuration."""
    p, c = config.particles, config.chute
    seed = f"_seed{config.run.seed}" if config.run.seed else ""
    launch = f"_{launch_tag(c.launch_angle_deg, c.launch_duration)}" if c.launched else ""
    phase = f"_phase{p.vertex_phase.capitalize()}" if p.vertex_phase is not None else ""
    spread = f"_efs{p.elliptic_factor_spread:g}" if p.elliptic_factor_spread is not None else ""
    return (f"{p.shape}_ef{p.elliptic_factor:g}_mupw{config.base.friction:g}_th{c.angle_deg:g}_H{c.height:g}"
            f"_g{c.gravity:g}_rho{p.density:g}{launch}{phase}{spread}{seed}")


def preset_configs(preset):
    """The configurations of a preset, by run name (dict of str to RunConfig): :func:`run_name`, with
    ``_dt<dt sqrt(g/d)>`` added where a variation sets the time step.

    Raises
    ------
    ValueError
        If two variations give one name.
    """
    spec = PRESETS[preset]
    configs = {}
    for change in spec.variations:
        config = RunConfig.from_dict(_merge(spec.base, change))
        name = run_name(config)
        if "dt_scaled" in change.get("solver", {}):
            name += f"_dt{config.solver.dt_scaled:g}"
        if name in configs:
            raise ValueError(f"preset {preset!r}: two variations are both named {name}")
        configs[name] = config
    return configs


def base_columns(preset):
    """The columns of runs.csv that the preset's base configuration fixes (the letter's base case).

    Returns
    -------
    dict
        shape, elliptic_factor, mu_pw, angle_deg, height, gravity, density.
    """
    config = RunConfig.from_dict(PRESETS[preset].base)
    return {"shape": config.particles.shape, "elliptic_factor": config.particles.elliptic_factor,
            "mu_pw": config.base.friction, "angle_deg": config.chute.angle_deg, "height": config.chute.height,
            "gravity": config.chute.gravity, "density": config.particles.density}


def run_label(row, base):
    """A short label of a runs.csv row: its grain (regular or elliptic factor), mu_pw, then the
    parameters where it differs from ``base`` (:func:`base_columns`), e.g. "ef 1.5, mu_pw 0.8, H 40"."""
    grain = "regular" if row["shape"] == "regular" else f"ef {row['elliptic_factor']:g}"
    others = [f"{symbol} {row[column]:g}" for symbol, column in (("θ", "angle_deg"), ("H", "height"),
                                                                 ("g", "gravity"), ("ρ_p", "density"))
              if row[column] != base[column]]
    return ", ".join([grain, f"μ_pw {row['mu_pw']:g}", *others])


def run_order(row):
    """Sort key of runs.csv rows for tables: shape, elliptic factor, theta, H, g, rho_p, then mu_pw."""
    return (row["shape"], row["elliptic_factor"], row["angle_deg"], row["height"], row["gravity"], row["density"],
            row["mu_pw"])


def write_configs(preset, directory):
    """Write the preset's TOML files into ``directory``; returns their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, config in preset_configs(preset).items():
        path = directory / f"{name}.toml"
        with atomic_write(path) as temporary:
            Path(temporary).write_text(f"# campaign '{preset}': {PRESETS[preset].description}\n" + config.to_toml())
        paths.append(path)
    return paths


def processed_row(name, config, summary, *, velocity_drift_bound=VELOCITY_DRIFT):
    """One row of runs.csv from a configuration and its run summary, judged steady under
    ``velocity_drift_bound`` (see :func:`granular_slip.analysis.steady.is_steady`)."""
    p, c = config.particles, config.chute
    row = {"name": name, "run_id": config.run_id(), "shape": p.shape, "elliptic_factor": p.elliptic_factor,
           "mu_pw": config.base.friction, "mu_p": p.friction, "angle_deg": c.angle_deg, "height": c.height,
           "length": c.length, "gravity": c.gravity, "density": p.density,
           "dt_scaled": config.dt() * math.sqrt(c.gravity / p.diameter), "tolerance": config.solver.tolerance,
           "seed": config.run.seed}
    row.update({column: summary[column] for column in RESULT_COLUMNS})
    row["steady"] = _steady(summary, velocity_drift_bound)
    return row


def _steady(summary, velocity_drift_bound):
    """:func:`~granular_slip.analysis.steady.is_steady` of a run summary under ``velocity_drift_bound``."""
    return is_steady(summary["velocity_drift"], summary["energy_drift"], summary["momentum_balance_error"],
                     summary["flowing"], velocity_drift_bound=velocity_drift_bound)


#: Columns read as text even when they look like numbers (a run_id of hex digits may be all digits).
TEXT_COLUMNS = frozenset({"name", "run_id", "shape", "reason"})
#: Columns of counts, read as int (and so written without a decimal point).
INTEGER_COLUMNS = frozenset({"seed", "n_bodies", "steps", "unconverged_steps"})


def read_rows(path):
    """Rows of a runs.csv or failures.csv as dicts (the :data:`TEXT_COLUMNS` as text, the
    :data:`INTEGER_COLUMNS` as int, other numbers as float where possible); [] if absent."""
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return [{k: v if k in TEXT_COLUMNS else _number(v, k in INTEGER_COLUMNS) for k, v in row.items()}
                for row in csv.DictReader(handle)]


def _number(text, integer):
    try:
        value = float(text)
    except ValueError:
        return {"True": True, "False": False}.get(text, text)
    return int(value) if integer and value.is_integer() else value


def write_rows(path, rows, columns=(*PARAMETER_COLUMNS, *RESULT_COLUMNS), order="name"):
    """Write rows atomically, sorted by the column ``order`` (``columns``: those of runs.csv by default)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: r[order]):
        writer.writerow({k: _cell(k, v) for k, v in row.items()})
    with atomic_write(path) as temporary:
        Path(temporary).write_text(buffer.getvalue())


def _cell(column, value):
    """The text of one value: floats exactly (repr), whole counts of the INTEGER_COLUMNS as int."""
    if not isinstance(value, float):
        return value
    return str(int(value)) if column in INTEGER_COLUMNS and value.is_integer() else repr(value)


def write_profiles(path, arrays):
    """A run's profiles and their errors (dict of name to array, see PROFILE_UNITS and
    PROFILE_ERROR_UNITS) as an .npz with a ``units`` table."""
    table = np.array([f"{name}={units}" for name, units in {**PROFILE_UNITS, **PROFILE_ERROR_UNITS}.items()])
    with atomic_write(path) as temporary:
        with open(temporary, "wb") as handle:
            np.savez(handle, units=table, **arrays)


@contextmanager
def exclusive(path, *, wait):
    """Hold an advisory lock on the file ``path`` (created if missing); yields whether it was
    acquired (always True with ``wait``)."""
    with open(path, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _recorded(out_dir, name, config, max_extensions):
    """Whether the campaign is done with run ``name`` of ``config``: it is in failures.csv of
    ``out_dir``, or its row in runs.csv is final (steady, at rest, or lengthened
    ``max_extensions`` averaging windows)."""
    out_dir, run_id = Path(out_dir), config.run_id()
    if any(row["name"] == name and row["run_id"] == run_id for row in read_rows(out_dir / "failures.csv")):
        return True
    return any(row["name"] == name and row["run_id"] == run_id and _final(row, config, max_extensions)
               for row in read_rows(out_dir / "runs.csv"))


def _final(row, config, max_extensions):
    """Whether a runs.csv row of ``config`` is final: steady, at rest, or lengthened ``max_extensions``
    averaging windows."""
    extensions = round((row["duration"] - config.run.duration) / config.run.averaging_window)
    return bool(row["steady"]) or not row["flowing"] or extensions >= max_extensions


def _run_one(config_toml, run_path, name, out_dir, velocity_drift_bound, max_extensions):
    """Worker: run one configuration to completion, lengthened one averaging window at a time
    while it flows unsteadily (up to ``max_extensions`` windows); returns its summary without
    the live Profiles object (recomputed arrays instead), ``{"_failure": message}``
    when the run raised (the simulation or anything else), or None when another campaign process is running
    it or has finished it."""
    config = RunConfig.from_toml(config_toml)
    chain = [lengthened(config, k * config.run.averaging_window) for k in range(max_extensions + 1)]
    with exclusive(f"{run_path}.lock", wait=False) as acquired:
        if not acquired or _recorded(out_dir, name, config, max_extensions):
            return None
        try:
            k = resume_point(chain, run_path)
            fresh = k is None
            k = 0 if fresh else k
            summary = run_chute(chain[k], run_path, resume=not fresh, progress=False)
            while k < max_extensions and summary["flowing"] and not _steady(summary, velocity_drift_bound):
                k += 1
                summary = run_chute(chain[k], run_path, resume=True, progress=False)
        except SimulationError as exc:
            return {"_failure": str(exc)}
        except Exception as exc:  # one run's error fails that run, not the campaign
            return {"_failure": f"{type(exc).__name__}: {exc}"}
    profiles = summary.pop("_profiles")
    summary["_profile_arrays"] = {**{key: np.asarray(getattr(profiles, key)) for key in PROFILE_UNITS},
                                  **summary.pop("_profile_sem")}
    return summary


def _record(out_dir, name, config, summary, velocity_drift_bound):
    """Add a finished run's profiles and then its row to runs.csv (merged with rows other processes
    wrote): a reader of runs.csv finds every row's profiles."""
    write_profiles(out_dir / "profiles" / f"{name}.npz", summary["_profile_arrays"])
    with exclusive(out_dir / "runs.csv.lock", wait=True):
        rows = {row["name"]: row for row in read_rows(out_dir / "runs.csv")}
        rows[name] = processed_row(name, config, summary, velocity_drift_bound=velocity_drift_bound)
        write_rows(out_dir / "runs.csv", rows.values())


def _record_failure(out_dir, name, config, message):
    """Add a failed run to failures.csv (merged under the rows lock): later calls skip it."""
    with exclusive(out_dir / "runs.csv.lock", wait=True):
        rows = {row["name"]: row for row in read_rows(out_dir / "failures.csv")}
        rows[name] = {"name": name, "run_id": config.run_id(), "reason": message}
        write_rows(out_dir / "failures.csv", rows.values(), FAILURE_COLUMNS)


def adopt_shared_runs(preset, configs, root):
    """Take into ``processed/<preset>/`` the rows and profiles of runs another preset has made with
    the same configuration (the same run_id: one deterministic run), where the row is final under
    ``preset``'s lengthening rule and ``preset`` has none of its own.

    Parameters
    ----------
    preset : str
    configs : dict of str to RunConfig
        The preset's runs by name.
    root : path
        The repository's ``data/`` directory.

    Returns
    -------
    dict of str to str
        The adopted run names, each with the preset it came from.
    """
    processed = Path(root) / "processed"
    out_dir, spec = processed / preset, PRESETS[preset]
    wanted = {config.run_id(): name for name, config in configs.items()
              if not _recorded(out_dir, name, config, spec.max_extensions)}
    adopted = {}
    for other in sorted(path.parent for path in processed.glob("*/runs.csv")):
        if other.name == preset or not wanted:
            continue
        for row in read_rows(other / "runs.csv"):
            name = wanted.get(row["run_id"])
            profile = other / "profiles" / f"{row['name']}.npz"
            if name is None or not profile.exists():
                continue
            if not _final(row, configs[name], spec.max_extensions):
                continue
            (out_dir / "profiles").mkdir(parents=True, exist_ok=True)
            with atomic_write(out_dir / "profiles" / f"{name}.npz") as temporary:
                temporary.write_bytes(profile.read_bytes())
            with exclusive(out_dir / "runs.csv.lock", wait=True):
                rows = {r["name"]: r for r in read_rows(out_dir / "runs.csv")}
                rows[name] = {**row, "name": name}
                write_rows(out_dir / "runs.csv", rows.values())
            adopted[name] = other.name
            del wanted[row["run_id"]]
    return adopted


def expected_cost(preset, root):
    """What is left of a campaign and its expected cost, before any run.

    The cost of a run is its grains x steps (:func:`granular_slip.config.estimate_run`, the deposit
    at its longest) x its bed height, at the median wall seconds per grain-step per unit height of
    the finished runs of every preset with the same [solver] keys: Gauss-Seidel's sweeps per step
    grow about linearly with the depth of the bed.

    Parameters
    ----------
    preset : str
    root : path
        The repository's ``data/`` directory.

    Returns
    -------
    dict
        ``runs`` (the preset's), ``left`` (neither recorded nor another preset's), ``core_hours``
        (of the runs left; NaN without a measured run) and ``measured`` (the runs the rate is from).
    """
    processed = Path(root) / "processed"
    solver = PRESETS[preset].base.get("solver", {})
    rates = []
    for name, spec in PRESETS.items():
        if spec.base.get("solver", {}) != solver:
            continue
        for row in read_rows(processed / name / "runs.csv"):
            if row["steps"] and row["n_bodies"] and row["height"] and math.isfinite(row["wall_seconds"]):
                rates.append(row["wall_seconds"] / (row["steps"] * row["n_bodies"] * row["height"]))
    configs = preset_configs(preset)
    shared = {row["run_id"] for other in processed.glob("*/runs.csv") for row in read_rows(other)}
    left = {name: config for name, config in configs.items()
            if not _recorded(processed / preset, name, config, PRESETS[preset].max_extensions)
            and config.run_id() not in shared}
    rate = float(np.median(rates)) if rates else math.nan
    work = sum(estimate_run(c).steps * estimate_run(c).grains * c.chute.height for c in left.values())
    return {"runs": len(configs), "left": len(left), "core_hours": rate * work / 3600 if left else 0.0,
            "measured": len(rates)}


def run_campaign(preset, *, root, jobs=1, scheduler=None, progress=None, only=None):
    """Run every pending configuration of ``preset``.

    Parameters
    ----------
    preset : str
        A key of :data:`PRESETS`.
    root : path
        The repository's ``data/`` directory.
    jobs : int
        Local worker processes (ignored with ``scheduler``).
    scheduler : str, optional
        Address of a dask.distributed scheduler.
    progress : bool or None
        Progress bar across runs; None: only on a terminal.
    only : sequence of str, optional
        Run names to restrict to, run in this order (default: every run, by name).

    Returns
    -------
    list of str
        Names of the runs completed by this call.
    """
    if only is not None:
        unknown = sorted(set(only) - set(preset_configs(preset)))
        if unknown:
            raise ValueError(f"only: {', '.join(unknown)} not in preset {preset!r} "
                             f"(names are the stems of data/configs/{preset}/*.toml)")
    root = Path(root)
    config_dir = root / "configs" / preset
    out_dir = root / "processed" / preset
    run_dir = root / "runs" / preset
    for directory in (out_dir / "profiles", run_dir):
        directory.mkdir(parents=True, exist_ok=True)
    write_configs(preset, config_dir)
    configs = {path.stem: load_config(path) for path in sorted(config_dir.glob("*.toml"))}
    configs = {n: c for n, c in configs.items() if n in preset_configs(preset)}
    spec = PRESETS[preset]
    for name, source in adopt_shared_runs(preset, configs, root).items():
        print(f"campaign {preset}: run {name} taken from {source} (the same configuration)", file=sys.stderr)
    order = list(configs) if only is None else list(dict.fromkeys(only))
    pending = {name: configs[name] for name in order
               if not _recorded(out_dir, name, configs[name], spec.max_extensions)}
    show = sys.stderr.isatty() if progress is None else progress
    done = []
    bar = tqdm(total=len(pending), disable=not show, unit="run", mininterval=5.0)
    with _executor(jobs, scheduler) as (submit, completed):
        futures = {submit(_run_one, config.to_toml(), str(run_dir / f"{name}.h5"), name, str(out_dir),
                          spec.velocity_drift_bound, spec.max_extensions): name
                   for name, config in pending.items()}
        for future in completed(futures):
            name = futures[future]
            summary = future.result()
            bar.update(1)
            if summary is None:  # another campaign process has it
                continue
            if "_failure" in summary:
                _record_failure(out_dir, name, configs[name], summary["_failure"])
                print(f"campaign {preset}: run {name} failed: {summary['_failure']} (in failures.csv; "
                      "remove its row to retry)", file=sys.stderr)
                continue
            _record(out_dir, name, configs[name], summary, spec.velocity_drift_bound)
            done.append(name)
            bar.set_postfix_str(name)
    bar.close()
    return done


#: The states of :func:`campaign_status`, in the order of its counts.
RUN_STATES = ("done", "failed", "running", "interrupted", "to lengthen", "pending")


def campaign_status(preset, *, root):
    """Where each run of ``preset`` stands in the data/ directory ``root``, without running anything.

    A run is ``done`` (its row is final: steady, at rest or lengthened as far as the preset allows),
    ``failed`` (in failures.csv), ``running`` (a campaign process holds its lock), ``interrupted``
    (a checkpoint and no process), ``to lengthen`` (a row that is not final) or ``pending``.

    Parameters
    ----------
    preset : str
        A key of :data:`PRESETS`.
    root : path
        The data/ directory.

    Returns
    -------
    list of dict
        One per run, by name: ``name``, ``state`` (one of :data:`RUN_STATES`), ``flow_time`` [s]
        simulated so far (its row's duration, or its checkpoint's; 0 before the flow, NaN with
        neither), ``duration`` [s] (the flow time of its row, else of its configuration),
        ``wall_seconds`` [s] spent so far (its checkpoint's, else its row's, NaN with neither),
        ``remaining_seconds`` [s], the wall time a running or interrupted run's checkpoint is still
        short of ``duration`` at the rate so far, deposit included (NaN otherwise, and before the flow),
        and ``slip_number`` (NaN without a row).
    """
    root, spec = Path(root), PRESETS[preset]
    out_dir, run_dir = root / "processed" / preset, root / "runs" / preset
    rows = {row["name"]: row for row in read_rows(out_dir / "runs.csv")}
    failed = {row["name"] for row in read_rows(out_dir / "failures.csv")}
    status = []
    for name, config in sorted(preset_configs(preset).items()):
        row = rows.get(name) if rows.get(name, {}).get("run_id") == config.run_id() else None
        run_path = run_dir / f"{name}.h5"
        saved = checkpoint_path(run_path)
        flow_time = row["duration"] if row else math.nan
        wall_seconds = row["wall_seconds"] if row else math.nan
        duration = row["duration"] if row else config.run.duration
        remaining = math.nan
        if saved.exists():
            state = load_checkpoint(saved)
            flow_time, wall_seconds = saved_flow_time(state, config.dt()), float(state["wall_seconds"])
            duration = max(duration, RunConfig.from_toml(state["config_toml"]).run.duration)
            if flow_time > 0:
                remaining = wall_seconds / flow_time * max(duration - flow_time, 0.0)
        if name in failed:
            state = "failed"
        elif row is not None and _recorded(out_dir, name, config, spec.max_extensions):
            state = "done"
        elif _held(f"{run_path}.lock"):
            state = "running"
        elif saved.exists():
            state = "interrupted"
        else:
            state = "pending" if row is None else "to lengthen"
        if state not in ("running", "interrupted"):  # a failed run's checkpoint has no time left to run
            remaining = math.nan
        status.append({"name": name, "state": state, "flow_time": float(flow_time), "duration": float(duration),
                       "wall_seconds": float(wall_seconds), "remaining_seconds": float(remaining),
                       "slip_number": row["slip_number"] if row else math.nan})
    return status


def _held(lock_path):
    """Whether a process holds the run lock at ``lock_path`` (taken and released at once when free)."""
    if not Path(lock_path).exists():
        return False
    with exclusive(lock_path, wait=False) as acquired:
        return not acquired


class _executor:
    """Context manager giving ``(submit, as_completed)`` on local processes or Dask."""

    def __init__(self, jobs, scheduler):
        self.jobs, self.scheduler = jobs, scheduler

    def __enter__(self):
        if self.scheduler:
            try:
                from dask.distributed import Client, as_completed as dask_completed
            except ImportError:
                raise ValueError("scheduler given but dask.distributed is not installed: "
                                 "pip install 'granular_slip[campaign]'") from None
            self._client = Client(self.scheduler)
            # pure=False: a resubmitted run is a new task, not a cached result
            return (lambda fn, *args: self._client.submit(fn, *args, pure=False)), dask_completed
        self._pool = ProcessPoolExecutor(max_workers=self.jobs)
        return self._pool.submit, as_completed

    def __exit__(self, *exc):
        if self.scheduler:
            self._client.close()
        else:
            self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)
        return False
