"""The time-step study (presets :data:`STUDY_PRESETS`), read by ``data/processed/dt-study/decision_rule.md``.

Step 1 is `step_table`, step 2 `extrapolate` (`dt_zero` over a table), step 3 `largest_step`,
step 4 `faster_convention`. The runs are those a published fit takes
(:func:`~granular_slip.analysis.fit.partition_runs`). A run's r = mu_w / mu_pw and slip number
come from a reading, the package's (`package_slip`) or the letter's (its profiles read by
:func:`~granular_slip.analysis.conventions.wall_reading`); the other quantities are runs.csv's
columns. The error of A and B is the scatter of the fits of each realisation alone (its mu_pw).
``python -m granular_slip.analysis.time_step [DATA]`` writes :data:`STUDY`.
"""
import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from granular_slip.analysis.attribution import load_profiles
from granular_slip.analysis.conventions import wall_reading
from granular_slip.analysis.fit import (LETTER_TOLERANCE_A, LETTER_TOLERANCE_B, campaign_rows, fit_slip_law,
                                        partition_runs)
from granular_slip.analysis.readings import reading_convention
from granular_slip.io.atomic import atomic_write

#: The study's presets: the letter's contact conventions, then the package's.
STUDY_PRESETS = ("dt-study", "dt-study-package-contacts")
#: The quantities averaged per (shape, mu_pw, dt); ``rolling_share`` is v_rolling / v_sliding.
QUANTITIES = ("slip_number", "v_slip", "gamma_dot_wall", "mu_w", "mean_velocity", "flow_rate", "rolling_share",
              "iterations_mean", "wall_seconds_per_simulated_second")
#: The largest dt sqrt(g/d) of the dt -> 0 fit, and the residual (in errors) that makes it non-linear.
FIT_MAX_STEP, RESIDUAL_BOUND = 0.025, 2.0
#: How close every mu_pw's flow rate must come to its dt -> 0 value at the largest step (relative).
FLOW_RATE_TOLERANCE = 0.05
#: The file :func:`main` writes, relative to ``data/``.
STUDY = Path("processed") / "dt-study" / "study.json"


def package_slip(row):
    """(r, slip number) of a runs.csv row under the package's reading: mu_w / mu_pw, ``slip_number``."""
    return row["mu_w"] / row["mu_pw"], row["slip_number"]


def _number(value):
    """A float for JSON: None when not a finite number (missing, NaN, an empty cell of runs.csv)."""
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def _step(row):
    """A row's dt sqrt(g/d) to 6 digits: dt_scaled is recomputed from dt, equal steps agree to 1e-15."""
    return float(f"{row['dt_scaled']:.6g}")


def _in_fit(dt):
    return dt <= FIT_MAX_STEP * (1 + 1e-9)


def _law(points, n_bootstrap, seed):
    """The slip-law fit of (r, slip number) points with 0 < r < 1 and slip > 0; None below 3."""
    usable = [(r, s) for r, s in points if _number(r) is not None and _number(s) is not None and 0 < r < 1 and s > 0]
    if len(usable) < 3:
        return None
    fit = fit_slip_law(*zip(*usable), n_bootstrap=n_bootstrap, seed=seed)
    return {"n_points": fit.n_points, "A": fit.A, "B": fit.B, "A_ci": [_number(v) for v in fit.A_ci],
            "B_ci": [_number(v) for v in fit.B_ci]}


def _series(samples, values=None):
    """Per step: the value (``values``, else the mean of the finite samples), the samples' sample
    standard deviation and count, and the rule's error (the sd at the end steps, their mean between)."""
    finite = [[float(v) for v in sample if _number(v) is not None] for sample in samples]
    sd = [float(np.std(f, ddof=1)) if len(f) >= 2 else None for f in finite]
    ends = [s for s in (sd[0], sd[-1]) if s is not None]
    middle = float(np.mean(ends)) if ends else None
    return {"value": values if values is not None else [float(np.mean(f)) if f else None for f in finite],
            "sd": sd, "n": [len(f) for f in finite],
            "error": [s if k in (0, len(sd) - 1) else middle for k, s in enumerate(sd)]}


def _quantity(name, row, slip_number):
    if name == "slip_number":
        return slip_number
    if name == "rolling_share":
        return row["v_rolling"] / row["v_sliding"] if row["v_sliding"] else math.nan
    return row[name]


def _shape_entry(points, steps, n_bootstrap, seed):
    """The laws and series of one shape's (row, r, slip number) points."""
    at = [[p for p in points if _step(p[0]) == step] for step in steps]
    laws = [_law([(r, s) for _, r, s in here], n_bootstrap, seed) for here in at]
    alone = [[_law([(r, s) for row, r, s in here if row["seed"] == k], 0, seed)
              for k in sorted({row["seed"] for row, _, _ in here})] for here in at]
    entry = {"law": laws}
    for name in ("A", "B"):
        entry[name] = _series([[fit[name] for fit in fits if fit] for fits in alone],
                              [law[name] if law else None for law in laws])
    entry["mu_pw"] = {f"{m:g}": {q: _series([[_quantity(q, row, s) for row, _, s in here if row["mu_pw"] == m]
                                             for here in at]) for q in QUANTITIES}
                      for m in sorted({row["mu_pw"] for row, _, _ in points})}
    return entry


def step_table(rows, *, slip=package_slip, n_bootstrap=2000, seed=0):
    """The rule's step 1: per shape and dt the slip law, per mu_pw the realisations' statistics.

    Parameters
    ----------
    rows : list of dict
        runs.csv rows (SI units).
    slip : callable
        ``slip(row) -> (r, slip_number)`` [1], the reading.
    n_bootstrap, seed : int
        Of the per-step fits (:func:`~granular_slip.analysis.fit.fit_slip_law`); the fits of one
        realisation alone have none.

    Returns
    -------
    dict
        ``steps``: dt sqrt(g/d) ascending; ``shapes``: per shape ``law`` (per step n_points, A, B,
        A_ci, B_ci; None below 3 points), and ``A``, ``B`` and ``mu_pw`` (per mu_pw, per quantity of
        :data:`QUANTITIES`) as series, lists over the steps: ``value`` (the law's A or B, the
        realisations' mean; None without), ``sd`` (between realisations, None below 2), ``n``,
        ``error`` (the sd at the end steps, their mean at the others).
    """
    if not callable(slip):
        raise ValueError(f"step_table: slip must be a callable row -> (ratio, slip_number), got {slip!r}")
    fitted, _ = partition_runs(rows)
    points = [(row, *slip(row)) for row in fitted]
    steps = sorted({_step(row) for row in fitted})
    return {"steps": steps, "shapes": {shape: _shape_entry([p for p in points if p[0]["shape"] == shape], steps,
                                                           n_bootstrap, seed)
                                       for shape in sorted({row["shape"] for row in fitted})}}


@dataclass(frozen=True)
class Extrapolation:
    """X at dt -> 0 (units of X).

    Attributes
    ----------
    value, error : float
        X0 and its error; with ``linear`` False, X at the smallest step and its error.
    slope : float
        c of the fit X0 + c dt [X per unit dt sqrt(g/d)].
    linear : bool
        Every residual within :data:`RESIDUAL_BOUND` errors (an unknown, NaN, error never fails it).
    """

    value: float
    error: float
    slope: float
    linear: bool


def extrapolate(dts, values, errors):
    """The rule's step 2: least squares X(dt) = X0 + c dt over the dt <= :data:`FIT_MAX_STEP`; X0's
    error the fit's standard error (residual variance over n - 2), at least the smallest step's.

    Parameters
    ----------
    dts : array_like of shape (n_steps,)
        Distinct dt sqrt(g/d) [1], > 0; at least 3 of them <= FIT_MAX_STEP.
    values, errors : array_like of shape (n_steps,)
        X, finite, and its errors, >= 0 or NaN (unknown).

    Returns
    -------
    Extrapolation
    """
    dts, values, errors = (np.asarray(a, dtype=np.float64) for a in (dts, values, errors))
    if dts.ndim != 1 or values.shape != dts.shape or errors.shape != dts.shape:
        raise ValueError(f"extrapolate: dts, values and errors must be 1-D of one length, got shapes "
                         f"{dts.shape}, {values.shape}, {errors.shape}")
    keep = _in_fit(dts)
    if np.any(dts <= 0) or np.unique(dts).size < dts.size or keep.sum() < 3:
        raise ValueError(f"extrapolate: dts must be distinct, > 0, 3 of them <= {FIT_MAX_STEP}; got {dts.tolist()}")
    if not np.all(np.isfinite(values[keep])) or np.any(errors[keep] < 0):
        raise ValueError(f"extrapolate: values must be finite and errors >= 0 or NaN, got {values.tolist()}, "
                         f"{errors.tolist()}")
    t, x, e = dts[keep], values[keep], errors[keep]
    design = np.column_stack([np.ones_like(t), t])
    (value, slope), *_ = np.linalg.lstsq(design, x, rcond=None)
    residuals = x - design @ np.array([value, slope])
    variance = np.linalg.inv(design.T @ design)[0, 0] * (residuals @ residuals) / (t.size - 2)
    smallest = int(np.argmin(t))
    if np.any(np.abs(residuals) > RESIDUAL_BOUND * e):
        return Extrapolation(float(x[smallest]), float(e[smallest]), float(slope), False)
    return Extrapolation(float(value), float(np.fmax(math.sqrt(variance), e[smallest])), float(slope), True)


def _limit(steps, series):
    """The JSON dict of a series' `extrapolate`, None with fewer than 3 steps of a value in the fit."""
    usable = [(t, v, math.nan if e is None else e) for t, v, e in zip(steps, series["value"], series["error"])
              if v is not None and _in_fit(t)]
    if len(usable) < 3:
        return None
    return {key: value if key == "linear" else _number(value)
            for key, value in asdict(extrapolate(*zip(*usable))).items()}


def dt_zero(table):
    """The dt -> 0 values of a `step_table`: per shape ``A``, ``B`` and ``mu_pw`` (per quantity),
    each the fields of `Extrapolation` or None (fewer than 3 steps with a value)."""
    steps = table["steps"]
    return {shape: {"A": _limit(steps, entry["A"]), "B": _limit(steps, entry["B"]),
                    "mu_pw": {m: {q: _limit(steps, s) for q, s in series.items()}
                              for m, series in entry["mu_pw"].items()}}
            for shape, entry in table["shapes"].items()}


def _within(value, limit, tolerance, relative):
    if value is None or limit is None or limit["value"] is None or (relative and limit["value"] == 0):
        return False
    return abs(value / limit["value"] - 1 if relative else value - limit["value"]) <= tolerance


def _converged(entry, limit, k):
    """The rule's step 3 at step index k for one shape."""
    return (_within(entry["A"]["value"][k], limit["A"], LETTER_TOLERANCE_A, True)
            and _within(entry["B"]["value"][k], limit["B"], LETTER_TOLERANCE_B, False)
            and all(_within(series["flow_rate"]["value"][k], limit["mu_pw"][m]["flow_rate"], FLOW_RATE_TOLERANCE,
                            True) for m, series in entry["mu_pw"].items()))


def largest_step(table, limits):
    """The rule's step 3: the largest dt sqrt(g/d) of ``table`` (`step_table`) at which, for every
    shape, A lies within LETTER_TOLERANCE_A (relative) and B within LETTER_TOLERANCE_B of their
    ``limits`` (`dt_zero`), and every mu_pw's flow rate within :data:`FLOW_RATE_TOLERANCE` of its
    own; None when no step passes (a missing value fails)."""
    passing = [step for k, step in enumerate(table["steps"]) if table["shapes"]
               and all(_converged(entry, limits[shape], k) for shape, entry in table["shapes"].items())]
    return passing[-1] if passing else None


def flow_rate_offset(table, limits):
    """``mean`` over shapes and mu_pw of |Q / Q0 - 1| [1] at the largest step of ``table``
    (`step_table`, Q0 of ``limits``, `dt_zero`), its standard ``error`` and the count ``n``; None
    without a term. A term's error is sigma_Q / Q0 and Q sigma_Q0 / Q0^2 in quadrature (the largest
    step lies outside the dt -> 0 fit: Q and Q0 are independent), the mean's sqrt(sum) / n; NaN
    when an error is unknown."""
    terms, variances = [], []
    for shape, entry in table["shapes"].items():
        for m, series in entry["mu_pw"].items():
            q, sigma = series["flow_rate"]["value"][-1], series["flow_rate"]["error"][-1]
            limit = limits[shape]["mu_pw"][m]["flow_rate"]
            if q is None or limit is None or not limit["value"]:
                continue
            q0, sigma0 = limit["value"], math.nan if limit["error"] is None else limit["error"]
            terms.append(abs(q / q0 - 1))
            variances.append(((math.nan if sigma is None else sigma) / q0) ** 2 + (q * sigma0 / q0 ** 2) ** 2)
    if not terms:
        return None
    return {"mean": float(np.mean(terms)), "error": math.sqrt(sum(variances)) / len(terms), "n": len(terms)}


def faster_convention(a, b):
    """The rule's step 4: of ``a`` and ``b``, each ``(name, table, limits)`` (`step_table`,
    `dt_zero`), the name of the one whose flow rates at the largest step lie nearer their dt -> 0
    values (`flow_rate_offset`) when the two means differ by more than their standard errors added
    in quadrature; None otherwise, or without an offset."""
    (name_a, *of_a), (name_b, *of_b) = a, b
    offset_a, offset_b = flow_rate_offset(*of_a), flow_rate_offset(*of_b)
    if offset_a is None or offset_b is None:
        return None
    if not abs(offset_a["mean"] - offset_b["mean"]) > math.hypot(offset_a["error"], offset_b["error"]):
        return None
    return name_a if offset_a["mean"] < offset_b["mean"] else name_b


def _letter_slip(processed, rows, convention):
    """The letter's reading of ``rows`` (profiles under ``processed``) as a `step_table` slip."""
    profiles = dict(zip((row["name"] for row in rows), load_profiles(processed, rows)))

    def slip(row):
        reading = wall_reading(row, profiles[row["name"]], convention)
        return reading.ratio, reading.slip_number
    return slip


def study(data_dir, presets=STUDY_PRESETS, reading="letter", *, n_bootstrap=2000, seed=0):
    """Apply the rule to the committed rows of ``data_dir/processed/<preset>/runs.csv``.

    ``data_dir`` is the repository's ``data/``; a preset without runs.csv is left out; ``reading``
    is "letter" or "package"; ``n_bootstrap`` and ``seed`` as in `step_table`. Returns a JSON-ready
    dict: ``reading``, ``conventions`` (per preset ``table``, ``dt_zero``, ``largest_step``,
    ``flow_rate_offset``) and ``faster_convention`` (None unless two presets have runs).
    """
    convention = reading_convention(data_dir, reading)
    conventions = {}
    for preset in presets:
        processed = Path(data_dir) / "processed" / preset
        if not (processed / "runs.csv").exists():
            continue
        rows, _ = partition_runs(campaign_rows(data_dir, preset))
        slip = package_slip if reading == "package" else _letter_slip(processed, rows, convention)
        table = step_table(rows, slip=slip, n_bootstrap=n_bootstrap, seed=seed)
        limits = dt_zero(table)
        offset = flow_rate_offset(table, limits)
        conventions[preset] = {"table": table, "dt_zero": limits, "largest_step": largest_step(table, limits),
                               "flow_rate_offset": offset and {**offset, "error": _number(offset["error"])}}
    faster = (faster_convention(*[(name, c["table"], c["dt_zero"]) for name, c in conventions.items()])
              if len(conventions) == 2 else None)
    return {"reading": reading, "conventions": conventions, "faster_convention": faster}


def main(argv=None):
    """Write :data:`STUDY` under ``data/`` (argument: the data directory, default ``data``), one
    `study` per reading; exit code 2 with a one-line error for bad input."""
    args = sys.argv[1:] if argv is None else argv
    data_dir = Path(args[0]) if args else Path("data")
    try:
        result = {reading: study(data_dir, reading=reading) for reading in ("letter", "package")}
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    (data_dir / STUDY).parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(data_dir / STUDY) as temporary:
        temporary.write_text(json.dumps(result, indent=2, allow_nan=False) + "\n")
    for reading, entry in result.items():
        for preset, convention in entry["conventions"].items():
            print(f"{reading} reading, {preset}: largest step {convention['largest_step']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
