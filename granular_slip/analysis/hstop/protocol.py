"""The h_stop protocol with chute runs: a trial's configuration, its runs and the campaign.

A trial. The bed is built and deposited as in every chute run
(:mod:`granular_slip.chute`: grains dropped normal to the base until at rest,
then gravity tilted to theta), with the letter's parameters of Fig. 1 by
default (:data:`HSTOP_BASE`: elongated pentagons, mu_pw = 0.8,
rho_p = 1000 kg/m^3). After ``run.duration`` seconds of flow (the observation
time) the final :data:`~.verdicts.VERDICT_WINDOW` (1 s, half the observation) of
its mass-averaged velocity <v_x>(t) gets its verdict (:func:`~.verdicts.flow_verdict`).

A slowing bed may come to rest or settle into a slower flow, so it is observed
longer, one window at a time (the run lengthened from its end state, bit for
bit), until it is at rest or flowing or its observation reaches
:data:`MAX_OBSERVATION` (6 s). A bed still slowing then is counted stopped by
the bisection (:mod:`.bisection`), and a bracket whose lower end it is has a
lower end that is not firm (:attr:`~.bisection.HStopPoint.low_is_firm`). A trial
whose bed outruns the time step (a surface grain would move more than the
engine's guard allows in one step, :class:`~granular_slip.simulation.RunawayVelocity`)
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
over the final :data:`~.verdicts.VERDICT_WINDOW_AFTER_LAUNCH` (2 s, a third of the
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
"""
import math
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from granular_slip.analysis.hstop.bisection import (HIGH, LOW, MAX_BISECTIONS, RESOLUTION, Bisection, Trial,
                                                    measure_hstop)
from granular_slip.analysis.hstop.files import merge_into
from granular_slip.analysis.hstop.verdicts import (FLOWING, SLOWING, VERDICT_WINDOW, VERDICT_WINDOW_AFTER_LAUNCH,
                                                   flow_verdict)
from granular_slip.campaign import launch_tag, run_name
from granular_slip.chute_run import ChuteRun, complete_run, lengthened, resume_point
from granular_slip.config import RunConfig
from granular_slip.presets import CAMPAIGN_SOLVER
from granular_slip.simulation import RunawayVelocity

#: Longest observation of a bed still slowing, tilted from rest [s]: three times the observation.
#: From rest, 7 of the 46 trials of the first h_stop measurement (docs/studies/hstop.md) were judged stopped
#: under two verdicts while still moving at 0.012-0.15 m/s after 2 s, each the lower end of its angle's bracket.
MAX_OBSERVATION = 6.0
#: Longest observation of a bed still slowing after its launch [s]: twice OBSERVATION_AFTER_LAUNCH.
#: After 6 s the 26 deg 32 d bed was losing about 0.05 m/s per second at 0.15-0.2 m/s, so that it would
#: come to rest within some 4 s more if it kept slowing so. Observed longer, beds near theta1 did not
#: all go on slowing: at 27 deg the 21.5 d bed slowed to 0.09 m/s at 7-9 s of flow (launch included), then sped
#: up to 0.15 m/s at 10 s; at 28 deg the 18 d bed settled at 0.22-0.27 m/s (docs/studies/hstop.md).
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
#: two seconds at 0.12-0.15 m/s; the 26 deg bed was still slowing at 0.15 m/s (docs/studies/hstop.md).
OBSERVATION_AFTER_LAUNCH = 6.0
#: Base configuration of the trials: the letter's Fig. 1 (chute.angle_deg and chute.height are set per trial),
#: in the paper campaign's 20 d cell with its solver (CAMPAIGN_SOLVER); 2 s of observation after the
#: tilt (a 10 d cell observed for 1 s gave a non-monotonic curve, docs/studies/hstop.md). Its averaging
#: window only sets the frames a trial keeps; the verdict reads the series (VERDICT_WINDOW).
HSTOP_BASE = {
    "particles": {"shape": "elongated", "elliptic_factor": 1.5, "density": 1000.0},
    "base": {"friction": 0.8},
    "chute": {"length": 20.0},
    "solver": dict(CAMPAIGN_SOLVER),
    "run": {"duration": 2.0, "settle_duration": 0.5, "averaging_window": 0.5, "sampling_interval": 0.01,
            "snapshot_interval": 0.5, "checkpoint_interval": 2000},
}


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
    and the rows of the other angles already there (:func:`~.files.merge_into`), so campaigns at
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
            merge_into(out_dir, [done[a] for a in angles_deg if a in done],
                       lock=run_dir / f"{out_dir.name}.csv.lock")
            bar.update(1)
    return [done[a] for a in angles_deg]
