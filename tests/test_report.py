"""The study report, built from a small synthetic results folder made with the package's own
functions (no DEM run): its tables, its comparison with the paper, a self-contained folder, and
every image loading in headless Chromium."""

from __future__ import annotations

import html
import json
import math
import re
import shutil
import subprocess
from functools import partial
from html.parser import HTMLParser
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd
import pytest

from dpnc.calibration import CalibrationCheck, fit_mohr_coulomb
from dpnc.curves import CurveFeatures, ShearCurve, peak_shear_stress
from dpnc.fidelity import (
    FidelityStudy,
    RunRecord,
    ladder_table,
    preset_for_budget,
    preset_table,
    seed_scatter_table,
)
from dpnc.fidelity_figures import plot_fidelity_pareto
from dpnc.figures import plot_direct_shear_calibration, plot_grouser_trend
from dpnc.fit_figures import plot_classical_fits, plot_magic_formula_fits
from dpnc.fitting import fit_curves, fits_table, law_params_from_row
from dpnc.intervals import per_lambda_intervals, recommend_with_intervals
from dpnc.laws import get_law, magic_formula
from dpnc.report import (
    CONCLUSIONS_FILE,
    FIGURES,
    ReportInputs,
    figure_caption,
    paper_comparison,
    render_report,
    report_figures,
    software_versions,
    traction_split_table,
    write_report,
)
from dpnc.traction import grouser_ratio_study, traction_series, traction_table
from dpnc.traction_figures import (
    plot_fluctuation_boxes,
    plot_periodicity,
    plot_static_and_dynamic,
    plot_traction_slip,
)
from dpnc.vehicle import Vehicle

REPO = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]
PEAK_WINDOW_M = 0.3e-3


def _synthetic_curve(name: str, tau_max: float, D: float, seed: int, normal_stress: float) -> ShearCurve:
    j = np.linspace(0.0, 5e-3, 80)
    noise = np.random.default_rng(seed).normal(0.0, 0.02 * tau_max, j.size)
    tau = magic_formula(j, tau_max=tau_max, C=1.6, D=D, E=0.3) + noise
    return ShearCurve(
        name,
        {
            "shear_displacement_m": j,
            "shear_stress_pa": tau,
            "normal_stress_pa": np.full(j.size, normal_stress),
        },
    )


def _fitted(curves):
    data = {curve.name: (curve.shear_displacement, curve.shear_stress) for curve in curves}
    return data, fit_curves(data, seed=0)


@pytest.fixture(scope="module")
def results(tmp_path_factory, study_config):
    """results/draft of a tiny study: 2 normal stresses, 2 lambdas, 2 slips, every figure."""
    root = tmp_path_factory.mktemp("report") / "results" / "draft"
    figures = root / "figures"
    sigmas = [25e3, 75e3]
    direct = [
        _synthetic_curve(
            f"direct_shear_{sigma / 1e3:g}kpa", 4320 + sigma * np.tan(np.radians(3.76)), 2000.0, seed, sigma
        )
        for seed, sigma in enumerate(sigmas)
    ]
    peaks = [
        peak_shear_stress(curve.shear_displacement, curve.shear_stress, PEAK_WINDOW_M)[0] for curve in direct
    ]
    check = CalibrationCheck(fit_mohr_coulomb(sigmas, peaks), 4320.0, 3.76, 0.15, 1.0)
    plot_direct_shear_calibration(
        direct, sigmas, check, PEAK_WINDOW_M, figures / "fig05_direct_shear_envelope.png"
    )

    ratios = [0.4, 1.4]
    grouser = [
        _synthetic_curve(f"grouser_shear_lambda{ratio:g}", 10e3, 4000.0 * ratio, 10 + index, 3.6e3)
        for index, ratio in enumerate(ratios)
    ]
    fits = {}
    for kind, curves in (("direct_shear", direct), ("grouser_shear", grouser)):
        data, fitted = _fitted(curves)
        identities = (
            {
                curve.name: {"grouser_ratio": ratio, "grouser_height_m": 0.008}
                for curve, ratio in zip(grouser, ratios)
            }
            if kind == "grouser_shear"
            else None
        )
        fits[kind] = fits_table(fitted, identities)
        plot_classical_fits(data, fitted, figures / f"fig08_{kind}_classical_laws.png")
        plot_magic_formula_fits(data, fitted, figures / f"fig09_{kind}_magic_formula.png")

    hump = {
        row["curve"]: law_params_from_row(row)[1]
        for row in fits["grouser_shear"][fits["grouser_shear"]["law"] == "wong_hump"].to_dict(
            orient="records"
        )
    }
    features = [
        CurveFeatures(
            hump[c.name]["tau_max"], hump[c.name]["Kr"] * hump[c.name]["tau_max"], hump[c.name]["Kw"]
        )
        for c in grouser
    ]
    plot_grouser_trend(grouser, ratios, features, PEAK_WINDOW_M, figures / "fig07_grouser_shear_trend.png")
    trend = pd.DataFrame(
        [
            {
                "curve": c.name,
                "grouser_ratio": ratio,
                "model_grouser_height_m": 0.008,
                "model_grouser_spacing_m": 0.008 / ratio,
                "grouser_count": 4,
                "tau_max_pa": f.peak_shear_stress,
                "tau_res_pa": f.residual_shear_stress,
                "k_omega_m": f.displacement_at_peak,
                "curve_peak_pa": f.peak_shear_stress,
                "curve_residual_pa": f.residual_shear_stress,
                # the tip plane at the peak: 45 % of it, at the grouser scenes' normal stress
                "tip_plane_shear_at_peak_pa": 0.45 * f.peak_shear_stress,
                "tip_plane_normal_at_peak_pa": 3567.0,
            }
            for c, ratio, f in zip(grouser, ratios, features)
        ]
    )

    vehicle = Vehicle.from_config(study_config["vehicle"])
    magic = fits["grouser_shear"][fits["grouser_shear"]["law"] == "magic_formula"]
    laws = {
        row["curve"]: (ratio, partial(get_law("magic_formula").function, **law_params_from_row(row)[1]))
        for ratio, row in zip(ratios, magic.to_dict(orient="records"))
    }
    cases = grouser_ratio_study(laws, vehicle, [0.1, 0.3], phases=64)
    table, series = traction_table(cases), traction_series(cases)
    # a second packing seed 2 % stronger: the tables and the recommendation over seeds
    second = table.assign(curve=table["curve"] + "_seed2", packing_seed=2)
    for column in ("static_n", "mean_n", "min_n", "max_n"):
        second[column] *= 1.02
    table = pd.concat([table.assign(packing_seed=1), second], ignore_index=True)
    recommendation = recommend_with_intervals(table, 0.5)
    recommendation.update(law="magic_formula", vehicle=vehicle.name)
    plot_static_and_dynamic(series, cases[0].curve, figures / "fig11_static_and_dynamic_traction.png")
    plot_periodicity(series, table, figures / "fig12_dynamic_traction_periods.png")
    plot_fluctuation_boxes(table, figures / "fig13_dynamic_traction_boxes.png", fluctuation_limit=0.5)
    plot_traction_slip(table, figures / "traction_slip.png")

    study = FidelityStudy.from_config(study_config)
    records = {
        (scene, name): RunRecord(
            scene,
            level,
            int(1000 / level.radius_scale**2),
            30.0 / level.radius_scale**3,
            30.0,
            0.0,
            5e3 * (1 + 0.1 * level.radius_scale),
            3e3,
            1e-3,
            1e-3,
        )
        for scene in ("direct_shear", "grouser_shear")
        for name, level in study.levels(scene).items()
    }
    fidelity_presets, fidelity_ladders = preset_table(study, records), ladder_table(study, records)
    plot_fidelity_pareto(
        fidelity_ladders, fidelity_presets, study.error_budget, figures / "fidelity_pareto.png"
    )

    inputs = ReportInputs(
        fidelity="draft",
        calibration=check.as_dict(),
        fits=fits,
        trend=trend,
        traction=table,
        series=series,
        recommendation=recommendation,
        vehicle_grouser_ratio=vehicle.grouser_ratio,
        config=study_config,
        versions=software_versions(REPO),
        fidelity_presets=fidelity_presets,
        fidelity_ladders=fidelity_ladders,
        fidelity_seeds=seed_scatter_table(study, records),
        fidelity_budget=preset_for_budget(fidelity_presets, study.error_budget),
        figure_paths=sorted(figures.glob("*.png")),
        traction_intervals=per_lambda_intervals(
            table,
            ("static_n", "mean_n", "min_n", "max_n", "fluctuation", "ratio"),
            by=("grouser_ratio", "slip"),
        ),
        # the influence range of one packing, taking 30 % off every lambda's traction: beyond the
        # two seeds' interval (2 % apart, one degree of freedom: about +- 13 %)
        influence_fit={"l_max_m": 0.02, "j_l_m": 0.002, "rmse_m": 1e-4, "points": 5, "saturated": True},
        influence_traction=table[table["packing_seed"] == 1][["curve", "grouser_ratio", "slip"]].assign(
            influence_change=-0.3
        ),
    )
    html_path = root / "report" / "index.html"
    write_report(inputs, html_path)
    return root, inputs, html_path


class _References(HTMLParser):
    """Every src/href and every id of a page."""

    def __init__(self):
        super().__init__()
        self.references, self.ids, self.images = [], set(), []

    def handle_starttag(self, tag, attributes):
        attributes = dict(attributes)
        if "id" in attributes:
            self.ids.add(attributes["id"])
        for name in ("src", "href"):
            if name in attributes:
                self.references.append(attributes[name])
        if tag == "img":
            self.images.append(attributes["src"])


def _references(html_path: Path) -> _References:
    parser = _References()
    parser.feed(html_path.read_text())
    return parser


def test_every_figure_is_in_the_report_with_a_caption(results):
    root, inputs, html_path = results
    made = sorted(path.name for path in (root / "figures").glob("*.png"))
    assert len(made) == 11
    assert sorted(_references(html_path).images) == made
    text = html.unescape(html_path.read_text())
    for figure in report_figures(made, inputs.config):
        assert figure.title in text and figure.caption in text


def test_the_report_folder_is_self_contained(results):
    _, _, html_path = results
    page = _references(html_path)
    for reference in page.references:
        assert "://" not in reference and not reference.startswith("/"), reference
        if reference.startswith("#"):
            assert reference[1:] in page.ids, f"anchor {reference} has no target"
        else:
            assert (html_path.parent / reference).is_file(), f"{reference} is not next to the page"


def test_the_report_shows_the_tables_the_config_and_the_versions(results):
    _, inputs, html_path = results
    text = html.unescape(re.sub(r"<[^>]+>", " ", html_path.read_text()))
    assert f"{inputs.calibration['cohesion_kpa']:.2f}" in text
    assert "Magic Formula (eq. 8)" in text and "RMSE (kPa)" in text
    assert "Traction per lambda and slip over the packing seeds" in text
    for row in inputs.traction_intervals.itertuples():  # each lambda and slip, mean (interval)
        low, high = row.mean_n_low / 1e3, row.mean_n_high / 1e3
        assert f"{row.mean_n_mean / 1e3:.2f} ({low:.2f} - {high:.2f})" in text
    assert "Fd / Fs (-)" in text and "Fs (kN)" in text
    assert "Recommended lambda for Kunlong 500" in text
    assert "j (h_model / h_vehicle)^1 (geometric similarity)" in text
    verdict = inputs.recommendation["verdict"]
    assert verdict[0].upper() + verdict[1:] in text
    assert "sqrt(R^2)" in text and "0.11-5.25 %" in text and "0.6-0.8" in text
    assert f"fidelity: {inputs.config['fidelity']}" in text  # the config, as YAML
    for name in ("yade", "snakemake", "dpnc", "git commit"):
        assert name in inputs.versions and inputs.versions[name] in text


def test_the_report_opens_with_every_conclusion_against_the_scatter(results):
    _, inputs, html_path = results
    page = html_path.read_text()
    assert page.index('id="conclusions"') < page.index('id="calibration"')
    text = html.unescape(re.sub(r"<[^>]+>", " ", page))
    assert "The study's conclusions, each against the packing scatter" in text
    written = pd.read_csv(html_path.parent / CONCLUSIONS_FILE)
    assert list(written["claim"]) == [conclusion.claim for conclusion in inputs.conclusions()]
    for row in written.itertuples():
        assert row.claim in text and row.ours in text and row.paper in text
    overestimate = written[written["claim"].str.contains("overestimates")].iloc[0]
    assert overestimate.beyond_scatter == "yes" and overestimate.agrees
    saturation = written[written["claim"].str.contains("saturates")].iloc[0]
    assert saturation.beyond_scatter == "not measured"


def test_the_report_shows_where_the_peak_traction_goes(results):
    """Issue 28, point 3: the tip plane's share of each curve's peak, and its shear against the
    target's Coulomb strength at the plane's normal stress."""
    _, inputs, html_path = results
    text = html.unescape(re.sub(r"<[^>]+>", " ", html_path.read_text()))
    assert "Where the peak traction goes" in text
    (table,) = traction_split_table(inputs.trend, inputs.config["soil"])
    strength = 4.32 + 3.567 * math.tan(math.radians(3.76))  # kPa, the target at 3.567 kPa
    first = inputs.trend.sort_values("grouser_ratio").iloc[0]
    assert table.rows[0][4] == "0.45"
    assert float(table.rows[0][6]) == pytest.approx(strength, rel=1e-3)
    assert float(table.rows[0][7]) == pytest.approx(0.45 * first.curve_peak_pa / 1e3 / strength, rel=1e-2)
    assert traction_split_table(inputs.trend.drop(columns=["tip_plane_shear_at_peak_pa"]), {}) == []


def test_the_report_shows_the_fidelity_study(results):
    _, inputs, html_path = results
    text = html.unescape(re.sub(r"<[^>]+>", " ", html_path.read_text()))
    assert "Fidelity presets: cost and error" in text and "Fidelity ladders" in text
    budget = inputs.fidelity_budget
    chosen = budget["preset"]
    assert ("Cheapest preset within the" in text) == (chosen is not None)
    for knob in inputs.fidelity_ladders["knob"].unique():
        assert knob in text
    assert "Scatter over packing seeds" in text


def test_the_comparison_says_where_we_differ(results):
    _, inputs, _ = results
    rows = paper_comparison(
        inputs.traction,
        inputs.series,
        inputs.fits["grouser_shear"],
        inputs.recommendation,
        inputs.vehicle_grouser_ratio,
    )
    assert len(rows) == 7
    for row in rows:
        assert row.agrees or "differs" in row.note, row
    recommended = rows[-1]
    assert recommended.agrees is False  # the synthetic study offers lambda 0.4 and 1.4 only
    assert "R^2" in rows[2].note and "nearest, 1.4" in rows[2].note


def test_a_perfect_match_agrees(results):
    _, inputs, _ = results
    table = inputs.traction.assign(ratio=1.03)
    series = inputs.series.assign(force_n=inputs.series["static_n"] * 1.02)
    recommendation = {**inputs.recommendation, "recommended": {"grouser_ratio": 0.7}}
    rows = paper_comparison(table, series, inputs.fits["grouser_shear"], recommendation, 0.62)
    assert rows[0].agrees and rows[1].agrees and rows[-1].agrees


def test_a_figure_without_a_caption_is_an_error():
    with pytest.raises(KeyError, match="fig99_new"):
        report_figures(["figures/fig05_direct_shear_envelope.png", "figures/fig99_new.png"])


def test_a_value_the_template_lacks_is_an_error(results, tmp_path):
    _, inputs, _ = results
    (tmp_path / "report.html.j2").write_text("{{ fidelity }} {{ no_such_value }}")
    with pytest.raises(jinja2.UndefinedError, match="no_such_value"):
        render_report(inputs, templates_dir=tmp_path)


_IMAGE_CHECK = """
<script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const broken = images.filter((image) => !(image.complete && image.naturalWidth > 0))
                       .map((image) => image.getAttribute("src"));
  const marker = document.createElement("pre");
  marker.id = "image-check";
  marker.textContent = JSON.stringify({images: images.length, broken: broken});
  document.body.appendChild(marker);
});
</script>
"""


def _chromium(tmp_path, *arguments):
    profile = tmp_path / f"chromium-profile-{len(list(tmp_path.glob('chromium-profile-*')))}"
    return subprocess.run(
        [CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *arguments],
        capture_output=True,
        text=True,
        timeout=180,
    )


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium is not installed (make bootstrap installs it: apt-get install chromium)",
)
def test_every_image_loads_in_chromium(results, tmp_path):
    root, inputs, html_path = results
    # a copy of the page with a script that lists the images that did not load, in the same
    # folder so the relative references resolve as they do for the page itself
    checked = html_path.with_name("_image_check.html")
    checked.write_text(html_path.read_text().replace("</body>", _IMAGE_CHECK + "</body>"))
    try:
        result = _chromium(tmp_path, "--virtual-time-budget=10000", "--dump-dom", checked.as_uri())
    finally:
        checked.unlink()
    assert result.returncode == 0, result.stderr[-2000:]
    marker = re.search(r'<pre id="image-check">(.*?)</pre>', result.stdout, re.DOTALL)
    assert marker, f"the image check did not run; chromium said: {result.stderr[-2000:]}"
    report = json.loads(html.unescape(marker.group(1)))
    assert report["broken"] == []
    assert report["images"] == len(inputs.figure_paths)

    screenshot = root / "report_screenshot.png"
    result = _chromium(tmp_path, "--window-size=1280,3000", f"--screenshot={screenshot}", html_path.as_uri())
    assert result.returncode == 0, result.stderr[-2000:]
    assert screenshot.stat().st_size > 10_000


# A figure a rule writes: its output name, whether it is wrapped in report(...), its file stem and
# its caption file (workflow/rules/*.smk).
FIGURE_OUTPUT = re.compile(
    r'(\w+)=(report\()?f"\{\w+\}/figures/([\w{}]+)\.png"(?:,\s*caption="\.\./report/([\w.]+)")?'
)


def test_every_figure_is_in_the_snakemake_report_with_a_caption_and_its_own_number():
    """Every figure a rule writes is in ``snakemake --report`` (report(...)) with a caption file
    of workflow/report/, and no two figures share a paper figure number (fig<NN>_)."""
    declared = [
        match.groups()
        for path in sorted((REPO / "workflow" / "rules").glob("*.smk"))
        for match in FIGURE_OUTPUT.finditer(path.read_text())
    ]
    assert len(declared) >= 15, declared  # the 15 of today
    unwrapped = [stem for _, wrapped, stem, _ in declared if not wrapped]
    assert unwrapped == []
    assert [
        stem for *_, stem, caption in declared if not (REPO / "workflow/report" / str(caption)).is_file()
    ] == []
    numbers = [stem.split("_")[0] for *_, stem, _ in declared if re.match(r"fig\d+_", stem)]
    assert sorted(numbers) == sorted(set(numbers)), numbers
    # the study report's captions are the same files (dpnc.report.FIGURES)
    captions = {
        stem.replace("{{kind}}", kind): caption
        for *_, stem, caption in declared
        for kind in ("direct_shear", "grouser_shear")
    }
    assert {stem: caption for stem, (_, caption, _) in FIGURES.items()} == {
        stem: captions[stem] for stem in FIGURES
    }


def test_every_caption_renders_with_its_title_for_the_study_config(study_config):
    for stem, (_, caption_file, wildcards) in FIGURES.items():
        title, caption = figure_caption(caption_file, study_config, wildcards)
        assert title and caption and "{" not in title + caption, stem
    assert figure_caption("fig13_dynamic_traction_boxes.rst", study_config)[1].endswith(
        f"design limit of {100 * study_config['traction']['fluctuation_limit']:g} %."
    )


def test_the_influence_range_figures_get_their_own_section():
    figures = report_figures(["figures/traction_slip.png", "figures/fig16_influence_length.png"])
    assert [(figure.file_name, figure.section) for figure in figures] == [
        ("traction_slip.png", "traction"),
        ("fig16_influence_length.png", "influence"),
    ]


def test_the_calibration_history_is_reported_once_a_calibration_ran(results, study_config, tmp_path):
    from dataclasses import replace

    from dpnc.autocalibration import Goal, SearchSpace, TrialLog, TrialResult
    from dpnc.calibration_figures import plot_calibration_history

    _, inputs, _ = results
    log = TrialLog.open(tmp_path / "trials.csv", SearchSpace.from_config(study_config))
    goal = Goal.from_config(study_config)
    log.record(
        "explore",
        "draft",
        {"bond_strength_kpa": 19.0, "contact_friction": 0.01},
        TrialResult(
            3900.0,
            4.1,
            (5e3, 8e3),
            8,
            160.0,
            cohesion_standard_error=520.0,
            friction_angle_standard_error_deg=0.43,
        ),
        goal,
    )
    log.record(
        "explore",
        "draft",
        {"bond_strength_kpa": 21.0, "contact_friction": 0.01},
        TrialResult(failure="normal_stress_drift", dem_runs=8, cpu_time_s=20.0),
        goal,
    )
    best = log.record(
        "confirm",
        "standard",
        {"bond_strength_kpa": 20.0, "contact_friction": 0.012},
        TrialResult(4300.0, 3.8, (5e3, 8e3), 8, 900.0),
        goal,
    )
    figure = tmp_path / "calibration_history.png"
    plot_calibration_history(log.table(), study_config, figure)
    calibrated = replace(
        inputs,
        calibration_trials=log.table(),
        calibrated_set={**best, "within_goal": True},
        figure_paths=[*inputs.figure_paths, figure],
    )
    text = html.unescape(re.sub(r"<[^>]+>", " ", render_report(calibrated)))
    assert "Automatic calibration: every trial" in text
    assert "failed: normal_stress_drift" in text
    assert "3.90 ± 0.52" in text and "4.10 ± 0.43" in text  # c and phi with the fit's standard errors
    assert "In all: 24 DEM runs, 1080 s of CPU" in text
    assert f"The study uses trial {best['trial']}'s set (standard), within the goal" in text
    assert "calibration_history.png" in render_report(calibrated)
    assert "Automatic calibration" not in html.unescape(render_report(inputs))


def test_the_track_check_gets_its_own_section_once_it_ran(results):
    from dataclasses import replace

    _, inputs, _ = results
    row = {
        "case": "lambda0.62_slip0.2",
        "grouser_ratio": 0.62,
        "slip": 0.2,
        "spacing_m": 0.01333,
        "dem_period_m": 0.0131,
        "dem_period_scatter_m": 0.0004,
        "dem_mean_n": 0.171,
        "model_mean_n": 0.152,
        "model_influence_mean_n": 0.149,
        "dem_over_model": 0.125,
        "dem_fluctuation": 0.41,
        "model_fluctuation": 0.07,
        "dem_ratio": 0.93,
        "model_ratio": 0.83,
        "dem_max_n": 0.22,
        "coulomb_limit_n": 0.243,
        "dem_front_load_share": 0.8,
        "dem_cycle_max_n": 0.2077,
        "dem_periodicity_p": 0.0123,
        "dem_steady_periods": 17,
    }
    checked = replace(inputs, track_check=pd.DataFrame([row]))
    text = html.unescape(re.sub(r"<[^>]+>", " ", render_report(checked)))
    assert "DEM check of the dynamic traction model" in text
    assert "13.10 +- 0.40" in text and "1.125" in text and "0.243" in text
    assert "0.208" in text and "0.012" in text  # the mean cycle's max, the periodicity's p
    assert " 17 " in text  # over its steady periods
    assert "DEM check of the dynamic traction model" not in html.unescape(render_report(inputs))


def test_the_convergence_tables_are_shown_when_committed(results, study_config):
    """The committed convergence tables (here from synthetic records) get their own section,
    with the seed scatter and the extrapolation's check; without them the section is left out."""
    from dataclasses import replace as replace_inputs

    from dpnc.convergence import ConvergenceStudy, extrapolation_table
    from dpnc.convergence import ladder_table as convergence_ladders
    from dpnc.report import render_report

    _, inputs, html_path = results
    assert "Convergence ladders" not in html_path.read_text()
    study = ConvergenceStudy.from_config(study_config)
    records = pd.DataFrame(
        [
            {
                "run": name,
                "inertial_number": run.inertial_number(study_config),
                "tau_max_pa": 3000.0 * (1 + 40 * run.inertial_number(study_config)) + 30 * run.packing_seed,
                "tau_res_pa": 1000.0,
                "k_omega_m": 1e-3,
                "cpu_time_s": 60.0,
                "failure": "",
                "commit": "x",
            }
            for name, run in study.runs(study_config).items()
        ]
    )
    page = render_report(
        replace_inputs(
            inputs,
            convergence=(
                convergence_ladders(study, study_config, records),
                extrapolation_table(study, study_config, records),
            ),
        )
    )
    assert "Convergence ladders" in page and "Rate extrapolation" in page
    assert "3/3" in page and "+-" in page


def test_the_strength_where_the_vehicle_works_is_shown_when_committed(results, study_config):
    """The committed operating strength (here from synthetic records 30 % too strong) joins the
    calibration section with its verdict; without it the table is left out."""
    from dataclasses import replace as replace_inputs

    from dpnc.config import soil_strength
    from dpnc.operating_strength import OperatingStrengthStudy, operating_line, strength_table
    from dpnc.report import render_report

    _, inputs, html_path = results
    title = "Strength where the vehicle works"
    assert title not in html_path.read_text()
    study, soil = OperatingStrengthStudy.from_config(study_config), study_config["soil"]
    cohesion, friction = soil_strength(soil)
    records = pd.DataFrame(
        [
            {
                "run": name,
                "failure": "",
                "peak_moving_average_pa": 1.3 * (cohesion + 1e3 * run.case * np.tan(friction))
                + 10.0 * run.packing_seed,
            }
            for name, run in study.runs().items()
        ]
    )
    table = strength_table(study, records, soil, tolerance=0.05)
    page = render_report(
        replace_inputs(inputs, operating_strength=(table, operating_line(study, records, soil)))
    )
    text = html.unescape(re.sub(r"<[^>]+>", " ", page))
    assert title in text and set(table["verdict"]) == {"outside"}
    for row in table.itertuples():
        assert f"{100 * row.error_relative:+.1f} %" in text and 0.29 < row.error_relative < 0.31
    assert page.index('id="calibration"') < page.index(title) < page.index('id="fits"')
