"""One chute's flow from a preset's committed continuum: what ``granular-slip predict`` prints.

The parameters are those fitted to every run of the preset (``in_sample`` of its
``continuum.json``, :mod:`granular_slip.continuum.predictions`). A chute is given as a run is
configured: theta, the bed height H / d (``chute.height``), mu_pw and the grain; d, g and rho_p
are those of the preset's base case. The bed holds as many grains per unit height as the grain's
steady runs do, a solid height M = H <M / H> (their mean), and flows as a layer M / phi(I) thick,
as each run is predicted.
"""
import math
from pathlib import Path

from granular_slip.campaign import PRESETS, base_columns, read_rows, run_label
from granular_slip.config import RunConfig
from granular_slip.continuum.model import NoSteadyFlow, Rheology, SlipLaw, chute_flow
from granular_slip.continuum.predictions import CASES, continuum_path, group_name, read_continuum

#: The grains of ``granular-slip predict``: "elongated" is the preset's base elliptic factor, or its only one.
GRAINS = ("elongated", "regular")
#: How the cases of :data:`~granular_slip.continuum.predictions.CASES` are printed.
LABELS = {"no-slip": "no-slip", "coulomb": "Coulomb sliding at μ_pw", "slip-law": "slip law, letter's reading",
          "slip-law, package reading": "slip law, package's reading"}
#: The runs.csv columns the nearest run is chosen by (with the grain).
NEAREST_COLUMNS = ("angle_deg", "height", "mu_pw", "gravity", "density")


def grain_group(table, preset, grain):
    """The name (``group_name``) of the group of ``grain`` in a preset's ``continuum.json``.

    Raises
    ------
    ValueError
        The preset has no fitted group of that grain, or several elongated ones, none the base case's.
    """
    groups = table["in_sample"]["groups"]
    if grain == "regular":
        chosen = [name for name in groups if name == "regular"]
    else:
        chosen = [name for name, group in groups.items() if group["shape"] == "elongated"]
        base = base_columns(preset)
        if base["shape"] == "elongated" and group_name("elongated", base["elliptic_factor"]) in chosen:
            chosen = [group_name("elongated", base["elliptic_factor"])]
    if len(chosen) != 1:
        found = f"several elongated grains ({', '.join(chosen)})" if chosen else f"no fitted {grain} grain"
        raise ValueError(f"grain {grain!r}: preset {preset!r} has {found}; its grains are {', '.join(groups)}")
    return chosen[0]


def angle_range(group):
    """The open range of theta [degrees] with a steady, dense flow of a group's rheology.

    (atan mu_s, atan mu_2), the upper end lowered to atan mu(I) where phi(I) reaches 0.
    """
    rheology = Rheology(**group["rheology"]["rheology"])
    high = rheology.mu_2
    if rheology.phi_min < rheology.phi_max:
        high = min(high, float(rheology.friction(rheology.I_ref * rheology.phi_max
                                                 / (rheology.phi_max - rheology.phi_min))))
    return math.degrees(math.atan(rheology.mu_s)), math.degrees(math.atan(high))


def scene(preset):
    """(d [m], g [m/s^2], rho_p [kg/m^3]) of the preset's base case."""
    config = RunConfig.from_dict(PRESETS[preset].base)
    return config.particles.diameter, config.chute.gravity, config.particles.density


def _log_distance(row, target):
    return math.fsum(math.log(row[column] / target[column]) ** 2 for column in NEAREST_COLUMNS)


def nearest_run(rows, shape, elliptic_factor, target):
    """The row of ``rows`` of the grain closest to ``target``, a steady one first on a tie.

    Parameters
    ----------
    rows : list of dict
        runs.csv rows.
    shape : str
    elliptic_factor : float
    target : dict
        The values of :data:`NEAREST_COLUMNS`, each > 0.

    Returns
    -------
    dict or None
        The row of least sum of squared log ratios over :data:`NEAREST_COLUMNS`; None without a run of
        the grain.
    """
    chosen = [row for row in rows if row["shape"] == shape and row["elliptic_factor"] == elliptic_factor]
    if not chosen:
        return None
    return min(chosen, key=lambda row: (_log_distance(row, target), row["steady"] is not True))


def _parameters(group):
    """The group's rheology and slip laws, each value with its 95 % interval."""
    fit = group["rheology"]
    names = ("mu_s", "mu_2", "I_0", "phi_max", "phi_min")
    return {"rheology": {name: {"value": fit["rheology"][name], "interval": fit["intervals"][name]} for name in names},
            "fixed": fit["fixed"], "phi_trend": fit["phi_trend"], "n_runs": fit["n_runs"], "n_angles": fit["n_angles"],
            "slip_laws": {reading: {key: law[key] for key in ("A", "A_ci", "B", "B_ci", "n_points")}
                          for reading, law in group["slip_laws"].items()}}


def _case(angle_deg, layer, mu_pw, scene_values, rheology, boundary, law):
    """``flow_rate`` [m^2/s], ``v_slip`` [m/s] and ``why_not`` of one case (the numbers None without a flow)."""
    entry = {"boundary": boundary, "reading": None if law is None else law["reading"], "flow_rate": None,
             "v_slip": None, "why_not": None}
    if law is not None and law["A"] is None:
        entry["why_not"] = f"no slip law under the {law['reading']} reading ({law['n_points']} runs, 3 needed)"
        return entry
    diameter, gravity, density = scene_values
    try:
        flow = chute_flow(angle_deg, layer, mu_pw, diameter=diameter, gravity=gravity, density=density,
                          rheology=rheology, boundary=boundary, slip=SlipLaw(law["A"], law["B"]) if law else None,
                          n_points=2)
    except NoSteadyFlow as error:
        entry["why_not"] = str(error)
        return entry
    entry.update(flow_rate=flow.flow_rate, v_slip=flow.v_slip)
    return entry


def chute_prediction(data_dir, preset, grain, angle_deg, height, mu_pw):
    """The flow of one chute under every case of :data:`~granular_slip.continuum.predictions.CASES`.

    Parameters
    ----------
    data_dir : path
        ``data/``: ``processed/<preset>/continuum.json`` and ``runs.csv``.
    preset : str
    grain : {"elongated", "regular"}
        :func:`grain_group`.
    angle_deg : float
        theta [degrees], inside :func:`angle_range` of the grain.
    height : float
        The bed height H / d, as ``chute.height`` configures a run.
    mu_pw : float
        > 0.

    Returns
    -------
    dict
        The inputs; ``group``, ``elliptic_factor``; ``diameter``, ``gravity``, ``density``
        (:func:`scene`); ``solid_height_per_height`` (<M / H> over ``n_steady`` runs),
        ``solid_height`` and ``layer_height`` [d], ``inertial_number``, ``solid_fraction``;
        ``cases`` (by case: ``flow_rate`` [m^2/s], ``v_slip`` [m/s], ``why_not``); ``parameters``
        (the group's fitted values with 95 % intervals, NaN as None); ``nearest_run`` (its runs.csv
        values, measured ``flow_rate`` and, for a steady run, the committed ``predicted`` flow rates).
    """
    table = read_continuum(data_dir, preset)
    name = grain_group(table, preset, grain)
    group = table["in_sample"]["groups"][name]
    rows = read_rows(Path(data_dir) / "processed" / preset / "runs.csv")
    by_name = {row["name"]: row for row in rows}
    committed = [p for p in table["in_sample"]["predictions"] if p["group"] == name]
    per_height = math.fsum(p["solid_height"] / by_name[p["name"]]["height"] for p in committed) / len(committed)
    rheology = Rheology(**group["rheology"]["rheology"])
    inertial = rheology.inertial_number(math.tan(math.radians(angle_deg)))
    phi = float(rheology.solid_fraction(inertial))
    layer = height * per_height / phi
    values = scene(preset)
    cases = {case: _case(angle_deg, layer, mu_pw, values, rheology, boundary,
                         group["slip_laws"][reading] if reading else None)
             for case, (boundary, reading) in CASES.items()}
    target = dict(zip(NEAREST_COLUMNS, (angle_deg, height, mu_pw, values[1], values[2])))
    row = nearest_run(rows, group["shape"], group["elliptic_factor"], target)
    nearest = None
    if row is not None:
        predicted = next((p["predicted"] for p in committed if p["name"] == row["name"]), None)
        nearest = {"name": row["name"], "label": run_label(row, base_columns(preset)),
                   **{column: row[column] for column in NEAREST_COLUMNS},
                   "steady": row["steady"] is True, "flowing": row["flowing"] is True, "flow_rate": row["flow_rate"],
                   "predicted": predicted}
    return {"preset": preset, "source": str(continuum_path(data_dir, preset)), "grain": grain, "group": name,
            "elliptic_factor": group["elliptic_factor"], "angle_deg": angle_deg, "height": height, "mu_pw": mu_pw,
            "ratio": math.tan(math.radians(angle_deg)) / mu_pw,
            "diameter": values[0], "gravity": values[1], "density": values[2],
            "solid_height_per_height": per_height, "n_steady": len(committed), "solid_height": height * per_height,
            "layer_height": layer, "inertial_number": inertial, "solid_fraction": phi,
            "cases": cases, "parameters": _parameters(group), "nearest_run": nearest}


def _short(value, digits=4):
    return "n/a" if value is None else f"{value:.{digits}g}"


def _with_interval(name, entry, digits=3):
    """"name = value [low, high]", the interval left out where the value is not fitted."""
    text = f"{name} = {_short(entry['value'], digits)}"
    low, high = entry["interval"] or (None, None)
    return text if low is None or high is None else f"{text} [{_short(low, digits)}, {_short(high, digits)}]"


def _law(law):
    if law["A"] is None:
        return f"no law ({law['n_points']} runs, 3 needed)"
    return (f"{_with_interval('A', {'value': law['A'], 'interval': law['A_ci']})}, "
            f"{_with_interval('B', {'value': law['B'], 'interval': law['B_ci']})} ({law['n_points']} runs)")


def _why_not(result, entry):
    if entry["flow_rate"] is not None:
        return None
    if entry["reading"] is not None and result["parameters"]["slip_laws"][entry["reading"]]["A"] is None:
        return "no slip law fitted"
    return f"no steady flow (tan θ / μ_pw = {result['ratio']:.3g} ≥ 1: the base slides)"


def _parameter_lines(parameters):
    fit = parameters["rheology"]
    friction = ", ".join(_with_interval(name, fit[key]) for name, key in (("μ_s", "mu_s"), ("μ_2", "mu_2"),
                                                                          ("I_0", "I_0")))
    lines = [f"parameters (fitted to the grain's {parameters['n_runs']} steady, flowing runs; 95 % intervals):",
             f"  μ(I): {friction}"]
    if parameters["fixed"]:
        angles = parameters["n_angles"]
        lines.append(f"        μ_s, μ_2 held at the h_stop law's tan θ1, tan θ2 (the runs span {angles} "
                     f"angle{'s' if angles > 1 else ''})")
    if parameters["phi_trend"]:
        lines.append(f"  φ(I): {_with_interval('φ_max', fit['phi_max'], 4)}, "
                     f"{_with_interval('φ_min', fit['phi_min'], 4)} (at I = 1)")
    else:
        lines.append(f"  φ(I): {_with_interval('φ', fit['phi_max'], 4)}, constant")
    return lines + [f"  {LABELS[case]}: {_law(parameters['slip_laws'][reading])}"
                    for case, (_, reading) in CASES.items() if reading]


def _nearest_lines(near):
    if near is None:
        return ["nearest measured run: none of this grain"]
    state = ", ".join(word if near[word] else f"not {word}" for word in ("steady", "flowing"))
    lines = [f"nearest measured run: {near['name']}", f"  {near['label']}; {state}; Q [m²/s]:",
             f"  {'measured':42s}{_short(near['flow_rate']):>10s}"]
    for case, q in (near["predicted"] or {}).items():
        error = f"{q / near['flow_rate'] - 1:+.1%}" if q is not None and near["flowing"] else ""
        lines.append(f"  {'the continuum, ' + LABELS[case]:42s}{_short(q):>10s}{error:>9s}")
    return lines


def format_prediction(result):
    """The text of :func:`chute_prediction`'s result, as ``granular-slip predict`` prints it."""
    grain = ("regular pentagons" if result["grain"] == "regular"
             else f"elongated pentagons (elliptic factor {result['elliptic_factor']:g})")
    lines = [f"preset {result['preset']} ({result['source']})",
             f"chute: {grain}, θ = {result['angle_deg']:g}°, bed H = {result['height']:g} d, "
             f"μ_pw = {result['mu_pw']:g} (tan θ / μ_pw = {result['ratio']:.3g})",
             f"scene: d = {result['diameter']:g} m, ρ_p = {result['density']:g} kg/m³, "
             f"g = {result['gravity']:g} m/s² (the preset's base case)",
             f"flowing layer: {result['layer_height']:.3g} d thick at I = {result['inertial_number']:.3g}, "
             f"φ = {result['solid_fraction']:.4g}, of {result['solid_height']:.3g} d of grains",
             f"  ({result['solid_height_per_height']:.3g} H, the mean over the grain's {result['n_steady']} steady runs)",
             "", f"{'boundary condition':30s}{'Q [m²/s]':>12s}{'v_slip [m/s]':>15s}"]
    for case, entry in result["cases"].items():
        why = _why_not(result, entry)
        values = f"  {why}" if why else f"{_short(entry['flow_rate']):>12s}{_short(entry['v_slip']):>15s}"
        lines.append(f"{LABELS[case]:30s}{values}")
    return "\n".join([*lines, "", *_parameter_lines(result["parameters"]), "", *_nearest_lines(result["nearest_run"])])
