"""The h_stop(theta) curve of the letter's Fig. 1: protocol, driver and fit.

At each inclination theta, h_stop (in mean diameters d) is bracketed by bisection on the bed
height H; each bed tried is a chute run whose velocity series gets a verdict, and the law of
Pouliquen (1999) is fitted to the brackets' midpoints. One module per concern:

* :mod:`.bisection`: the search on H at one angle and its records (:class:`Trial`,
  :class:`HStopPoint`);
* :mod:`.verdicts`: at rest, flowing or slowing, from the final window of a bed's <v_x>(t)
  (:func:`flow_verdict`);
* :mod:`.protocol`: a trial's configuration and runs, observed longer while slowing, the stopping
  protocol's launch, and the campaign over angles (:func:`run_hstop_campaign`);
* :mod:`.files`: ``hstop.csv`` and ``trials.csv``, written atomically and merged under a lock;
* :mod:`.law`: the law, its inverse and its fits (:func:`fit_brackets`).

Every public name of these modules is importable from this package.
"""
from granular_slip.analysis.hstop.bisection import (HIGH, LOW, MAX_BISECTIONS, RESOLUTION, Bisection, HStopPoint,
                                                    Trial, measure_hstop)
from granular_slip.analysis.hstop.files import (HSTOP_COLUMNS, TRIAL_COLUMNS, merge_into, merge_points, read_hstop,
                                                write_hstop)
from granular_slip.analysis.hstop.law import (CONFIDENCE, HStopAsymptote, HStopFit, HStopLaw, fit_brackets, fit_hstop,
                                              fit_hstop_asymptote, hstop_height, hstop_law, length_not_fixed)
from granular_slip.analysis.hstop.protocol import (HSTOP_BASE, LAUNCH, LAUNCH_SAMPLE, MAX_OBSERVATION,
                                                   MAX_OBSERVATION_AFTER_LAUNCH, OBSERVATION_AFTER_LAUNCH,
                                                   hstop_directory, make_hstop_config, observation_chain,
                                                   run_hstop_campaign, run_hstop_point)
from granular_slip.analysis.hstop.verdicts import (AT_REST, DECELERATION, FLOW_VELOCITY, FLOWING, SLOWING,
                                                   VERDICT_WINDOW, VERDICT_WINDOW_AFTER_LAUNCH, WINDOW_LOSS,
                                                   flow_verdict)

__all__ = [
    "AT_REST", "CONFIDENCE", "DECELERATION", "FLOWING", "FLOW_VELOCITY", "HIGH", "HSTOP_BASE", "HSTOP_COLUMNS",
    "LAUNCH", "LAUNCH_SAMPLE", "LOW", "MAX_BISECTIONS", "MAX_OBSERVATION", "MAX_OBSERVATION_AFTER_LAUNCH",
    "OBSERVATION_AFTER_LAUNCH", "RESOLUTION", "SLOWING", "TRIAL_COLUMNS", "VERDICT_WINDOW",
    "VERDICT_WINDOW_AFTER_LAUNCH", "WINDOW_LOSS", "Bisection", "HStopAsymptote", "HStopFit", "HStopLaw",
    "HStopPoint", "Trial", "fit_brackets", "fit_hstop", "fit_hstop_asymptote", "flow_verdict", "hstop_directory",
    "hstop_height", "hstop_law", "length_not_fixed", "make_hstop_config", "measure_hstop", "merge_into",
    "merge_points", "observation_chain", "read_hstop", "run_hstop_campaign", "run_hstop_point", "write_hstop",
]
