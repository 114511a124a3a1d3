"""Write every number of the report from data/ into paper/_generated/: variables.json and the
Markdown files the pages include.

    python paper/generate_variables.py

``variables.json`` maps names to the strings the book shows (MyST substitutions, ``{{ name }}``);
its ``raw`` entry holds the same quantities as numbers. Each page's part is a module of
``paper/pages/`` (the results page one per figure), the page 'What moves the slip law' is
``paper/attribution_page.py``, the page 'Against LMGC90' ``paper/lmgc90_page.py``, the page 'The elongated grain'
``paper/elongated_page.py``. The letter's own numbers are quoted once, in
:data:`pages.shared.LETTER` and :data:`granular_slip.analysis.fit.LETTER_SLIP_LAWS`.
"""
import json
import sys
from pathlib import Path

from pages import (comparison, comparison_conventions, comparison_quick, continuum, fig1_hstop, fig2_stress_ratios,
                   fig3_profiles, fig4_master_curve, intro, method, runs, scaling, tradeoff, variations)
from pages.shared import load_campaign

import attribution_page  # paper/attribution_page.py: the page 'What moves the slip law'
import elongated_page  # paper/elongated_page.py: the page 'The elongated grain'
import lmgc90_page  # paper/lmgc90_page.py: the page 'Against LMGC90'
import paths  # figures/paths.py, on the path through the pages package
from granular_slip.io.atomic import atomic_write

#: The page modules, in the order of the book.
PAGES = (intro, method, fig1_hstop, fig2_stress_ratios, fig3_profiles, fig4_master_curve, variations, scaling,
         comparison, comparison_quick, comparison_conventions, continuum, runs, tradeoff)


def variables(campaign):
    """Every page's substitutions and their numbers: ``(strings, raw)``, each by name; a name given by
    two pages is an error."""
    strings, raw = {}, {}
    for page in PAGES:
        for given, new in zip((strings, raw), page.variables(campaign)):
            twice = given.keys() & new.keys()
            if twice:
                raise ValueError(f"{page.__name__} gives {sorted(twice)}, already given by another page")
            given.update(new)
    return strings, raw


def _write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as temporary:
        Path(temporary).write_text(text)
    print(f"wrote {path}")


def main():
    campaign = load_campaign()
    strings, raw = variables(campaign)
    _write(paths.VARIABLES_JSON, json.dumps({**strings, "raw": raw}, indent=1, sort_keys=True) + "\n")
    for page in PAGES:
        for name, text in page.files(campaign, strings).items():
            _write(paths.GENERATED / name, text)
    _write(paths.GENERATED / "attribution.md", attribution_page.markdown(paths.PROCESSED / "attribution"))
    _write(paths.GENERATED / "lmgc90.md", lmgc90_page.markdown(paths.LMGC90_RESULTS))
    _write(paths.GENERATED / "elongated.md", elongated_page.markdown(paths.PROCESSED.parent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
