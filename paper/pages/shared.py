"""What several pages use: the campaign read once, the letter's claims, and the report's helpers
that are not number formatting (that is paper/formatting.py)."""
import inspect
import math
from dataclasses import dataclass

import paths
from formatting import NOT_AVAILABLE, number, percent
from granular_slip.analysis.fit import CONFIDENCE, FEW_POINTS, CHI2_QUANTILE, fit_table
from granular_slip.analysis.conventions import Convention
from granular_slip.analysis.readings import reading_convention, reading_table
from granular_slip.campaign import base_columns, read_rows
from granular_slip.sampling import WallSlip

#: The letter's claims, as it states them (its slip-law fits are in analysis.fit.LETTER_SLIP_LAWS).
LETTER = {
    "flow_excess": 0.50,        # "the real flow rate ... can be 50 % higher than expected from simple Coulomb sliding"
    "rolling_ratio": 0.1,       # "v_slip,rolling < 0.1 v_slip,sliding"
    "inertial_low": 5e-3,       # "I ... in the range 5e-3 - 1.5e-1 at the wall"
    "inertial_high": 1.5e-1,
    "n_simulations": 40,        # "More than 40 simulations were performed"
    "max_particles": 5000,      # "filled with up to 5000 particles"
    "solid_layer": 5,           # solid fraction "increases with y in a 5 d_p wide layer"
    "height_low": 30,           # "flow depth (H/d_p ~ 30, 40, 80, 100)"
    "height_high": 100,
}
#: Heights of the slab centres averaged for the stress ratios "near the wall", in diameters:
#: the band of the wall shear rate (WallSlip's default).
NEAR_WALL = inspect.signature(WallSlip).parameters["band"].default
#: Points needed by the fits of A, B and of theta1, theta2, L.
MIN_FIT_POINTS = 3
#: The two grain shapes of the letter.
SHAPES = ("elongated", "regular")


@dataclass(frozen=True)
class Campaign:
    """The finished runs of the preset the report shows, read once.

    Attributes
    ----------
    preset : str
        The campaign preset (figures/paths.py).
    rows : list of dict
        Its ``runs.csv``.
    steady : list of dict
        The rows that are steady and flowing.
    base : dict
        The base case's columns (:func:`granular_slip.campaign.base_columns`).
    table : dict
        The slip-law fits by shape under the package's reading
        (:func:`granular_slip.analysis.fit.fit_table`).
    letter_table : dict or None
        The same under the letter's reading (:func:`granular_slip.analysis.readings.reading_table`),
        None when it cannot be read.
    letter_convention : Convention or None
        The letter's reading (:func:`granular_slip.analysis.readings.reading_convention`), None when it
        cannot be read.
    letter_label : str
        The letter's reading (its convention's label), or why it cannot be read.
    """
    preset: str
    rows: list
    steady: list
    base: dict
    table: dict
    letter_table: dict | None
    letter_convention: Convention | None
    letter_label: str


def load_campaign():
    """The campaign of ``paths.preset()`` from data/."""
    preset = paths.preset()
    rows = read_rows(paths.runs_csv())
    steady = [row for row in rows if row["steady"] is True and row["flowing"] is True]
    letter_table, letter_convention, letter_label = _letter_reading(preset, rows)
    return Campaign(preset=preset, rows=rows, steady=steady, base=base_columns(preset),
                    table=fit_table(paths.DATA, preset), letter_table=letter_table,
                    letter_convention=letter_convention, letter_label=letter_label)


def _letter_reading(preset, rows):
    """``(table, convention, label)`` of the letter's reading of the preset's runs (``rows``); ``(None,
    convention, why)`` while a run's profiles are not written yet, ``(None, None, why)`` without a decision of
    the reading."""
    try:
        convention = reading_convention(paths.DATA, "letter")
    except ValueError as exc:
        return None, None, f"not available ({exc})"
    waiting = sum(not paths.profile_npz(row["name"]).exists() for row in rows)
    if waiting:
        return None, convention, f"not available: the profiles of {waiting} run(s) are not written yet"
    return reading_table(paths.DATA, preset, "letter"), convention, convention.label


def small_percent(value):
    """A fraction as a percentage with two significant digits, "0.17 %"."""
    return NOT_AVAILABLE if value is None or not math.isfinite(value) else f"{number(100 * value, 2)} %"


def with_error(row):
    """A row's slip number with its batch-means standard error, "0.516 ± 0.032" (the number alone without one)."""
    error = row.get("slip_number_sem", math.nan)
    return number(row["slip_number"]) + (f" ± {number(error, 2)}" if math.isfinite(error) else "")


def chi2_text(entry):
    """A fit's chi^2 per degree of freedom over its runs' standard errors, with the bound a law holding
    within them stays below: "9.64 (11 degrees of freedom; the law's 95 % bound 4.8)"."""
    if entry.get("reduced_chi2") is None:
        return NOT_AVAILABLE
    return (f"{number(entry['reduced_chi2'])} ({entry['n_points'] - 2} degrees of freedom; "
            f"the law's {percent(CHI2_QUANTILE)} bound {number(entry['reduced_chi2_bound'], 2)})")


def few_points_note(counts):
    """A warning under a table of fits when one rests on fewer than FEW_POINTS runs ('' otherwise)."""
    few = sorted({n for n in counts if n < FEW_POINTS})
    if not few:
        return ""
    return (f"\nIntervals of fits through {' or '.join(map(str, few))} runs are the spread of fits through subsets "
            f"of the same runs, not {percent(CONFIDENCE)} confidence intervals: they understate the uncertainty "
            f"(below {FEW_POINTS} runs; `granular_slip.analysis.fit`).\n")
