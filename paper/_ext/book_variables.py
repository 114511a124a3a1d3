"""Sphinx extension: every entry of ``_generated/variables.json`` becomes a MyST substitution.

The book's numbers are written in the text as ``{{ name }}``; the values come
from ``paper/generate_variables.py``, which reads data/. A name used in the text
and missing from the file is a build warning (an error with ``-W``).
"""
import json
from pathlib import Path

VARIABLES = Path(__file__).resolve().parents[1] / "_generated" / "variables.json"


def _load(app, config):
    if not VARIABLES.exists():
        raise FileNotFoundError(f"{VARIABLES} is missing: run python paper/generate_variables.py first")
    values = json.loads(VARIABLES.read_text())
    values.pop("raw")
    config.myst_substitutions = {**config.myst_substitutions, **values}


def setup(app):
    app.connect("config-inited", _load)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
