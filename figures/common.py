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
from granular_slip.campaign import base_columns, read_rows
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
