"""The workflow on a real SU2, end to end through Snakemake (volume mesh, steady, forced runs,
GAF, poles), on a coarse case of about 9,500 tetrahedra and 280 steps (a few minutes on two
cores). SU2 is found by tests/conftest.py (``$SU2_RUN`` or ``../shared/su2/bin``); the test
skips, saying so, only where there is none.

This is a test of the pipeline on the real solver, not of the physics: on a mesh this coarse
the response rings after the pulse (the decay limit is loosened to 0.1) and the damping is not
converged (docs/su2.md has the convergence study).
"""

import copy
import csv
import importlib.util
import os

import numpy as np
import pytest
import yaml
from workflow_helpers import planned_jobs, snakemake

from scripts.common.h5io import read_h5

pytestmark = [
    pytest.mark.skipif(
        importlib.util.find_spec("pysu2") is None,
        reason="no real SU2: neither $SU2_RUN nor ../shared/su2/bin holds an importable pysu2",
    ),
    pytest.mark.skipif(importlib.util.find_spec("gmsh") is None, reason="gmsh is not installed"),
]

CASES = "case\tmach\talpha_deg\tspeed_m_s\tdensity_kg_m3\nreference\t0.855\t1.0\t287.03\t0.842\n"
CONFIG = {
    "cases": "cases.tsv",
    "mesh": {"axial_spacing_m": 1.0, "n_circumferential": 12, "nose_cells": 4},
    "selection": {"n_modes": 2},
    "motion": {"window_s": 0.03, "kappa": 0.18, "time_step_s": 2.5e-4, "record_s": 0.07},
    "gaf": {"max_decay": 0.1},
    "sweeps": [],
    "cfd": {
        "adapter": "su2",
        "options": {
            "su2": {
                "work_dir": "results/su2",
                "volume_mesh": {"farfield_body_lengths": 4, "growth": 0.5},
                "steady": {"max_iter": 400, "residual_minval": -8},
                "unsteady": {"inner_iter": 25, "residual_minval": -6},
                "expected_cells": 10000,
                "expected_steps": 280,
            }
        },
    },
}
POINT = "M0.855_a1_V287.03"
TARGET = "results/stability/reference/poles.csv"


@pytest.fixture(scope="module")
def su2_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("su2_campaign")
    (d / "cases.tsv").write_text(CASES)
    (d / "su2_ci.yaml").write_text(yaml.safe_dump(CONFIG))
    res = snakemake(
        "--directory", str(d), "--configfile", str(d / "su2_ci.yaml"), "--cores", "2", "--", TARGET
    )
    return d, res


def test_real_su2_campaign_ends_in_poles(su2_run):
    d, _ = su2_run
    rows = list(csv.DictReader((d / TARGET).open()))
    assert [r["dominant_mode"] for r in rows] == ["m07_pitch", "m08_yaw"]
    for r in rows:
        s = complex(float(r["s_real_rad_s"]), float(r["s_imag_rad_s"]))
        # the first bending pair near its natural frequency (3.99 Hz), aerodynamically shifted
        assert np.isfinite(s) and abs(s.imag / (2 * np.pi) - 3.99) < 0.2
    data, attrs = read_h5(d / f"results/aero/{POINT}/gaf.h5")
    assert attrs["adapter"] == "su2"
    E = data["E"]
    assert E.shape[1:] == (2, 2) and np.all(np.isfinite(E))


def test_su2_console_reaches_the_job_logs_not_the_terminal(su2_run):
    d, res = su2_run
    terminal = res.stdout + res.stderr
    assert "Exit Success (SU2_CFD)" not in terminal and "su2_worker" not in terminal
    log = (d / f"results/logs/cfd/{POINT}/mode_m07_pitch.log").read_text()
    assert "Exit Success (SU2_CFD)" in log  # SU2's own console
    assert "[su2_worker] step 281 of 281:" in log and "left 0:00:00" in log
    assert "unsteady SU2: 281 steps, inner iterations" in log
    assert "SU2 run folder results/su2/unsteady-" in log
    steady_log = (d / f"results/logs/cfd/{POINT}/steady.log").read_text()
    assert "steady SU2:" in steady_log and "Exit Success (SU2_CFD)" in steady_log


def test_su2_run_folders_hold_no_absolute_links(su2_run):
    d, _ = su2_run
    links = [p for p in (d / "results/su2").rglob("*") if p.is_symlink()]
    assert links and all(not os.path.isabs(os.readlink(p)) for p in links)
    assert all(p.resolve().is_file() for p in links)
    assert not [p for p in (d / "results/su2").iterdir() if ".tmp-" in p.name]


def test_su2_rerun_has_nothing_to_do(su2_run):
    d, _ = su2_run
    res = snakemake(
        "-n", "--directory", str(d), "--configfile", str(d / "su2_ci.yaml"), "--", TARGET
    )
    assert "Nothing to be done" in res.stdout + res.stderr


def _dry_run_with_su2_options(d, tmp_path, su2_options):
    cfg = copy.deepcopy(CONFIG)
    for key, value in su2_options.items():
        opts = cfg["cfd"]["options"]["su2"]
        opts[key] = {**opts.get(key, {}), **value} if isinstance(value, dict) else value
    (tmp_path / "changed.yaml").write_text(yaml.safe_dump(cfg))
    res = snakemake(
        "-n", "--directory", str(d), "--configfile", str(tmp_path / "changed.yaml"), "--", TARGET
    )
    return planned_jobs(res.stdout + res.stderr)


# the reference case's poles: the reference case's stability job
AFTER_CFD = {"project_forces", "identify_gaf", "stability_reference"}


@pytest.mark.parametrize(
    "options,rerun",
    [
        # the volume mesh: the mesh and every CFD job, never the surface or the structure
        (
            {"volume_mesh": {"growth": 0.45}},
            {"su2_volume_mesh", "cfd_steady", "cfd_unsteady"} | AFTER_CFD,
        ),
        # a forced-run setting: the forced runs, not the steady solve they restart from
        ({"unsteady": {"inner_iter": 30}}, {"cfd_unsteady"} | AFTER_CFD),
        # a steady setting: both (the forced runs restart from the steady solution)
        ({"steady": {"max_iter": 450}}, {"cfd_steady", "cfd_unsteady"} | AFTER_CFD),
        # resource sizes change no result: nothing reruns
        ({"expected_cells": 20000, "runtime_min": 90}, set()),
    ],
    ids=["volume_mesh", "unsteady", "steady", "resources"],
)
def test_a_changed_su2_option_reruns_what_depends_on_it(su2_run, tmp_path, options, rerun):
    d, _ = su2_run
    jobs = _dry_run_with_su2_options(d, tmp_path, options)
    assert set(jobs) == rerun, sorted(jobs)


def test_real_su2_campaign_with_mirror_pairs(tmp_path):
    """motion.excitation: mirror_pairs on the real SU2 through Snakemake: the mirrored volume
    mesh, one forced run for the pitch-yaw pair (half the per-mode runs), both modes' forces
    from it, poles; the cross-plane entries are zero by the symmetry. The agreement with
    per-mode runs on the same mesh is benchmarks/mirror_pairs.py --su2's (1.8e-4)."""
    cfg = copy.deepcopy(CONFIG)
    cfg["motion"]["excitation"] = "mirror_pairs"
    cfg["cfd"]["options"]["su2"]["volume_mesh"]["mirror"] = True
    (tmp_path / "cases.tsv").write_text(CASES)
    (tmp_path / "pairs.yaml").write_text(yaml.safe_dump(cfg))
    args = ("--directory", str(tmp_path), "--configfile", str(tmp_path / "pairs.yaml"))
    jobs = planned_jobs((r := snakemake("-n", *args, "--", TARGET)).stdout + r.stderr)
    assert len(jobs["cfd_mirror_pair"]) == 1 and "cfd_unsteady" not in jobs
    snakemake(*args, "--cores", "2", "--", TARGET)
    rows = list(csv.DictReader((tmp_path / TARGET).open()))
    assert [r["dominant_mode"] for r in rows] == ["m07_pitch", "m08_yaw"]
    for r in rows:
        s = complex(float(r["s_real_rad_s"]), float(r["s_imag_rad_s"]))
        assert np.isfinite(s) and abs(s.imag / (2 * np.pi) - 3.99) < 0.2
    E = read_h5(tmp_path / f"results/aero/{POINT}/gaf.h5")[0]["E"]
    diagonal = np.abs(E[:, [0, 1], [0, 1]]).max()
    assert np.abs(E[:, [0, 1], [1, 0]]).max() < 1e-6 * diagonal
    assert sorted(p.name for p in (tmp_path / f"results/cfd/{POINT}").iterdir() if p.is_dir()) == [
        "pair_m07_pitch+m08_yaw"
    ]


def test_real_su2_forced_runs_of_a_point_in_one_job(su2_run, tmp_path):
    """cfd.batch: point on the real SU2 (auto gives each SU2 run its own job): a copy of the
    campaign switched over plans its forced runs as one job (and, the files having been made
    by the per-run rule, their projections and what follows, as the reuse map says), runs both
    SU2 runs in it one after the other, and gives every Cp history and the GAF bit for bit."""
    import shutil

    from workflow_helpers import assert_same_h5

    d, _ = su2_run
    copy_dir = tmp_path / "run"
    shutil.copytree(d, copy_dir, symlinks=True)
    cfg = copy.deepcopy(CONFIG)
    cfg["cfd"]["batch"] = "point"
    (copy_dir / "batch.yaml").write_text(yaml.safe_dump(cfg))
    args = ("--directory", str(copy_dir), "--configfile", str(copy_dir / "batch.yaml"))
    res = snakemake("-n", *args, "--", TARGET)
    jobs = planned_jobs(res.stdout + res.stderr, batched_as_per_run=False)
    assert set(jobs) == {"cfd_forced_runs_of_point", "project_forces_of_point"} | {
        "identify_gaf",
        "stability_reference",
    }, sorted(jobs)
    assert len(jobs["cfd_forced_runs_of_point"]) == 1
    snakemake(*args, "--cores", "2", "--", TARGET)
    log = (copy_dir / f"results/logs/cfd/{POINT}/forced_runs.log").read_text()
    assert log.count("Exit Success (SU2_CFD)") == 2  # both runs, in this one job
    for rel in (
        f"results/cfd/{POINT}/mode_m07_pitch/cp.h5",
        f"results/cfd/{POINT}/mode_m08_yaw/cp.h5",
        f"results/aero/{POINT}/gaf.h5",
    ):
        assert_same_h5(d / rel, copy_dir / rel, attrs=False, what=rel)
