"""The two readings of the slip number that ``granular-slip fit`` fits a campaign's slip law under.

* ``"package"``: the package's own wall measurement, the ``slip_number`` and ``mu_w`` of
  ``runs.csv``: v_slip of the grains pressing on the base over gamma_dot of layers 2-4
  (:func:`granular_slip.analysis.fit.fit_table`, the published fits);
* ``"letter"``: the letter's reading as the decision rule of ``data/README.md`` chooses it,
  ``processed/attribution/decision.json`` (:func:`granular_slip.analysis.attribution.build`):
  v_slip and gamma_dot of the Bagnold profile fitted to the bulk, at the wall, read from the
  runs' committed profiles (:func:`granular_slip.analysis.conventions.fit_convention`).

Both fit the same runs (:func:`granular_slip.analysis.fit.partition_runs`) in the same groups
(:func:`granular_slip.analysis.fit.fit_groups`); under ``"letter"`` a run whose reading is not
positive (a Bagnold profile that reaches zero above the wall) is left out as well.
"""
import math
from pathlib import Path

from granular_slip.analysis.attribution import DECISION, decided_convention, load_profiles
from granular_slip.analysis.conventions import PACKAGE_CONVENTION, fit_convention
from granular_slip.analysis.fit import campaign_rows, fit_groups, fit_table, group_fit, partition_runs

#: The readings, the package's first (the default).
READINGS = ("package", "letter")


def reading_convention(data_dir, reading):
    """The :class:`~granular_slip.analysis.conventions.Convention` of ``reading``.

    Raises
    ------
    ValueError
        An unknown reading, or ``"letter"`` before ``granular-slip attribution`` has written
        ``data_dir/processed/attribution/decision.json``.
    """
    if reading not in READINGS:
        raise ValueError(f"reading = {reading!r} must be one of {', '.join(map(repr, READINGS))}")
    if reading == "package":
        return PACKAGE_CONVENTION
    chosen = decided_convention(data_dir)
    if chosen is None:
        raise ValueError(f"{Path(data_dir) / DECISION}: no decision of the letter's reading: "
                         "run 'granular-slip attribution' first")
    return chosen


def _letter_entry(rows, shape, elliptic_factor, convention, profiles_dir, n_bootstrap, seed):
    """The entry of one group under ``convention``, with the keys of `fit_table`'s."""
    fitted, excluded = partition_runs(rows, shape=shape, elliptic_factor=elliptic_factor)
    fit = fit_convention(fitted, load_profiles(profiles_dir, fitted), convention, n_bootstrap=n_bootstrap,
                         seed=seed)
    found = math.isfinite(fit.A)
    return {"shape": shape, "elliptic_factor": elliptic_factor, "n_points": fit.n_points,
            "n_excluded": len(excluded) + fit.n_runs - fit.n_points,
            "A": fit.A if found else None, "B": fit.B if found else None,
            "A_ci": list(fit.A_ci) if found else None, "B_ci": list(fit.B_ci) if found else None,
            "method": fit.method, "reduced_chi2": None, "reduced_chi2_bound": None}


def group_entry(rows, shape, elliptic_factor, reading, data_dir, processed, *, n_bootstrap=2000, seed=0):
    """The entry of one (shape, elliptic factor) group of ``rows`` under ``reading``, with the keys
    of :func:`granular_slip.analysis.fit.fit_table`'s; ``processed`` holds the runs' profiles."""
    convention = reading_convention(data_dir, reading)
    if reading == "package":
        return group_fit(rows, shape, elliptic_factor, n_bootstrap, seed)
    return _letter_entry(rows, shape, elliptic_factor, convention, processed, n_bootstrap, seed)


def reading_table(data_dir, preset, reading="package", *, n_bootstrap=2000, seed=0):
    """Slip-law fits of a campaign's runs under ``reading``, by shape and by elliptic factor.

    Parameters
    ----------
    data_dir : path
        The repository's ``data/`` directory: ``processed/<preset>/runs.csv`` and, for
        ``"letter"``, ``processed/<preset>/profiles/`` and ``processed/attribution/decision.json``.
    preset : str
        Campaign name.
    reading : {"package", "letter"}
    n_bootstrap, seed
        As in :func:`granular_slip.analysis.fit.fit_slip_law`.

    Returns
    -------
    dict of str to dict
        The entries of :func:`granular_slip.analysis.fit.fit_table`, each with ``reading`` (its
        name) and ``reading_label`` (the convention's label) added. Under ``"letter"``,
        ``n_points`` counts the runs of positive reading, ``n_excluded`` the others, and
        ``reduced_chi2`` and its bound are None: the runs' batch-means errors are those of the
        package's slip numbers.

    Raises
    ------
    ValueError
        An unknown preset or reading, or ``"letter"`` without the decision.
    """
    convention = reading_convention(data_dir, reading)
    if reading == "package":
        table = fit_table(data_dir, preset, n_bootstrap=n_bootstrap, seed=seed)
    else:
        rows = campaign_rows(data_dir, preset)
        groups = fit_groups(rows, preset)
        profiles_dir = Path(data_dir) / "processed" / preset
        entries = {group: _letter_entry(rows, *group, convention, profiles_dir, n_bootstrap, seed)
                   for group in dict.fromkeys(groups.values())}
        table = {name: dict(entries[group]) for name, group in groups.items()}
    for entry in table.values():
        entry.update(reading=reading, reading_label=convention.label)
    return table
