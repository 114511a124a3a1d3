"""``granular-slip predict`` prints the continuum's own numbers and a real nearest run of the committed data.

The expected flows are computed here from ``continuum.json`` and ``runs.csv`` read independently
and :func:`granular_slip.continuum.chute_flow` called directly.
"""
import json
import math
from pathlib import Path

import pytest

from granular_slip.analysis.scaling import diameter
from granular_slip.campaign import base_columns, read_rows
from granular_slip.cli import PREDICT_GRAINS, PREDICT_PRESET, main
from granular_slip.continuum import CASES, NoSteadyFlow, Rheology, SlipLaw, chute_flow
from granular_slip.continuum.query import GRAINS, LABELS

DATA = Path(__file__).resolve().parents[2] / "data"
#: (preset, grain, its group in continuum.json, theta, H, mu_pw): the base case, other chutes, a sliding base.
CHUTES = [(PREDICT_PRESET, "regular", "regular", 29.0, 30.0, 0.8),
          (PREDICT_PRESET, "elongated", "elongated_ef1.25", 27.5, 45.0, 0.66),
          ("paper", "elongated", "elongated_ef1.5", 28.0, 40.0, 1.0),
          ("paper", "regular", "regular", 30.0, 30.0, 0.55)]


def predict(capsys, preset, grain, angle, height, mu_pw, *options):
    argv = ["predict", "--angle", angle, "--height", height, "--mu-pw", mu_pw, "--grain", grain, "--data", DATA,
            *options]
    if preset != PREDICT_PRESET:
        argv += ["--preset", preset]
    assert main([str(arg) for arg in argv]) == 0
    return capsys.readouterr().out


def expected_flows(preset, group_name, angle, height, mu_pw):
    """By case: (Q [m^2/s], v_slip [m/s]), or None where the model has no steady flow or no law."""
    table = json.loads((DATA / "processed" / preset / "continuum.json").read_text())
    rows = {row["name"]: row for row in read_rows(DATA / "processed" / preset / "runs.csv")}
    group = table["in_sample"]["groups"][group_name]
    runs = [p for p in table["in_sample"]["predictions"] if p["group"] == group_name]
    grains = sum(p["solid_height"] / rows[p["name"]]["height"] for p in runs) / len(runs) * height
    rheology = Rheology(**group["rheology"]["rheology"])
    phi = float(rheology.solid_fraction(rheology.inertial_number(math.tan(math.radians(angle)))))
    base = base_columns(preset)
    flows = {}
    for case, (boundary, reading) in CASES.items():
        law = group["slip_laws"][reading] if reading else None
        try:
            if law is not None and law["A"] is None:
                raise NoSteadyFlow("no law")
            flow = chute_flow(angle, grains / phi, mu_pw, diameter=diameter(next(iter(rows.values()))),
                              gravity=base["gravity"], density=base["density"], rheology=rheology, boundary=boundary,
                              slip=SlipLaw(law["A"], law["B"]) if law else None)
            flows[case] = (flow.flow_rate, flow.v_slip)
        except NoSteadyFlow:
            flows[case] = None
    return flows


def test_the_grains_are_the_modules():
    assert PREDICT_GRAINS == GRAINS == ("elongated", "regular")


@pytest.mark.parametrize(("preset", "grain", "group", "angle", "height", "mu_pw"), CHUTES)
def test_json_holds_the_continuums_numbers(capsys, preset, grain, group, angle, height, mu_pw):
    result = json.loads(predict(capsys, preset, grain, angle, height, mu_pw, "--json"))
    assert (result["preset"], result["group"]) == (preset, group)
    for case, flow in expected_flows(preset, group, angle, height, mu_pw).items():
        entry = result["cases"][case]
        if flow is None:
            assert entry["flow_rate"] is None and entry["v_slip"] is None and entry["why_not"]
        else:
            assert (entry["flow_rate"], entry["v_slip"]) == pytest.approx(flow, rel=1e-12, abs=0)
            assert entry["why_not"] is None
    fitted = json.loads((DATA / "processed" / preset / "continuum.json").read_text())["in_sample"]["groups"][group]
    for name, value in fitted["rheology"]["rheology"].items():
        if name != "I_ref":
            assert result["parameters"]["rheology"][name] == {"value": value,
                                                              "interval": fitted["rheology"]["intervals"][name]}
    for reading, law in fitted["slip_laws"].items():
        assert all(result["parameters"]["slip_laws"][reading][key] == law[key] for key in ("A", "A_ci", "B", "B_ci"))


@pytest.mark.parametrize(("preset", "grain", "group", "angle", "height", "mu_pw"), CHUTES)
def test_text_prints_the_continuums_numbers(capsys, preset, grain, group, angle, height, mu_pw):
    lines = predict(capsys, preset, grain, angle, height, mu_pw).splitlines()
    flows = expected_flows(preset, group, angle, height, mu_pw)
    assert any(flow is None for flow in flows.values()) == (math.tan(math.radians(angle)) >= mu_pw)
    for case, flow in flows.items():
        line = next(line for line in lines if line.startswith(LABELS[case]))
        if flow is None:
            assert "no steady flow" in line or "no slip law" in line
        else:
            assert line.split()[-2:] == [f"{flow[0]:.4g}", f"{flow[1]:.4g}"]


@pytest.mark.parametrize(("preset", "grain", "group", "angle", "height", "mu_pw"), CHUTES)
def test_the_nearest_run_is_a_row_of_runs_csv(capsys, preset, grain, group, angle, height, mu_pw):
    near = json.loads(predict(capsys, preset, grain, angle, height, mu_pw, "--json"))["nearest_run"]
    rows = read_rows(DATA / "processed" / preset / "runs.csv")
    row = next(row for row in rows if row["name"] == near["name"])
    assert near["flow_rate"] == row["flow_rate"]
    assert all(near[key] == row[key] for key in ("angle_deg", "height", "mu_pw", "gravity", "density"))
    base = base_columns(preset)
    target = {"angle_deg": angle, "height": height, "mu_pw": mu_pw, "gravity": base["gravity"],
              "density": base["density"]}

    def distance(candidate):
        return sum(math.log(candidate[key] / value) ** 2 for key, value in target.items())

    same_grain = [r for r in rows if (r["shape"], r["elliptic_factor"]) == (row["shape"], row["elliptic_factor"])]
    assert row["shape"] == grain and distance(row) == pytest.approx(min(map(distance, same_grain)), rel=1e-12)


def test_a_run_of_the_preset_is_its_own_nearest_and_its_committed_prediction(capsys):
    table = json.loads((DATA / "processed" / "paper" / "continuum.json").read_text())
    committed = next(p for p in table["in_sample"]["predictions"] if p["name"].startswith("regular_ef1_mupw0.9_"))
    row = next(r for r in read_rows(DATA / "processed" / "paper" / "runs.csv") if r["name"] == committed["name"])
    result = json.loads(predict(capsys, "paper", "regular", row["angle_deg"], row["height"], row["mu_pw"], "--json"))
    assert result["nearest_run"]["name"] == row["name"]
    assert result["nearest_run"]["predicted"] == committed["predicted"]
    for case, entry in result["cases"].items():  # its grains differ from the mean's by their count's rounding only
        assert entry["flow_rate"] == pytest.approx(committed["predicted"][case], rel=1e-3)
