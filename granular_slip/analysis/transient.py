"""The slip number during the transient after the tilt, under named readings.

The letter averages "after an initial transient" of unstated length. A complete run file keeps a
snapshot every ``run.snapshot_interval`` from the tilt on and every sample in its final averaging
window; :func:`transient_readings` summarizes consecutive windows of it
(:func:`granular_slip.chute_run.window_summaries` with ``every_sample=False``), each as if the run
had ended there, and reads each window's slip number under each convention
(:func:`granular_slip.analysis.conventions.wall_reading`).
"""
import math

import numpy as np

from granular_slip.analysis.conventions import wall_reading
from granular_slip.chute_run import window_summaries

#: Window of the transient readings [s].
TRANSIENT_WINDOW = 1.0


def transient_readings(config, path, conventions, *, window=TRANSIENT_WINDOW):
    """Slip numbers of consecutive windows of a complete run, from the first after the tilt to the last.

    Parameters
    ----------
    config : RunConfig
        The run's configuration.
    path : path
        Its complete run file.
    conventions : sequence of Convention
    window : float
        Window length [s], > 0; the windows end at window, 2 window, ... up to ``run.duration``.

    Returns
    -------
    list of dict
        Per (window, convention): ``window_end`` [s], ``window_frames``, ``mu_w``, ``ratio`` (mu_w / mu_pw),
        ``mean_velocity`` [m/s], ``slip_velocity``, ``shear_rate``, ``convention`` (its label),
        ``slip_number``, ``v_slip`` [m/s] and ``gamma_dot`` [1/s].
    """
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"transient_readings: window must be > 0 [s], got {window!r}")
    count = int(math.floor(config.run.duration / window + 1e-9))
    ends = [window * (k + 1) for k in range(count)]
    rows = []
    for summary in window_summaries(config, path, window, ends, every_sample=False):
        profiles = summary["_profiles"]
        profile = {"y": profiles.y, "velocity": np.asarray(profiles.velocity), "omega": np.asarray(profiles.omega),
                   "solid_fraction": np.asarray(profiles.solid_fraction),
                   "sxy_over_syy": np.asarray(profiles.sxy_over_syy)}
        for convention in conventions:
            try:
                reading = wall_reading(summary, profile, convention)
            except ValueError:        # a bed too thin or too dilute for the profile readings
                reading = None
            rows.append({"window_end": summary["window_end"], "window_frames": summary["window_frames"],
                         "mu_w": summary["mu_w"], "ratio": summary["mu_w"] / summary["mu_pw"],
                         "mean_velocity": summary["mean_velocity"], "slip_velocity": convention.slip_velocity,
                         "shear_rate": convention.shear_rate, "strain_rate": convention.strain_rate,
                         "wall_friction": convention.wall_friction,
                         "slip_number": reading.slip_number if reading else math.nan,
                         "v_slip": reading.v_slip if reading else math.nan,
                         "gamma_dot": reading.shear_rate if reading else math.nan})
    return rows
