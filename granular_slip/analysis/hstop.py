"""The h_stop(theta) curve of the letter's Fig. 1: protocol, driver and fit.

Protocol. For each inclination theta, the bed height H (in mean diameters d)
separating beds that flow from beds that stay at rest is bracketed by
bisection:

1. the upper end of the start bracket (default 32 d) is tried first: if it does
   not flow, h_stop(theta) > 32 d and the search ends (bracket [32 d, inf));
2. then the lower end (default 4 d): if it flows, h_stop(theta) < 4 d and the
   search ends (bracket [0, 4 d]);
3. otherwise the midpoint of the bracket is tried and replaces the end with the
   same outcome, until the bracket is narrower than ``resolution`` (2 d) or
   ``max_bisections`` (5) midpoints were tried. From [4 d, 32 d] the
   resolution stops it after 4 midpoints (width 1.75 d): 6 runs per angle.

h_stop is the midpoint of the final bracket; an angle whose bracket stayed open
has none (NaN) and is left out of the fit.

A trial. The bed is built and deposited as in every chute run
(:mod:`granular_slip.chute`: grains dropped normal to the base until at rest,
then gravity tilted to theta), with the letter's parameters of Fig. 1 by
default (:data:`HSTOP_BASE`: elongated pentagons, mu_pw = 0.8,
rho_p = 1000 kg/m^3). After ``run.duration`` seconds of flow (the observation
time) the final :data:`VERDICT_WINDOW` (1 s, half the observation) of its
mass-averaged velocity <v_x>(t) gets one of three verdicts (:func:`flow_verdict`):

* **at rest** (:data:`AT_REST`): <v_x> over the window is at most
  ``0.01 sqrt(g d)``, the threshold of ``flowing`` in
  :mod:`granular_slip.analysis.steady`;
* **flowing** (:data:`FLOWING`): it moves and is not decelerating: the
  least-squares slope a of v_x(t) over the window of duration T satisfies
  ``-a T / <v_x> < 0.05``, the velocity-drift bound of a steady run, and <v_x>
  over the window is not 15 % or more below that over the window before it
  (:data:`WINDOW_LOSS`: a slowing bed may look steady within one window). A bed
  that accelerates (a > 0) flows;
* **slowing** (:data:`SLOWING`): it moves and fails either test.

A slowing bed may come to rest or settle into a slower flow, so it is observed
longer, one window at a time (the run lengthened from its end state, bit for
bit), until it is at rest or flowing or its observation reaches
:data:`MAX_OBSERVATION` (6 s). A bed still slowing then is counted stopped by
the bisection, and a bracket whose lower end it is has a lower end that is not
firm (:attr:`HStopPoint.low_is_firm`). A trial whose bed outruns the
time step (a surface grain would move more than the engine's guard allows in
one step, :class:`~granular_slip.simulation.RunawayVelocity`)
flows: only a fast, accelerating bed does that, as the steepest angles'
thickest beds do within the observation. Two caveats, stated in the
report: a bed that decelerates by less than 5 % per window is counted as
flowing, and the bed starts from rest, so the threshold found is that of a
deposited bed set in motion by the tilt (Pouliquen's h_stop is measured on a
flow that stops; the two differ by the hysteresis between starting and
stopping: the stopping protocol below measures the other).

The stopping protocol. Pouliquen's h_stop is the thickness at which a flow
stops. With a launch (``launch=(angle, duration)``, ``granular-slip hstop
--launch-angle``) every trial is set flowing first: the deposit is tilted to
the launch angle, steeper than theta, and after the launch duration the chute
goes to theta (``chute.launch_angle_deg``, :mod:`granular_slip.chute_run`);
the observation (:data:`OBSERVATION_AFTER_LAUNCH`, 6 s) and its verdict,
over the final :data:`VERDICT_WINDOW_AFTER_LAUNCH` (2 s, a third of the
observation: over 1 s a steady flow's fluctuation read as a stop), follow the
launch, and a bed still slowing is observed up to
:data:`MAX_OBSERVATION_AFTER_LAUNCH` (12 s) after its launch. A trial records the bed's <v_x> over the launch's last
:data:`LAUNCH_SAMPLE` (``launch_velocity``): a bed that was not flowing then
(below ``FLOW_VELOCITY sqrt(g d)``) did not start on the launch, and its "stopped"
says nothing about stopping. A bed that outruns the time step during the launch
ends the search with an error (the launch is too steep or too long for it); after
the launch it flows, as in the start protocol. These trials have their own run
files (the run name carries the launch) and their own output directory,
``processed/hstop_launch<angle>deg<duration>s/``.

The fit. ``tan theta = tan theta1 + (tan theta2 - tan theta1) / (1 + h / L)``
with h = h_stop / d (Pouliquen 1999) is fitted by least squares on tan theta
(scipy ``curve_fit``), h taken as exact; the bracket widths are not propagated.
"""
import csv
import io
import math
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit
from scipy.stats import linregress
from scipy.stats import t as student_t
from tqdm import tqdm

from granular_slip.analysis.steady import VELOCITY_DRIFT
from granular_slip.campaign import exclusive, launch_tag, run_name
from granular_slip.chute_run import ChuteRun, complete_run, lengthened, resume_point
from granular_slip.config import RunConfig
from granular_slip.io.atomic import atomic_write
from granular_slip.presets import SOLVER_PRESETS
from granular_slip.simulation import RunawayVelocity

#: Start bracket of the bisection on H / d, the bracket width and midpoint count that stop it.
LOW, HIGH, RESOLUTION, MAX_BISECTIONS = 4.0, 32.0, 2.0, 5
#: A bed flows when <v_x> exceeds this fraction of sqrt(g d) ...
FLOW_VELOCITY = 0.01
#: ... and its relative velocity loss over the window, -a T / <v_x>, is below this.
DECELERATION = VELOCITY_DRIFT
#: ... and <v_x> over the window is not below <v_x> over the window before it by this fraction or more.
#: Within one window a bed slowing from seconds of flow may read as steady for a fluctuation: the
#: 27 deg 19.75 d bed launched at 0.43 m/s ran at 0.16 then 0.11 m/s over two 2 s windows (34 % lost)
#: with a flat slope over the last. Between the two last windows of the launched beds of
#: data/README.md flowing steadily (0.26-0.73 m/s) the loss is -5.8 to +6.1 % (the fluctuation of
#: the 20 d cell), that of the beds slowing 28-34 %: 15 % lies between. Chosen on these trials.
WINDOW_LOSS = 0.15
#: Final part of a trial's velocity series the verdict judges [s]. Half a second judged a bed that
#: sped up from 0.14 to 0.18 m/s over its observation (29 deg, H = 12.75 d) stopped, for a dip of
#: its last 0.3 s; over 1 s a fluctuation of a flowing bed no longer reads as a stop, while a bed
#: on its way to rest (its velocity halves within a second) still does.
VERDICT_WINDOW = 1.0
#: The verdict's window after a launch [s]: a third of the observation. Over 1 s a bed flowing
#: steadily at 0.49-0.51 m/s from 2 to 7 s (28 deg, 25 d) lost 5.7 % and read as stopped. Over 2 s the
#: velocity losses of the eleven launched trials of data/README.md fall in two groups far on either
#: side of DECELERATION (-1.3 to 1.8 %, 10 to 260 %); over 1 s and 3 s beds land within 1-4 points of
#: it (5.7 %, 7.8 %, 8.7 %). Chosen on those trials.
VERDICT_WINDOW_AFTER_LAUNCH = 2.0
#: The three verdicts of a trial (:func:`flow_verdict`).
FLOWING, AT_REST, SLOWING = "flowing", "at rest", "slowing"
#: Longest observation of a bed still slowing, tilted from rest [s]: three times the observation.
#: From rest, 7 of the 46 trials of the first h_stop measurement (data/README.md) were judged stopped
#: under two verdicts while still moving at 0.012-0.15 m/s after 2 s, each the lower end of its angle's bracket.
MAX_OBSERVATION = 6.0
#: Longest observation of a bed still slowing after its launch [s]: twice OBSERVATION_AFTER_LAUNCH.
#: After 6 s the 26 deg 32 d bed was losing about 0.05 m/s per second at 0.15-0.2 m/s, so that it would
#: come to rest within some 4 s more if it kept slowing so. Observed longer, beds near theta1 did not
#: all go on slowing: at 27 deg the 21.5 d bed slowed to 0.09 m/s at 7-9 s of flow (launch included), then sped
#: up to 0.15 m/s at 10 s; at 28 deg the 18 d bed settled at 0.22-0.27 m/s (data/README.md).
MAX_OBSERVATION_AFTER_LAUNCH = 12.0
#: Final part of a launch over which a trial's launch_velocity is averaged [s].
LAUNCH_SAMPLE = 0.1
#: The launch of the stopping protocol as published (``make hstop-from-flow``): 1 s at 30 deg, where
#: beds of 11 d and more start from rest (data/processed/hstop/), so that the beds near theta1,
#: whose h_stop from rest lies above 16 d, are flowing when the chute is lowered.
LAUNCH = (30.0, 1.0)
#: Observation after a launch [s]. A launched bed near its threshold first slows from the launch's
#: flow: after 2 s at 27 deg a bed of 18 d launched at 0.34 m/s was still slowing (0.21 -> 0.155 m/s
#: over the last second, read as stopped) but levelling off, and one of 32 d at 26 deg slowed from
#: 0.53 to 0.29 m/s in 2 s. Observed 6 s, the 18 d bed came to rest 5.5 s after its launch, after
#: two seconds at 0.12-0.15 m/s; the 26 deg bed was still slowing at 0.15 m/s (data/README.md).
OBSERVATION_AFTER_LAUNCH = 6.0
#: Probability of the intervals of the h_stop fit.
CONFIDENCE = 0.95
#: Base configuration of the trials: the letter's Fig. 1 (chute.angle_deg and chute.height are set per trial),
#: in the paper campaign's 20 d cell with its ``fast`` solver preset; 2 s of observation after the
#: tilt (a 10 d cell observed for 1 s gave a non-monotonic curve, data/README.md). Its averaging
#: window only sets the frames a trial keeps; the verdict reads the series (VERDICT_WINDOW).
HSTOP_BASE = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5, "density": 1000.0},
    "base": {"friction": 0.8},
    "chute": {"length": 20.0},
    "solver": dict(SOLVER_PRESETS["fast"]),
    "run": {"duration": 2.0, "settle_duration": 0.5, "averaging_window": 0.5, "sampling_interval": 0.01,
            "snapshot_interval": 0.5, "checkpoint_interval": 2000},
}
HSTOP_COLUMNS = ("angle_deg", "h_stop_low", "h_stop_high", "h_stop")
TRIAL_COLUMNS = ("angle_deg", "height", "verdict", "mean_velocity", "launch_velocity", "observed")


@dataclass(frozen=True)
class Trial:
    """One bed tried.

    Attributes
    ----------
    angle_deg : float
        Inclination [degrees].
    height : float
        Bed height H / d.
    verdict : str
        :data:`FLOWING`, :data:`AT_REST` or :data:`SLOWING` (still slowing when its longest
        observation ended).
    mean_velocity : float
        <v_x> over the verdict's window [m/s].
    launch_velocity : float
        <v_x> at the end of its launch [m/s] (NaN without a launch).
    observed : float
        How long the bed was observed after its tilt, or after its launch [s]; for a bed that
        outran the time step, until it did (NaN when not recorded).
    """

    angle_deg: float
    height: float
    verdict: str
    mean_velocity: float
    launch_velocity: float = math.nan
    observed: float = math.nan

    def __post_init__(self):
        if self.verdict not in (FLOWING, AT_REST, SLOWING):
            raise ValueError(f"Trial: verdict must be one of {FLOWING!r}, {AT_REST!r}, {SLOWING!r}; "
                             f"got {self.verdict!r}")

    @property
    def flowing(self):
        """bool: The bisection's outcome: a bed flows, or counts as stopped (at rest or still slowing)."""
        return self.verdict == FLOWING


@dataclass(frozen=True)
class HStopPoint:
    """The bisection's outcome at one inclination.

    Attributes
    ----------
    angle_deg : float
    low, high : float
        Final bracket of h_stop / d: the highest bed found stopped (0 if none)
        and the lowest found flowing (inf if none).
    trials : tuple of Trial
        In the order tried.
    """

    angle_deg: float
    low: float
    high: float
    trials: tuple = field(default=())

    @property
    def bracketed(self):
        """bool: Both ends of the bracket were observed."""
        return self.low > 0 and math.isfinite(self.high)

    @property
    def h_stop(self):
        """float: Midpoint of the bracket, NaN when it is open."""
        return 0.5 * (self.low + self.high) if self.bracketed else math.nan

    @property
    def low_is_firm(self):
        """bool: The lower end is 0 or a bed that came to rest, not one counted stopped while still
        slowing (:data:`SLOWING`), which might have settled into a slower flow."""
        return self.low == 0 or any(t.height == self.low and t.verdict == AT_REST for t in self.trials)


class Bisection:
    """The search at one inclination, one trial at a time (protocol in the module docstring).

    Parameters
    ----------
    angle_deg : float
    low, high : float
        Start bracket of H / d, 0 < low < high.
    resolution : float
        Stop when the bracket is narrower, > 0.
    max_bisections : int
        Stop after this many midpoints, >= 0.
    """

    def __init__(self, angle_deg, *, low=LOW, high=HIGH, resolution=RESOLUTION, max_bisections=MAX_BISECTIONS):
        if not (0 < low < high and math.isfinite(high)):
            raise ValueError(f"Bisection: need 0 < low < high (diameters), got low={low!r}, high={high!r}")
        if not resolution > 0:
            raise ValueError(f"Bisection: resolution must be > 0 (diameters), got {resolution!r}")
        if int(max_bisections) != max_bisections or max_bisections < 0:
            raise ValueError(f"Bisection: max_bisections must be an integer >= 0, got {max_bisections!r}")
        self.angle_deg = float(angle_deg)
        self._start = (float(low), float(high))
        self._resolution = float(resolution)
        self._max_bisections = int(max_bisections)
        self._low, self._high = 0.0, math.inf
        self._trials = []
        self._open = False

    def next_height(self):
        """The next H / d to try, or None when the search is over."""
        n = len(self._trials)
        if n == 0:
            return self._start[1]
        if n == 1:
            return None if self._open else self._start[0]
        if self._open or self._high - self._low < self._resolution or n - 2 >= self._max_bisections:
            return None
        return 0.5 * (self._low + self._high)

    def record(self, trial):
        """Take the outcome of the height returned by :meth:`next_height`."""
        expected = self.next_height()
        if expected is None or trial.height != expected or trial.angle_deg != self.angle_deg:
            raise ValueError(f"Bisection.record: expected a trial at angle {self.angle_deg!r}, height {expected!r}; "
                             f"got angle {trial.angle_deg!r}, height {trial.height!r}")
        first = not self._trials
        self._trials.append(trial)
        if trial.flowing:
            self._high = trial.height
        else:
            self._low = trial.height
        # the high end stopped, or the low end flowed: h_stop is outside the start bracket
        self._open = (first and not trial.flowing) or (len(self._trials) == 2 and trial.flowing)

    def result(self):
        """The HStopPoint (call when :meth:`next_height` is None)."""
        if self.next_height() is not None:
            raise RuntimeError("Bisection.result: the search is not over")
        return HStopPoint(self.angle_deg, self._low, self._high, tuple(self._trials))


def measure_hstop(angles_deg, judge, *, low=LOW, high=HIGH, resolution=RESOLUTION,
                  max_bisections=MAX_BISECTIONS):
    """Bracket h_stop at each inclination by bisection on H.

    Parameters
    ----------
    angles_deg : sequence of float
        Inclinations [degrees].
    judge : callable
        ``judge(angle_deg, height_over_d) -> Trial``, e.g. :func:`run_hstop_point`.
    low, high, resolution, max_bisections
        As in :class:`Bisection`.

    Returns
    -------
    list of HStopPoint
        One per angle, in the order given.
    """
    points = []
    for angle in angles_deg:
        search = Bisection(angle, low=low, high=high, resolution=resolution, max_bisections=max_bisections)
        while (height := search.next_height()) is not None:
            search.record(judge(angle, height))
        points.append(search.result())
    return points


def flow_verdict(time, mean_velocity, *, window, velocity_scale, window_loss=WINDOW_LOSS):
    """The verdict on a bed, judged on the final window of its velocity series.

    Parameters
    ----------
    time, mean_velocity : ndarray of shape (n_samples,)
        Samples of the flow [s] and the mass-averaged v_x [m/s].
    window : float
        Final part of the series judged [s], > 0, holding >= 3 samples.
    velocity_scale : float
        sqrt(g d) [m/s].
    window_loss : float
        Loss of the window's mean against the window before's that makes a bed slowing, in [0, 1)
        (default :data:`WINDOW_LOSS`; another value re-judges a trial's series to test that choice).

    Returns
    -------
    verdict : str
        :data:`AT_REST` when <v_x> <= FLOW_VELOCITY sqrt(g d); else :data:`FLOWING` when
        -a T / <v_x> < DECELERATION (a the least-squares slope, T the window's span) and
        <v_x> > (1 - window_loss) <v_x>_before, the mean over the window before (when the
        series covers it, to within one sampling interval, with >= 3 samples), else
        :data:`SLOWING`.
    mean_velocity : float
        <v_x> over the window [m/s].

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> verdict, velocity = flow_verdict(t, 0.1 + 0 * t, window=0.5, velocity_scale=0.1)
    >>> verdict, round(velocity, 12)
    ('flowing', 0.1)
    >>> flow_verdict(t, 0.1 * (1 - t), window=0.5, velocity_scale=0.1)[0]
    'slowing'
    >>> flow_verdict(t, 0 * t, window=0.5, velocity_scale=0.1)[0]
    'at rest'
    >>> flow_verdict(t, np.where(t < 0.45, 0.2, 0.1), window=0.5, velocity_scale=0.1)[0]  # halved, then steady
    'slowing'
    """
    if not 0.0 <= window_loss < 1.0:
        raise ValueError(f"flow_verdict: window_loss = {window_loss!r} is out of range: must be in [0, 1)")
    time, velocity = np.asarray(time, dtype=np.float64), np.asarray(mean_velocity, dtype=np.float64)
    last = time >= time[-1] - window * (1 + 1e-9)
    if np.count_nonzero(last) < 3:
        raise ValueError(f"flow_verdict: the window of {window} s holds fewer than 3 samples")
    t, v = time[last], velocity[last]
    mean = float(np.mean(v))
    if not mean > FLOW_VELOCITY * velocity_scale:
        return AT_REST, mean
    slope = float(np.polyfit(t, v, 1)[0])
    start = time[-1] - 2 * window * (1 + 1e-9)
    before = (time >= start) & ~last
    # the window before counts when the series covers it, to within one sampling interval
    covered = time[0] - (time[1] - time[0]) <= start and np.count_nonzero(before) >= 3
    kept = not covered or mean > (1.0 - window_loss) * float(np.mean(velocity[before]))
    return (FLOWING if kept and -slope * (t[-1] - t[0]) / mean < DECELERATION else SLOWING), mean


def make_hstop_config(angle_deg, height_over_d, base_config=None, launch=None):
    """The configuration of one trial.

    Parameters
    ----------
    angle_deg : float
        Inclination [degrees].
    height_over_d : float
        Bed height H / d.
    base_config : RunConfig, optional
        Everything else; default :data:`HSTOP_BASE`.
    launch : (float, float), optional
        Launch angle [degrees] and duration [s] of the stopping protocol; the flow then lasts the
        launch and :data:`OBSERVATION_AFTER_LAUNCH`.

    Returns
    -------
    RunConfig
    """
    base = _base(base_config)
    chute = replace(base.chute, angle_deg=float(angle_deg), height=float(height_over_d))
    if launch is None:
        return replace(base, chute=chute)
    angle, duration = map(float, launch)
    return replace(base, chute=replace(chute, launch_angle_deg=angle, launch_duration=duration),
                   run=replace(base.run, duration=duration + OBSERVATION_AFTER_LAUNCH))


def _base(base_config):
    return RunConfig.from_dict(HSTOP_BASE) if base_config is None else base_config


def observation_chain(config):
    """The runs a trial of ``config`` goes through while its bed is still slowing.

    Parameters
    ----------
    config : RunConfig
        A trial's configuration (:func:`make_hstop_config`).

    Returns
    -------
    list of RunConfig
        ``config``, then ``config`` lengthened by one verdict window at a time (run.duration)
        up to the longest observation (:data:`MAX_OBSERVATION`, or after a launch
        :data:`MAX_OBSERVATION_AFTER_LAUNCH`); just ``config`` when it observes that long already.

    Raises
    ------
    ValueError
        When run.averaging_window is longer than the verdict's window: a run is lengthened only
        by at least its averaging window (its new window starts after the state it continues).
    """
    window = _verdict_window(config)
    if config.run.averaging_window > window:
        raise ValueError(f"h_stop trial: run.averaging_window = {config.run.averaging_window!r} s is out of range: "
                         f"must be at most the verdict's window, {window!r} s, by which a slowing bed's run is "
                         "lengthened")
    longest = (MAX_OBSERVATION_AFTER_LAUNCH + config.chute.launch_duration if config.chute.launched
               else MAX_OBSERVATION)
    count = max(0, math.floor((longest - config.run.duration) / window + 1e-9))
    return [lengthened(config, k * window) for k in range(count + 1)]


def run_hstop_point(angle_deg, height_over_d, *, run_dir, base_config=None, launch=None, progress=False):
    """Run one trial (or reuse its run file) and judge its bed, observed longer while it is slowing.

    The run file is ``run_dir/<name>.h5`` (:func:`granular_slip.campaign.run_name`): a
    complete file of a configuration of :func:`observation_chain` is reused, an interrupted one
    resumed from its checkpoint, and a bed still slowing is lengthened from its end state to the
    next configuration of the chain.

    Parameters
    ----------
    angle_deg, height_over_d : float
    run_dir : path
    base_config, launch
        See :func:`make_hstop_config`.
    progress : bool or None
        Progress bar of the run.

    Returns
    -------
    Trial
        The verdict of :func:`flow_verdict` over :data:`VERDICT_WINDOW` (a launched trial:
        :data:`VERDICT_WINDOW_AFTER_LAUNCH`) of its last run. A trial that stops on a runaway
        velocity (:class:`~granular_slip.simulation.RunawayVelocity`) after its launch flows, with
        <v_x> over the window before it stopped.

    Raises
    ------
    RunawayVelocity
        When it stops so during its launch.
    """
    chain = observation_chain(make_hstop_config(angle_deg, height_over_d, base_config, launch))
    path = Path(run_dir) / f"{run_name(chain[0])}.h5"
    k = resume_point(chain, path)
    resume = k is not None  # None: its saved state is another configuration's, the trial starts over
    k = k or 0
    while True:
        trial = _run_trial(chain[k], path, resume=resume, progress=progress)
        if trial.verdict != SLOWING or k + 1 == len(chain):
            return trial
        k, resume = k + 1, True


def _verdict_window(config):
    """The verdict's window of a trial of ``config`` [s]."""
    return VERDICT_WINDOW_AFTER_LAUNCH if config.chute.launched else VERDICT_WINDOW


def _run_trial(config, path, *, resume, progress):
    """The Trial of one run of ``config`` at ``path``: its complete file reused, else run (resumed
    from a saved state with ``resume``)."""
    c, window = config.chute, _verdict_window(config)
    start = c.launch_duration if c.launched else 0.0
    done = complete_run(path, config)
    if done is not None:
        series = done.series
    else:
        run = ChuteRun(config, path, resume=resume)
        try:
            run.execute(progress=progress)
        except RunawayVelocity as exc:  # the bed sped up until a grain outran the time step: it flows
            time, velocity = np.asarray(run.series["time"]), np.asarray(run.series["mean_velocity"])
            if c.launched and (not time.size or time[-1] <= c.launch_duration):
                raise RunawayVelocity(f"h_stop trial at {c.angle_deg:g} deg, H = {c.height:g} d: the bed ran "
                                      f"away during its launch at {c.launch_angle_deg:g} deg; choose a "
                                      f"gentler or shorter launch ({exc})") from exc
            mean = float(np.mean(velocity[time >= time[-1] - window])) if time.size else math.nan
            observed = float(time[-1]) - start if time.size else math.nan
            return Trial(c.angle_deg, c.height, FLOWING, mean, _launch_velocity(config, time, velocity), observed)
        series = {name: np.asarray(values) for name, values in run.series.items()}
    time, velocity = np.asarray(series["time"]), np.asarray(series["mean_velocity"])
    verdict, mean = flow_verdict(time, velocity, window=window,
                                 velocity_scale=math.sqrt(c.gravity * config.particles.diameter))
    return Trial(c.angle_deg, c.height, verdict, mean, _launch_velocity(config, time, velocity),
                 config.run.duration - start)


def _launch_velocity(config, time, mean_velocity):
    """<v_x> over the last LAUNCH_SAMPLE of the launch of ``config`` [m/s]; NaN without one."""
    if not config.chute.launched:
        return math.nan
    end = config.chute.launch_duration * (1 + 1e-9)
    last = (time <= end) & (time > end - LAUNCH_SAMPLE)
    return float(np.mean(mean_velocity[last]))


def _measure_angle(angle_deg, base_toml, run_dir, launch, protocol):
    """Worker: the whole bisection at one angle with real runs."""
    base = RunConfig.from_toml(base_toml)
    return measure_hstop(
        [angle_deg], lambda a, h: run_hstop_point(a, h, run_dir=run_dir, base_config=base, launch=launch),
        **protocol)[0]


def hstop_directory(launch=None):
    """The name of the processed directory of a protocol: ``hstop``, or with a launch
    ``hstop_launch<angle>deg<duration>s``."""
    return "hstop" if launch is None else f"hstop_{launch_tag(*launch)}"


def run_hstop_campaign(angles_deg, *, root, base_config=None, launch=None, jobs=1, progress=None, low=LOW,
                       high=HIGH, resolution=RESOLUTION, max_bisections=MAX_BISECTIONS):
    """Measure h_stop at several angles with chute runs, one process per angle.

    Run files go to ``root/runs/hstop/``; after each angle, ``hstop.csv`` and
    ``trials.csv`` in ``root/processed/<hstop_directory(launch)>/`` are rewritten
    (atomically, under a lock in ``root/runs/hstop/``) with every angle finished so far,
    and the rows of the other angles already there (:func:`merge_points`), so campaigns at
    different angles may run side by side. Rerunning reuses complete run files, so an
    interrupted campaign resumes.

    Parameters
    ----------
    angles_deg : sequence of float
    root : path
        The repository's ``data/`` directory.
    base_config, launch
        See :func:`make_hstop_config`; a launch is the stopping protocol.
    jobs : int
        Worker processes.
    progress : bool or None
        Progress bar over angles; None: only on a terminal.
    low, high, resolution, max_bisections
        As in :class:`Bisection`.

    Returns
    -------
    list of HStopPoint
        In the order of ``angles_deg``.
    """
    root = Path(root)
    Bisection(float(angles_deg[0]), low=low, high=high, resolution=resolution,
              max_bisections=max_bisections)  # the protocol, launch and base are checked before any run starts
    observation_chain(make_hstop_config(float(angles_deg[0]), high, base_config, launch))
    run_dir, out_dir = root / "runs" / "hstop", root / "processed" / hstop_directory(launch)
    for directory in (run_dir, out_dir):
        directory.mkdir(parents=True, exist_ok=True)
    base = _base(base_config)
    protocol = {"low": low, "high": high, "resolution": resolution, "max_bisections": max_bisections}
    done = {}
    show = sys.stderr.isatty() if progress is None else progress
    with ProcessPoolExecutor(max_workers=jobs) as pool, tqdm(total=len(angles_deg), disable=not show,
                                                           unit="angle") as bar:
        futures = {pool.submit(_measure_angle, float(a), base.to_toml(), str(run_dir), launch, protocol): a
                   for a in angles_deg}
        for future in as_completed(futures):
            done[futures[future]] = future.result()
            # another campaign may write the same files: read, merge and write under its lock
            with exclusive(run_dir / f"{out_dir.name}.csv.lock", wait=True):
                write_hstop(out_dir, merge_points(read_hstop(out_dir), [done[a] for a in angles_deg if a in done]))
            bar.update(1)
    return [done[a] for a in angles_deg]


def merge_points(previous, points):
    """The h_stop points of a directory after a campaign at some angles.

    Parameters
    ----------
    previous : sequence of HStopPoint
        The points the directory held (:func:`read_hstop`).
    points : sequence of HStopPoint
        The points just measured.

    Returns
    -------
    list of HStopPoint
        ``previous`` in its order, each angle measured again replaced by its new point, then
        the new angles in the order of ``points``: a campaign at one angle keeps the others.
    """
    new = {p.angle_deg: p for p in points}
    kept = [new.pop(p.angle_deg, p) for p in previous]
    return kept + [p for p in points if p.angle_deg in new]


def write_hstop(directory, points):
    """Write ``hstop.csv`` (one row per angle) and ``trials.csv`` (one row per trial), atomically.

    Parameters
    ----------
    directory : path
        Usually ``data/processed/hstop``.
    points : sequence of HStopPoint
    """
    directory = Path(directory)
    _write_csv(directory / "hstop.csv", HSTOP_COLUMNS,
               [(p.angle_deg, p.low, p.high, p.h_stop) for p in points])
    _write_csv(directory / "trials.csv", TRIAL_COLUMNS,
               [(t.angle_deg, t.height, t.verdict, t.mean_velocity, t.launch_velocity, t.observed)
                for p in points for t in p.trials])


def _write_csv(path, columns, rows):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows([[repr(v) if isinstance(v, float) else v for v in row] for row in rows])
    with atomic_write(path) as temporary:
        Path(temporary).write_text(buffer.getvalue())


def read_hstop(directory):
    """Read ``hstop.csv`` and ``trials.csv`` back.

    Parameters
    ----------
    directory : path

    Returns
    -------
    list of HStopPoint
        With their trials, in file order; [] if ``hstop.csv`` is absent.

    Raises
    ------
    ValueError
        A ``trials.csv`` without the columns of :data:`TRIAL_COLUMNS` (written before the
        three verdicts: ``granular-slip hstop`` writes it anew, reusing its run files).
    """
    directory = Path(directory)
    if not (directory / "hstop.csv").exists():
        return []
    with (directory / "hstop.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    trials = {}
    if (directory / "trials.csv").exists():
        with (directory / "trials.csv").open(newline="") as handle:
            reader = csv.DictReader(handle)
            missing = sorted(set(TRIAL_COLUMNS) - set(reader.fieldnames or ()))
            if missing:
                raise ValueError(f"{directory / 'trials.csv'}: no column {', '.join(missing)}; written by an older "
                                 "version: rerun `granular-slip hstop` on its angles, which reuses the run files")
            for row in reader:
                trial = Trial(float(row["angle_deg"]), float(row["height"]), row["verdict"],
                              *(float(row[key]) for key in ("mean_velocity", "launch_velocity", "observed")))
                trials.setdefault(trial.angle_deg, []).append(trial)
    return [HStopPoint(float(row["angle_deg"]), float(row["h_stop_low"]), float(row["h_stop_high"]),
                       tuple(trials.get(float(row["angle_deg"]), ()))) for row in rows]


def hstop_law(h_over_d, theta1_deg, theta2_deg, length):
    """tan theta of the h_stop law at h = h_stop / d (Pouliquen 1999).

    Parameters
    ----------
    h_over_d : float or ndarray
        h_stop / d, >= 0.
    theta1_deg, theta2_deg : float
        Angles where h_stop diverges and where it vanishes [degrees].
    length : float
        L, the decay length in diameters.

    Returns
    -------
    float or ndarray
        tan theta1 + (tan theta2 - tan theta1) / (1 + h / L).
    """
    tan1, tan2 = math.tan(math.radians(theta1_deg)), math.tan(math.radians(theta2_deg))
    return tan1 + (tan2 - tan1) / (1.0 + np.asarray(h_over_d, dtype=np.float64) / length)


def hstop_height(angle_deg, theta1_deg, theta2_deg, length):
    """h_stop / d at inclination theta from the law (inverse of :func:`hstop_law`).

    Returns
    -------
    float or ndarray
        L (tan theta2 - tan theta) / (tan theta - tan theta1): inf at theta <= theta1,
        0 at theta >= theta2.
    """
    tan = np.tan(np.radians(np.asarray(angle_deg, dtype=np.float64)))
    tan1, tan2 = math.tan(math.radians(theta1_deg)), math.tan(math.radians(theta2_deg))
    with np.errstate(divide="ignore", invalid="ignore"):
        height = length * (tan2 - tan) / (tan - tan1)
    return np.where(tan <= tan1, np.inf, np.maximum(height, 0.0))


@dataclass(frozen=True, eq=False)
class HStopFit:
    """The fitted h_stop law and its intervals.

    Attributes
    ----------
    theta1_deg, theta2_deg : float
        [degrees].
    length : float
        L [diameters].
    theta1_ci, theta2_ci, length_ci : ndarray of shape (2,)
        95 % intervals from the covariance of the fit (Student t with n - 3
        degrees of freedom); NaN with 3 points.
    residuals : ndarray of shape (n_points,)
        tan theta - law, in input order.
    n_points : int
    method : str
    """

    theta1_deg: float
    theta2_deg: float
    length: float
    theta1_ci: np.ndarray
    theta2_ci: np.ndarray
    length_ci: np.ndarray
    residuals: np.ndarray
    n_points: int
    method: str


def fit_hstop(angles_deg, h_stop_over_d):
    """Fit tan theta = tan theta1 + (tan theta2 - tan theta1) / (1 + h / L).

    Least squares on tan theta with `scipy.optimize.curve_fit`, started from a
    scan over L in which (tan theta1, tan theta2) enter linearly and are solved
    exactly.

    Parameters
    ----------
    angles_deg : array_like of shape (n_points,)
        Inclinations [degrees], in (0, 90).
    h_stop_over_d : array_like of shape (n_points,)
        h_stop / d at those angles, finite and > 0.

    Returns
    -------
    HStopFit

    Raises
    ------
    ValueError
        Fewer than 3 points, shapes that differ, angles outside (0, 90),
        heights not finite and > 0, or points that do not determine the law
        (the least squares does not converge).
    """
    angles, heights = _fit_points("fit_hstop", angles_deg, h_stop_over_d, "theta1, theta2, L")
    tan = np.tan(np.radians(angles))
    start = _scan(heights, tan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)  # 3 points: no degrees of freedom left, covariance inf
        try:
            params, covariance = curve_fit(hstop_law, heights, tan, p0=start, xtol=1e-12, ftol=1e-12,
                                           maxfev=20000)
        except RuntimeError as exc:
            raise ValueError(f"fit_hstop: the least squares did not converge ({exc}); the points "
                             f"{list(zip(angles.tolist(), heights.tolist()))} do not determine theta1, theta2, L") from None
    dof = angles.shape[0] - 3
    if dof > 0:
        half = student_t.ppf(0.5 + CONFIDENCE / 2, dof) * np.sqrt(np.diag(covariance))
        intervals = [np.array([p - h, p + h]) for p, h in zip(params, half)]
    else:
        intervals = [np.full(2, np.nan)] * 3
    theta1, theta2, length = (float(p) for p in params)
    return HStopFit(theta1_deg=theta1, theta2_deg=theta2, length=length, theta1_ci=intervals[0],
                    theta2_ci=intervals[1], length_ci=intervals[2],
                    residuals=tan - hstop_law(heights, theta1, theta2, length), n_points=int(angles.shape[0]),
                    method=f"least squares on tan(theta) (scipy curve_fit); {CONFIDENCE:.0%} intervals from the "
                           f"covariance, Student t with {dof} degrees of freedom")


def length_not_fixed(fit, h_stop_over_d):
    """Why a :func:`fit_hstop` does not fix L, so that only theta1 and (tan theta2 - tan theta1) L can be
    fitted, by the law's h >> L d form (:func:`fit_hstop_asymptote`); empty when it fixes L.

    Parameters
    ----------
    fit : HStopFit
    h_stop_over_d : array_like of shape (n_points,)
        The fitted points' h_stop / d.

    Returns
    -------
    str
        "3 angles fit the three parameters exactly, with no interval", "its interval reaches 0", or
        "every point lies above 10 L" (L below a tenth of the smallest h_stop); "" otherwise.
    """
    low = fit.length_ci[0]
    if not np.isfinite(low):
        return f"{fit.n_points} angles fit the three parameters exactly, with no interval"
    if low <= 0:
        return "its interval reaches 0"
    if fit.length < 0.1 * float(np.min(h_stop_over_d)):
        return "every point lies above 10 L"
    return ""


def _fit_points(caller, angles_deg, h_stop_over_d, parameters):
    """The points of an h_stop fit as float arrays, checked: 1-D of one length, at least as many as
    ``parameters`` (their names, comma-separated), angles in (0, 90), heights finite and > 0."""
    angles = np.asarray(angles_deg, dtype=np.float64)
    heights = np.asarray(h_stop_over_d, dtype=np.float64)
    if angles.ndim != 1 or heights.shape != angles.shape:
        raise ValueError(f"{caller}: angles and heights must be 1-D of one length, got shapes "
                         f"{angles.shape} and {heights.shape}")
    needed = len(parameters.split(","))
    if angles.shape[0] < needed:
        raise ValueError(f"{caller}: at least {needed} points are needed to fit {parameters}, got {angles.shape[0]}")
    if not np.all(np.isfinite(angles) & (angles > 0) & (angles < 90)):
        raise ValueError(f"{caller}: angles must be in (0, 90) degrees, got {angles.tolist()}")
    if not np.all(np.isfinite(heights) & (heights > 0)):
        raise ValueError(f"{caller}: h_stop / d must be finite and > 0, got {heights.tolist()}")
    return angles, heights


@dataclass(frozen=True)
class HStopAsymptote:
    """The h_stop law where every point lies far above L: tan theta = tan theta1 + c / h.

    For h >> L d the law tends to tan theta1 + (tan theta2 - tan theta1) L / h, so such points fix
    theta1 and the product c = (tan theta2 - tan theta1) L, not theta2 and L apart.

    Attributes
    ----------
    theta1_deg : float
        [degrees].
    c : float
        (tan theta2 - tan theta1) L [diameters].
    theta1_ci, c_ci : ndarray of shape (2,)
        95 % intervals (Student t with n - 2 degrees of freedom); NaN with 2 points.
    n_points : int
    method : str
    """

    theta1_deg: float
    c: float
    theta1_ci: np.ndarray
    c_ci: np.ndarray
    n_points: int
    method: str


def fit_hstop_asymptote(angles_deg, h_stop_over_d):
    """Fit tan theta = tan theta1 + c / h by linear least squares on tan theta against 1 / h.

    Parameters
    ----------
    angles_deg : array_like of shape (n_points,)
        Inclinations [degrees], in (0, 90).
    h_stop_over_d : array_like of shape (n_points,)
        h_stop / d at those angles, finite and > 0, not all equal.

    Returns
    -------
    HStopAsymptote

    Raises
    ------
    ValueError
        Fewer than 2 points, bad values as for :func:`fit_hstop`, or heights all equal.
    """
    angles, heights = _fit_points("fit_hstop_asymptote", angles_deg, h_stop_over_d, "tan theta1, c")
    if np.ptp(heights) == 0:
        raise ValueError(f"fit_hstop_asymptote: the heights must not all be equal, got {heights.tolist()}")
    result = linregress(1.0 / heights, np.tan(np.radians(angles)))
    dof = angles.shape[0] - 2
    quantile = student_t.ppf(0.5 + CONFIDENCE / 2, dof) if dof > 0 else np.nan
    tan1 = np.array([result.intercept - quantile * result.intercept_stderr,
                     result.intercept + quantile * result.intercept_stderr])
    return HStopAsymptote(theta1_deg=float(np.degrees(np.arctan(result.intercept))), c=float(result.slope),
                          theta1_ci=np.degrees(np.arctan(tan1)),
                          c_ci=np.array([result.slope - quantile * result.stderr, result.slope + quantile * result.stderr]),
                          n_points=int(angles.shape[0]),
                          method=f"linear least squares of tan(theta) on d/h (scipy linregress); {CONFIDENCE:.0%} "
                                 f"intervals, Student t with {dof} degrees of freedom")


@dataclass(frozen=True)
class HStopLaw:
    """The h_stop law fitted to the brackets of one protocol.

    Attributes
    ----------
    fit : HStopFit
        The three-parameter law.
    asymptote : HStopAsymptote or None
        The h >> L d law, when the three-parameter fit does not fix L: then it is the law to show.
    why_asymptote : str
        Why it does not (:func:`length_not_fixed`); empty exactly when ``asymptote`` is None.
    """

    fit: HStopFit
    asymptote: HStopAsymptote | None
    why_asymptote: str


def fit_brackets(points):
    """Fit the h_stop law to the midpoints of the bracketed angles of one protocol.

    Parameters
    ----------
    points : sequence of HStopPoint
        One protocol's points (:func:`read_hstop`); those whose bracket is open are left out.

    Returns
    -------
    HStopLaw

    Raises
    ------
    ValueError
        Fewer than 3 angles bracketed, or bracket midpoints that do not determine the law
        (:func:`fit_hstop`).
    """
    bracketed = [p for p in points if p.bracketed]
    if len(bracketed) < 3:
        raise ValueError(f"{len(bracketed)} angles bracketed, 3 needed")
    angles, heights = [p.angle_deg for p in bracketed], [p.h_stop for p in bracketed]
    fit = fit_hstop(angles, heights)
    why = length_not_fixed(fit, heights)
    return HStopLaw(fit, fit_hstop_asymptote(angles, heights) if why else None, why)


def _scan(heights, tan):
    """Starting (theta1, theta2, L): best L on a log grid, the two tangents solved linearly for each."""
    best = None
    for length in np.geomspace(1e-2, 1e2, 161) * float(np.median(heights)):
        weight = 1.0 / (1.0 + heights / length)
        design = np.column_stack([1.0 - weight, weight])
        (tan1, tan2), *_ = np.linalg.lstsq(design, tan, rcond=None)
        misfit = float(np.sum((design @ (tan1, tan2) - tan) ** 2))
        if best is None or misfit < best[0]:
            best = (misfit, tan1, tan2, length)
    _, tan1, tan2, length = best
    return math.degrees(math.atan(tan1)), math.degrees(math.atan(tan2)), float(length)
