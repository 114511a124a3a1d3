"""The report builds offline, and the numbers it shows are those of data/.

Runs ``paper/build.py`` (variables, figures, jupyter-book) with the HTML in a
temporary directory; ``paper/_generated/`` and ``figures/out/`` are rewritten
in place, as ``make report`` does.
"""
import importlib.util
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("jupyter_book") is None,
    reason="jupyter-book is not installed: pip install 'jupyter-book<2' sphinx-mathjax-offline (the report extra)")


def _text(path):
    """The visible text of an HTML page, whitespace collapsed."""
    from bs4 import BeautifulSoup  # a dependency of jupyter-book

    return " ".join(BeautifulSoup(path.read_text(), "html.parser").get_text(" ").split())


#: TeX left in a page's visible text: a superscript or subscript group, a command with an argument
#: or a dollar-delimited span (MathJax typesets only what MyST put in math elements).
UNRENDERED_TEX = re.compile(r"\^\{|_\{|\\[A-Za-z]+\{|\$[^$\s][^$]*\$")


def _prose(path):
    """The visible text of an HTML page outside its math, code and scripts, whitespace collapsed."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(path.read_text(), "html.parser")
    for element in soup.select(".math, script, style, pre, code, .highlight"):
        element.decompose()
    return " ".join(soup.get_text(" ").split())


def test_report_builds_with_the_numbers_of_data(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "paper" / "build.py"), "--output", str(tmp_path)],
                            cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    html = tmp_path / "_build" / "html"
    variables = json.loads((ROOT / "paper" / "_generated" / "variables.json").read_text())

    sys.path.insert(0, str(ROOT / "paper"))
    try:
        from formatting import NOT_AVAILABLE, interval, number
        from pages.fig1_hstop import verdict_label  # the pages package puts figures/ on the path
        import paths  # figures/paths.py
    finally:
        sys.path.pop(0)
    from granular_slip.analysis.fit import fit_table, partition_runs, wall_ratio
    from granular_slip.analysis.readings import reading_table
    from granular_slip.campaign import base_columns, preset_configs, read_rows, run_label

    table = fit_table(paths.DATA, paths.preset())
    try:
        letter_table = reading_table(paths.DATA, paths.preset(), "letter")
    except ValueError:  # no decision of the letter's reading
        letter_table = None
    assert variables["preset"] == paths.preset()
    assert variables["n_runs"] == str(len(read_rows(paths.runs_csv())))
    for page in sorted(html.rglob("*.html")):
        if page.name not in ("genindex.html", "search.html") and not page.relative_to(html).parts[0].startswith("_"):
            found = UNRENDERED_TEX.search(_prose(page))
            assert found is None, f"{page.name}: unrendered TeX {found.group(0)!r} in {_prose(page)[max(0, found.start() - 60):found.end() + 60]!r}"
    pages = {name: _text(html / f"{name}.html") for name in ("intro", "method", "results", "comparison", "runs",
                                                              "continuum")}
    for shape in ("elongated", "regular"):
        entry = table.get(shape)
        fitted = entry is not None and entry["A"] is not None
        for name in ("A", "B"):
            expected = number(entry[name]) if fitted else NOT_AVAILABLE
            assert variables[f"{name}_{shape}"] == expected
        if fitted:
            assert variables[f"A_ci_{shape}"] == interval(entry["A_ci"])
            assert f"A = {variables[f'A_{shape}']} {variables[f'A_ci_{shape}']}" in variables[f"fit_{shape}"]
        assert variables[f"fit_{shape}"] in pages["results"]
        if fitted and entry["reduced_chi2"] is not None:
            assert variables[f"chi2_{shape}"].startswith(number(entry["reduced_chi2"]) + " (")
            assert f"{shape} {variables[f'chi2_{shape}']}" in pages["results"]
        assert variables[f"fit_{shape}"] in pages["comparison"]
        assert variables[f"verdict_{shape}"] in pages["comparison"]
        # the letter's reading: the fits of granular-slip fit --reading letter, on both pages
        entry = letter_table.get(shape) if letter_table is not None else None
        if entry is not None and entry["A"] is not None:
            assert variables[f"fit_{shape}_letter_reading"] == (f"A = {number(entry['A'])} {interval(entry['A_ci'])}, "
                                                              f"B = {number(entry['B'])} {interval(entry['B_ci'])}")
        assert variables[f"fit_{shape}_letter_reading"] in pages["results"]
        assert variables[f"verdict_{shape}_letter_reading"] in pages["comparison"]
    assert f"{variables['n_runs']} finished runs of {variables['n_configurations']} configured" in pages["intro"]
    steady = [row for row in read_rows(paths.runs_csv()) if row["steady"] is True and row["flowing"] is True]
    with_profiles = [row for row in steady if paths.profile_npz(row["name"]).exists()]
    assert len(variables["raw"]["shear_exponents"]) == len(with_profiles)
    base = base_columns(paths.preset())
    assert all(f"{run_label(row, base)} | {number(row['duration'])} |"
               in (ROOT / "paper" / "_generated" / "runs.md").read_text() for row in read_rows(paths.runs_csv()))
    assert all(run_label(row, base) in pages["runs"] for row in read_rows(paths.runs_csv()))
    done = {row["name"] for row in read_rows(paths.runs_csv())}  # the configured runs without a row, counted
    missing = [name for name in preset_configs(paths.preset()) if name not in done]
    assert variables["runs_not_run"] in pages["runs"]
    assert variables["runs_not_run"].startswith(
        f"{len(missing)} of {len(preset_configs(paths.preset()))} configured runs not run yet" if missing
        else "every configured run has run")
    failures = read_rows(paths.processed() / "failures.csv")
    assert variables["n_failed"] == str(len(failures))
    assert all(row["name"] in pages["comparison"] and row["reason"] in pages["comparison"] for row in failures)
    assert f"median {variables['shear_exponent_median']}, runs {variables['shear_exponent_range']}" in pages["comparison"]
    for shape in ("elongated", "regular"):
        entry = table.get(shape)
        if entry is not None and entry["A"] is not None:  # our definition of gamma_dot_w refits to the published law
            ours = (f"| {shape} | layers 2-4 (ours) | slab centres in [1 d, 4 d] | {entry['n_points']} | "
                    f"{number(entry['A'])} {interval(entry['A_ci'])} | ")
            assert ours in (ROOT / "paper" / "_generated" / "shear_definitions.md").read_text()
            ours = (f"| {shape} | on y, unweighted (ours) | {entry['n_points']} | "  # the estimators refit our law
                    f"{number(entry['A'])} {interval(entry['A_ci'])} | "
                    f"{number(entry['B'])} {interval(entry['B_ci'])} | ")
            assert ours in (ROOT / "paper" / "_generated" / "estimators.md").read_text()
    base_factor = table["elongated"]["elliptic_factor"] if "elongated" in table else None
    if base_factor is not None and table["elongated"]["A"] is not None:
        entry = table["elongated"]
        row = (f"| {number(base_factor, 4)} | {entry['n_points']} | "  # 1.175 is not 1.18
               f"{number(entry['A'])} {interval(entry['A_ci'])} |")
        assert row in (ROOT / "paper" / "_generated" / "elliptic_factors.md").read_text()
        assert f"{number(entry['A'])} {interval(entry['A_ci'])}" in pages["method"]
    table_md = (ROOT / "paper" / "_generated" / "table.md").read_text()
    if table.get(base["shape"], {}).get("A") is not None:  # each θ, H, g, rho_p variation beside the fit at its r
        law, varied = table[base["shape"]], []
        for row in partition_runs(read_rows(paths.runs_csv()), shape=base["shape"],
                                  elliptic_factor=base["elliptic_factor"])[0]:
            if any(row[key] != base[key] for key in ("angle_deg", "height", "gravity", "density")):
                ratio = wall_ratio(row)
                predicted = law["A"] * (ratio / (1 - ratio)) ** law["B"]
                varied.append((row["slip_number"] - predicted) / row["slip_number_sem"])
                assert (f"{run_label(row, base)} {number(ratio)} "
                        f"{number(row['slip_number'])} ± "
                        f"{number(row['slip_number_sem'], 2)} {number(predicted)} "
                        f"{row['slip_number'] / predicted - 1:+.0%} "
                        f"{varied[-1]:+.1f}") in pages["results"]
        if varied:  # the table's row summarizes them: count, range, median
            summary = (f"{len(varied)} runs at another θ, H, g or ρ<sub>p</sub>: residual from the fit "
                       f"{min(varied):+.1f} to {max(varied):+.1f} standard errors, median {np.median(varied):+.1f}, ")
            assert variables["collapse"].startswith(summary) and variables["collapse"] in table_md
    at_limit = [(row["mu_w"] / row["mu_pw"], row["wall_sliding_fraction"]) for row in steady  # base contacts sliding
                if math.isfinite(row.get("wall_sliding_fraction", math.nan))]
    if at_limit:  # the table's row: median, range and count, not one entry per run
        r, fraction = np.array(at_limit).T
        assert (f"| median {number(np.median(fraction), 2)}, runs {interval((fraction.min(), fraction.max()), 2)} "
                f"({len(at_limit)} runs, r ∈ {interval((r.min(), r.max()), 2)}); fraction − r: median "
                f"{np.median(fraction - r):+.2f}, runs [{np.min(fraction - r):+.2f}, {np.max(fraction - r):+.2f}] |"
                ) in table_md
        assert " at r = " not in table_md
    rolling = [abs(row["v_rolling"] / row["v_sliding"]) for row in steady if row["v_sliding"] != 0]
    assert (f"median {number(np.median(rolling), 2)}, max {number(max(rolling), 2)}; below 0.1 in "
            f"{sum(value < 0.1 for value in rolling)} of {len(rolling)} runs") in table_md
    configs = preset_configs(paths.preset())
    lengthened = [row for row in read_rows(paths.runs_csv())
                  if row["duration"] > configs[row["name"]].run.duration * (1 + 1e-9)]
    if lengthened:
        assert f"{len(lengthened)} of the {variables['n_runs']} runs are lengthened" in pages["method"]
    ratios = []  # sigma_yy of the wall slab over the weight above it, recomputed from the profiles
    for row in partition_runs(read_rows(paths.runs_csv()))[0]:
        with np.load(paths.profile_npz(row["name"])) as profile:
            phi, width = profile["solid_fraction"], profile["y"][1] - profile["y"][0]
            weight = (row["density"] * row["gravity"] * math.cos(math.radians(row["angle_deg"])) * width
                      * (phi[0] / 2 + np.sum(phi[1:])))
            ratios.append(profile["stress"][0, 1, 1] / weight)
    assert (f"σ_yy is {interval((min(ratios), max(ratios)))} of the weight above it over "
            f"{len(ratios)} independent steady runs") in pages["results"]
    quick = json.loads((paths.processed("quick") / "slip_law.json").read_text())["elongated"]
    assert f"{number(quick['A'])} {interval(quick['A_ci'])}" in pages["comparison"]
    scatter = json.loads((paths.processed("quick") / "replicas.json").read_text())["regular"]
    seeds = [fit["B"] for fit in scatter["fits"]]  # the seeds' range, then mean ± sd and the interval
    assert (f"{number(min(seeds))}–{number(max(seeds))} {number(scatter['B_mean'])} ± {number(scatter['B_sd'])} "
            f"{interval(scatter['B_interval'])}") in pages["comparison"]
    from granular_slip.analysis.hstop import fit_brackets, read_hstop
    from_rest = {p.angle_deg: p for p in read_hstop(paths.HSTOP)}
    both = [(p, from_rest[p.angle_deg]) for p in read_hstop(paths.HSTOP_FROM_FLOW) if p.angle_deg in from_rest]
    if both:  # the stopping protocol's brackets against those tilted from rest, counted
        lower = sum(flow.high <= rest.low for flow, rest in both)
        assert f"at {lower} of the {len(both)} angles measured both ways" in variables["hstop_from_flow"]
    assert variables["hstop_from_flow"] in pages["results"]
    assert variables["hstop_not_firm"] in pages["results"]
    for label, directory in (("tilted from rest", paths.HSTOP), ("from a flowing bed", paths.HSTOP_FROM_FLOW)):
        bracketed = [p for p in read_hstop(directory) if p.bracketed]
        loose = sum(not p.low_is_firm for p in bracketed)
        assert f"{loose} of {len(bracketed)} {label}" in variables["hstop_not_firm"]
    for label, key, directory in (("tilted from rest", "hstop_fit", paths.HSTOP),
                                  ("from a flowing bed", "hstop_fit_from_flow", paths.HSTOP_FROM_FLOW)):
        law = fit_brackets(read_hstop(directory))  # each protocol's law, refitted from data/
        theta1 = (law.asymptote or law.fit).theta1_deg
        assert f"θ₁ = {number(theta1)}°" in variables[key] and variables[key] in pages["results"]
        line = f"{label}: θ₁ = {number(theta1)}° {interval((law.asymptote or law.fit).theta1_ci)}, "
        line += (f"c = {number(law.asymptote.c)} d {interval(law.asymptote.c_ci)}" if law.asymptote else
                 f"θ₂ = {number(law.fit.theta2_deg)}° {interval(law.fit.theta2_ci)}")
        assert line in table_md  # the table's h_stop row: one short line per protocol
    hstop_row = next(row for row in table_md.splitlines() if row.startswith("| h<sub>stop</sub> law"))
    assert hstop_row.count("<br>") == 1 and "three-parameter fit" not in hstop_row  # why L is not fixed: Fig. 1

    def bracket(point):
        if point.bracketed:
            return f"∈ [{number(point.low)}, {number(point.high)}] d"
        return f"> {number(point.low)} d" if math.isinf(point.high) else f"< {number(point.high)} d"

    for point in read_hstop(paths.HSTOP_FROM_FLOW):  # every bracket and trial of the stopping protocol, as in data/
        rest = bracket(from_rest[point.angle_deg]) if point.angle_deg in from_rest else NOT_AVAILABLE
        assert f"{number(point.angle_deg)} {rest} {bracket(point)}" in pages["results"]
        for t in point.trials:
            assert (f"{number(t.angle_deg)} {number(t.height)} {number(t.launch_velocity)} {number(t.observed)} "
                    f"{number(t.mean_velocity)} "
                    f"{verdict_label(t)}") in pages["results"]
    assert all("{{" not in text for text in pages.values())
    # offline: MathJax comes with the book, no script is loaded from the network
    assert (html / "_static" / "mathjax" / "tex-chtml.js").exists()
    for name in pages:
        assert 'src="http' not in (html / f"{name}.html").read_text()
    for figure in ("fig2_stress_ratios", "fig3_profiles", "fig4_master_curve", "scaling_collapse",
                   "contact_stress_probe"):
        assert (html / "_images" / f"{figure}.png").exists()
    # each figure names its VTK files, and build.py has written every file named
    named = set(re.findall(r"figures/out/vtk/[\w./]+\w", pages["results"]))
    assert {f"figures/out/vtk/{name}" for name in (
        "fig1_hstop_shapes.vtu", "fig1_hstop_points.vtu", "fig2_stress_ratios.vtm", "fig3_profiles.vtm",
        "fig4_master_curve.vtu", "base_case_flowing/run.pvd")} <= named
    assert all((ROOT / name).exists() for name in named), sorted(name for name in named if not (ROOT / name).exists())
    # the page 'Against LMGC90': every group's mean v_x from its realisations, recomputed
    from granular_slip.analysis.realisations import group
    lmgc90 = _text(html / "lmgc90.html")
    for path in sorted(paths.LMGC90_RESULTS.glob("*_realisations.json")):
        record = json.loads(path.read_text())
        for label, entry in record["groups"].items():
            g = group([r["mean_velocity"] for r in entry["realisations"]])
            assert label in lmgc90 and f"{number(g.mean)} ± " in lmgc90 and f"({g.n})" in lmgc90
    _assert_continuum_page(pages["continuum"], variables, html)


def _assert_continuum_page(page, variables, html):
    """The page 'The slip law as a boundary condition' shows every continuum.json's parameters, errors and
    excess over Coulomb's, and the output of its ``granular-slip predict`` example as the command prints it."""
    import contextlib
    import io

    from bs4 import BeautifulSoup
    from formatting import interval, number, percent
    from pages.shared import small_percent
    from granular_slip.campaign import PRESETS, base_columns
    from granular_slip.cli import PREDICT_PRESET, main

    found = {preset: json.loads(path.read_text()) for preset in PRESETS
             if (path := ROOT / "data" / "processed" / preset / "continuum.json").exists()}
    assert found and "continuum" in (ROOT / "paper" / "_toc.yml").read_text()
    parameters = (ROOT / "paper" / "_generated" / "continuum_parameters.md").read_text()
    errors = (ROOT / "paper" / "_generated" / "continuum_errors.md").read_text()
    for preset, table in found.items():
        for group in table["in_sample"]["groups"].values():
            fit = group["rheology"]
            grain = "regular" if group["shape"] == "regular" else f"ef {number(group['elliptic_factor'])}"
            I_0 = f"{number(fit['rheology']['I_0'])} {interval(fit['intervals']['I_0'])}"
            assert f"| {preset} | {grain} | {fit['n_runs']} ({fit['n_angles']}) | " in parameters
            assert f"| {I_0} | {number(fit['rheology']['phi_max'], 4)} " in parameters and I_0 in page
            for law in group["slip_laws"].values():
                if law["A"] is not None:
                    fitted = f"{number(law['A'])} {interval(law['A_ci'])} | {number(law['B'])} {interval(law['B_ci'])}"
                    assert fitted in parameters
        summary = table["in_sample"]["summary"]["all"]  # the cells' spaces are no-break spaces
        no_slip, slip_law = (f"{small_percent(summary[case]['mean_abs'])} (".replace(" ", "\u00a0")
                             for case in ("no-slip", "slip-law"))
        assert f"| {preset}, in sample | all ({summary['no-slip']['n_runs']}) | {no_slip}" in errors
        assert slip_law in errors
        assert percent(summary["excess_over_coulomb_max"]) in variables["continuum_claim"]
        assert percent(summary["excess_over_own_no_slip_max"]) in variables["continuum_claim"]
    for name in ("continuum_claim", "continuum_held_out", "continuum_coulomb"):  # as the page shows their markup
        assert " ".join(BeautifulSoup(variables[name], "html.parser").get_text(" ").split()) in page
    base = base_columns(PREDICT_PRESET)
    argv = ["predict", "--angle", number(base["angle_deg"]), "--height", number(base["height"]), "--mu-pw",
            number(base["mu_pw"]), "--grain", base["shape"]]
    printed = io.StringIO()
    with contextlib.chdir(ROOT), contextlib.redirect_stdout(printed):
        assert main(argv) == 0
    shown = (ROOT / "paper" / "_generated" / "continuum_predict.md").read_text()
    assert f"$ granular-slip {' '.join(argv)}\n{printed.getvalue()}" in shown
    assert " ".join(printed.getvalue().split()) in page
    assert (html / "_images" / "continuum.png").exists()
