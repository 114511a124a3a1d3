"""The bisection on H that brackets h_stop at one inclination, and its records.

For each inclination theta, the bed height H (in mean diameters d) separating
beds that flow from beds that stay at rest is bracketed by bisection:

1. the upper end of the start bracket (default 32 d) is tried first: if it does
   not flow, h_stop(theta) > 32 d and the search ends (bracket [32 d, inf));
2. then the lower end (default 4 d): if it flows, h_stop(theta) < 4 d and the
   search ends (bracket [0, 4 d]);
3. otherwise the midpoint of the bracket is tried and replaces the end with the
   same outcome, until the bracket is narrower than ``resolution`` (2 d) or
   ``max_bisections`` (5) midpoints were tried. From [4 d, 32 d] the
   resolution stops it after 4 midpoints (width 1.75 d): 6 runs per angle.

h_stop is the midpoint of the final bracket; an angle whose bracket stayed open
has none (NaN) and is left out of the fit. Each bed is judged by the caller's
``judge`` (:func:`measure_hstop`); with chute runs, by
:func:`~.protocol.run_hstop_point`.
"""
import math
from dataclasses import dataclass, field

from granular_slip.analysis.hstop.verdicts import AT_REST, FLOWING, SLOWING

#: Start bracket of the bisection on H / d, the bracket width and midpoint count that stop it.
LOW, HIGH, RESOLUTION, MAX_BISECTIONS = 4.0, 32.0, 2.0, 5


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
    """The search at one inclination, one trial at a time (steps in the module docstring).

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
        ``judge(angle_deg, height_over_d) -> Trial``, e.g. :func:`~.protocol.run_hstop_point`.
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
