"""The scale transfer (dpnc/scale_transfer.py, issue 28 point 4): its scenes scaled from the model
grouser's, its tables and exponents on synthetic records, the config's checks, and the
scale_transfer and operating_strength targets on smoke-scale scenes (real YADE runs)."""

from __future__ import annotations

import copy
import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake_output import job_counts, run_snakemake

from dpnc.config import ConfigError, validate_config
from dpnc.convergence import ConvergenceStudy
from dpnc.operating_strength import OperatingStrengthStudy
from dpnc.scale_transfer import (
    SIMILARITY_EXPONENTS,
    ScaleTransferStudy,
    deep_bed_check,
    scale_exponents,
    scale_table,
)


@pytest.fixture
def study(study_config):
    return ScaleTransferStudy.from_config(study_config)


def test_every_height_runs_on_every_seed_and_the_deeper_bed_at_the_first(study):
    runs = list(study.runs().values())
    assert len(runs) == (len(study.scales) + 1) * len(study.seeds)
    assert len({run.name for run in runs}) == len(runs) and len({run.bed_name for run in runs}) == len(runs)
    deep = [run for run in runs if run.bed_depth_factor != 1.0]
    assert {run.bed_depth_factor for run in deep} == {study.deep_bed_factor}
    assert {run.grouser_scale for run in deep} == {study.scales[0]}


def test_the_model_height_scene_is_the_convergence_studys_own_run(study_config, study):
    """Same name, same scene digest: one record serves both studies."""
    model = study.run(1.0, study.seeds[0])
    assert model.grouser_scale == 1.0 and "_x" not in model.name and "_deep" not in model.name
    convergence = ConvergenceStudy.from_config(study_config).runs(study_config)
    assert model.name in convergence
    assert model.scene_digest(study_config) == convergence[model.name].scene_digest(study_config)


def test_a_scaled_scene_scales_every_length_and_keeps_lambda_and_the_pitch_count(study_config, study):
    base = study.run(1.0, 1)
    scaled = study.run(3.0, 1)
    assert scaled.grouser_scale == pytest.approx(3.0)
    small, large = base.parameters(study_config, "bed"), scaled.parameters(study_config, "bed")
    for key in (
        "grouser_height_m",
        "grouser_spacing_m",
        "grouser_thickness_m",
        "shear_distance_m",
        "shear_ramp_m",
    ):
        assert large[key] == pytest.approx(3.0 * small[key]), key
    assert (
        large["grouser_ratio"] == small["grouser_ratio"] and large["grouser_count"] == small["grouser_count"]
    )
    assert (
        large["radius_min_m"] == small["radius_min_m"]
        and large["shear_speed_m_s"] == small["shear_speed_m_s"]
    )
    small_bed, large_bed = base.bed_parameters(study_config), scaled.bed_parameters(study_config)
    assert large_bed["bed_length_m"] == pytest.approx(3.0 * small_bed["bed_length_m"])
    assert large_bed["bed_depth_m"] == pytest.approx(3.0 * small_bed["bed_depth_m"])
    assert scaled.scene_digest(study_config) != base.scene_digest(study_config)
    # the shear zone is the grouser height: at one speed the larger scene is slower in I
    assert scaled.inertial_number(study_config) == pytest.approx(base.inertial_number(study_config) / 3.0)


def test_the_deeper_bed_changes_only_the_depth(study_config, study):
    base = study.run(study.scales[0], 1)
    deep = study.run(study.scales[0], 1, study.deep_bed_factor)
    base_bed, deep_bed = base.bed_parameters(study_config), deep.bed_parameters(study_config)
    assert deep_bed["bed_depth_m"] == pytest.approx(study.deep_bed_factor * base_bed["bed_depth_m"])
    assert {k: v for k, v in deep_bed.items() if k != "bed_depth_m"} == {
        k: v for k, v in base_bed.items() if k != "bed_depth_m"
    }


def _records(study, k_omega_exponent: float, deep_shift: float, noise: float = 0.02) -> pd.DataFrame:
    """Synthetic records: K_omega and the peak displacement ~ h^k_omega_exponent, the stresses
    level; the deeper bed's tau_max shifted by deep_shift (relative)."""
    rng = np.random.default_rng(7)
    rows = []
    for name, run in study.runs().items():
        h = study.model_height_mm * run.grouser_scale
        factor = 1.0 + rng.normal(0.0, noise)
        tau_max = 3800.0 * factor * (1.0 + deep_shift if run.bed_depth_factor != 1.0 else 1.0)
        rows.append(
            {
                "run": name,
                "failure": "",
                "tau_max_pa": tau_max,
                "tau_res_pa": 900.0 * factor,
                "k_omega_m": 2e-4 * (h / 8.0) ** k_omega_exponent * factor,
                "curve_peak_displacement_m": 1e-4 * (h / 8.0) ** k_omega_exponent * factor,
                "cpu_time_s": 300.0 * run.grouser_scale**3,
            }
        )
    return pd.DataFrame(rows)


def test_geometric_similarity_is_recognised_and_a_departure_measured(study):
    similar = scale_exponents(study, _records(study, 1.0, 0.0)).set_index("quantity")
    for quantity, expected in SIMILARITY_EXPONENTS.items():
        assert similar.loc[quantity, "exponent"] == pytest.approx(expected, abs=0.1)
        assert similar.loc[quantity, "similar"]
    weaker = scale_exponents(study, _records(study, 0.5, 0.0)).set_index("quantity")
    assert weaker.loc["k_omega_m", "exponent"] == pytest.approx(0.5, abs=0.1)
    assert not weaker.loc["k_omega_m", "similar"] and weaker.loc["tau_res_pa", "similar"]


def test_the_table_gives_each_size_its_seed_mean_and_scatter(study):
    table = scale_table(study, _records(study, 1.0, 0.0))
    assert len(table) == len(study.scales) + 1
    assert (table["seeds"] == len(study.seeds)).all()
    standard = table[table["bed_depth_factor"] == 1.0].sort_values("grouser_height_mm")
    ratio = standard["k_omega_m_mean"].iloc[-1] / standard["k_omega_m_mean"].iloc[0]
    assert ratio == pytest.approx(max(study.scales) / min(study.scales), rel=0.1)


def test_a_deeper_bed_that_moves_the_curve_beyond_the_scatter_is_flagged(study):
    alike = deep_bed_check(study, _records(study, 1.0, 0.0)).set_index("quantity")
    assert alike.loc["tau_max_pa", "beyond_scatter"] == False  # noqa: E712 (a bool, not None)
    shifted = deep_bed_check(study, _records(study, 1.0, 0.3)).set_index("quantity")
    assert shifted.loc["tau_max_pa", "beyond_scatter"] == True  # noqa: E712
    assert shifted.loc["tau_max_pa", "difference_in_standard_errors"] > 2.0


def test_a_size_without_records_is_left_out_and_one_seed_has_no_scatter(study):
    records = _records(study, 1.0, 0.0)
    one_seed = records[records["run"].str.endswith("_s1")]
    table = scale_table(study, one_seed)
    assert (table["seeds"] == 1).all() and table["tau_max_pa_std"].isna().all()
    assert deep_bed_check(study, one_seed)["beyond_scatter"].isna().all()


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("fidelity", "nonesuch", r"scale_transfer\.fidelity.*'nonesuch' is not a preset"),
        (
            "grouser_scales",
            [1.0, 8.0],
            r"scale_transfer\.grouser_scales.*beyond dem_run\.timeout_min",
        ),
        ("shear_ramp_mm", 6.0, r"scale_transfer\.shear_ramp_mm.*not shorter than"),
        ("grouser_lambda", 0.05, r"scale_transfer\.grouser_lambda.*too long for bed_length_mm"),
        ("deep_bed_factor", 1.0, r"scale_transfer.deep_bed_factor"),
    ],
)
def test_bad_scale_transfer_input_is_refused_naming_the_key(study_config, key, value, message):
    config = copy.deepcopy(study_config)
    config["scale_transfer"][key] = value
    with pytest.raises(ConfigError, match=message):
        validate_config(config)


@pytest.fixture(scope="module")
def size_and_strength_run(tmp_path_factory, tiny_config):
    """snakemake scale_transfer operating_strength on the smoke config (tests/smoke.py: lambda
    1.4 at 1 and 1.5 times the grouser and on a 1.5 times deeper bed; direct shear at the grouser
    stress and 10 kPa; one seed): real YADE runs, records in the work folder."""
    workdir = tmp_path_factory.mktemp("scale_transfer")
    (workdir / "config.yaml").write_text(yaml.safe_dump(tiny_config))
    result = run_snakemake(workdir, "-j2", "scale_transfer", "operating_strength")
    return workdir, tiny_config, result


@pytest.mark.dem
@pytest.mark.workflow
@pytest.mark.wall_minutes(4)  # 8 min beside two other DEM jobs on 2 cores
class TestScaleTransferAndOperatingStrengthTargets:
    def test_they_run(self, size_and_strength_run):
        _, _, result = size_and_strength_run
        assert result.returncode == 0, result.stderr[-3000:]

    def test_every_run_leaves_a_record_of_its_own_scene(self, size_and_strength_run):
        workdir, config, _ = size_and_strength_run
        runs = {
            **ScaleTransferStudy.from_config(config).runs(),
            **OperatingStrengthStudy.from_config(config).runs(),
        }
        for name, run in runs.items():
            record = json.loads((workdir / "validation/convergence/runs" / f"{name}.json").read_text())
            assert record["scene_digest"] == run.scene_digest(config)
            assert record["knobs"]["grouser_scale"] == run.grouser_scale
            assert record["failure"] is None or record["failure"]["reason"]
        larger = next(run for run in runs.values() if run.grouser_scale > 1)
        particles = {
            name: json.loads((workdir / "validation/convergence/runs" / f"{name}.json").read_text())[
                "figures"
            ]["particles"]
            for name in (larger.name, replace(larger, grouser_scale=1.0, shear_distance_mm=1.0).name)
        }
        # 1.5 times every length: about 2.25 times the discs
        assert 1.8 < particles[larger.name] / min(particles.values()) < 2.7

    def test_the_tables_cover_the_plan(self, size_and_strength_run):
        workdir, config, _ = size_and_strength_run
        folder = workdir / "validation/convergence"
        scale = pd.read_csv(folder / "scale_transfer.csv")
        assert len(scale) == 3 and set(scale["bed_depth_factor"]) == {1.0, 1.5}
        exponents = pd.read_csv(folder / "scale_transfer_exponents.csv")
        assert set(exponents["quantity"]) == set(SIMILARITY_EXPONENTS)
        assert np.isfinite(exponents.set_index("quantity").loc["tau_max_pa", "exponent"])
        assert len(pd.read_csv(folder / "scale_transfer_deep_bed.csv")) == len(SIMILARITY_EXPONENTS)
        strength = pd.read_csv(folder / "operating_strength.csv")
        assert list(strength["normal_stress_kpa"]) == pytest.approx([3.56727, 10.0], rel=1e-4)
        assert set(strength["verdict"]) <= {"within", "outside", "unresolved"}
        line = json.loads((folder / "operating_strength_line.json").read_text())
        assert line["runs"] == strength["seeds"].sum() and line["cohesion_pa"] is not None

    def test_a_second_run_runs_no_scene(self, size_and_strength_run):
        workdir, _, _ = size_and_strength_run
        result = run_snakemake(workdir, "-n", "scale_transfer", "operating_strength", timeout=300)
        assert result.returncode == 0, result.stderr[-3000:]
        output = result.stdout + result.stderr
        assert "Nothing to be done" in output or "run_convergence_scene" not in job_counts(output)
