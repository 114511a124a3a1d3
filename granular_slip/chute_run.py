"""A whole chute run: deposit, tilt, flow, finish with the run file.

With ``chute.launch_angle_deg`` the tilt goes to that angle, and the chute is
set to ``chute.angle_deg`` after ``chute.launch_duration`` (a whole number of
steps, counted from the tilt, as every time below): the bed is observed on its
chute after being set flowing on a steeper one. With ``solver.start_at_tilt =
"cold"`` the flow's first solve starts from zero impulses instead of the
deposit's.

During the flow the run records its time series and snapshots
(:mod:`granular_slip.run_recording`). At the end come profiles and wall
quantities from the window's samples, with the steady-state verdict of
:mod:`granular_slip.analysis.steady`; the wall friction mu_w is the window's
base traction ratio from the series (every step), see :func:`summarize`. The
slip number and every profile carry a batch-means standard error
(``slip_number_sem``, ``<profile>_sem``). The profiles' contact stress averages
the single-step forces of the window's frames, or, with
``run.contact_stress = "every_step"``, the forces of every step: each window
frame then keeps the mean contact stress of its sampling interval beside it.

A complete run file is never run again: resumed, it is summarized anew by the
current analysis (:func:`summarize_run_file`), which is how a campaign records
a run whose row was lost or re-derives rows after a change of the analysis.

Every ``run.checkpoint_interval`` steps the run file is rewritten atomically
(status "running") and a checkpoint ``RUN.h5.checkpoint`` beside it holds the
engine state; ``resume=True`` continues from it bit for bit. SIGINT or SIGTERM
(:data:`STOP_SIGNALS`) stops the run at the next step boundary: it writes the
checkpoint there and raises :class:`RunInterrupted`. When the run completes, the
checkpoint gives way to its end state ``RUN.h5.end_state`` (the same record at
the last step). A run can be lengthened: resumed with a
configuration whose run.duration and run.averaging_window alone are larger (its
run.contact_stress, which only observes, may change too), the trajectory
continues bit for bit from the checkpoint of an interrupted run or from the end
state of a complete one, provided the new window starts after that state. A run
that starts afresh removes the end state of an earlier run at its path. Besides
`collect_provenance`'s record, the run file's provenance holds ``status``
("running" or "complete"), ``bed_height_m``, ``settled_at_rest`` and the solver
cost of the steps so far: ``steps``, ``unconverged_steps``, ``iterations_mean``.
"""
import math
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from granular_slip.analysis.steady import steady_state
from granular_slip.chute import MAX_SETTLE_FACTOR, at_rest, chute_simulation, tilted_gravity
from granular_slip.config import RunConfig
from granular_slip.io.atomic import check_writable
from granular_slip.io.checkpoint import load_checkpoint, save_checkpoint
from granular_slip.io.runfile import RunFileError, collect_provenance, load_run, read_run_header, write_run
from granular_slip.run_recording import FlowRecording, step_counts, window_frames, window_indices, window_stress
from granular_slip.sampling import Profiles, SlabGrid, WallSlip, bulk_solid_fraction

#: Keys of [run] a lengthened run may change (see ChuteRun._check_extension): its flow and window,
#: and how its new window's contact stress is averaged, which only observes the flow.
EXTENDABLE_KEYS = ("duration", "averaging_window", "contact_stress")
#: Signals that stop a run at the next step boundary, its checkpoint written (:class:`RunInterrupted`).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class RunInterrupted(Exception):
    """A run stopped by a signal of :data:`STOP_SIGNALS` at a step boundary, its checkpoint written.

    Attributes
    ----------
    signum : int
        The signal.
    checkpoint : pathlib.Path
        The checkpoint, from which ``ChuteRun(..., resume=True)`` continues bit for bit.
    step : int
        The steps done.
    """

    def __init__(self, signum, checkpoint, step):
        super().__init__(signum, checkpoint, step)  # the arguments, so that it pickles across processes
        self.signum, self.checkpoint, self.step = signum, Path(checkpoint), step

    def __str__(self):
        return (f"interrupted by {signal.Signals(self.signum).name} at step {self.step}: "
                f"checkpoint written to {self.checkpoint}")


@contextmanager
def _stop_requests():
    """Within the block, :data:`STOP_SIGNALS` only append their number to the yielded list (so that
    no step is cut short); the former handlers come back after it. Outside the main thread, where
    Python delivers no signal, the list stays empty and the handlers are left alone."""
    received = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return
    previous = {signum: signal.signal(signum, lambda signum, frame: received.append(signum))
                for signum in STOP_SIGNALS}
    try:
        yield received
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)


def _recorded(name, doc):
    """A read-only attribute of a ChuteRun that is its recording's ``name``."""
    return property(lambda run: getattr(run.recording, name), doc=doc)


class ChuteRun:
    """One chute run from a :class:`~granular_slip.config.RunConfig`.

    Parameters
    ----------
    config : RunConfig
    path : str or os.PathLike
        The run file to write (HDF5).
    resume : bool
        Continue from ``path``'s checkpoint if there is one, else from its end state if there is
        one (a complete run, lengthened or summarized again).

    Attributes
    ----------
    recording : FlowRecording
        What the flow records (:mod:`granular_slip.run_recording`). ``series``, ``frames``,
        ``frame_stress``, ``frames_dropped`` and the sampling cadence (``sample_every``,
        ``snapshot_every``, ``window_steps``, ``every_step_stress``) are read from it.
    """

    def __init__(self, config, path, *, resume=False):
        self.config = config
        self.path = Path(path)
        self.checkpoint_path = checkpoint_path(self.path)
        steps = step_counts(config)
        self.flow_steps, self.settle_steps, self.launch_steps = (steps["flow_steps"], steps["settle_steps"],
                                                                 steps["launch_steps"])
        self.recording = FlowRecording(config)
        check_writable(self.path)  # before the deposit, not at its first checkpoint
        self.sim = chute_simulation(config)
        self.phase = "settle"
        self.tilt_step = None
        self.bed_height = math.nan
        self.settled_at_rest = False
        self.wall_seconds = 0.0
        self.restored_from = None
        if resume:
            saved = next((p for p in (self.checkpoint_path, end_state_path(self.path)) if p.exists()), None)
            if saved is not None:
                self._restore(saved)

    # ------------------------------------------------------------ recording
    series = _recorded("series", "dict of str to list of float: The time series so far, a value per sample.")
    frames = _recorded("frames", "list of Frame: The tilt's frame, then the snapshots and the window's samples.")
    frame_stress = _recorded("frame_stress", "list: Beside each frame, its interval's mean contact stress, or None.")
    frames_dropped = _recorded("frames_dropped", "int: Snapshots left behind when the run was carried.")
    sample_every = _recorded("sample_every", "int: Steps between samples.")
    snapshot_every = _recorded("snapshot_every", "int: Steps between snapshots.")
    window_steps = _recorded("window_steps", "int: Steps of the averaging window.")
    every_step_stress = _recorded("every_step_stress", "bool: The window's contact stress averages every step.")

    # ----------------------------------------------------------------- loop
    @property
    def total_steps_estimate(self):
        return self.settle_steps + self.flow_steps

    def execute(self, progress=None):
        """Run to the end and write the run file; returns the summary dict.

        Parameters
        ----------
        progress : bool or None
            Show a progress bar; None shows it only on a terminal.

        Raises
        ------
        RunInterrupted
            On SIGINT or SIGTERM during the steps (in the main thread): the checkpoint is written at
            the step boundary after the signal.
        """
        sim = self.sim
        if self.restored_from is None:  # a new run: an earlier run's end state no longer matches the file
            end_state_path(self.path).unlink(missing_ok=True)
        started = time.perf_counter()
        show = sys.stderr.isatty() if progress is None else progress
        bar = tqdm(total=self.total_steps_estimate, initial=sim.step_count, disable=not show,
                   mininterval=1.0, unit="step", dynamic_ncols=True)
        last_tick, last_steps = time.perf_counter(), sim.step_count
        with _stop_requests() as stop:
            while not self._done() and not stop:
                report = sim.step()
                self._after_step(report)
                bar.update(1)
                if sim.step_count % 50 == 0 and show:
                    now = time.perf_counter()
                    rate = (sim.step_count - last_steps) / max(now - last_tick, 1e-9)
                    last_tick, last_steps = now, sim.step_count
                    bar.set_postfix_str(f"{self.phase} t={sim.time:.4f}s {rate:.0f} steps/s "
                                        f"contacts={sim.contacts.n_contacts} it={report.iterations}")
                if sim.step_count % self.config.run.checkpoint_interval == 0:
                    self.wall_seconds += time.perf_counter() - started
                    started = time.perf_counter()
                    self._checkpoint()
            bar.close()
            if stop:
                self.wall_seconds += time.perf_counter() - started
                self._checkpoint()
                raise RunInterrupted(stop[0], self.checkpoint_path, sim.step_count)
        self.wall_seconds += time.perf_counter() - started
        summary = self._finish()
        save_checkpoint(end_state_path(self.path), self._state())
        self.checkpoint_path.unlink(missing_ok=True)
        return summary

    def _done(self):
        return self.phase == "flow" and self.sim.step_count - self.tilt_step >= self.flow_steps

    def _after_step(self, report):
        if self.phase == "settle":
            self._deposit()
        else:
            self._flow(report)

    def _deposit(self):
        """After a step of the deposit: tilt once the bed is at rest (checked every 100 steps from
        run.settle_duration on), or after MAX_SETTLE_FACTOR times run.settle_duration."""
        sim = self.sim
        long_enough = sim.step_count >= self.settle_steps
        rest = long_enough and sim.step_count % 100 == 0 and at_rest(sim)
        if rest or sim.step_count >= MAX_SETTLE_FACTOR * self.settle_steps:
            self.settled_at_rest = bool(rest)
            self._tilt()

    def _tilt(self):
        sim = self.sim
        profiles = Profiles(self._grid(), self.config.particles.density).accumulate(sim.frame())
        self.bed_height = bed_height_from_profile(profiles)
        chute = self.config.chute
        sim.set_gravity(tilted_gravity(chute.launch_angle_deg if chute.launched else chute.angle_deg, chute.gravity))
        if self.config.solver.start_at_tilt == "cold":
            sim.solver.forget()
        self.phase = "flow"
        self.tilt_step = sim.step_count
        self.recording.start(sim.frame())

    def _grid(self):
        d = self.config.particles.diameter
        top = float(np.max(self.sim.positions[:, 1])) + 2 * d
        return SlabGrid(self.config.run.slab_width * d, top)

    def _flow(self, report):
        """After a step of the flow: end the launch on its last step, record the step."""
        flow_step = self.sim.step_count - self.tilt_step
        if flow_step == self.launch_steps:  # the launch is over: the chute goes to its angle
            self.sim.set_gravity(tilted_gravity(self.config.chute.angle_deg, self.config.chute.gravity))
        self.recording.record(self.sim, report, flow_step)

    # ------------------------------------------------------------- results
    def window_frames(self):
        """Frames sampled in the final averaging window."""
        return self.recording.window_frames(self.tilt_step * self.sim.dt)

    def window_stress(self):
        """The every-step contact stress sums of the window's frames, or None (see :func:`summarize`)."""
        return self.recording.window_stress(self.tilt_step * self.sim.dt)

    def _finish(self):
        window = self.window_frames()
        summary = summarize(self.config, {n: np.asarray(v) for n, v in self.series.items()}, window,
                            self.bed_height, self.settled_at_rest, self.wall_seconds, self._cost(),
                            contact_sums=self.window_stress())
        profiles, wall = results_tables(summary)
        self._write("complete", profiles, wall)
        return summary

    def _cost(self):
        statistics = self.sim.statistics
        return {"steps": statistics.n_steps, "unconverged_steps": statistics.n_unconverged,
                "iterations_mean": float(np.mean(statistics.iterations)) if statistics.n_steps else 0.0}

    def _write(self, status, profiles=None, wall=None):
        provenance = collect_provenance(seed=self.config.run.seed, wall_time_s=self.wall_seconds)
        provenance.update({"status": status, "bed_height_m": self.bed_height,
                           "settled_at_rest": int(self.settled_at_rest), **self._cost()})
        if self.frames_dropped:
            provenance["carried_frames_dropped"] = self.frames_dropped
        write_run(self.path, config_toml=self.config.to_toml(), run_id=self.config.run_id(),
                  provenance=provenance, frames=self.frames or [self.sim.frame()],
                  series=self.recording.series_arrays(), profiles=profiles, wall=wall,
                  contact_stress=self.frame_stress if self.frames else None)

    # ---------------------------------------------------------- checkpoint
    def _checkpoint(self):
        if self.frames:
            self._write("running")
        save_checkpoint(self.checkpoint_path, self._state())

    def _state(self):
        """The record of a checkpoint or end state: the engine, the run's phase and its recording."""
        state = {f"sim_{k}": v for k, v in self.sim.checkpoint().items()}
        state.update({
            "phase": self.phase,
            "tilt_step": -1 if self.tilt_step is None else self.tilt_step,
            "bed_height": self.bed_height,
            "settled_at_rest": self.settled_at_rest,
            "wall_seconds": self.wall_seconds,
            "config_toml": self.config.to_toml(),
        })
        state.update(self.recording.state())
        return state

    def _restore(self, saved):
        """Continue from the checkpoint or end state at ``saved``."""
        state = load_checkpoint(saved)
        if state["config_toml"] != self.config.to_toml():
            self._check_extension(RunConfig.from_toml(state["config_toml"]), state, saved)
        self.sim.restore({k[4:]: v for k, v in state.items() if k.startswith("sim_")})
        self.phase = state["phase"]
        self.tilt_step = None if state["tilt_step"] < 0 else state["tilt_step"]
        self.bed_height = state["bed_height"]
        self.settled_at_rest = state["settled_at_rest"]
        self.wall_seconds = state["wall_seconds"]
        self.recording.restore(state, self.path)
        self.restored_from = Path(saved)

    def _check_extension(self, config, state, saved):
        """Accept the state at ``saved``, of the run of ``config``, for this longer run: the
        configurations may differ only in :data:`EXTENDABLE_KEYS`, and the new window must start
        after the state (its samples are all still to come)."""
        mine, theirs = self.config.to_dict(), config.to_dict()
        for section in (mine, theirs):
            section["run"] = {k: v for k, v in section["run"].items() if k not in EXTENDABLE_KEYS}
        if mine != theirs:
            raise ValueError(f"{saved}: the saved state belongs to another configuration")
        done = saved_flow_time(state, self.sim.dt)
        window_start = self.config.run.duration - self.config.run.averaging_window
        if window_start < done:
            raise ValueError(
                f"{saved}: cannot extend this run: its saved state is {done:.6g} s into the flow, "
                f"after the start of the new averaging window at {window_start:.6g} s; "
                "run.duration - run.averaging_window must be at least the flow time already done")


def saved_flow_time(state, dt):
    """The flow time of a checkpoint or end state: 0 before the tilt, else the steps since it.

    Parameters
    ----------
    state : mapping
        A record of :func:`granular_slip.io.checkpoint.load_checkpoint` of a chute run.
    dt : float
        The run's time step [s].

    Returns
    -------
    float
        Flow time [s].
    """
    return 0.0 if state["phase"] == "settle" else dt * (state["sim_step_count"] - state["tilt_step"])


def checkpoint_path(path):
    """The checkpoint ``<path>.checkpoint`` beside the run file ``path``."""
    return Path(str(path) + ".checkpoint")


def lengthened(config, seconds):
    """``config`` with its flow ``seconds`` longer (run.duration), all else unchanged: the same
    run continued, averaged over its last window (:func:`resume_point` finds where it continues).

    Parameters
    ----------
    config : RunConfig
    seconds : float
        Added flow time [s] >= 0.

    Returns
    -------
    RunConfig
    """
    return replace(config, run=replace(config.run, duration=config.run.duration + seconds))


def resume_point(chain, path):
    """Index in ``chain`` (a configuration and its lengthenings, shortest first) of the one the run
    at ``path`` continues: that of its checkpoint, else of its end state, else of its complete file
    (made before end states were kept), else 0; None when its checkpoint or end state belongs to
    another configuration (an earlier version of the protocol: the run starts over).

    Parameters
    ----------
    chain : sequence of RunConfig
    path : path
        The run file.

    Returns
    -------
    int or None
    """
    for saved in (checkpoint_path(path), end_state_path(path)):
        if saved.exists():
            toml = load_checkpoint(saved)["config_toml"]
            return next((k for k, config in enumerate(chain) if config.to_toml() == toml), None)
    try:
        header = read_run_header(path)
    except RunFileError:
        return 0
    if header.provenance.get("status") != "complete":
        return 0
    return next((k for k, config in enumerate(chain) if config.run_id() == header.run_id), 0)


def end_state_path(path):
    """The end state ``<path>.end_state`` of the complete run file ``path`` (a checkpoint at its
    last step, from which the run can be lengthened)."""
    return Path(str(path) + ".end_state")


def bed_height_from_profile(profiles):
    """H = integral of phi dy / phi_bulk [m], phi_bulk the median solid fraction
    of the slabs between 20 % and 60 % of the highest slab holding grains."""
    phi = profiles.solid_fraction
    y = profiles.y
    width = y[1] - y[0] if y.size > 1 else 2 * y[0]
    return float(np.sum(phi) * width / bulk_solid_fraction(y, phi))


def _slip_number(wall, diameter):
    """v_slip / (gamma_dot_w d) of a computed WallSlip (NaN without shear)."""
    return wall.v_slip / (wall.shear_rate * diameter) if wall.shear_rate else math.nan


#: Consecutive batches of the averaging window's frames (equal up to one frame) whose slip numbers
#: and profiles give the standard errors of the window's by batch means (``slip_number_sem``,
#: ``<profile>_sem``).
SLIP_BATCHES = 5


def _batch_error(values):
    """Standard error of the mean of :data:`SLIP_BATCHES` batch values, along axis 0 (NaN where
    a batch is NaN)."""
    return np.std(values, axis=0, ddof=1) / math.sqrt(SLIP_BATCHES)


def _profile_errors(profiles, batches):
    """``<name>_sem`` of every profile but y (see :data:`PROFILE_ERROR_UNITS`): the batch-means
    standard error of each slab's value, an array of the profile's shape (NaN without batches)."""
    errors = {}
    for name in PROFILE_ERROR_UNITS:
        profile = name.removesuffix("_sem")
        errors[name] = (_batch_error(np.stack([np.asarray(getattr(b.profiles, profile)) for b in batches]))
                        if batches else np.full(np.shape(getattr(profiles, profile)), math.nan))
    return errors


def summarize(config, series, window, bed_height, settled_at_rest, wall_seconds, cost, *, contact_sums=None):
    """Wall scalars, steady verdict and cost of a finished run, as a flat dict.

    ``mu_w`` is the base's tangential over normal traction averaged over the window from the
    series (the impulses of every step), not from the window's frames: the frames sample one
    step in ``sampling_interval / dt`` of an intermittent contact force, which scatters mu_w by
    a few percent, and r / (1 - r) with r = mu_w / mu_pw amplifies that by 1 / (1 - r).
    ``slip_number_sem`` is the standard error of the slip number by batch means: the window's
    frames are split into :data:`SLIP_BATCHES` consecutive batches, and the standard deviation of
    their slip numbers is divided by sqrt(SLIP_BATCHES), which holds when batches are uncorrelated
    (NaN for a window of fewer frames than batches). ``_profile_sem`` holds the same error of each
    profile, slab by slab: the profile stresses average single-step contact forces of the frames
    (one step in ``sampling_interval / dt``), whose sampling error this is.
    ``cost`` holds ``steps``, ``unconverged_steps`` and ``iterations_mean``. ``contact_sums``
    (one array per window frame, ``run.contact_stress = "every_step"``) replaces the frames' own
    contact stress in the profiles with the mean over each frame's sampling interval; the slabs
    then reach at least as high as those sums.
    """
    d, g = config.particles.diameter, config.chute.gravity
    n_bodies = window[0].n_bodies if window else 0
    mass = float(window[0].masses.sum()) if window else math.nan
    verdict = steady_state(series["time"], series["mean_velocity"], series["kinetic_energy"],
                           series["base_shear_stress"], series["base_normal_stress"],
                           window=config.run.averaging_window,
                           tan_theta=math.tan(math.radians(config.chute.angle_deg)),
                           velocity_scale=math.sqrt(g * d), energy_scale=mass * g * d)
    summary = {"run_id": config.run_id(), "duration": config.run.duration, "n_bodies": n_bodies, "bed_height": bed_height,
               "bed_height_over_d": bed_height / d, "settled_at_rest": settled_at_rest,
               **verdict.to_dict()}
    width = config.run.slab_width * d
    top = max(float(np.max(f.positions[:, 1])) for f in window) + 2 * d
    grid = SlabGrid(width, max(top, width * max((len(sums) for sums in contact_sums), default=0))
                    if contact_sums is not None else top)
    wall = WallSlip(grid, config.particles.density, friction=config.base.friction).compute(window, contact_sums)
    profiles = wall.profiles
    batches = ([WallSlip(grid, config.particles.density).compute(
                    window[part[0]:part[-1] + 1], None if contact_sums is None else contact_sums[part[0]:part[-1] + 1])
                for part in np.array_split(np.arange(len(window)), SLIP_BATCHES)]
               if len(window) >= SLIP_BATCHES else [])
    batch_slip = [_slip_number(b, d) for b in batches]
    summary.update({
        "v_slip": wall.v_slip, "v_sliding": wall.v_sliding, "v_rolling": wall.v_rolling,
        "gamma_dot_wall": wall.shear_rate, "mu_w": verdict.traction_ratio, "mu_pw": config.base.friction,
        "pressure_wall": wall.pressure, "inertial_number_wall": wall.inertial_number,
        "wall_sliding_fraction": wall.sliding_fraction, "wall_points_per_grain": wall.points_per_grain,
        "slip_number": _slip_number(wall, d),
        "slip_number_sem": float(_batch_error(batch_slip)) if batches else math.nan,
        "flow_rate": profiles.flow_rate, "flow_rate_no_slip": profiles.flow_rate_no_slip(wall.v_slip),
        "mean_velocity": float(np.mean(series["mean_velocity"][series["time"] >= series["time"][-1]
                                                               - config.run.averaging_window])),
        "tan_theta": math.tan(math.radians(config.chute.angle_deg)),
        "wall_seconds": wall_seconds,
        "steps": int(cost["steps"]),
        "unconverged_steps": int(cost["unconverged_steps"]),
        "iterations_mean": float(cost["iterations_mean"]),
        "wall_seconds_per_simulated_second": wall_seconds / (cost["steps"] * config.dt()),
    })
    summary["_profiles"] = profiles
    summary["_profile_sem"] = _profile_errors(profiles, batches)
    return summary


PROFILE_UNITS = {
    "y": "m", "solid_fraction": "1", "velocity": "m/s", "omega": "rad/s", "granular_temperature": "m^2/s^2",
    "stress": "Pa", "pressure": "Pa", "shear_stress": "Pa", "mu_star": "1", "sxy_over_syy": "1",
    "sxy_over_syx": "1", "syy_over_sxx": "1", "shear_rate": "1/s", "inertial_number": "1",
}
#: The batch-means standard error of every profile but y, in its units (see :func:`summarize`).
PROFILE_ERROR_UNITS = {f"{name}_sem": units for name, units in PROFILE_UNITS.items() if name != "y"}
WALL_UNITS = {
    "v_slip": "m/s", "v_sliding": "m/s", "v_rolling": "m/s", "gamma_dot_wall": "1/s", "mu_w": "1", "mu_pw": "1",
    "pressure_wall": "Pa", "inertial_number_wall": "1", "slip_number": "1", "slip_number_sem": "1",
    "flow_rate": "m^2/s",
    "flow_rate_no_slip": "m^2/s", "mean_velocity": "m/s", "tan_theta": "1", "bed_height": "m",
    "steady": "1", "flowing": "1", "velocity_drift": "1", "energy_drift": "1", "momentum_balance_error": "1",
    "wall_sliding_fraction": "1", "wall_points_per_grain": "1",
}


def results_tables(summary):
    """(profiles, wall) dicts of (value, units) for the run file."""
    profiles = summary["_profiles"]
    table = {name: (np.asarray(getattr(profiles, name)), units) for name, units in PROFILE_UNITS.items()}
    table.update({name: (summary["_profile_sem"][name], units) for name, units in PROFILE_ERROR_UNITS.items()})
    wall = {name: (float(summary[name]), units) for name, units in WALL_UNITS.items()}
    return table, wall


def summarize_run_file(config, path):
    """The summary of a complete run file of ``config``, derived again by the current analysis.

    The window's frames and the series are read back from the file, the profiles and wall
    values recomputed and written into it (atomically; its provenance keeps the run's record
    and gains ``summarized_by``, the commit of this analysis).

    Parameters
    ----------
    config : RunConfig
    path : path
        The run file.

    Returns
    -------
    dict
        As :func:`summarize`.

    Raises
    ------
    RunFileError
        If the file is missing or unreadable; ValueError if it is not a complete run of ``config``.
    """
    return _summarize_again(config, _load_complete(path, config))


def complete_run(path, config):
    """The run file at ``path`` if it is a complete run of ``config``, else None (also when
    it is missing or unreadable).

    Returns
    -------
    Run or None
    """
    try:
        run = load_run(path)
    except RunFileError:
        return None
    return run if _completes(run, config) else None


def _completes(run, config):
    return run.run_id == config.run_id() and run.provenance.get("status") == "complete"


def _load_complete(path, config):
    """The complete run file of ``config`` at ``path``; RunFileError or ValueError otherwise."""
    run = load_run(path)
    if not _completes(run, config):
        raise ValueError(f"{path}: not a complete run of run_id {config.run_id()} "
                         f"(run_id {run.run_id}, status {run.provenance.get('status')!r})")
    return run


def _summarize_loaded(config, run, series, *, samples_only=True):
    """:func:`summarize` of a loaded run's ``series`` over the window of ``config``, with its
    recorded bed height, deposit verdict and cost (from its sample frames, or with ``samples_only``
    False from every frame in the window, whose stresses are then the frames' own contact forces)."""
    provenance = run.provenance
    cost = {key: provenance[key] for key in ("steps", "unconverged_steps", "iterations_mean")}
    tilt_time = run.frames[0].time
    window = window_frames(run.frames, tilt_time, config, samples_only=samples_only)
    return summarize(config, series, window, provenance["bed_height_m"],
                     bool(provenance["settled_at_rest"]), provenance["wall_time_s"], cost,
                     contact_sums=window_stress(run.frames, run.contact_stress, tilt_time, config)
                     if samples_only else None)


def _summarize_again(config, run):
    """:func:`summarize_run_file` of a loaded complete run."""
    path, provenance = run.path, run.provenance
    summary = _summarize_loaded(config, run, {name: np.asarray(values) for name, values in run.series.items()})
    profiles, wall = results_tables(summary)
    record = {**provenance, "summarized_by": collect_provenance(seed=config.run.seed, wall_time_s=0.0)["git_commit"]}
    series = {name: (np.asarray(values), run.units[f"series/{name}"]) for name, values in run.series.items()}
    write_run(path, config_toml=run.config_toml, run_id=run.run_id, provenance=record, frames=list(run.frames),
              series=series, profiles=profiles, wall=wall, contact_stress=run.contact_stress)
    return summary


def _sample_steps(run, config):
    """The flow steps of a run file's frames that are samples (multiples of the sampling interval)."""
    dt, every = config.dt(), step_counts(config)["sample_every"]
    steps = {round((frame.time - run.frames[0].time) / dt) for frame in run.frames}
    return {step for step in steps if step % every == 0}


def window_covered(run, config, window, end):
    """Whether a run file holds a frame of every sample of the window ``(end - window, end]``
    (flow times [s]): its own averaging window, and for a lengthened run those of its shorter runs.

    Parameters
    ----------
    run : Run
        A loaded run file (its first frame is the tilt).
    config : RunConfig
        Its configuration.
    window, end : float
        [s].

    Returns
    -------
    bool
    """
    dt, every = config.dt(), step_counts(config)["sample_every"]
    low, high = round((end - window) / dt), round(end / dt)
    if low < 0 or high > round(config.run.duration / dt):
        return False
    samples = _sample_steps(run, config)
    return all(step in samples for step in range((low // every + 1) * every, high + 1, every))


def _sampled_spans(run, config):
    """The flow-time intervals [s] of two or more consecutive sample frames, as text for a message."""
    dt, every = config.dt(), step_counts(config)["sample_every"]
    samples = sorted(_sample_steps(run, config))
    spans, first = [], samples[0]
    for before, step in zip(samples, samples[1:] + [None]):
        if step != before + every:
            if before > first:
                spans.append(f"[{first * dt:.6g}, {before * dt:.6g}]")
            first = step
    return ", ".join(spans) or "none"


def window_summaries(config, path, window, ends, *, every_sample=True):
    """Summaries of the windows ``[end - window, end]`` of a complete run file, each as if the run
    had ended there: whether its window averages have converged in time.

    Each window is summarized by :func:`summarize` from the run's frames inside it and its series
    up to ``end``; the window ending with the run is the run's own summary. The run must keep
    frames of every sample over every window asked for (:func:`window_covered`), unless
    ``every_sample`` is False: a window is then summarized from every frame it holds, the samples
    inside the run's own averaging window and the snapshots (every ``run.snapshot_interval``)
    before it, which reads the transient after the tilt at a coarser sampling.

    Parameters
    ----------
    config : RunConfig
        The run's configuration.
    path : path
        The complete run file.
    window : float
        Duration of each window [s], > 0.
    ends : sequence of float
        Flow times the windows end at [s], each window covered by the frames (:func:`window_covered`).
    every_sample : bool
        Require a frame of every sample in each window.

    Returns
    -------
    list of dict
        One summary per end, in order (as :func:`summarize`'s, with ``_profiles`` and
        ``_profile_sem``), each with ``window_end`` [s] and ``window_frames``, the frames averaged.

    Raises
    ------
    ValueError
        Not a complete run of ``config``, or a window outside the run's frames.
    """
    if not window > 0:
        raise ValueError(f"window must be > 0 [s], got {window!r}")
    run = _load_complete(path, config)
    series_all = {name: np.asarray(values) for name, values in run.series.items()}
    data = config.to_dict()
    summaries = []
    for end in ends:
        if every_sample and not window_covered(run, config, window, end):
            raise ValueError(f"ends: the window of {window:g} s ending at {end!r} s must lie in the run "
                             f"(0 to {config.run.duration:g} s) where its frames hold every sample: "
                             f"{_sampled_spans(run, config)} s")
        settings = RunConfig.from_dict({**data, "run": {**data["run"], "duration": end, "averaging_window": window}})
        kept = series_all["time"] <= end * (1 + 1e-12)
        frames = len(window_indices(run.frames, run.frames[0].time, settings, samples_only=every_sample))
        if frames == 0:
            raise ValueError(f"ends: the window of {window:g} s ending at {end!r} s holds no frame of the run")
        summary = _summarize_loaded(settings, run, {name: values[kept] for name, values in series_all.items()},
                                    samples_only=every_sample)
        summaries.append({"window_end": float(end), "window_frames": frames, **summary})
    return summaries


def run_chute(config, path, *, resume=False, progress=None):
    """Run a chute config to completion; returns the summary dict (see :func:`summarize`).

    With ``resume``, a complete run file of the same configuration is not run again: its
    summary is derived from it (:func:`summarize_run_file`).
    """
    if resume and not checkpoint_path(path).exists():
        run = complete_run(path, config)
        if run is not None:
            return _summarize_again(config, run)
    return ChuteRun(config, path, resume=resume).execute(progress=progress)
