"""The spread of a campaign's slip-law fit over realisations of the same runs.

A chaotic flow is reproduced bit for bit only on one floating-point path. On another CPU, another
compiler or another contact alert, each run is another realisation of the same flow: the deposit
and the trajectory differ, and so do the fitted A and B. The ``quick`` preset (deposit seed 0) and
its replicas (``quick-replicas``, seeds :data:`granular_slip.campaign.REPLICA_SEEDS`) are several
realisations of the same six cells. Each seed is fitted on its own (`fits_by_seed`), and the
spread of those fits states how far a quick campaign run from scratch may land from the published
one (`replica_table`).

Interval for one more realisation: the Student prediction interval of the n fits,
``mean +- t_{(1 + c) / 2, n - 1} s sqrt(1 + 1 / n)``, with s their sample standard deviation and
c = :data:`PREDICTION`. It assumes the fits scatter normally; with n = 5 it is about 5 s wide on
either side.

A realisation can also jam: a deposit that the tilt does not set flowing stays at rest, and
its run is left out of its seed's fit (:func:`granular_slip.analysis.fit.exclusion_reason`). The
table lists such runs, so the rate of jams is a measured number too.
"""
from pathlib import Path

import numpy as np
from scipy import stats

from granular_slip.analysis.fit import fit_runs, partition_runs, select_rows
from granular_slip.campaign import PRESETS, read_rows

#: Confidence of the prediction interval of one more realisation's fit.
PREDICTION = 0.99


def prediction_interval(values, *, confidence=PREDICTION):
    """Student prediction interval of one more draw from the distribution of ``values``.

    Parameters
    ----------
    values : array_like of shape (n,)
        n >= 2 finite draws.
    confidence : float
        In (0, 1).

    Returns
    -------
    list of two floats
        mean -+ t_{(1 + confidence) / 2, n - 1} s sqrt(1 + 1 / n).

    Raises
    ------
    ValueError
        Fewer than 2 values, a value not finite, or confidence outside (0, 1).

    Examples
    --------
    >>> low, high = prediction_interval([1.0, 2.0, 3.0], confidence=0.95)
    >>> round(low, 4), round(high, 4)
    (-2.9683, 6.9683)
    """
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 1 or values.shape[0] < 2 or not np.all(np.isfinite(values)):
        raise ValueError(f"prediction_interval: values must be at least 2 finite numbers, got {values!r}")
    if not 0 < confidence < 1:
        raise ValueError(f"prediction_interval: confidence must be in (0, 1), got {confidence!r}")
    n = values.shape[0]
    half = stats.t.ppf((1 + confidence) / 2, n - 1) * np.std(values, ddof=1) * np.sqrt(1 + 1 / n)
    mean = float(np.mean(values))
    return [mean - float(half), mean + float(half)]


def fits_by_seed(rows, *, shape, elliptic_factor):
    """Fit each deposit seed's runs of one shape on their own.

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv of one or more campaigns.
    shape : {"elongated", "regular"}
    elliptic_factor : float

    Returns
    -------
    list of dict
        One per seed, by seed: ``seed``, ``n_points``, ``left_out`` (list of [run name, reason])
        and ``A``, ``B`` (None with fewer than 3 eligible runs).
    """
    chosen = select_rows(rows, shape=shape, elliptic_factor=elliptic_factor)
    fits = []
    for seed in sorted({row["seed"] for row in chosen}):
        fitted, excluded = partition_runs([row for row in chosen if row["seed"] == seed])
        entry = {"seed": seed, "n_points": len(fitted), "left_out": [[row["name"], why] for row, why in excluded],
                 "A": None, "B": None}
        if len(fitted) >= 3:
            fit = fit_runs(fitted, n_bootstrap=0)
            entry.update(A=fit.A, B=fit.B)
        fits.append(entry)
    return fits


def replica_table(data_dir, presets, *, confidence=PREDICTION):
    """The slip-law fit of every realisation of a campaign and their spread, by shape.

    Parameters
    ----------
    data_dir : path
        The repository's ``data/`` directory; reads ``processed/<preset>/runs.csv`` of each preset.
    presets : sequence of str
        Campaigns that are realisations of the same runs, e.g. ("quick", "quick-replicas"); the
        first one's base elliptic factor is the elongated shape's.
    confidence : float
        Of the prediction intervals.

    Returns
    -------
    dict of str to dict
        ``"elongated"`` and ``"regular"``: ``fits`` (`fits_by_seed`), ``n_realisations`` (the
        seeds with a fit), ``A_mean``, ``A_sd``, ``B_mean``, ``B_sd`` (sample standard
        deviations), ``A_interval``, ``B_interval`` (`prediction_interval`; None with fewer than
        2 fits) and ``confidence``.

    Raises
    ------
    ValueError
        An unknown preset, or no presets.
    """
    unknown = [preset for preset in presets if preset not in PRESETS]
    if not presets or unknown:
        raise ValueError(f"replica_table: presets must be some of {', '.join(PRESETS)}, got {list(presets)!r}")
    rows = [row for preset in presets for row in read_rows(Path(data_dir) / "processed" / preset / "runs.csv")]
    base_factor = float(PRESETS[presets[0]].base["particles"]["elliptic_factor"])
    table = {}
    for shape, factor in (("elongated", base_factor), ("regular", 1.0)):
        fits = fits_by_seed(rows, shape=shape, elliptic_factor=factor)
        fitted = [entry for entry in fits if entry["A"] is not None]
        A, B = np.array([e["A"] for e in fitted]), np.array([e["B"] for e in fitted])
        spread = len(fitted) >= 2
        table[shape] = {
            "fits": fits, "n_realisations": len(fitted), "confidence": confidence,
            "A_mean": float(A.mean()) if spread else None, "A_sd": float(A.std(ddof=1)) if spread else None,
            "B_mean": float(B.mean()) if spread else None, "B_sd": float(B.std(ddof=1)) if spread else None,
            "A_interval": prediction_interval(A, confidence=confidence) if spread else None,
            "B_interval": prediction_interval(B, confidence=confidence) if spread else None,
        }
    return table
