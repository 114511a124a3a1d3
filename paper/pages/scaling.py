"""The section 'Gravity and density scaling' of the page 'Results, figure by figure'
(paper/results.md): the runs at other g and ρ_p beside the base case (scaling.md)."""
import common
from formatting import number
from granular_slip.analysis.fit import TRAJECTORY_COLUMNS
from granular_slip.analysis.scaling import dimensionless_wall, scaling_family


def variables(campaign):
    return {}, {}


def files(campaign, strings):
    return {"scaling.md": scaling_markdown(campaign.rows, campaign.base)}


def scaling_markdown(rows, base):
    """The runs at other g and rho_p beside the base case, in units of d, sqrt(d / g) and rho_p."""
    centre, others = scaling_family(rows, base)
    if centre is None or not others:
        waiting = common.not_run_text(rows, ("gravity", "density"))
        return ("```{note}\nNo g or ρ_p variation of the base case has run"
                + (f" (configured, not run yet: {waiting})" if waiting else " in this preset")
                + ": the scaling is shown when `data/processed/<preset>/runs.csv` holds the base case and one of "
                "them.\n```\n")
    labels = {"slip_number": "v<sub>slip</sub>/(γ̇<sub>w</sub> d)", "v_slip": "v<sub>slip</sub>/√(gd)",
              "gamma_dot_wall": "γ̇<sub>w</sub>√(d/g)", "inertial_number_wall": "I<sub>w</sub>", "mu_w": "μ<sub>w</sub>",
              "pressure_wall": "σ<sub>w</sub>/(ρ<sub>p</sub> g d)"}
    lines = ["| g [m/s²] | ρ<sub>p</sub> [kg/m³] | steady, flowing | " + " | ".join(labels.values()) + " |",
             "|" + "---|" * (3 + len(labels))]
    reference = dimensionless_wall(centre)
    for row in [centre, *others]:
        values = dimensionless_wall(row)
        cells = [number(values[key]) if row is centre else
                 f"{number(values[key])} ({values[key] / reference[key] - 1:+.0%})" for key in labels]
        lines.append(f"| {number(row['gravity'])} | {number(row['density'])} | "
                     f"{'yes' if row['steady'] is True and row['flowing'] is True else 'no'} | " + " | ".join(cells) + " |")
    family = [centre, *others]
    twins = [(a, b) for i, a in enumerate(family) for b in family[i + 1:]
             if all(a[column] == b[column] for column in TRAJECTORY_COLUMNS)]
    note = "".join(
        f" g = {number(a['gravity'])}, ρ<sub>p</sub> = {number(a['density'])} and g = {number(b['gravity'])}, "
        f"ρ<sub>p</sub> = {number(b['density'])} are one trajectory, bit for bit (their slip numbers, μ<sub>w</sub> and "
        "solver iterations are equal): their ρ<sub>p</sub> differ by a power of two and their g by a power of four, "
        "which scale every number "
        "exactly, so the fits count them once." for a, b in twins)
    return "\n".join(lines) + "\n\nIn brackets: the difference from the base case (first row)." + note + "\n"
