"""Every path of the figures and the report, in one place.

The campaign preset is chosen by the environment variable
``GRANULAR_SLIP_PRESET``; without it, the first of "letter" (the letter's study under
the letter's conventions), "paper" (under the package's numerics) and "quick" whose
results exist (``data/processed/<preset>/runs.csv``), else "quick".
"""
import os
from pathlib import Path

from granular_slip.analysis.hstop import LAUNCH, hstop_directory

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
PROCESSED = DATA / "processed"
FIGURES = ROOT / "figures"
OUT = FIGURES / "out"
#: The figures' data as VTK files for ParaView (figures/vtk_out.py).
VTK_OUT = OUT / "vtk"
MATPLOTLIBRC = FIGURES / "matplotlibrc"
HSTOP = PROCESSED / "hstop"
HSTOP_CSV = HSTOP / "hstop.csv"
#: h_stop of the stopping protocol (beds set flowing first), written by ``make hstop-from-flow``.
HSTOP_FROM_FLOW = PROCESSED / hstop_directory(LAUNCH)
#: A flowing frame of the base case (granular_slip.io.snapshot), written by bench/base_case_snapshot.py.
SNAPSHOT = PROCESSED / "snapshots" / "base_case_flowing.npz"
PAPER = ROOT / "paper"
#: The cross-checks against LMGC90 (bench/lmgc90/).
LMGC90_RESULTS = ROOT / "bench" / "lmgc90" / "results"
GENERATED = PAPER / "_generated"
VARIABLES_JSON = GENERATED / "variables.json"
TABLE_MD = GENERATED / "table.md"
#: The figure scripts, in the order of the letter.
FIGURE_SCRIPTS = ("fig1_hstop.py", "fig2_stress_ratios.py", "fig3_profiles.py", "fig4_master_curve.py", "attribution.py",
                  "tradeoff.py",
                  "cost_scaling.py", "scaling_collapse.py", "contact_stress_probe.py", "base_case_flowing.py", "continuum.py")


#: The presets shown without GRANULAR_SLIP_PRESET, the first whose runs.csv exists.
DEFAULT_PRESETS = ("letter", "paper", "quick")


def preset():
    """The campaign preset the figures and the report show.

    Returns
    -------
    str
        ``GRANULAR_SLIP_PRESET`` when it is set; else the first of :data:`DEFAULT_PRESETS`
        with a ``data/processed/<preset>/runs.csv``, "quick" when none has one.
    """
    chosen = os.environ.get("GRANULAR_SLIP_PRESET")
    if chosen:
        return chosen
    return next((name for name in DEFAULT_PRESETS if (PROCESSED / name / "runs.csv").exists()), DEFAULT_PRESETS[-1])


def processed(name=None):
    """``data/processed/<preset>``."""
    return PROCESSED / (name or preset())


def runs_csv(name=None):
    """``data/processed/<preset>/runs.csv``."""
    return processed(name) / "runs.csv"


def profile_npz(run, name=None):
    """``data/processed/<preset>/profiles/<run>.npz``."""
    return processed(name) / "profiles" / f"{run}.npz"


def figure_outputs(stem):
    """The PNG and PDF files of one figure in ``figures/out/``."""
    return OUT / f"{stem}.png", OUT / f"{stem}.pdf"
