"""The page 'Every run' (paper/runs.md): one row per finished run (runs.md), its slip number under
both readings, the configured runs not run yet and the failed runs."""
import math

import common
import paths
from formatting import NOT_AVAILABLE, number
from granular_slip.analysis.attribution import load_profiles
from granular_slip.analysis.conventions import wall_reading
from granular_slip.analysis.fit import wall_ratio
from granular_slip.campaign import read_rows, run_label, run_order

from .shared import with_error


def variables(campaign):
    failures = read_rows(paths.processed() / "failures.csv")
    return {"runs_not_run": common.not_run_note(campaign.rows) or "every configured run has run",
            "n_failed": str(len(failures)),
            "failed_runs": "; ".join(f"{row['name']}: {row['reason']}" for row in failures) if failures else "none"}, {}


def files(campaign, strings):
    return {"runs.md": runs_markdown(campaign.rows, campaign.base, campaign.letter_convention)}


def letter_slip_number(row, convention):
    """A run's slip number under the letter's reading (NaN without the reading, its profiles, or a positive
    reading)."""
    if convention is None or not paths.profile_npz(row["name"]).exists():
        return math.nan
    return wall_reading(row, load_profiles(paths.processed(), [row])[0], convention).slip_number


def runs_markdown(rows, base, convention):
    """Every finished run of the preset: its verdict and wall values, one row each; ``convention``: the
    letter's reading (:class:`granular_slip.analysis.conventions.Convention`, or None)."""
    lines = ["| run | flow [s] | steady (velocity drift) | mean velocity [m/s] | v<sub>slip</sub>/(γ̇<sub>w</sub> d) "
             "| letter's reading | r = μ<sub>w</sub>/μ<sub>pw</sub> | I<sub>w</sub> | flow excess "
             "| v<sub>rolling</sub>/v<sub>sliding</sub> | at the Coulomb limit | wall s |", "|" + "---|" * 12]
    for row in sorted(rows, key=run_order):
        verdict = "yes" if row["steady"] is True else "no"
        verdict += "" if row["flowing"] is True else ", not flowing"
        excess = row["flow_rate"] / row["flow_rate_no_slip"] - 1 if row["flow_rate_no_slip"] > 0 else None
        rolling = row["v_rolling"] / row["v_sliding"] if row["v_sliding"] != 0 else None
        lines.append(f"| {run_label(row, base)} | {number(row['duration'])} | {verdict} ({row['velocity_drift']:.1%}) "
                     f"| {row['mean_velocity']:.3f} | {with_error(row)} | {number(letter_slip_number(row, convention))} "
                     f"| {number(wall_ratio(row))} "
                     f"| {number(row['inertial_number_wall'])} | {NOT_AVAILABLE if excess is None else f'{excess:.1%}'} "
                     f"| {number(rolling, 2)} "
                     f"| {number(row['wall_sliding_fraction'], 2)} | {number(row['wall_seconds'], 4)} |")
    return "\n".join(lines) + "\n"
