"""The verdict on an h_stop trial's bed, judged on the final window of its velocity series.

The final window of the mass-averaged velocity <v_x>(t) of a trial gets one of three verdicts
(:func:`flow_verdict`):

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

The window is :data:`VERDICT_WINDOW` (1 s) for a bed tilted from rest and
:data:`VERDICT_WINDOW_AFTER_LAUNCH` (2 s) for a launched one.
"""
import numpy as np

from granular_slip.analysis.steady import VELOCITY_DRIFT

#: A bed flows when <v_x> exceeds this fraction of sqrt(g d) ...
FLOW_VELOCITY = 0.01
#: ... and its relative velocity loss over the window, -a T / <v_x>, is below this.
DECELERATION = VELOCITY_DRIFT
#: ... and <v_x> over the window is not below <v_x> over the window before it by this fraction or more.
#: Within one window a bed slowing from seconds of flow may read as steady for a fluctuation: the
#: 27 deg 19.75 d bed launched at 0.43 m/s ran at 0.16 then 0.11 m/s over two 2 s windows (34 % lost)
#: with a flat slope over the last. Between the two last windows of the launched beds of
#: docs/studies/hstop.md flowing steadily (0.26-0.73 m/s) the loss is -5.8 to +6.1 % (the fluctuation of
#: the 20 d cell), that of the beds slowing 28-34 %: 15 % lies between. Chosen on these trials.
WINDOW_LOSS = 0.15
#: Final part of a trial's velocity series the verdict judges [s]. Half a second judged a bed that
#: sped up from 0.14 to 0.18 m/s over its observation (29 deg, H = 12.75 d) stopped, for a dip of
#: its last 0.3 s; over 1 s a fluctuation of a flowing bed no longer reads as a stop, while a bed
#: on its way to rest (its velocity halves within a second) still does.
VERDICT_WINDOW = 1.0
#: The verdict's window after a launch [s]: a third of the observation. Over 1 s a bed flowing
#: steadily at 0.49-0.51 m/s from 2 to 7 s (28 deg, 25 d) lost 5.7 % and read as stopped. Over 2 s the
#: velocity losses of the eleven launched trials of docs/studies/hstop.md fall in two groups far on either
#: side of DECELERATION (-1.3 to 1.8 %, 10 to 260 %); over 1 s and 3 s beds land within 1-4 points of
#: it (5.7 %, 7.8 %, 8.7 %). Chosen on those trials.
VERDICT_WINDOW_AFTER_LAUNCH = 2.0
#: The three verdicts of a trial (:func:`flow_verdict`).
FLOWING, AT_REST, SLOWING = "flowing", "at rest", "slowing"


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
