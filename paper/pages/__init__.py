"""The generated part of each report page: one module per page (the results page one per figure).

Each module has ``variables(campaign) -> (strings, raw)``, the MyST substitutions it adds to
``variables.json`` and their numbers, and ``files(campaign, strings) -> {name: markdown}``, the
files of ``paper/_generated/`` its page includes; ``strings`` holds every page's substitutions.
Importing the package puts ``figures/`` on the path: ``paths`` (the one module of paths) and
``common`` (the slabs of a flowing bed) are the figures' own.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "figures"))
