"""The summary of a run file: wall scalars, steady-state verdict and cost.

`run_report` reads it from a :class:`~granular_slip.io.runfile.Run` (the
``wall`` group and the provenance written by
:class:`~granular_slip.chute_run.ChuteRun`); `format_report` lays it out as the
table printed by ``granular-slip run`` and ``granular-slip summary``. An
incomplete run (status "running") has no wall group: its report holds the
status and what is known so far (bodies, bed height, steps, flow time, cost).
"""
import math

#: Rows of the table of a complete run: (key, label, format of the value).
_WALL_ROWS = (
    ("v_slip", "slip velocity v_slip", ".4g"),
    ("gamma_dot_wall", "wall shear rate gamma_dot_w", ".4g"),
    ("mu_w", "wall friction mu_w", ".4f"),
    ("mu_w_over_mu_pw", "mu_w / mu_pw", ".4f"),
    ("slip_number", "slip number v_slip / (gamma_dot_w d)", ".4g"),
    ("inertial_number_wall", "inertial number at the wall I_w", ".4g"),
)
_STEADY_ROWS = (
    ("velocity_drift", "velocity drift", ".3g"),
    ("energy_drift", "energy drift", ".3g"),
    ("momentum_balance_error", "momentum balance error", ".3g"),
)


def run_report(run):
    """The summary of a run file as a flat dict (NaN where a value is undefined).

    Parameters
    ----------
    run : granular_slip.io.runfile.Run

    Returns
    -------
    dict
        ``status`` ("complete", "running" or "unknown"), ``run_id``, ``n_bodies``,
        ``bed_height`` [m], ``bed_height_over_d``, ``steps``, ``unconverged_steps``,
        ``iterations_mean``, ``flow_time`` [s] (simulated time after the tilt),
        ``wall_seconds`` [s], ``wall_seconds_per_simulated_second``, ``steps_per_second``,
        ``n_snapshots``, ``units`` (of the wall values); for a complete run also every
        value of the wall group (``v_slip`` [m/s], ``gamma_dot_wall`` [1/s], ``mu_w``,
        ``mu_pw``, ``slip_number``, ``inertial_number_wall``, ``steady`` and
        ``flowing`` as bool, the three steady-state measures, ...) and ``mu_w_over_mu_pw``.
    """
    config = run.config
    provenance = run.provenance
    diameter = config.particles.diameter
    steps = provenance.get("steps")  # None in files written before ChuteRun recorded it
    wall_seconds = float(provenance.get("wall_time_s", math.nan))
    simulated = steps * config.dt() if steps else math.nan
    bed_height = float(provenance.get("bed_height_m", math.nan))
    time = run.series.get("time")
    report = {
        "status": str(provenance.get("status", "unknown")),
        "run_id": run.run_id,
        "n_bodies": run.frames[0].n_bodies,
        "bed_height": bed_height,
        "bed_height_over_d": bed_height / diameter,
        "steps": steps,
        "unconverged_steps": provenance.get("unconverged_steps"),
        "iterations_mean": float(provenance.get("iterations_mean", math.nan)),
        "flow_time": float(time[-1]) if time is not None and time.size else 0.0,
        "duration": config.run.duration,
        "wall_seconds": wall_seconds,
        "wall_seconds_per_simulated_second": wall_seconds / simulated if simulated > 0 else math.nan,
        "steps_per_second": steps / wall_seconds if steps and wall_seconds > 0 else math.nan,
        "n_snapshots": len(run.frames),
    }
    if run.wall is not None:
        wall = dict(run.wall)
        wall["steady"] = bool(wall["steady"])
        wall["flowing"] = bool(wall["flowing"])
        report.update(wall)
        report["mu_w_over_mu_pw"] = wall["mu_w"] / wall["mu_pw"] if wall["mu_pw"] > 0 else math.nan
    report["units"] = {key.split("/", 1)[1]: units for key, units in run.units.items() if key.startswith("wall/")}
    return report


def json_ready(report):
    """``report`` with NaN and infinities replaced by None, for strict JSON."""
    def clean(value):
        if isinstance(value, dict):
            return {key: clean(item) for key, item in value.items()}
        if isinstance(value, float) and not math.isfinite(value):
            return None
        return value

    return clean(report)


def format_report(report):
    """The human-readable table of a complete run's report (see `run_report`).

    Returns
    -------
    str
        Several lines, no trailing newline.
    """
    units = report["units"]
    lines = [f"run {report['run_id']} ({report['status']})"]
    for key, label, spec in _WALL_ROWS:
        lines.append(_row(label, format(report[key], spec), units.get(key, "1")))
    verdict = "yes" if report["steady"] else "NO"
    lines.append(_row("steady", f"{verdict} ({'flowing' if report['flowing'] else 'not flowing'})", ""))
    for key, label, spec in _STEADY_ROWS:
        lines.append(_row(f"  {label}", format(report[key], spec), "1"))
    lines += [
        _row("bed height H / d", f"{report['bed_height_over_d']:.2f}", "1"),
        _row("bodies N", str(report["n_bodies"]), ""),
        _row("steps", _count(report["steps"]), ""),
        _row("unconverged steps", _count(report["unconverged_steps"]), ""),
        _row("Gauss-Seidel iterations (mean)", f"{report['iterations_mean']:.1f}", "per step"),
        _row("cost", f"{report['wall_seconds_per_simulated_second']:.4g}", "wall s per simulated s"),
        _row("speed", f"{report['steps_per_second']:.0f}", "steps/s"),
    ]
    return "\n".join(lines)


def _count(value):
    return "n/a" if value is None else str(value)


def _row(label, value, units):
    shown = "" if units == "1" else units
    return f"  {label:<38} {value:>12} {shown}".rstrip()
