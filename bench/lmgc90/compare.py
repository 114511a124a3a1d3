"""Reduce granular_slip run files and LMGC90 runs (run_lmgc90.py) to one side-by-side table.

    python bench/lmgc90/compare.py [LABEL=]SOURCE... [--window START:END ...] [--json OUT.json]

A SOURCE ending in ``.h5`` is a complete granular_slip run file, one ending in ``.npz`` the output
of run_lmgc90.py or run_granular_slip.py. Both are turned into the same objects, a time series of the package's names and
units and a list of `granular_slip.frame.Frame` (the LMGC90 snapshots with their contacts), and
every number is then measured by the same code, the package's own: the window's frames and series
go through `granular_slip.chute_run.summarize` (`granular_slip.sampling.WallSlip` and `Profiles`:
v_slip, v_rolling, v_sliding, gamma_dot_w over the slab centres 1.5-3.5 d, mu_w as the base's
tangential over normal traction of every step), and the Bagnold reading of the slip number is
`granular_slip.analysis.conventions.wall_reading` under
``Convention("Bagnold at the wall", "Bagnold at the wall")``. The mean omega of the grains touching
the base is taken over the same (grain, frame) samples as WallSlip's v_slip (bodies with a base
contact of positive normal impulse); WallSlip reports only its rolling part -omega d / 2.

Windows are flow times after the tilt, ``START:END`` in seconds (default: the last 3 s of the
shortest source). A window uses the frames of its samples when the source keeps one of each (the
final averaging window), else every frame inside it (the snapshots every ``run.snapshot_interval``). Cost: Gauss-Seidel sweeps per step over
the window (the package's series hold the mean of each sampling interval); ms per step over the
window for LMGC90, over the whole run (deposit included) for the package, whose run file records
only the run's total wall time.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from granular_slip.analysis.conventions import Convention, wall_reading
from granular_slip.chute_run import summarize, window_indices
from granular_slip.config import RunConfig
from granular_slip.frame import Frame
from granular_slip.io.runfile import RunFileError, load_run

BAGNOLD = Convention("Bagnold at the wall", "Bagnold at the wall")
#: (key, label, format) of the table's rows.
ROWS = (
    ("mean_velocity", "mean vx [m/s]", "{:.4f}"),
    ("velocity_drift", "  relative drift of mean vx over the window", "{:.3f}"),
    ("steady", "  steady (the package's verdict)", "{}"),
    ("v_slip", "v_slip [m/s]", "{:.4f}"),
    ("omega_base", "ω of base grains [rad/s]", "{:.2f}"),
    ("gamma_dot_wall", "γ̇_w [1/s]", "{:.2f}"),
    ("mu_w", "μ_w", "{:.4f}"),
    ("rolling_over_sliding", "v_rolling/v_sliding", "{:.3f}"),
    ("slip_number", "slip number v_slip/(γ̇_w d)", "{:.3f}"),
    ("slip_number_sem", "  ± (batch means)", "{:.3f}"),
    ("slip_number_bagnold", "slip number, Bagnold at the wall", "{:.3f}"),
    ("wall_sliding_fraction", "base contacts at the Coulomb limit", "{:.3f}"),
    ("wall_points_per_grain", "base contact points per grain", "{:.3f}"),
    ("sweeps_per_step", "sweeps per step", "{:.1f}"),
    ("unconverged_steps", "steps unconverged (at the sweep cap)", "{:d}"),
    ("ms_per_step", "ms per step", "{:.2f}"),
)


class Source:
    """One engine's run as the package's objects: config, frames (the first at the tilt), series, cost."""

    def __init__(self, label, config, frames, series, bed_height, cost, n_steps, settings):
        self.label, self.config, self.frames, self.series = label, config, frames, series
        self.bed_height, self.cost, self.n_steps, self.settings = bed_height, cost, n_steps, settings

    @property
    def duration(self):
        """The flow run [s]: its steps times the time step."""
        return self.n_steps * self.config.dt()


def package_source(label, path):
    """A complete granular_slip run file."""
    run = load_run(path)
    if run.provenance.get("status") != "complete":
        raise ValueError(f"{path}: not a complete run (status {run.provenance.get('status')!r})")
    config = run.config
    series = {name: np.asarray(values) for name, values in run.series.items()}
    provenance = run.provenance
    per_step_ms = 1e3 * provenance["wall_time_s"] / provenance["steps"]

    def cost(start, end):
        inside = (series["time"] > start + 1e-9) & (series["time"] <= end + 1e-9)
        return {"sweeps_per_step": float(np.mean(series["iterations_mean"][inside])),
                "unconverged_steps": int(np.sum(series["unconverged_steps"][inside])),
                "ms_per_step": per_step_ms}

    return Source(label, config, list(run.frames), series, provenance["bed_height_m"], cost,
                  round(config.run.duration / config.dt()),
                  {"engine": "granular_slip", "dt": config.dt(), **config.to_dict()["solver"],
                   "run_id": run.run_id, "steps": provenance["steps"], "wall_time_s": provenance["wall_time_s"]})


def lmgc90_source(label, path):
    """An output archive of run_lmgc90.py (or run_granular_slip.py), its snapshots as Frames."""
    data = np.load(path, allow_pickle=False)
    config = RunConfig.from_toml(str(data["config_toml"]))
    settings = json.loads(str(data["settings"]))
    dt, length = settings["dt"], float(data["periodic_length"])
    offsets = data["snapshot_contact_offsets"]
    shared = {name: data[name] for name in ("masses", "inertias", "diameters", "vertex_offsets", "local_vertices")}
    # each item of an archive is read from disk on every access: read each once
    snapshots = {name: data[f"snapshot_{name}"] for name in ("positions", "angles", "velocities", "omegas")}
    contacts = {name: data[f"contact_{name}"] for name in ("bodies", "points", "normals", "impulses", "arms")}
    frames = []
    for k, time in enumerate(data["snapshot_time"]):
        part = slice(offsets[k], offsets[k + 1])
        frames.append(Frame(
            time=float(time), dt=dt, **{name: values[k] for name, values in snapshots.items()}, **shared,
            wall_points=np.array([[0.0, 0.0]]), wall_normals=np.array([[0.0, 1.0]]), periodic_length=length,
            **{f"contact_{name}": values[part] for name, values in contacts.items()}))
    force = data["series_base_force"]
    # the package's base stresses: the base's normal and tangential (along (-1, 0)) traction per length
    series = {"time": data["series_time"], "mean_velocity": data["series_mean_velocity"],
              "kinetic_energy": data["series_kinetic_energy"],
              "base_normal_stress": force[:, 1] / length, "base_shear_stress": -force[:, 0] / length}
    step_time = dt * np.arange(1, data["step_sweeps"].shape[0] + 1)
    sweeps, converged, seconds = data["step_sweeps"], data["step_converged"], data["step_seconds"]

    def cost(start, end):
        inside = (step_time > start + 1e-9) & (step_time <= end + 1e-9)
        return {"sweeps_per_step": float(np.mean(sweeps[inside])),
                "unconverged_steps": int(np.count_nonzero(converged[inside] == 0)),
                "ms_per_step": 1e3 * float(np.mean(seconds[inside]))}

    return Source(label, config, frames, series, float(data["bed_height"]), cost, int(sweeps.shape[0]),
                  {"engine": "LMGC90", **settings, "setup_check": json.loads(str(data["check"])),
                   "deposit_run_id": str(data["run_id"]), "steps": int(sweeps.shape[0]),
                   "wall_time_s": float(np.sum(seconds))})


def base_grain_omega(frames):
    """Mean omega [rad/s] over the (grain, frame) samples of grains with a pressing base contact."""
    total, count = 0.0, 0
    for frame in frames:
        pressing = (frame.contact_bodies[:, 0] == -1) & (frame.contact_impulses[:, 0] > 0)
        grains = np.unique(frame.contact_bodies[pressing, 1])
        total += float(frame.omegas[grains].sum())
        count += grains.shape[0]
    return total / count if count else math.nan


def window_frames(frames, settings, start, end):
    """The frames of the flow window (start, end] [s]: those of the samples when the source keeps a
    frame of every sample in it (the package's own averaging window), else every frame in it."""
    dt, tilt = settings.dt(), frames[0].time
    every = max(1, round(settings.run.sampling_interval / dt))
    low, high = round(start / dt), round(end / dt)
    kept = {round((frame.time - tilt) / dt) for frame in frames}
    covered = set(range((low // every + 1) * every, high + 1, every)) <= kept
    return [frames[k] for k in window_indices(frames, tilt, settings, samples_only=covered)]


def measure(source, start, end):
    """The table's quantities of one source over the flow window (start, end] [s]."""
    data = source.config.to_dict()
    settings = RunConfig.from_dict({**data, "run": {**data["run"], "duration": end, "averaging_window": end - start}})
    window = window_frames(source.frames, settings, start, end)
    kept = source.series["time"] <= end * (1 + 1e-12)
    series = {name: values[kept] for name, values in source.series.items()}
    cost = source.cost(start, end)
    n_steps = round((end - start) / settings.dt())
    summary = summarize(settings, series, window, source.bed_height, True, cost["ms_per_step"] * 1e-3 * n_steps,
                        {"steps": n_steps, "unconverged_steps": cost["unconverged_steps"],
                         "iterations_mean": cost["sweeps_per_step"]})
    profiles = summary["_profiles"]
    profile = {"y": profiles.y, "velocity": np.asarray(profiles.velocity), "omega": np.asarray(profiles.omega),
               "solid_fraction": np.asarray(profiles.solid_fraction), "sxy_over_syy": np.asarray(profiles.sxy_over_syy)}
    bagnold = wall_reading(summary, profile, BAGNOLD)
    result = {key: float(summary[key]) for key in ("mean_velocity", "v_slip", "v_sliding", "v_rolling",
                                                     "gamma_dot_wall", "mu_w", "slip_number", "slip_number_sem",
                                                     "wall_sliding_fraction", "wall_points_per_grain",
                                                     "inertial_number_wall", "flow_rate")}
    result.update({"velocity_drift": float(summary["velocity_drift"]), "steady": bool(summary["steady"]),
                   "omega_base": base_grain_omega(window),
                   "rolling_over_sliding": summary["v_rolling"] / summary["v_sliding"],
                   "slip_number_bagnold": bagnold.slip_number, "v_slip_bagnold": bagnold.v_slip,
                   "gamma_dot_bagnold": bagnold.shear_rate, "window_frames": len(window),
                   "unconverged_steps": cost["unconverged_steps"],
                   "sweeps_per_step": cost["sweeps_per_step"], "ms_per_step": cost["ms_per_step"]})
    return result


def load(spec):
    label, _, path = spec.rpartition("=")
    path = Path(path)
    if path.suffix == ".h5":
        return package_source(label or f"granular_slip {path.stem}", path)
    if path.suffix == ".npz":
        return lmgc90_source(label or f"LMGC90 {path.stem}", path)
    raise ValueError(f"{spec}: a source ends in .h5 (granular_slip) or .npz (run_lmgc90.py)")


def window_spec(text):
    start, _, end = text.partition(":")
    try:
        start, end = float(start), float(end)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a window is START:END in seconds, got {text!r}") from None
    if not 0 <= start < end:
        raise argparse.ArgumentTypeError(f"a window needs 0 <= START < END, got {text!r}")
    return start, end


def table(labels, results):
    """Markdown table: one row per quantity, one column per source."""
    lines = ["| quantity | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for key, name, form in ROWS:
        lines.append(f"| {name} | " + " | ".join(form.format(r[key]) for r in results) + " |")
    return "\n".join(lines)


def _finite(value):
    """``value`` with every NaN float replaced by None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+", help="[LABEL=]RUN.h5 or [LABEL=]LMGC90.npz")
    parser.add_argument("--window", type=window_spec, action="append",
                        help="START:END flow time [s]; repeatable (default: the last 3 s of the shortest source)")
    parser.add_argument("--json", type=Path, help="write the numbers to this JSON file")
    args = parser.parse_args(argv)
    try:
        sources = [load(spec) for spec in args.sources]
    except (OSError, ValueError, RunFileError) as error:
        sys.exit(f"compare: error: {error}")
    shortest = min(s.duration for s in sources)
    windows = args.window or [(max(0.0, round(shortest - 3.0, 6)), round(shortest, 6))]
    record = {"sources": {s.label: {"path": spec.rpartition("=")[2], **s.settings}
                          for s, spec in zip(sources, args.sources)},
              "windows": {}}
    for start, end in windows:
        late = [s.label for s in sources if s.duration < end - 0.5 * s.config.dt()]
        if late:
            sys.exit(f"compare: error: the window {start:g}-{end:g} s ends after the flow of {', '.join(late)}")
        results = [measure(s, start, end) for s in sources]
        print(f"\nwindow {start:g}-{end:g} s of flow after the tilt "
              f"({', '.join(str(r['window_frames']) for r in results)} frames)\n")
        print(table([s.label for s in sources], results))
        record["windows"][f"{start:g}-{end:g} s"] = {s.label: r for s, r in zip(sources, results)}
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(_finite(record), indent=1) + "\n")


if __name__ == "__main__":
    main()
