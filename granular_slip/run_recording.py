"""What a chute run records during its flow: the time series, the snapshots and the window's frames.

Times are counted from the tilt, and every interval is a whole number of steps
(:func:`step_counts`):

* every ``run.sampling_interval``: one row of the time series (kinetic energy,
  mean velocity, base stresses, solver cost, overlaps). Kinetic energy,
  velocity, contacts and overlaps are those of the sampled step; the base
  stresses and the solver cost are averages over the steps of the interval
  (the base impulses summed over them), so that over any run of samples the
  mean base stresses balance the weight up to the change of momentum;
* every ``run.snapshot_interval``, and every sample inside the final
  ``run.averaging_window``: a snapshot (a Frame) for the run file;
* with ``run.contact_stress = "every_step"``, the contact stress sums of every
  step whose sampling interval ends in the window: each window frame keeps the
  mean of its interval beside it.
"""
import numpy as np

from granular_slip.config import ConfigError
from granular_slip.io.runfile import load_run
from granular_slip.sampling.profiles import contact_stress_sums

#: The steady-state verdict fits lines through the window's samples: it needs at least this many.
MIN_WINDOW_SAMPLES = 3

SERIES_UNITS = {
    "time": "s",
    "kinetic_energy": "J/m",
    "mean_velocity": "m/s",
    "base_normal_stress": "Pa",
    "base_shear_stress": "Pa",
    "iterations_mean": "1",
    "iterations_max": "1",
    "unconverged_steps": "1",
    "n_contacts": "1",
    "mean_overlap": "m",
    "max_overlap": "m",
}


def step_counts(config):
    """The [run] intervals of ``config`` in time steps."""
    run, dt = config.run, config.dt()
    return {"sample_every": max(1, round(run.sampling_interval / dt)),
            "snapshot_every": max(1, round(run.snapshot_interval / dt)),
            "flow_steps": round(run.duration / dt), "window_steps": round(run.averaging_window / dt),
            "settle_steps": round(run.settle_duration / dt),
            "launch_steps": round(config.chute.launch_duration / dt) if config.chute.launched else 0}


def window_indices(frames, tilt_time, config, *, samples_only=True):
    """Indices of the frames of the final averaging window (those of the samples, or with
    ``samples_only`` False every frame in it), the flow starting at ``tilt_time`` and ending at
    ``config.run.duration``."""
    dt, steps = config.dt(), step_counts(config)
    start, end = (steps["flow_steps"] - steps["window_steps"]) * dt, steps["flow_steps"] * dt
    return [k for k, f in enumerate(frames) if start * (1 + 1e-12) < f.time - tilt_time <= end * (1 + 1e-12)
            and (not samples_only or round((f.time - tilt_time) / dt) % steps["sample_every"] == 0)]


def window_frames(frames, tilt_time, config, *, samples_only=True):
    """The frames of the final averaging window (see :func:`window_indices`)."""
    return [frames[k] for k in window_indices(frames, tilt_time, config, samples_only=samples_only)]


def window_stress(frames, frame_stress, tilt_time, config):
    """The every-step contact stress sums beside the window's frames, or None when
    ``config.run.contact_stress`` is not "every_step".

    Raises
    ------
    ValueError
        If a frame of the window has none (its steps were not coarse-grained).
    """
    if config.run.contact_stress != "every_step":
        return None
    window = window_indices(frames, tilt_time, config)
    missing = [frames[k].time - tilt_time for k in window if frame_stress[k] is None]
    if missing:
        raise ValueError(f"run.contact_stress = 'every_step': {len(missing)} frames of the window (from "
                         f"{min(missing):.6g} s) have no every-step contact stress")
    return [frame_stress[k] for k in window]


class FlowRecording:
    """The record of a run's flow, taken step by step (cadence in the module docstring).

    Parameters
    ----------
    config : RunConfig

    Attributes
    ----------
    series : dict of str to list of float
        One list per name of :data:`SERIES_UNITS`, a value per sample.
    frames : list of Frame
        The tilt's frame, then the snapshots and the window's samples.
    frame_stress : list of (ndarray of shape (n_slabs, 4) or None)
        Beside each frame: the mean contact stress sums of its sampling interval, or None.
    frames_dropped : int
        Snapshots left behind when the run was carried (:mod:`granular_slip.carry`).

    Raises
    ------
    ConfigError
        When run.averaging_window holds fewer than :data:`MIN_WINDOW_SAMPLES` samples.
    """

    def __init__(self, config):
        run = config.run
        steps = step_counts(config)
        self.config = config
        self.sample_every, self.snapshot_every = steps["sample_every"], steps["snapshot_every"]
        self.flow_steps, self.window_steps = steps["flow_steps"], steps["window_steps"]
        if self.window_steps // self.sample_every < MIN_WINDOW_SAMPLES:
            raise ConfigError(
                f"run.averaging_window = {run.averaging_window!r} is out of range: must hold at least "
                f"{MIN_WINDOW_SAMPLES} samples of run.sampling_interval = {run.sampling_interval!r} s")
        self.every_step_stress = run.contact_stress == "every_step"
        self.series = {name: [] for name in SERIES_UNITS}
        self.frames = []
        self.frame_stress = []
        self.frames_dropped = 0
        self._interval = []  # per step of the sampling interval: iterations, converged, base impulses
        self._stress_sum = np.zeros((0, 4))
        self._stress_steps = 0

    def start(self, frame):
        """Keep the frame of the tilt, where the flow's time starts."""
        self.frames.append(frame)
        self.frame_stress.append(None)

    def record(self, sim, report, flow_step):
        """Record the step ``sim`` just took, ``flow_step`` steps after the tilt.

        Parameters
        ----------
        sim : Simulation
        report : SolveReport
            The step's solver report.
        flow_step : int
        """
        base = sim.contacts.bodies[:, 0] < 0
        impulses = sim.impulses[base]
        self._interval.append((report.iterations, report.converged,
                               float(np.sum(impulses[:, 0])), float(np.sum(impulses[:, 1]))))
        if flow_step % self.sample_every == 0:
            self._sample(sim, flow_step)
        in_window = flow_step > self.flow_steps - self.window_steps
        window_sample = in_window and flow_step % self.sample_every == 0
        if self.every_step_stress and self._closes_in_window(flow_step):
            self._add_step_stress(sim)
        if flow_step % self.snapshot_every == 0 or window_sample:
            self.frames.append(sim.frame())
            self.frame_stress.append(self._take_interval_stress() if self.every_step_stress and window_sample
                                     else None)

    def _closes_in_window(self, flow_step):
        """Whether the sample that ends this step's sampling interval is a frame of the window."""
        closing = -(-flow_step // self.sample_every) * self.sample_every
        return self.flow_steps - self.window_steps < closing <= self.flow_steps

    def _add_step_stress(self, sim):
        """Add this step's contact stress sums to those of the current sampling interval."""
        sums = contact_stress_sums(sim.frame(), self.config.run.slab_width * self.config.particles.diameter)
        if sums.shape[0] > self._stress_sum.shape[0]:
            self._stress_sum = np.vstack([self._stress_sum, np.zeros((sums.shape[0] - self._stress_sum.shape[0], 4))])
        self._stress_sum[: sums.shape[0]] += sums
        self._stress_steps += 1

    def _take_interval_stress(self):
        """The mean contact stress sums per step of the sampling interval just ended; starts the next."""
        mean = self._stress_sum / self._stress_steps
        self._stress_sum, self._stress_steps = np.zeros((0, 4)), 0
        return mean

    def _sample(self, sim, flow_step):
        contacts = sim.contacts
        length = self.config.chute.length * self.config.particles.diameter
        interval = np.array(self._interval, dtype=np.float64)
        self._interval = []
        duration = interval.shape[0] * sim.dt
        # base tangent is (-1, 0): shear = sum r_t / (T L) is the traction resisting flow along +x
        normal = float(np.sum(interval[:, 2])) / (duration * length)
        shear = float(np.sum(interval[:, 3])) / (duration * length)
        overlap = np.maximum(-contacts.gaps, 0.0)
        iterations = interval[:, 0]
        unconverged = int(np.count_nonzero(interval[:, 1] == 0))
        row = {
            "time": flow_step * sim.dt,
            "kinetic_energy": sim.kinetic_energy(),
            "mean_velocity": float(sim.masses @ sim.velocities[:, 0] / sim.masses.sum()),
            "base_normal_stress": normal,
            "base_shear_stress": shear,
            "iterations_mean": float(iterations.mean()),
            "iterations_max": float(iterations.max()),
            "unconverged_steps": float(unconverged),
            "n_contacts": float(contacts.n_contacts),
            "mean_overlap": float(overlap.mean()) if overlap.size else 0.0,
            "max_overlap": float(overlap.max()) if overlap.size else 0.0,
        }
        for name, value in row.items():
            self.series[name].append(value)

    def window_frames(self, tilt_time):
        """Frames sampled in the final averaging window, the flow starting at ``tilt_time`` [s]."""
        return window_frames(self.frames, tilt_time, self.config)

    def window_stress(self, tilt_time):
        """The every-step contact stress sums of the window's frames, or None (:func:`window_stress`)."""
        return window_stress(self.frames, self.frame_stress, tilt_time, self.config)

    def series_arrays(self):
        """The series for the run file: name to (float64 array, units)."""
        return {name: (np.asarray(values, dtype=np.float64), SERIES_UNITS[name])
                for name, values in self.series.items()}

    def state(self):
        """The record's part of a checkpoint or end state (the frames by their count: they are in the
        run file)."""
        state = {
            "n_frames": len(self.frames),
            "interval": np.array(self._interval, dtype=np.float64).reshape(-1, 4),
            "stress_sum": self._stress_sum,
            "stress_steps": self._stress_steps,
            "frames_dropped": self.frames_dropped,
        }
        state.update({f"series_{k}": np.asarray(v, dtype=np.float64) for k, v in self.series.items()})
        return state

    def restore(self, state, path):
        """Continue from the record of :meth:`state` in ``state``, its frames read from the run file
        ``path``."""
        self._interval = [(int(it), bool(ok), float(normal), float(shear))
                          for it, ok, normal, shear in state["interval"]]
        self.series = {name: list(state[f"series_{name}"]) for name in SERIES_UNITS}
        run = load_run(path) if state["n_frames"] else None
        self.frames = list(run.frames[: state["n_frames"]]) if run else []
        self.frame_stress = list(run.contact_stress[: state["n_frames"]]) if run else []
        if "stress_sum" in state:  # states saved before every-step contact stress have none under way
            self._stress_sum, self._stress_steps = np.asarray(state["stress_sum"]), int(state["stress_steps"])
        self.frames_dropped = int(state.get("frames_dropped", 0))  # states saved before carrying have none
