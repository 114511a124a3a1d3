"""The command line: ``granular-slip run | summary | windows | slim | vtk | profiles | campaign | carry | fit | replicas | hstop | predict``.

::

    granular-slip run CONFIG.toml -o RUN.h5 [--preset fast|default|accurate] [--resume] [--progress | --no-progress]
    granular-slip summary RUN.h5 [--json]
    granular-slip windows RUN.h5 [--window SECONDS] [--every SECONDS] [-o WINDOWS.csv]
    granular-slip slim RUN.h5 -o SMALL.h5 [--force]
    granular-slip vtk RUN.h5 -o DIR [--png]
    granular-slip profiles RUN.h5 -o FIGURE.png
    granular-slip campaign {paper,quick,quick-replicas} [--jobs N | --scheduler ADDRESS] [--data DIR] [--only NAME ...] [--status]
    granular-slip carry {pack,unpack} PRESET [--data DIR]
    granular-slip fit [--preset NAME] [--reading package|letter] [--data DIR] [--json | -o FIT.json]
    granular-slip replicas PRESET [PRESET ...] [--data DIR] [-o REPLICAS.json]
    granular-slip hstop ANGLE [ANGLE ...] [--jobs N] [--data DIR] [--max-bisections N] [--low H] [--high H]
                        [--launch-angle DEG [--launch-duration S]]
    granular-slip predict --angle DEG --height H --mu-pw M [--grain elongated|regular] [--preset NAME] [--data DIR] [--json]

Exit codes: 0 on success; 1 when a run file is incomplete (status "running")
and the command needs a complete one, or when the simulation fails; 2 on bad
input (unreadable or invalid configuration, missing, corrupt or foreign run
file or checkpoint, unwritable output, bad arguments), reported as one line
``granular-slip: error: <message>`` on stderr; 130 on SIGINT and 143 on SIGTERM
(128 + the signal's number): a run stops at the next step boundary, writes its
checkpoint and says in one line where it is and how to resume. Every output
file is written atomically, so a failed command leaves none behind.
"""
import argparse
import json
import math
import sys
from pathlib import Path

from granular_slip import SimulationError, __version__
from granular_slip.chute_run import ChuteRun, RunInterrupted, checkpoint_path, end_state_path
from granular_slip.campaign import PRESETS
from granular_slip.config import ConfigError, RunConfig, load_config
from granular_slip.io.atomic import atomic_write
from granular_slip.io.runfile import load_run
from granular_slip.presets import SOLVER_PRESETS, with_solver_preset
from granular_slip.io.vtk import export_vtk, render_png
from granular_slip.profile_figure import write_profiles_figure
from granular_slip.report import format_report, json_ready, run_report
from granular_slip.sampling import band_floor

PROG = "granular-slip"
#: File name of the picture of the last frame written by ``vtk --png``.
LAST_FRAME_PNG = "last.png"
#: The readings of ``fit --reading``, the default first: granular_slip.analysis.readings.READINGS, named
#: here so that the parser does not import the analysis.
FIT_READINGS = ("package", "letter")
#: The grains of ``predict``: granular_slip.continuum.query.GRAINS, named here for the same reason.
PREDICT_GRAINS = ("elongated", "regular")
#: The preset whose continuum ``predict`` reads by default: the letter's conventions (data/README.md).
PREDICT_PRESET = "letter-vertex-gaps"


class CommandError(Exception):
    """A failure reported as one line on stderr with the given exit code."""

    def __init__(self, message, exit_code):
        super().__init__(message)
        self.exit_code = exit_code


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line, like every other error."""

    def error(self, message):
        raise CommandError(f"{message} (see {self.prog} --help)", 2)


def _incomplete(run):
    report = run_report(run)
    return CommandError(
        f"{run.path}: the run is incomplete (status {report['status']!r}, flow time "
        f"{report['flow_time']:g} s of {report['duration']:g} s): resume it with "
        f"'{PROG} run CONFIG -o {run.path} --resume'", 1)


def _output_file(path):
    """``path`` as a Path whose directory exists, else a CommandError."""
    path = Path(path)
    if path.is_dir():
        raise CommandError(f"{path}: is a directory, expected a file name", 2)
    if path.parent.exists() and not path.parent.is_dir():
        raise CommandError(f"{path}: {path.parent} is not a directory", 2)
    if not path.parent.is_dir():
        raise CommandError(f"{path}: directory {path.parent} does not exist", 2)
    return path


def run_config(config_path, output, *, resume, progress, preset=None):
    """Run a chute configuration file to completion and write its run file.

    Parameters
    ----------
    config_path : str or os.PathLike
        The TOML configuration.
    output : str or os.PathLike
        The run file; its checkpoint is ``<output>.checkpoint``.
    resume : bool
        Continue from the checkpoint, or lengthen a complete run from its end state
        ``<output>.end_state``; one of them must exist.
    progress : bool or None
        Show a progress bar; None shows it only on a terminal.
    preset : str, optional
        A key of `granular_slip.presets.SOLVER_PRESETS`: replaces the file's
        time step, theta, tolerance, sweep cap and Anderson extrapolation.

    Returns
    -------
    granular_slip.io.runfile.Run
        The run file just written.

    Raises
    ------
    CommandError
        On a missing output directory, ``resume`` without a checkpoint or end state, or a run
        stopped by SIGINT or SIGTERM (exit code 128 + the signal's number, the message saying
        how to resume).
    OSError
        On an output directory where no file can be created, before the deposit.
    granular_slip.config.ConfigError, granular_slip.io.checkpoint.CheckpointError, ValueError
        On an invalid configuration or checkpoint.
    """
    config = load_config(config_path)
    if preset is not None:
        config = with_solver_preset(config, preset)
    output = _output_file(output)
    if resume and not (checkpoint_path(output).exists() or end_state_path(output).exists()):
        raise CommandError(f"{checkpoint_path(output)}: no checkpoint (nor end state) to resume from; "
                           "run without --resume to start over", 2)
    try:
        chute_run = ChuteRun(config, output, resume=resume)
    except ConfigError as exc:  # a check of the whole run, after those of the sections
        raise ConfigError(f"{config_path}: {exc}") from None
    try:
        chute_run.execute(progress=progress)
    except RunInterrupted as exc:
        again = f"{PROG} run {config_path} -o {output} --resume" + ("" if preset is None else f" --preset {preset}")
        raise CommandError(f"{exc}; resume with '{again}'", 128 + exc.signum) from None
    return load_run(output)


def export_run(run, directory, *, png):
    """Export every snapshot of a run as VTK, and optionally a picture of the last one.

    Returns
    -------
    list of pathlib.Path
        The ``.pvd`` collection, then the PNG if written.
    """
    directory = Path(directory)
    written = [export_vtk(run.frames, directory)]
    if png:
        render_png(run.frames[-1], directory / LAST_FRAME_PNG)
        written.append(directory / LAST_FRAME_PNG)
    return written


def _run(args):
    run = run_config(args.config, args.output, resume=args.resume, progress=args.progress, preset=args.preset)
    print(format_report(run_report(run)))
    print(f"run file: {run.path}")


def _summary(args):
    run = load_run(args.run)
    report = run_report(run)
    if args.json:
        print(json.dumps(json_ready(report), allow_nan=False))
    elif run.wall is None:
        raise _incomplete(run)
    else:
        print(format_report(report))


#: Columns of ``windows``: the window's end [s], then summary values (units: chute_run.WALL_UNITS).
WINDOW_COLUMNS = ("window_end", "mean_velocity", "velocity_drift", "steady", "v_slip", "gamma_dot_wall",
                  "slip_number", "slip_number_sem", "mu_w", "inertial_number_wall", "flow_rate")


def _windows(args):
    from granular_slip.campaign import write_rows
    from granular_slip.chute_run import window_covered, window_summaries
    from granular_slip.config import RunConfig

    run = load_run(args.run)
    if run.wall is None:
        raise _incomplete(run)
    config = RunConfig.from_toml(run.config_toml)
    if not (args.window > 0 and args.every > 0):
        raise CommandError(f"--window and --every must be > 0 [s], got {args.window!r} and {args.every!r}", 2)
    # ends every --every seconds back from the run's end, as far as the frames hold every sample
    # (the last window alone when even it is not covered: window_summaries says why)
    ends = [config.run.duration]
    while window_covered(run, config, args.window, ends[0] - args.every):
        ends.insert(0, ends[0] - args.every)
    rows = [{key: summary[key] for key in WINDOW_COLUMNS}
            for summary in window_summaries(config, args.run, args.window, ends)]
    if args.output:
        write_rows(_output_file(args.output), rows, WINDOW_COLUMNS, order="window_end")
        print(f"wrote {args.output}")
    print(" ".join(f"{column:>14s}" for column in WINDOW_COLUMNS))
    for row in rows:
        print(" ".join(f"{row[column]!s:>14s}" if isinstance(row[column], bool) else f"{row[column]:14.6g}"
                       for column in WINDOW_COLUMNS))


def _slim(args):
    from granular_slip.slim import slim_copy

    source = Path(args.run)
    try:
        copy = slim_copy(source, _output_file(args.output), force=args.force)
    except FileExistsError as exc:
        raise CommandError(f"{exc.filename}: exists; --force replaces it", 2) from None
    before, after = source.stat().st_size, copy.path.stat().st_size
    print(f"wrote {copy.path}: {copy.frames_kept} of {copy.frames_kept + copy.frames_left_out} frames, "
          f"{after / 1e6:.3g} MB of {before / 1e6:.3g} MB ({1 - after / before:.0%} smaller)")
    for path in copy.states:
        print(f"wrote {path}")


def _vtk(args):
    run = load_run(args.run)
    for path in export_run(run, args.output, png=args.png):
        print(f"wrote {path}")


def _profiles(args):
    run = load_run(args.run)
    output = _output_file(args.output)
    if run.profiles is None:
        raise _incomplete(run)
    write_profiles_figure(run, output)
    print(f"wrote {output}")


def _list_presets():
    from granular_slip.campaign import PRESET_GROUPS, PRESETS, preset_configs

    width = max(map(len, PRESETS))
    for group, title in PRESET_GROUPS.items():
        print(f"{group}: {title}")
        for name, spec in PRESETS.items():
            if spec.group == group:
                print(f"  {name:<{width}}  {len(preset_configs(name)):>3} runs  {spec.description}")


def _campaign(args):
    from granular_slip.campaign import RUN_STATES, campaign_status, expected_cost, run_campaign

    if args.list:
        _list_presets()
        return
    if args.preset is None:
        raise CommandError("campaign: give a preset (granular-slip campaign --list names them)", 2)
    if args.status:
        status = campaign_status(args.preset, root=args.data)
        width = max(len(entry["name"]) for entry in status)
        print(f"{'run':<{width}}  {'state':<11}  flow time [s]  of [s]  wall [h]  left [h]  slip number")
        for entry in status:
            print(f"{entry['name']:<{width}}  {entry['state']:<11}  {entry['flow_time']:>13.3f}  "
                  f"{entry['duration']:>6.3g}  {entry['wall_seconds'] / 3600:>8.2f}  "
                  f"{entry['remaining_seconds'] / 3600:>8.2f}  {entry['slip_number']:.4g}")
        counts = [f"{sum(e['state'] == state for e in status)} {state}" for state in RUN_STATES]
        spent = sum(e["wall_seconds"] for e in status if math.isfinite(e["wall_seconds"])) / 3600
        print(f"campaign {args.preset}: {len(status)} runs: " + ", ".join(counts)
              + f"; {spent:.1f} wall hours so far")
        return
    cost = expected_cost(args.preset, args.data)
    hours = (f"about {cost['core_hours']:.1f} core-hours (from {cost['measured']} finished runs of its numerics)"
             if math.isfinite(cost["core_hours"]) else "no finished run of its numerics to cost them by")
    print(f"campaign {args.preset}: {cost['runs']} runs, {cost['left']} to simulate: {hours}", file=sys.stderr)
    done = run_campaign(args.preset, root=args.data, jobs=args.jobs, scheduler=args.scheduler,
                        progress=args.progress, only=args.only)
    print(f"campaign {args.preset}: {len(done)} runs completed; results in {Path(args.data) / 'processed' / args.preset}")


def _attribution(args):
    from granular_slip.analysis.attribution import DECISION, build, transient_table, write_table

    data = Path(args.data)
    out = data / DECISION.parent if args.output is None else Path(args.output)
    decision = build(data / "processed", out, n_bootstrap=args.bootstrap)
    for shape, fit in sorted(decision["fits"].items()):
        print(f"{shape}: A = {fit['A']:.3g} [{fit['A_low']:.3g}, {fit['A_high']:.3g}], B = {fit['B']:.3g} "
              f"[{fit['B_low']:.3g}, {fit['B_high']:.3g}] ({fit['n_points']} of {fit['n_runs']} runs)")
    print(f"chosen reading: {decision['chosen']['label']}")
    if args.transient:
        table = transient_table(data)
        if not table:
            raise CommandError(f"attribution --transient: no complete run file of the studies in {data / 'runs'}", 1)
        write_table(out / "transient.csv", table)
    print(f"wrote {out}")


def _carry(args):
    from granular_slip.carry import pack, unpack

    runs, carried = Path(args.data) / "runs" / args.preset, Path(args.data) / "carry" / args.preset
    if args.action == "pack":
        for name, (kept, dropped) in pack(runs, carried).items():
            print(f"{name}: packed into {carried} ({kept} frames kept, {dropped} snapshots dropped)")
    else:
        for name, outcome in unpack(carried, runs).items():
            print(f"{name}: {outcome}")


def _write_json(path, table):
    """Write ``table`` as indented JSON, atomically."""
    with atomic_write(path) as temporary:
        Path(temporary).write_text(json.dumps(json_ready(table), allow_nan=False, indent=1) + "\n")


def _fit(args):
    from granular_slip.analysis.readings import reading_table

    table = reading_table(args.data, args.preset, args.reading)
    if not table:
        raise CommandError(f"no processed runs in {Path(args.data) / 'processed' / args.preset / 'runs.csv'}: "
                           f"run 'granular-slip campaign {args.preset}' first", 2)
    if args.output:
        _write_json(args.output, table)
        print(f"fit ({args.reading} reading) written to {args.output}")
        return
    if args.json:
        print(json.dumps(json_ready(table), allow_nan=False))
        return
    print(f"reading: {args.reading} ({next(iter(table.values()))['reading_label']})")
    points = "steady, flowing runs" if args.reading == "package" else "steady, flowing runs of positive reading"
    for group, entry in table.items():
        if entry["A"] is None:
            print(f"{group:18s} no fit ({entry['n_points']} {points}; 3 needed)")
        else:
            print(f"{group:18s} A = {entry['A']:.3g} [{entry['A_ci'][0]:.3g}, {entry['A_ci'][1]:.3g}]  "
                  f"B = {entry['B']:.3g} [{entry['B_ci'][0]:.3g}, {entry['B_ci'][1]:.3g}]  "
                  f"({entry['n_points']} runs)")


def _replicas(args):
    from granular_slip.analysis.replicas import replica_table

    missing = [p for p in args.presets if not (Path(args.data) / "processed" / p / "runs.csv").exists()]
    if missing:
        raise CommandError(f"presets: no processed runs of {', '.join(missing)} in {Path(args.data) / 'processed'}: "
                           f"run 'granular-slip campaign {missing[0]}' first", 2)
    table = replica_table(args.data, args.presets)
    if args.output:
        _write_json(args.output, table)
        print(f"replica fits written to {args.output}")
        return
    for shape, entry in table.items():
        seeds = ", ".join(f"seed {e['seed']}: " + ("no fit" if e["A"] is None else f"A {e['A']:.3g}, B {e['B']:.3g}")
                          for e in entry["fits"])
        print(f"{shape:10s} {seeds}")
        if entry["A_interval"] is not None:
            print(f"{'':10s} {entry['confidence']:.0%} interval of one more realisation: "
                  f"A [{entry['A_interval'][0]:.3g}, {entry['A_interval'][1]:.3g}], "
                  f"B [{entry['B_interval'][0]:.3g}, {entry['B_interval'][1]:.3g}]")


def _hstop(args):
    from granular_slip.analysis.hstop import HIGH, LAUNCH, LOW, MAX_BISECTIONS, hstop_directory, run_hstop_campaign

    if args.launch_angle is None and args.launch_duration is not None:
        raise CommandError("hstop: --launch-duration needs --launch-angle", 2)
    duration = LAUNCH[1] if args.launch_duration is None else args.launch_duration
    launch = None if args.launch_angle is None else (args.launch_angle, duration)
    run_hstop_campaign(args.angles, root=args.data, launch=launch, jobs=args.jobs, progress=args.progress,
                       low=LOW if args.low is None else args.low, high=HIGH if args.high is None else args.high,
                       max_bisections=MAX_BISECTIONS if args.max_bisections is None else args.max_bisections)
    print(f"h_stop written to {Path(args.data) / 'processed' / hstop_directory(launch)}")


def _predict(args):
    if not 0 < args.mu_pw < math.inf:
        raise CommandError(f"--mu-pw = {args.mu_pw!r} is out of range: must be finite and > 0", 2)
    floor = band_floor(RunConfig.from_dict(PRESETS[args.preset].base).run.slab_width)
    if not floor <= args.height < math.inf:
        raise CommandError(f"--height = {args.height!r} is out of range: must be finite and >= {floor:g} (the bed "
                           "height H / d of a run, chute.height: granular_slip.sampling.band_floor of its slabs)", 2)
    from granular_slip.continuum.predictions import continuum_path, read_continuum
    from granular_slip.continuum.query import angle_range, chute_prediction, format_prediction, grain_group

    path = continuum_path(args.data, args.preset)
    if not path.exists():
        raise CommandError(f"--preset {args.preset}: no {path}: make it with "
                           f"'python -m granular_slip.continuum {args.preset}' (make continuum)", 2)
    table = read_continuum(args.data, args.preset)
    group = grain_group(table, args.preset, args.grain)
    entry = table["in_sample"]["groups"][group]
    low, high = angle_range(entry)
    if not low < args.angle < high:
        raise CommandError(f"--angle = {args.angle!r} is out of range: must lie in ({low:.4g}, {high:.4g}) degrees, "
                           f"atan μ_s < θ < atan μ_2{' with φ(I) > 0' if entry['rheology']['phi_trend'] else ''} of "
                           f"the {group} rheology of preset {args.preset}", 2)
    result = chute_prediction(args.data, args.preset, args.grain, args.angle, args.height, args.mu_pw)
    if args.json:
        print(json.dumps(json_ready(result), allow_nan=False))
    else:
        print(format_prediction(result))


def build_parser():
    """The argument parser of ``granular-slip``."""
    parser = _Parser(prog=PROG, description="2D contact dynamics of polygons on an inclined chute.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

    run = commands.add_parser("run", help="run a chute configuration, write its run file, print the summary")
    run.add_argument("config", metavar="CONFIG", help="the TOML configuration")
    run.add_argument("-o", "--output", required=True, metavar="RUN.h5", help="the run file to write")
    run.add_argument("--resume", action="store_true", help="continue from RUN.h5.checkpoint, or lengthen a complete run from RUN.h5.end_state")
    run.add_argument("--preset", choices=tuple(SOLVER_PRESETS),
                     help="solver preset replacing the file's dt, theta, tolerance, sweep cap and "
                          "extrapolation (measured cost and error: bench/RESULTS.md)")
    run.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                     help="show a progress bar (default: only on a terminal)")
    run.set_defaults(handler=_run)

    summary = commands.add_parser("summary", help="print the summary of a run file")
    summary.add_argument("run", metavar="RUN.h5")
    summary.add_argument("--json", action="store_true",
                         help="print one JSON object (also for an incomplete run, with its status)")
    summary.set_defaults(handler=_summary)

    windows = commands.add_parser("windows", help="summarize windows ending every few seconds of a complete run: "
                                                  "have its window averages converged in time?")
    windows.add_argument("run", metavar="RUN.h5")
    windows.add_argument("--window", type=float, default=3.0, help="window duration [s] (default 3)")
    windows.add_argument("--every", type=float, default=1.0, help="time between window ends [s] (default 1)")
    windows.add_argument("-o", "--output", metavar="WINDOWS.csv", help="also write the table as CSV (atomically)")
    windows.set_defaults(handler=_windows)

    slim = commands.add_parser(
        "slim", help="copy a run file with only the frames its results read, resumable: to share or archive long runs",
        description="Copy a run file with only the frames its results read (the tilt and the averaging windows), "
                    "its checkpoint or end state beside it: the copy resumes and lengthens bit for bit, and "
                    "summary and windows print what they print of the original. For sharing or archiving long "
                    "runs; vtk and the transient read fewer snapshots from it.")
    slim.add_argument("run", metavar="RUN.h5")
    slim.add_argument("-o", "--output", required=True, metavar="SMALL.h5",
                      help="the slim run file (with SMALL.h5.checkpoint or SMALL.h5.end_state when RUN.h5 has one)")
    slim.add_argument("--force", action="store_true", help="replace SMALL.h5 and its checkpoint or end state")
    slim.set_defaults(handler=_slim)

    vtk = commands.add_parser("vtk", help="export the snapshots as VTK (.vtu + .pvd) for ParaView")
    vtk.add_argument("run", metavar="RUN.h5")
    vtk.add_argument("-o", "--output", required=True, metavar="DIR", help="directory, created if missing")
    vtk.add_argument("--png", action="store_true", help=f"also write DIR/{LAST_FRAME_PNG}, the last frame")
    vtk.set_defaults(handler=_vtk)

    profiles = commands.add_parser("profiles", help="plot the profiles of a complete run file")
    profiles.add_argument("run", metavar="RUN.h5")
    profiles.add_argument("-o", "--output", required=True, metavar="FIGURE.png", help="the PNG to write")
    profiles.set_defaults(handler=_profiles)

    campaign = commands.add_parser("campaign", help="run a preset's configurations (resumable)")
    campaign.add_argument("preset", nargs="?", choices=tuple(PRESETS))
    campaign.add_argument("--list", action="store_true", help="list the presets by group, one line each; run nothing")
    campaign.add_argument("--jobs", type=int, default=1, help="local worker processes (default 1)")
    campaign.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler instead")
    campaign.add_argument("--data", default="data", metavar="DIR", help="the data/ directory (default ./data)")
    campaign.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None)
    campaign.add_argument("--only", nargs="+", metavar="NAME",
                          help="run only these runs (file stems in data/configs/PRESET/)")
    campaign.add_argument("--status", action="store_true",
                          help="print where each run stands (done, failed, running, ...), its flow time, the wall "
                               "hours spent and, for a run with a checkpoint in the flow, left at the rate so far "
                               "(deposit included); run nothing")
    campaign.set_defaults(handler=_campaign)

    fit = commands.add_parser("fit", help="fit v_slip/(gamma_dot d) = A (r/(1-r))^B to a campaign's runs")
    fit.add_argument("--preset", default="paper", help="campaign whose processed runs to fit (default paper)")
    fit.add_argument("--reading", choices=FIT_READINGS, default=FIT_READINGS[0],
                     help="the slip number fitted: package, the package's wall measurement (runs.csv: v_slip of the "
                          "base grains, γ̇ over layers 2-4; default), or letter, the decision rule's reading "
                          "(processed/attribution/decision.json: v_slip and γ̇ of the bulk's Bagnold profile at "
                          "the wall, from the runs' profiles)")
    fit.add_argument("--data", default="data", metavar="DIR")
    fit.add_argument("--json", action="store_true", help="print one JSON object")
    fit.add_argument("-o", "--output", metavar="FIT.json", help="write the JSON object to this file (atomically)")
    fit.set_defaults(handler=_fit)

    replicas = commands.add_parser("replicas", help="fit each deposit seed of realisations of one campaign, and their spread")
    replicas.add_argument("presets", nargs="+", choices=("quick", "quick-replicas"), metavar="PRESET",
                          help="campaigns that are realisations of the same runs (quick, quick-replicas)")
    replicas.add_argument("--data", default="data", metavar="DIR")
    replicas.add_argument("-o", "--output", metavar="REPLICAS.json", help="write the JSON object to this file (atomically)")
    replicas.set_defaults(handler=_replicas)

    attribution = commands.add_parser(
        "attribution", help="the slip law under every reading and simulation setting, scored against the letter's")
    attribution.add_argument("--data", default="data", metavar="DIR", help="the data/ directory (default ./data)")
    attribution.add_argument("-o", "--output", metavar="DIR",
                             help="where to write analysis.csv, simulation.csv, decision.json "
                                  "(default DIR/processed/attribution)")
    attribution.add_argument("--bootstrap", type=int, default=2000, help="bootstrap resamples per fit (default 2000)")
    attribution.add_argument("--transient", action="store_true",
                             help="also read the transient after the tilt from the studies' run files in "
                                  "DIR/runs/ (transient.csv)")
    attribution.set_defaults(handler=_attribution)

    carry = commands.add_parser(
        "carry", help="move a preset's unfinished runs between clones or machines through git",
        description="Move a preset's unfinished runs between clones or machines through git: pack writes slim "
                    "copies of them (see slim) small enough to commit, unpack puts them back to resume.")
    carry.add_argument("action", choices=("pack", "unpack"),
                       help="pack: slim copies of data/runs/PRESET's unfinished runs into data/carry/PRESET; "
                            "unpack: back into data/runs/PRESET, where no run is under way")
    carry.add_argument("preset", choices=tuple(PRESETS))
    carry.add_argument("--data", default="data", metavar="DIR")
    carry.set_defaults(handler=_carry)

    hstop = commands.add_parser("hstop", help="bracket h_stop(theta) by bisection on the bed height")
    hstop.add_argument("angles", nargs="+", type=float, metavar="ANGLE", help="chute angles [deg]")
    hstop.add_argument("--jobs", type=int, default=1)
    hstop.add_argument("--data", default="data", metavar="DIR")
    hstop.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None)
    hstop.add_argument("--max-bisections", type=int, metavar="N",
                       help="midpoints tried at most per angle, each halving the bracket (default: "
                            "analysis.hstop.MAX_BISECTIONS, 5, which the 2 d resolution stops at 4)")
    hstop.add_argument("--low", type=float, metavar="H",
                       help="lower end of the start bracket, H / d (default: analysis.hstop.LOW, 4)")
    hstop.add_argument("--high", type=float, metavar="H",
                       help="upper end of the start bracket, tried first, H / d (default: analysis.hstop.HIGH, 32; "
                            "above a bed found stopped at 32 d: --low 32 --high 48)")
    hstop.add_argument("--launch-angle", type=float, metavar="DEG",
                       help="stopping protocol: set each bed flowing at this angle first [deg]")
    hstop.add_argument("--launch-duration", type=float, metavar="S",
                       help="how long the launch lasts [s] (default: that of analysis.hstop.LAUNCH, 1 s)")
    hstop.set_defaults(handler=_hstop)

    predict = commands.add_parser(
        "predict", help="the steady flow rate and slip velocity of a chute under no-slip, Coulomb and slip-law bases",
        description="The steady flow of a chute from the mu(I) continuum of a preset (granular_slip.continuum): "
                    "flow rate [m²/s] and slip velocity [m/s] under a no-slip base, Coulomb sliding at mu_pw and "
                    "the slip law (letter's and package's readings), with the parameters fitted to the preset's "
                    "runs and the nearest measured run. d, g and rho_p are the preset's base case's.")
    predict.add_argument("--angle", type=float, required=True, metavar="DEG",
                         help="chute angle theta [deg], atan mu_s < theta < atan mu_2 of the grain's rheology")
    predict.add_argument("--height", type=float, required=True, metavar="H",
                         help="bed height H / d, as chute.height configures a run (>= 2 with slabs of 1 d)")
    predict.add_argument("--mu-pw", type=float, required=True, metavar="M", help="particle-wall friction, > 0")
    predict.add_argument("--grain", choices=PREDICT_GRAINS, default=PREDICT_GRAINS[0],
                         help="the pentagons (default elongated: the preset's base elliptic factor, or its only one)")
    predict.add_argument("--preset", choices=tuple(PRESETS), default=PREDICT_PRESET, metavar="PRESET",
                         help=f"campaign whose committed data/processed/PRESET/continuum.json gives the parameters "
                              f"(default {PREDICT_PRESET}: the letter's conventions, which the decision rule of "
                              "data/README.md keeps and whose slip law predicts its runs' flow rates best; paper: the "
                              "package's own)")
    predict.add_argument("--data", default="data", metavar="DIR")
    predict.add_argument("--json", action="store_true", help="print one JSON object")
    predict.set_defaults(handler=_predict)
    return parser


def main(argv=None):
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code.
    """
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help and --version
        return exc.code
    except CommandError as exc:
        return _fail(str(exc), exc.exit_code)
    return guarded(args.handler, args)


def guarded(action, argument):
    """Call ``action(argument)``, reporting its errors as one line on stderr.

    Returns
    -------
    int
        The exit code: 0, or that of the error (see the module docstring).
    """
    try:
        action(argument)
    except CommandError as exc:
        return _fail(str(exc), exc.exit_code)
    except ValueError as exc:  # ConfigError, RunFileError, CheckpointError and validation errors
        return _fail(str(exc), 2)
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return _fail(f"{where}{exc.strerror or exc}", 2)
    except SimulationError as exc:
        return _fail(f"the simulation failed: {exc}", 1)
    except RunInterrupted as exc:  # a run of a campaign or of h_stop: the command resumes it when run again
        return _fail(f"{exc}; the same command resumes it", 128 + exc.signum)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    return 0


def _fail(message, exit_code):
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr)
    return exit_code
