"""What the figure scripts share: the style, reading runs and profiles, annotating, saving.

Importing this module loads ``figures/matplotlibrc`` (backend agg); figures are
made with `matplotlib.figure.Figure` (no pyplot state) and written atomically
as PNG and PDF into ``figures/out/``.
"""
import math
import textwrap

import matplotlib
import numpy as np
from matplotlib.figure import Figure

import paths
from granular_slip.analysis.scaling import diameter  # noqa: F401  (the figures' d of a run)
from granular_slip.analysis.shear import free_surface
from granular_slip.campaign import base_columns, preset_configs, read_rows
from granular_slip.io.atomic import atomic_write

matplotlib.rcParams.update(matplotlib.rc_params_from_file(str(paths.MATPLOTLIBRC), fail_on_error=True))

#: Marker of a run left out of fits (not steady, not flowing, or outside the law's domain).
EXCLUDED_STYLE = {"mfc": "none", "mec": "0.55", "color": "0.55", "linestyle": "none"}
#: Appended to the legend label of a run that is not steady and flowing, and its explanation.
EXCLUDED_MARK = "*"
EXCLUDED_NOTE = "; * dashed, hollow: not steady and flowing, left out of fits"
#: Font size of the footer [pt].
_FOOTER_SIZE = 5
#: Profile line of a run that is not steady and flowing (in the run's colour).
EXCLUDED_LINE = {"linestyle": "--", "linewidth": 0.7, "marker": "o", "markersize": 1.8, "mfc": "none",
                 "markeredgewidth": 0.4}
#: Profile line of a steady, flowing run (in the run's colour).
STEADY_LINE = {"marker": ".", "markersize": 2}
#: The columns a variation of the base case changes, with their symbols and units in footers.
VARIED_COLUMNS = {"mu_pw": ("μ_pw", ""), "angle_deg": ("θ", "°"), "height": ("H", " d"), "gravity": ("g", " m/s²"),
                  "density": ("ρ_p", " kg/m³")}


def runs():
    """The rows of the preset's runs.csv ([] if there is none yet)."""
    return read_rows(paths.runs_csv())


def base_case():
    """The columns of runs.csv that the preset's base configuration fixes (see campaign.base_columns)."""
    return base_columns(paths.preset())


def matching(rows, **values):
    """Rows whose columns equal every given value (floats within 1e-9)."""
    def equal(a, b):
        return math.isclose(a, b, rel_tol=1e-9) if isinstance(a, float) and isinstance(b, float) else a == b
    return [row for row in rows if all(equal(row[key], value) for key, value in values.items())]


def configured(**values):
    """The preset's configurations (granular_slip.campaign.preset_configs) as the parameter columns of
    runs.csv (name, shape, elliptic_factor and the :data:`VARIED_COLUMNS`), those whose columns equal every
    given value (as `matching`)."""
    columns = [{"name": name, "shape": c.particles.shape, "elliptic_factor": c.particles.elliptic_factor,
                "mu_pw": c.base.friction, "angle_deg": c.chute.angle_deg, "height": c.chute.height,
                "gravity": c.chute.gravity, "density": c.particles.density}
               for name, c in preset_configs(paths.preset()).items()]
    return matching(columns, **values)


def not_run(rows, column, **values):
    """The values of ``column`` (sorted, each once) of the preset's configurations whose columns equal
    ``values`` and that have no row in ``rows`` yet."""
    done = {row["name"] for row in rows}
    return sorted({config[column] for config in configured(**values) if config["name"] not in done})


def values_text(column, values):
    """Values of a :data:`VARIED_COLUMNS` column as a footer names them, "θ = 26, 27°"."""
    symbol, unit = VARIED_COLUMNS[column]
    return f"{symbol} = {', '.join(f'{value:g}' for value in values)}{unit}"


def variations_not_run(rows, columns):
    """For each of ``columns`` (keys of :data:`VARIED_COLUMNS`), the values of the preset's variations of the
    base case in that column alone that have no row in ``rows`` yet: ``{column: sorted values}``, the base
    case itself counted in the mu_pw series only."""
    case = base_case()
    return {column: [value for value in not_run(rows, column, **{k: v for k, v in case.items() if k != column})
                     if column == "mu_pw" or value != case[column]] for column in columns}


def not_run_text(rows, columns):
    """:func:`variations_not_run` as a footer names it, "θ = 26, 27°; H = 40 d" ('' when none)."""
    return "; ".join(values_text(column, values) for column, values in variations_not_run(rows, columns).items()
                     if values)


def not_run_note(rows):
    """What the footer says of the preset's configurations without a row in ``rows``: the base case's
    variations in each column of :data:`VARIED_COLUMNS` not run yet, then the count of any others ('' when
    every configuration has a row)."""
    done = {row["name"] for row in rows}
    missing = [config for config in configured() if config["name"] not in done]
    if not missing:
        return ""
    case = base_case()
    grain = "regular" if case["shape"] == "regular" else f"{case['shape']} ef {case['elliptic_factor']:g}"
    others = len(missing) - sum(map(len, variations_not_run(rows, VARIED_COLUMNS).values()))
    named = [f"the base case ({grain}) at {not_run_text(rows, VARIED_COLUMNS)}"] if others < len(missing) else []
    named += [f"{others} runs of other grains"] if others else []
    return f"{len(missing)} of {len(configured())} configured runs not run yet: " + "; ".join(named)


def profiles(row):
    """The profiles of a run (dict of arrays, see granular_slip.chute_run.PROFILE_UNITS), or None if absent."""
    path = paths.profile_npz(row["name"])
    if not path.exists():
        return None
    with np.load(path) as data:
        return {name: data[name] for name in data.files if name != "units"}


def in_bed(profile):
    """The slabs of a profile below the flowing bed's free surface (granular_slip.analysis.shear.free_surface:
    where phi falls to half its bulk value), which lies above the deposit's height H as the flow dilates."""
    return (profile["y"] <= free_surface(profile["y"], profile["solid_fraction"])) & (profile["solid_fraction"] > 0)


def is_steady(row):
    """Steady and flowing, the condition of every fit."""
    return row["steady"] is True and row["flowing"] is True


def new_figure(width=3.375, height=2.6):
    """A Figure of the given size [inches] (defaults: one column)."""
    return Figure(figsize=(width, height))


def footer(figure, text):
    """Small grey text under the panels, wrapped to the figure's width (room kept by the layout)."""
    width_pt, height_pt = 72 * figure.get_size_inches()
    lines = textwrap.wrap(text, width=int(width_pt / _FOOTER_SIZE * 1.9))
    bottom = (len(lines) * 1.25 * _FOOTER_SIZE + 2) / height_pt
    figure.get_layout_engine().set(rect=(0, bottom, 1, 1 - bottom))
    figure.text(0.005, 0.003, "\n".join(lines), ha="left", va="bottom", fontsize=_FOOTER_SIZE, color="0.4")


def annotate(figure, rows, what=""):
    """Write the preset and the number of runs (and how many are steady and flowing) under the panels."""
    steady = sum(is_steady(row) for row in rows)
    text = f"preset '{paths.preset()}': {len(rows)} runs, {steady} steady and flowing"
    footer(figure, text + (f"; {what}" if what else ""))


def save(figure, stem):
    """Write ``figures/out/<stem>.png`` and ``.pdf`` atomically; print their paths."""
    paths.OUT.mkdir(parents=True, exist_ok=True)
    for path in paths.figure_outputs(stem):
        with atomic_write(path) as temporary:
            figure.savefig(temporary, format=path.suffix[1:])
        print(f"wrote {path}")
