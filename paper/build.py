"""Build the report: numbers from data/, then the figures, then the book (offline).

    python paper/build.py [--output DIR] [--skip-figures]

1. ``paper/generate_variables.py`` writes ``paper/_generated/`` from data/;
2. ``figures/make_all.py`` draws ``figures/out/`` (skipped with ``--skip-figures``);
3. ``jupyter-book build paper/ --path-output DIR`` (default ``paper/``, so the HTML lands in
   ``paper/_build/html``), warnings as errors: a substitution missing from variables.json or a
   missing figure fails the build. MathJax is served from the book's ``_static``
   (sphinx-mathjax-offline), so neither the build nor the reader needs the network.

Exit status: that of the first step that fails, else 0.
"""
import argparse
import shutil
import subprocess
import sys
from pathlib import Path

PAPER = Path(__file__).resolve().parent
ROOT = PAPER.parent


def jupyter_book():
    """The jupyter-book command of this interpreter's environment."""
    found = Path(sys.executable).parent / "jupyter-book"
    if found.exists():
        return str(found)
    found = shutil.which("jupyter-book")
    if found is None:
        raise SystemExit("build.py: jupyter-book is not installed: pip install 'jupyter-book<2' sphinx-mathjax-offline")
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=PAPER,
                        help="directory that receives _build/ (default: paper/)")
    parser.add_argument("--skip-figures", action="store_true", help="use the figures already in figures/out/")
    args = parser.parse_args(argv)
    steps = [[sys.executable, str(PAPER / "generate_variables.py")]]
    if not args.skip_figures:
        steps.append([sys.executable, str(ROOT / "figures" / "make_all.py")])
    steps.append([jupyter_book(), "build", str(PAPER), "--path-output", str(args.output), "--warningiserror",
                  "--keep-going", "--quiet"])
    for command in steps:
        result = subprocess.run(command, cwd=ROOT)
        if result.returncode != 0:
            print(f"build.py: failed: {' '.join(command)} (exit {result.returncode})", file=sys.stderr)
            return result.returncode
    print(f"report: {args.output / '_build' / 'html' / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
