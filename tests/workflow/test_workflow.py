"""The workflow through its command line: dry-run, lint, and one end-to-end run on a small mesh."""

import csv

import numpy as np
import pytest
from workflow_helpers import ROOT, assert_same_h5, planned_jobs, snakemake

from scripts.common.h5io import read_h5, units_of


@pytest.mark.parametrize(
    "batch,forced_runs",
    [
        # the surrogate's default (cfd.batch: auto): one job per CFD point for its 8 forced
        # runs, one for their projections
        ([], [("cfd_forced_runs_of_point", 5), ("project_forces_of_point", 5)]),
        # one job per forced run and per projection, as for SU2
        (["--config", "cfd={batch: run}"], [("cfd_unsteady", 40), ("project_forces", 40)]),
    ],
    ids=["batch_auto", "batch_run"],
)
def test_default_campaign_dry_run(tmp_path, batch, forced_runs):
    res = snakemake("-n", "--directory", str(tmp_path), "--quiet", "rules", *batch)
    out = res.stdout + res.stderr
    # the paper's campaign: 8 cases on 3 flow points, plus 2 more Mach points of the sweep;
    # 8 modes each; density, frequency and mode-set variants share the reference CFD
    for rule, count in [
        ("cfd_steady", 5),
        *forced_runs,
        ("identify_gaf", 5),
        ("aero_figures", 1),  # the aero stage's figures: the reference case's point
        ("stability_reference", 1),
        ("stability", 7),  # each with its figure against the reference
        ("sweep", 1),
        ("sensitivity_summary", 1),
        ("pole_sensitivity", 1),
        ("fe_modes", 1),
        ("surface_mesh", 1),
    ]:
        assert any(line.split()[:2] == [rule, str(count)] for line in out.splitlines()), out


def test_aero_figures_of_the_points_of_the_named_cases(tmp_path):
    """figures.aero_points names cases: one figure job per CFD point among them (density_+15
    shares the reference case's point), in the points' folders."""
    res = snakemake(
        "-n",
        "--directory",
        str(tmp_path),
        "--config",
        "figures={aero_points: [reference, mach_0.875, density_+15]}",
    )
    jobs = planned_jobs(res.stdout + res.stderr)
    assert sorted(jobs["aero_figures"]) == [
        "results/aero/M0.855_a1_V287.03/figures/pulse.png",
        "results/aero/M0.875_a1_V293.744/figures/pulse.png",
    ]


def test_linearity_target_dry_run(tmp_path):
    res = snakemake("all_linearity", "-n", "--directory", str(tmp_path), "--quiet", "rules")
    out = res.stdout + res.stderr
    # every forced run again at the second amplitude, one comparison per CFD point; a point's
    # runs in one job, their projections in another (cfd.batch: auto on the surrogate)
    for rule in ("cfd_forced_runs_of_point", "project_forces_of_point"):
        assert any(
            line.split()[:2] == [f"{rule}_second_amplitude", "5"] for line in out.splitlines()
        ), out
    assert any(line.split()[:2] == ["linearity_check", "5"] for line in out.splitlines()), out


def test_nested_config_values_on_the_command_line(tmp_path):
    """`--config key={a: 4}`: Snakemake hands the nested values over as strings; they are
    read as YAML where the schema wants a number (as the README recommends --config)."""
    res = snakemake(
        "-n",
        "--directory",
        str(tmp_path),
        "--quiet",
        "rules",
        "--config",
        "selection={n_modes: 4, include: []}",
        "motion={amplitude: 0.5}",
        "cfd={batch: run}",
    )
    out = res.stdout + res.stderr
    assert any(line.split()[:2] == ["cfd_unsteady", "20"] for line in out.splitlines()), out


def test_one_job_per_forced_run_gives_the_batched_results_bit_for_bit(small_run, tmp_path):
    """cfd.batch: run (one job per forced run and per projection, SU2's default) against the
    surrogate's default, cfd.batch: auto (a point's forced runs in one job, their projections
    in another): every Cp history, every mode's forces and the GAF of a point the same."""
    point = "M0.855_a1_V287.03"
    cfg = tmp_path / "run.yaml"
    cfg.write_text((small_run / "small.yaml").read_text() + "cfd: {batch: run}\n")
    res = snakemake(
        "--directory", str(tmp_path), "--configfile", str(cfg), "--cores", "2",
        f"results/aero/{point}/gaf.h5",
    )  # fmt: skip
    out = res.stdout + res.stderr
    assert "cfd_forced_runs_of_point" not in out and "rule cfd_unsteady:" in out
    files = sorted((tmp_path / "results").glob(f"*/{point}/**/*.h5"))
    assert len(files) == 4 + 4 + 2  # cp.h5, forces.h5, steady.h5 and gaf.h5
    for path in files:
        rel = path.relative_to(tmp_path)
        assert_same_h5(small_run / rel, path, what=str(rel))


def test_lint_is_clean():
    res = snakemake("--lint", check=False)
    assert res.returncode == 0, res.stdout + res.stderr


def test_slurm_profile_dry_run(tmp_path):
    res = snakemake(
        "-n",
        "--directory",
        str(tmp_path),
        "--workflow-profile",
        str(ROOT / "profiles/slurm"),
        check=False,
    )
    out = res.stdout + res.stderr
    if (
        "No module named 'snakemake_executor_plugin_slurm'" in out
        or "slurm" in out
        and "not installed" in out
    ):
        pytest.skip("SLURM executor plugin not installed")
    assert res.returncode == 0, out


def test_end_to_end_small_mesh(small_run):
    d = small_run
    res = d / "results"
    point = "M0.855_a1_V287.03"
    data, attrs = read_h5(res / "aero" / point / "gaf.h5")
    assert attrs["step"] == "identify_gaf" and attrs["adapter"] == "surrogate"
    assert attrs["schema_version"] == "1"
    u = units_of(res / "aero" / point / "gaf.h5")
    assert u["omega_rad_s"] == "rad/s" and u["E"].startswith("m^3") and u["k"].startswith("1")
    E = data["E"]
    assert E.shape == (data["omega_rad_s"].size, 4, 4) and np.iscomplexobj(E)
    assert np.allclose(data["k"], data["omega_rad_s"] * 2.526 / 287.03)
    assert data["k"].max() >= 1.1
    ids = list(data["mode_id"])
    assert ids == ["m07_pitch", "m08_yaw", "m10_pitch", "m11_yaw"]
    # the planes do not couple in this theory: the cross-plane block is roundoff (Cp ~ 1 - dCp)
    pitch = [i for i, m in enumerate(ids) if m.endswith("pitch")]
    yaw = [i for i, m in enumerate(ids) if m.endswith("yaw")]
    assert np.abs(E[:, pitch][:, :, yaw]).max() < 1e-7 * np.abs(E).max()
    cp, a = read_h5(res / "cfd" / point / "mode_m07_pitch" / "cp.h5")
    assert (
        a["step"] == "cfd_unsteady"
        and units_of(res / "cfd" / point / "mode_m07_pitch" / "cp.h5")["time_s"] == "s"
    )
    assert cp["cp"].shape == (cp["time_s"].size, cp["cp"].shape[1])
    f, _ = read_h5(res / "aero" / point / "mode_m07_pitch" / "forces.h5")
    assert f["force_per_dynamic_pressure"].shape == (f["time_s"].size, 4)
    m, _ = read_h5(res / "structure" / "modes.h5")
    assert units_of(res / "structure" / "modes.h5")["modal_mass"] == "kg m^2"
    assert np.allclose(m["modal_mass"], 1.0)
    with open(res / "stability" / "reference" / "poles.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4
    for r in rows:
        s = complex(float(r["s_real_rad_s"]), float(r["s_imag_rad_s"]))
        assert float(r["zeta"]) == pytest.approx(-s.real / abs(s), rel=1e-6)
        assert float(r["real_imag_ratio"]) == pytest.approx(s.real / s.imag, rel=1e-6)
        assert float(r["frequency_hz"]) == pytest.approx(s.imag / (2 * np.pi), rel=1e-6)
        assert r["dominant_mode"] in ids
        assert r["within_gaf_band"] == str(float(r["s_imag_rad_s"]) <= 1.1 * 287.03 / 2.526)
    assert (res / "stability" / "reference" / "poles.png").stat().st_size > 10_000
    assert (res / "mesh" / "modes_on_surface.vtu").exists()
    # nothing partial is left behind
    assert not list(res.rglob(".*partial*"))


def test_rerun_is_a_no_op(small_run):
    cfg = small_run / "small.yaml"
    res = snakemake("-n", "--directory", str(small_run), "--configfile", str(cfg))
    assert "Nothing to be done" in res.stdout + res.stderr


def test_two_runs_of_the_same_config_give_identical_datasets(small_run, tmp_path):
    """Reproducible: the reference point's chain made again in a fresh folder (same config)
    gives every HDF5 dataset bit for bit; only the creation time differs."""
    cfg = tmp_path / "small.yaml"
    cfg.write_text((small_run / "small.yaml").read_text())
    point = "M0.855_a1_V287.03"
    targets = [f"results/aero/{point}/gaf.h5", "results/stability/reference/poles.h5"]
    snakemake(
        "--directory", str(tmp_path), "--configfile", str(cfg), "--cores", "2", "--", *targets
    )
    files = sorted(p.relative_to(tmp_path) for p in (tmp_path / "results").rglob("*.h5"))
    assert len(files) >= 12  # mesh, structure, steady, 4 forced runs and their chain, GAF, poles
    for rel in files:
        assert_same_h5(small_run / rel, tmp_path / rel, what=str(rel))
