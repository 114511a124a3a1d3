"""The cost of a campaign's finished runs, from its runs.csv, as the markdown table of docs/studies/campaign-cost.md.

Per run: Gauss-Seidel sweeps per step (mean), steps at the sweep cap, wall seconds and wall seconds
per simulated second (deposit and flow), as recorded by the campaign (`wall_seconds` adds the
segments of a resumed or lengthened run).

    python bench/campaign_cost.py                 # data/processed/paper/runs.csv
    python bench/campaign_cost.py --preset quick
"""
import argparse
import sys
from pathlib import Path

from granular_slip.campaign import base_columns, read_rows, run_label, run_order

ROOT = Path(__file__).resolve().parents[1]


def cost_table(rows, base):
    """The markdown table of the rows' cost, sorted by shape, factor, then the other parameters
    (``base``: the preset's :func:`~granular_slip.campaign.base_columns`, for the labels)."""
    lines = ["| run | flow s | sweeps per step | steps at the cap | wall s | wall s per simulated s |",
             "|---|---|---|---|---|---|"]
    for row in sorted(rows, key=run_order):
        share = row["unconverged_steps"] / row["steps"]
        lines.append(f"| {run_label(row, base)} | {row['duration']:.3g} | {row['iterations_mean']:.0f} | "
                     f"{row['unconverged_steps']} ({share:.2%}) | {row['wall_seconds']:.0f} | "
                     f"{row['wall_seconds_per_simulated_second']:.0f} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper")
    args = parser.parse_args(argv)
    rows = read_rows(ROOT / "data" / "processed" / args.preset / "runs.csv")
    if not rows:
        print(f"campaign_cost.py: no rows in data/processed/{args.preset}/runs.csv", file=sys.stderr)
        return 1
    print(cost_table(rows, base_columns(args.preset)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
