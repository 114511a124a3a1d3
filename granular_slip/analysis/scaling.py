"""The gravity and density scaling of a campaign: runs that differ from its base case only in g or rho_p.

Rigid grains without cohesion have no stress scale of their own, so a chute
run in units of the mean diameter d, the time sqrt(d / g) and the density
rho_p depends on g and rho_p through nothing: the runs of the letter at
g = 19.62, 98.1 m/s^2 and rho_p = 5000, 10000 kg/m^3 must fall on the base
case once made dimensionless, up to the run-to-run scatter of a chaotic flow
(bit for bit when the factors are powers of two:
``tests/integration/test_chute_scaling_collapse.py``).

>>> row = {"gravity": 9.81, "density": 1000.0, "bed_height": 0.03, "bed_height_over_d": 30.0,
...        "slip_number": 0.5, "v_slip": 0.0495, "gamma_dot_wall": 99.0, "inertial_number_wall": 0.1,
...        "mu_w": 0.55, "pressure_wall": 196.2}
>>> round(dimensionless_wall(row)["v_slip"], 3), round(dimensionless_wall(row)["pressure_wall"], 1)
(0.5, 20.0)
"""
import math

#: Wall quantities of runs.csv and their dimension: 1, a velocity (sqrt(g d)), a rate (sqrt(g / d))
#: or a stress (rho_p g d).
WALL_DIMENSIONS = {"slip_number": "1", "v_slip": "velocity", "gamma_dot_wall": "rate",
                   "inertial_number_wall": "1", "mu_w": "1", "pressure_wall": "stress"}
#: Columns of runs.csv that a scaling run shares with the base case.
SHARED = ("shape", "elliptic_factor", "mu_pw", "angle_deg", "height")


def diameter(row):
    """Mean diameter d of a run [m], from its bed height in metres and in diameters."""
    return row["bed_height"] / row["bed_height_over_d"]


def dimensionless_wall(row):
    """The wall quantities of a runs.csv row in units of d, sqrt(d / g) and rho_p.

    Parameters
    ----------
    row : dict
        A row of runs.csv (needs gravity, density, bed_height, bed_height_over_d and the keys of
        :data:`WALL_DIMENSIONS`).

    Returns
    -------
    dict of str to float
        The keys of :data:`WALL_DIMENSIONS`, dimensionless.
    """
    d, g, rho = diameter(row), row["gravity"], row["density"]
    scale = {"1": 1.0, "velocity": math.sqrt(g * d), "rate": math.sqrt(g / d), "stress": rho * g * d}
    return {key: row[key] / scale[kind] for key, kind in WALL_DIMENSIONS.items()}


def scaling_family(rows, base):
    """The base case's row and the rows that differ from it only in g or rho_p.

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv.
    base : dict
        The base case's values of :data:`SHARED`, ``gravity`` and ``density``.

    Returns
    -------
    (dict or None, list of dict)
        The base case's row (None if it has not run) and the others, sorted by (g, rho_p).
    """
    def same(row, key):
        a, b = row[key], base[key]
        return math.isclose(a, b, rel_tol=1e-9) if isinstance(a, float) and isinstance(b, float) else a == b

    family = sorted((row for row in rows if all(same(row, key) for key in SHARED)),
                    key=lambda row: (row["gravity"], row["density"]))
    centre = next((row for row in family if same(row, "gravity") and same(row, "density")), None)
    return centre, [row for row in family if row is not centre]
