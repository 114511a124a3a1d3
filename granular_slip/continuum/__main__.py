"""Write ``data/processed/<preset>/continuum.json`` of each preset named.

    python -m granular_slip.continuum paper letter-vertex-gaps [--data DIR]

Exit code 2 on a bad preset or missing data.
"""
import argparse
import sys

from granular_slip.continuum.predictions import continuum_path, write_continuum


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m granular_slip.continuum", description=__doc__.splitlines()[0])
    parser.add_argument("presets", nargs="+", metavar="PRESET")
    parser.add_argument("--data", default="data", metavar="DIR", help="the data/ directory (default data)")
    args = parser.parse_args(argv)
    for preset in args.presets:
        try:
            table = write_continuum(args.data, preset)
        except (ValueError, OSError) as error:
            print(f"python -m granular_slip.continuum: {preset}: {error}", file=sys.stderr)
            return 2
        summary = table["in_sample"]["summary"]["all"]
        errors = ", ".join(f"{case} {entry['mean_abs']:.1%}" for case, entry in summary.items()
                           if isinstance(entry, dict))
        print(f"wrote {continuum_path(args.data, preset)} (mean |Q error| in sample: {errors})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
