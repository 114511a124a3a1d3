"""The elongated grain's elliptic factor, chosen by the rule of
``data/processed/elliptic-factor-band/decision_rule.md``.

The letter never states the factor. The rule chooses it on one number, the ratio of the elongated
grain's A to the regular pentagons' A under the same conventions (``letter-vertex-gaps``, the
letter's reading), against the letter's 2.2 / 4.23:

* the band (preset ``elliptic-factor-band``) gives A per factor; ln A is interpolated linearly in
  the factor between the two factors whose ratios bracket the target, and rounded to
  :data:`FACTOR_STEP`;
* the factor of the full series (at least :data:`FULL_SERIES_POINTS` mu_pw) is chosen if the
  interval of its ratio holds the target, else the measured factor whose ratio is nearest, named
  with its miss;
* the check at dt sqrt(g/d) = 0.01 (preset ``elliptic-factor-band-dt0.01``): the ratio within
  :data:`CHECK_TOLERANCE_A` of the ratio at dt 0.05, or inside its own interval, and B within
  :data:`CHECK_TOLERANCE_B`.

Ratio intervals combine the two 95 % bootstrap intervals of A in log space: each side's
half-widths of ln A (lower and upper apart) added in quadrature, the two fits being of
independent runs.

``python -m granular_slip.analysis.elliptic_factor`` writes :data:`CHOICE`.
"""
import json
import math
import sys
from pathlib import Path

from granular_slip.analysis.attribution import load_profiles
from granular_slip.analysis.conventions import fit_convention
from granular_slip.analysis.fit import (LETTER_SLIP_LAWS, LETTER_TOLERANCE_A, LETTER_TOLERANCE_B, campaign_rows,
                                        partition_runs, select_rows)
from granular_slip.analysis.readings import reading_convention, reading_table
from granular_slip.io.atomic import atomic_write

#: The letter's ratio of the elongated to the regular A.
TARGET_RATIO = LETTER_SLIP_LAWS["elongated"][0] / LETTER_SLIP_LAWS["regular"][0]
#: The presets of the band, of the regular pentagons and of the check at dt 0.01.
BAND_PRESET, REGULAR_PRESET, CHECK_PRESET = "elliptic-factor-band", "letter-vertex-gaps", "elliptic-factor-band-dt0.01"
#: The resolution of the interpolated factor (the rule's amendment: one factor's ratio interval
#: spans about this much factor where the band is steep), and the fewest mu_pw of a full series.
FACTOR_STEP, FULL_SERIES_POINTS = 0.025, 6
#: The check's tolerances: the letter's on A (relative, on the ratio) and on B (absolute).
CHECK_TOLERANCE_A, CHECK_TOLERANCE_B = LETTER_TOLERANCE_A, LETTER_TOLERANCE_B
#: The file the choice is written to, relative to ``data/``.
CHOICE = Path("processed") / BAND_PRESET / "choice.json"


def ratio_interval(A, A_ci, A_regular, A_regular_ci):
    """95 % interval of A / A_regular from the two fits' intervals (log-space quadrature).

    Parameters
    ----------
    A, A_regular : float
        The two prefactors [1], > 0.
    A_ci, A_regular_ci : sequence of 2 float
        Their 95 % intervals [1].

    Returns
    -------
    tuple of 2 float
    """
    ratio = A / A_regular
    low = math.hypot(math.log(A / A_ci[0]), math.log(A_regular_ci[1] / A_regular))
    high = math.hypot(math.log(A_ci[1] / A), math.log(A_regular / A_regular_ci[0]))
    return ratio * math.exp(-low), ratio * math.exp(high)


def _entry(fit, regular):
    """A factor's fit with its ratio to ``regular`` (None where there is no law)."""
    entry = {key: fit[key] for key in ("elliptic_factor", "n_points", "A", "A_ci", "B", "B_ci")}
    if fit["A"] is None:
        return {**entry, "ratio": None, "ratio_ci": None}
    return {**entry, "ratio": fit["A"] / regular["A"],
            "ratio_ci": list(ratio_interval(fit["A"], fit["A_ci"], regular["A"], regular["A_ci"]))}


def interpolated_factor(band, target=TARGET_RATIO):
    """The factor where the band's ln A (as a ratio) crosses ``target``, linear between the two
    neighbouring factors that bracket it; None when no neighbours do.

    Parameters
    ----------
    band : sequence of dict
        Entries with ``elliptic_factor`` and ``ratio`` (None: skipped), any order.
    target : float

    Returns
    -------
    float or None
    """
    measured = sorted((e["elliptic_factor"], e["ratio"]) for e in band if e["ratio"] is not None)
    for (f0, r0), (f1, r1) in zip(measured, measured[1:]):
        if (r0 - target) * (r1 - target) <= 0 and r0 != r1:
            return f0 + (f1 - f0) * math.log(r0 / target) / math.log(r0 / r1)
    return None


def choose(band, full_factor, target=TARGET_RATIO):
    """The rule's choice among the band's factors.

    Parameters
    ----------
    band : sequence of dict
        As for :func:`interpolated_factor`, with ``n_points`` and ``ratio_ci``.
    full_factor : float or None
        The factor of the full series (the interpolated factor, rounded).

    Returns
    -------
    dict
        ``elliptic_factor``, ``ratio``, ``miss`` (ratio - target), ``holds_target`` (the
        interval holds it) and ``how`` (which branch of the rule chose).
    """
    full = next((e for e in band if full_factor is not None and math.isclose(e["elliptic_factor"], full_factor)
                 and e["ratio"] is not None and e["n_points"] >= FULL_SERIES_POINTS), None)
    if full is not None and full["ratio_ci"][0] <= target <= full["ratio_ci"][1]:
        chosen, how = full, "the full series' interval holds the target"
    else:
        chosen = min((e for e in band if e["ratio"] is not None), key=lambda e: abs(e["ratio"] - target))
        how = ("no full series of at least {} mu_pw".format(FULL_SERIES_POINTS) if full is None
               else "the full series' interval misses the target") + ": the nearest ratio"
    return {"elliptic_factor": chosen["elliptic_factor"], "ratio": chosen["ratio"],
            "ratio_ci": chosen["ratio_ci"], "miss": chosen["ratio"] - target,
            "holds_target": chosen["ratio_ci"][0] <= target <= chosen["ratio_ci"][1], "how": how}


def step_check(at_letter_step, fine_regular, fine_elongated):
    """The check of the chosen grain at dt sqrt(g/d) = 0.01 against its fit at the letter's step.

    Parameters
    ----------
    at_letter_step : dict
        The chosen factor's band entry (ratio, ratio_ci, B).
    fine_regular, fine_elongated : dict or None
        The fits at dt 0.01 (keys of :func:`~granular_slip.analysis.fit.fit_table`); None when not
        run (then the check is partial: A of the grain alone).

    Returns
    -------
    dict
    """
    if fine_elongated is None or fine_elongated["A"] is None:
        return {"state": "not run"}
    out = {"elongated": {key: fine_elongated[key] for key in ("n_points", "A", "A_ci", "B", "B_ci")},
           "B_change": fine_elongated["B"] - at_letter_step["B"]}
    b_holds = abs(out["B_change"]) <= CHECK_TOLERANCE_B
    if fine_regular is None or fine_regular["A"] is None:
        out["A_change"] = fine_elongated["A"] / at_letter_step["A"] - 1.0
        out["state"] = "partial: no regular law at dt 0.01, A of the grain alone"
        out["holds"] = abs(out["A_change"]) <= CHECK_TOLERANCE_A and b_holds
        return out
    fine = _entry({**fine_elongated, "elliptic_factor": at_letter_step["elliptic_factor"]}, fine_regular)
    out["regular"] = {key: fine_regular[key] for key in ("n_points", "A", "A_ci", "B", "B_ci")}
    out.update(ratio=fine["ratio"], ratio_ci=fine["ratio_ci"], ratio_change=fine["ratio"] / at_letter_step["ratio"] - 1.0)
    ratio_holds = (abs(out["ratio_change"]) <= CHECK_TOLERANCE_A
                   or fine["ratio_ci"][0] <= at_letter_step["ratio"] <= fine["ratio_ci"][1])
    out.update(state="complete", holds=ratio_holds and b_holds)
    return out


def letter_fit(data_dir, preset, rows, *, n_bootstrap=2000):
    """The slip law of ``rows`` of ``preset`` under the letter's reading, with the letter's other claims.

    Parameters
    ----------
    data_dir : path
        The repository's ``data/``.
    preset : str
        The campaign whose profiles the rows have.
    rows : list of dict
        runs.csv rows; those :func:`~granular_slip.analysis.fit.partition_runs` keeps are fitted.
    n_bootstrap : int

    Returns
    -------
    dict
        ``n_points``, ``A``, ``A_ci``, ``B``, ``B_ci`` (None without a law), and the (min, max) over
        the runs of ``inertial_number`` (I_w at the wall), ``rolling_over_sliding`` and
        ``flow_rate_excess`` (over a Coulomb wall; :class:`~granular_slip.analysis.conventions.ConventionFit`).
    """
    fitted, _ = partition_runs(rows)
    fit = fit_convention(fitted, load_profiles(Path(data_dir) / "processed" / preset, fitted),
                         reading_convention(data_dir, "letter"), n_bootstrap=n_bootstrap)
    found = math.isfinite(fit.A)
    return {"n_points": fit.n_points, "A": fit.A if found else None, "A_ci": list(fit.A_ci) if found else None,
            "B": fit.B if found else None, "B_ci": list(fit.B_ci) if found else None,
            "inertial_number": list(fit.inertial_number), "rolling_over_sliding": list(fit.rolling_over_sliding),
            "flow_rate_excess": list(fit.flow_rate_excess)}


def claims(data_dir, preset, elliptic_factor):
    """The letter's other claims on the elongated runs of one factor of ``preset`` (:func:`letter_fit`)."""
    rows = select_rows(campaign_rows(data_dir, preset), shape="elongated", elliptic_factor=elliptic_factor)
    fit = letter_fit(data_dir, preset, rows, n_bootstrap=0)
    return {key: fit[key] for key in ("inertial_number", "rolling_over_sliding", "flow_rate_excess")}


def _fits(data_dir, preset):
    """The letter-reading fits of ``preset``, or {} when it has no runs yet."""
    if not (Path(data_dir) / "processed" / preset / "runs.csv").exists():
        return {}
    return reading_table(data_dir, preset, "letter")


def decide(data_dir):
    """Apply the rule to the committed runs of ``data_dir`` (the repository's ``data/``).

    Returns
    -------
    dict
        ``target_ratio``, ``regular`` (the calibration's law), ``band`` (per factor),
        ``interpolated_factor``, ``full_series_factor``, ``choice`` and ``check``.
    """
    regular = _fits(data_dir, REGULAR_PRESET)["regular"]
    fits = _fits(data_dir, BAND_PRESET)
    band = sorted((_entry(fit, regular) for name, fit in fits.items() if name.startswith("elongated_ef")),
                  key=lambda e: e["elliptic_factor"])
    crossing = interpolated_factor(band)
    full_factor = None if crossing is None else round(round(crossing / FACTOR_STEP) * FACTOR_STEP, 10)
    choice = choose(band, full_factor)
    chosen = next(e for e in band if e["elliptic_factor"] == choice["elliptic_factor"])
    fine = _fits(data_dir, CHECK_PRESET)
    check = step_check(chosen, fine.get("regular"), fine.get(f"elongated_ef{choice['elliptic_factor']:g}"))
    choice["claims"] = claims(data_dir, BAND_PRESET, choice["elliptic_factor"])
    return {"target_ratio": TARGET_RATIO, "regular": {key: regular[key] for key in ("n_points", "A", "A_ci", "B", "B_ci")},
            "band": band, "interpolated_factor": crossing, "full_series_factor": full_factor,
            "choice": choice, "check": check}


def main(argv=None):
    """Write :data:`CHOICE` under ``data/`` (argument: the data directory, default ``data``)."""
    args = sys.argv[1:] if argv is None else argv
    data_dir = Path(args[0]) if args else Path("data")
    decision = decide(data_dir)
    with atomic_write(data_dir / CHOICE) as temporary:
        temporary.write_text(json.dumps(decision, indent=2) + "\n")
    c = decision["choice"]
    print(f"elliptic factor {c['elliptic_factor']:g}: ratio {c['ratio']:.3f} "
          f"[{c['ratio_ci'][0]:.3f}, {c['ratio_ci'][1]:.3f}] against {TARGET_RATIO:.3f} ({c['how']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
