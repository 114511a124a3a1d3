"""Fig. 3 of the page 'Results, figure by figure' (paper/results.md): the flow-rate excess over a
Coulomb (no-slip) boundary and the rolling part of the slip."""
import numpy as np

from formatting import number, percent

from .shared import LETTER, SHAPES


def flow_excess(steady, shape):
    """The largest Q/Q_no-slip − 1 over the steady, flowing runs of ``shape`` (None without one)."""
    chosen = [row for row in steady if row["shape"] == shape and row["flow_rate_no_slip"] > 0]
    return max((row["flow_rate"] / row["flow_rate_no_slip"] - 1 for row in chosen), default=None)


def rolling_ratios(steady):
    """|v_rolling/v_sliding| of each steady, flowing run that slides."""
    return [abs(row["v_rolling"] / row["v_sliding"]) for row in steady if row["v_sliding"] != 0]


def variables(campaign):
    out, raw = {}, {}
    for shape in SHAPES:
        excess = flow_excess(campaign.steady, shape)
        out[f"flow_excess_{shape}"] = percent(excess)
        raw[f"flow_excess_{shape}"] = excess
    rolling = rolling_ratios(campaign.steady)
    out["rolling_ratio_max"] = number(max(rolling, default=None), 2)
    out["rolling_ratio_median"] = number(float(np.median(rolling)) if rolling else None, 2)
    out["rolling_ratio_n_below"] = str(sum(value < LETTER["rolling_ratio"] for value in rolling))
    out["rolling_ratio_n"] = str(len(rolling))
    out["rolling_by_grain"] = _rolling_by_grain(campaign.steady)
    return out, raw


def files(campaign, strings):
    return {}


def _rolling_by_grain(steady):
    """The range of |v_rolling/v_sliding| over the steady, flowing runs of each grain shape."""
    groups = {}
    for row in steady:
        if row["v_sliding"] != 0:
            key = "regular" if row["shape"] == "regular" else f"elliptic factor {number(row['elliptic_factor'], 4)}"
            groups.setdefault(key, []).append(abs(row["v_rolling"] / row["v_sliding"]))
    if not groups:
        return ""
    return "By grain: " + "; ".join(f"{key} {number(min(values), 2)}–{number(max(values), 2)} ({len(values)} runs)"
                                    for key, values in sorted(groups.items())) + "."
