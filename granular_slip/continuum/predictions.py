"""The continuum's flow rates against a campaign's, in sample and held out: ``processed/<preset>/continuum.json``.

Each steady run is predicted from what it is given: theta, mu_pw, d, g, rho_p and its
amount of grains, the solid height M = integral of phi dy (:class:`~.calibration.BulkPoint`),
the layer's thickness being H = M / phi(I) (the deposit's height, measured at rest, is
not the flowing layer's, which dilates). Its grain's rheology and slip law
(:mod:`granular_slip.continuum.calibration`) are fitted either to every run of the
preset (in sample) or, for the held-out split, to the runs at the preset's base angle,
height, g and rho_p (:func:`granular_slip.campaign.base_columns`: the mu_pw series of
each grain) and compared on the others. The relative error is Q_predicted / Q_measured - 1,
Q_measured the run's ``flow_rate`` (integral of phi v_x dy).
"""
import json
import math
from pathlib import Path

import numpy as np

from granular_slip.analysis.fit import campaign_rows, select_rows
from granular_slip.analysis.scaling import diameter
from granular_slip.campaign import base_columns, run_label
from granular_slip.continuum.calibration import (bulk_point, fit_rheology, fit_slip, hstop_closure, read_profile,
                                                 rheology_rows)
from granular_slip.continuum.model import Rheology, SlipLaw, chute_flow
from granular_slip.io.atomic import atomic_write

#: The predictions: name -> (boundary condition, reading of its slip law). The decision rule's
#: reading ("letter": v_slip and gamma_dot of the Bagnold profile fitted to the bulk, at the wall) is
#: the continuum's own: its v_slip and gamma_dot_w are the wall values of a bulk Bagnold profile.
CASES = {"no-slip": ("no-slip", None), "coulomb": ("coulomb", None), "slip-law": ("slip-law", "letter"),
         "slip-law, package reading": ("slip-law", "package")}
#: The file of a preset, in ``data/processed/<preset>/``.
FILE_NAME = "continuum.json"
#: The columns of :func:`granular_slip.campaign.base_columns` that the held-out split's training runs share.
SPLIT_COLUMNS = ("angle_deg", "height", "gravity", "density")


def group_name(shape, elliptic_factor):
    """``"regular"`` or ``"elongated_ef<f>"``."""
    return "regular" if shape == "regular" else f"elongated_ef{elliptic_factor:g}"


def calibrate(rows, points, data_dir, processed, closure, *, n_bootstrap=2000, seed=0):
    """The rheology and the slip laws of every grain of ``rows`` with a steady, flowing run.

    Parameters
    ----------
    rows : list of dict
        runs.csv rows.
    points : dict of str to BulkPoint
        By run name, for the steady, flowing rows.
    data_dir, processed : path
        ``data/`` and ``data/processed/<preset>``.
    closure : (float, float)
        :func:`~granular_slip.continuum.calibration.hstop_closure`.
    n_bootstrap, seed : int
        As :func:`granular_slip.analysis.fit.fit_slip_law`.

    Returns
    -------
    dict of str to dict
        By :func:`group_name`: ``shape``, ``elliptic_factor``, ``rheology``
        (:func:`~granular_slip.continuum.calibration.fit_rheology`) and ``slip_laws`` by reading
        (:func:`~granular_slip.continuum.calibration.fit_slip`).
    """
    readings = [reading for _, reading in CASES.values() if reading]
    groups = {}
    for shape, factor in sorted({(row["shape"], row["elliptic_factor"]) for row in rows}):
        chosen = rheology_rows(select_rows(rows, shape=shape, elliptic_factor=factor))
        if chosen:
            groups[group_name(shape, factor)] = {
                "shape": shape, "elliptic_factor": factor,
                "rheology": fit_rheology([points[row["name"]] for row in chosen], [row["angle_deg"] for row in chosen],
                                         closure),
                "slip_laws": {reading: fit_slip(rows, shape, factor, reading, data_dir, processed,
                                                n_bootstrap=n_bootstrap, seed=seed) for reading in readings},
            }
    return groups


def _flow(row, point, rheology, boundary, law):
    """(ChuteFlow, None) of one run under one case, or (None, why not)."""
    try:
        phi = float(rheology.solid_fraction(rheology.inertial_number(math.tan(math.radians(row["angle_deg"])))))
        if law is not None and law["A"] is None:
            raise ValueError(f"no slip law under the {law['reading']} reading ({law['n_points']} points, 3 needed)")
        return chute_flow(row["angle_deg"], point.solid_height / phi, row["mu_pw"], diameter=diameter(row),
                          gravity=row["gravity"], density=row["density"], rheology=rheology, boundary=boundary,
                          slip=SlipLaw(law["A"], law["B"]) if law else None, n_points=2), None
    except ValueError as error:
        return None, str(error)


def predict(row, point, group, base):
    """The flow rate of one run under every case of :data:`CASES`.

    Parameters
    ----------
    row : dict
        Its runs.csv row.
    point : BulkPoint
    group : dict
        Its grain's entry of :func:`calibrate`.
    base : dict
        :func:`granular_slip.campaign.base_columns` of the preset (for the run's label).

    Returns
    -------
    dict
        ``name``, ``label``, ``group``, ``flowing``; the inputs ``angle_deg``, ``mu_pw`` and
        ``solid_height`` [d]; the model's ``height`` [d], ``inertial_number`` and
        ``solid_fraction`` (None when it has no flow); ``measured`` (``flow_rate``) and
        ``measured_no_slip`` (``flow_rate_no_slip``: the run's own profile less its slip)
        [m^2/s]; by case ``predicted`` [m^2/s], ``relative_error`` (None for a run that does not
        flow: its measured Q is zero) and ``why_not`` (None, or why the case has no steady flow or
        no law).
    """
    rheology = Rheology(**group["rheology"]["rheology"])
    entry = {"name": row["name"], "label": run_label(row, base),
             "group": group_name(row["shape"], row["elliptic_factor"]), "flowing": row["flowing"] is True,
             "angle_deg": row["angle_deg"], "mu_pw": row["mu_pw"],
             "solid_height": point.solid_height, "height": None, "inertial_number": None, "solid_fraction": None,
             "measured": row["flow_rate"], "measured_no_slip": row["flow_rate_no_slip"],
             "predicted": {}, "relative_error": {}, "why_not": {}}
    for case, (boundary, reading) in CASES.items():
        flow, why = _flow(row, point, rheology, boundary, group["slip_laws"][reading] if reading else None)
        if flow is not None:
            phi = float(flow.solid_fraction[0])
            entry.update(height=point.solid_height / phi, inertial_number=flow.inertial_number, solid_fraction=phi)
        entry["predicted"][case] = flow.flow_rate if flow else None
        entry["relative_error"][case] = flow.flow_rate / row["flow_rate"] - 1.0 if flow and entry["flowing"] else None
        entry["why_not"][case] = why
    return entry


def summarize(predictions):
    """Relative errors by case over the flowing runs of ``predictions``, and the flow above Coulomb's.

    Returns
    -------
    dict
        By case: ``n_runs``, ``mean`` (signed), ``mean_abs`` and ``worst`` (the error of largest
        magnitude, signed), None without a prediction; ``excess_over_coulomb_max``, the largest
        Q_measured / Q_coulomb - 1, and ``excess_over_own_no_slip_max``, the largest
        flow_rate / flow_rate_no_slip - 1 (the letter's Fig. 2 comparison: each run's profile
        less its slip).
    """
    flowing = [p for p in predictions if p["flowing"]]
    summary = {}
    for case in CASES:
        errors = np.array([p["relative_error"][case] for p in flowing if p["relative_error"][case] is not None])
        summary[case] = ({"n_runs": int(errors.size), "mean": float(errors.mean()),
                          "mean_abs": float(np.abs(errors).mean()), "worst": float(errors[np.argmax(np.abs(errors))])}
                         if errors.size else None)
    coulomb = [p["measured"] / p["predicted"]["coulomb"] - 1 for p in flowing if p["predicted"]["coulomb"]]
    summary["excess_over_coulomb_max"] = max(coulomb) if coulomb else None
    own = [p["measured"] / p["measured_no_slip"] - 1 for p in flowing if p["measured_no_slip"] > 0]
    summary["excess_over_own_no_slip_max"] = max(own) if own else None
    return summary


def _by_group(predictions):
    """:func:`summarize` of all the predictions and of each group's."""
    groups = dict.fromkeys(p["group"] for p in predictions)
    return {"all": summarize(predictions),
            **{group: summarize([p for p in predictions if p["group"] == group]) for group in groups}}


def _block(groups, predicted, points, base):
    """``groups``, the predictions of the rows of ``predicted`` whose grain they hold, their summary."""
    predictions = [predict(row, points[row["name"]], groups[group_name(row["shape"], row["elliptic_factor"])], base)
                   for row in predicted if group_name(row["shape"], row["elliptic_factor"]) in groups]
    return {"groups": groups, "predictions": predictions, "summary": _by_group(predictions)}


def continuum_table(data_dir, preset, *, n_bootstrap=2000, seed=0):
    """The continuum's parameters and predictions of a campaign (the content of ``continuum.json``).

    Parameters
    ----------
    data_dir : path
        ``data/``: ``processed/<preset>/runs.csv`` and ``profiles/``, the decision of the letter's
        reading and the h_stop brackets of the stopping protocol.
    preset : str
    n_bootstrap, seed : int
        Of the slip-law fits.

    Returns
    -------
    dict
        ``preset``, ``closure`` (mu_s, mu_2 of the h_stop law), ``in_sample`` and ``held_out``
        (None when every steady run shares the base's angle, height, g and rho_p), each with
        ``groups`` (:func:`calibrate`), ``predictions`` (:func:`predict`, every steady run of a
        calibrated grain) and ``summary`` (:func:`summarize`, of ``all`` and by group);
        ``held_out`` adds ``training``, the names of its training runs (those of the grains it tests).
    """
    rows = campaign_rows(data_dir, preset)
    processed = Path(data_dir) / "processed" / preset
    steady = [row for row in rows if row["steady"] is True]
    points = {row["name"]: bulk_point(row, read_profile(processed, row)) for row in steady}
    closure = hstop_closure(data_dir)
    base = base_columns(preset)

    def fitted(chosen):
        return calibrate(chosen, points, data_dir, processed, closure, n_bootstrap=n_bootstrap, seed=seed)

    training = [row for row in rows if all(row[column] == base[column] for column in SPLIT_COLUMNS)]
    names = {row["name"] for row in training}
    tested = [row for row in steady if row["name"] not in names]
    held_out = None
    if tested:
        grains = {(row["shape"], row["elliptic_factor"]) for row in tested}
        training = [row for row in training if (row["shape"], row["elliptic_factor"]) in grains]
        held_out = {"training": [row["name"] for row in training], **_block(fitted(training), tested, points, base)}
    return {"preset": preset, "closure": {"mu_s": closure[0], "mu_2": closure[1]},
            "in_sample": _block(fitted(rows), steady, points, base), "held_out": held_out}


def json_ready(value):
    """``value`` as JSON holds it: NaN as None, numpy scalars as Python numbers, tuples as lists."""
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(item) for item in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def continuum_path(data_dir, preset):
    """``data_dir/processed/<preset>/continuum.json``."""
    return Path(data_dir) / "processed" / preset / FILE_NAME


def write_continuum(data_dir, preset, *, n_bootstrap=2000, seed=0):
    """Write :func:`continuum_table` to :func:`continuum_path` (atomically); return it, JSON-ready."""
    table = json_ready(continuum_table(data_dir, preset, n_bootstrap=n_bootstrap, seed=seed))
    with atomic_write(continuum_path(data_dir, preset)) as temporary:
        Path(temporary).write_text(json.dumps(table, allow_nan=False, indent=1) + "\n")
    return table


def read_continuum(data_dir, preset):
    """The committed ``continuum.json`` of a preset (dict)."""
    return json.loads(continuum_path(data_dir, preset).read_text())
