"""Storage (README, Storage): with storage.keep_cp_histories false the Cp histories are temp
files, and a campaign keeps none of them and gives the same results bit for bit. In that lean
mode, and in a normal campaign whose Cp histories a user deleted by hand, a change of what the
CFD depends on reruns the CFD and everything after it, and nothing else; a change after the
projection reruns no CFD. Read from the dry-run job table, as the reuse map
(test_reuse_map.py); Snakemake keeps the metadata of a removed file, so the params of the
forced runs are still compared."""

import filecmp
import shutil

import pandas as pd
import pytest
import yaml
from workflow_helpers import (
    EVERYTHING,
    FLUTTER_ON,
    FORCED_RUNS_ON,
    GAF_ON,
    MODES_ON,
    ROOT,
    SMALL,
    assert_same_h5,
    merged,
    planned_jobs,
    snakemake,
    workflow_copy,
)

LEAN = merged(SMALL, {"storage": {"keep_cp_histories": False}})
CP_HISTORIES = ("cfd/*/mode_*/cp*.h5", "aero/*/mode_*/dcp*.h5")
CFD_ON = {"cfd_steady"} | FORCED_RUNS_ON


def _cp_histories(run_dir):
    return sorted(p for pattern in CP_HISTORIES for p in (run_dir / "results").glob(pattern))


def _plan(run_dir, cfg, tmp_path, *extra, snakefile=ROOT / "Snakefile"):
    """{rule: [first output of every job]} that a dry run with ``cfg`` plans in ``run_dir``."""
    path = tmp_path / "changed.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = snakemake(
        "-n", "--snakefile", str(snakefile), "--directory", str(run_dir), *extra,
        "--configfile", str(path),
    )  # fmt: skip
    return planned_jobs(res.stdout + res.stderr)


_FULL = {}


def _assert_whole_stages(jobs, rerun, run_dir, cfg, tmp_path):
    """The rules planned are ``rerun``, each with every job of the campaign (a forced run)."""
    assert set(jobs) == rerun, sorted(jobs)
    if run_dir not in _FULL:
        _FULL[run_dir] = _plan(run_dir, cfg, tmp_path, "--forceall")
    for rule in rerun:
        assert sorted(jobs[rule]) == sorted(_FULL[run_dir][rule]), rule


def test_a_lean_campaign_keeps_no_cp_history_and_gives_the_same_results(
    lean_run, small_run, tmp_path
):
    """No cp.h5 left (and no dcp.h5 ever written), the forces and GAFs kept; every CSV of the
    normal campaign the same byte for byte, every HDF5 file bit for bit; a rerun plans nothing."""
    assert _cp_histories(lean_run) == []
    histories = set(_cp_histories(small_run))
    assert len(histories) == 20  # 5 points x 4 modes, cp.h5 (the subtraction writes no file)
    kept = sorted(p.relative_to(lean_run) for p in (lean_run / "results").rglob("*.h5"))
    normal = sorted(p.relative_to(small_run) for p in (small_run / "results").rglob("*.h5"))
    assert kept == [p for p in normal if small_run / p not in histories]
    assert sum(p.name == "forces.h5" for p in kept) == 20
    assert sum(p.name == "gaf.h5" for p in kept) == 5
    for rel in kept:
        assert_same_h5(small_run / rel, lean_run / rel, what=str(rel))
    csvs = sorted(p.relative_to(small_run) for p in (small_run / "results").rglob("*.csv"))
    assert len(csvs) > 10
    for rel in csvs:
        assert filecmp.cmp(small_run / rel, lean_run / rel, shallow=False), rel
    assert _plan(lean_run, LEAN, tmp_path) == {}


@pytest.mark.parametrize(
    "overlay,rerun",
    [
        ({"motion": {"amplitude": 0.3}}, FORCED_RUNS_ON),
        ({"cfd": {"options": {"surrogate": {"crossflow_eta": 0.5}}}}, CFD_ON),
        ({"cfd": {"density_kg_m3": 0.9}}, CFD_ON),
        ({"mesh": {"n_circumferential": 20}}, EVERYTHING - {"fe_modes", "select_modes"}),
        ({"selection": {"strain_energy_threshold": 0.25}}, MODES_ON),
        ({"gaf": {"max_decay": 0.02}}, GAF_ON),
        ({"flutter": {"tolerance": 1e-11}}, FLUTTER_ON),
        ({"storage": {"keep_cp_histories": True}}, set()),
    ],
    ids=["motion", "adapter_option", "cfd_density", "mesh", "selection", "gaf", "flutter", "keep"],
)
def test_lean_a_change_reruns_its_stage_and_dependents_only(lean_run, tmp_path, overlay, rerun):
    """Lean mode, one value changed: what the CFD depends on reruns every forced run (their
    Cp histories are not there) and everything after; what comes after the projection reruns
    no CFD; switching the Cp histories back on reruns nothing."""
    cfg = merged(LEAN, overlay)
    jobs = _plan(lean_run, cfg, tmp_path)
    _assert_whole_stages(jobs, rerun, lean_run, LEAN, tmp_path)


@pytest.mark.parametrize(
    "module,rerun",
    [
        ("scripts/aero/identify_gaf.py", GAF_ON),
        # the projection needs the Cp histories again: in lean mode, the forced runs too
        ("scripts/aero/project_forces.py", FORCED_RUNS_ON),
        ("scripts/cfd/cfd_unsteady.py", CFD_ON),
    ],
)
def test_lean_an_edited_module_reruns_its_stage_and_dependents_only(
    lean_run, tmp_path, module, rerun
):
    snakefile = workflow_copy(tmp_path)
    assert _plan(lean_run, LEAN, tmp_path, snakefile=snakefile) == {}
    path = tmp_path / module
    path.write_text(path.read_text() + "\n# edited\n")
    jobs = _plan(lean_run, LEAN, tmp_path, snakefile=snakefile)
    _assert_whole_stages(jobs, rerun, lean_run, LEAN, tmp_path)


def test_lean_a_new_mach_number_runs_the_cfd_of_that_point_only(lean_run, tmp_path):
    cases = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#", dtype=str)
    cases.loc[cases["case"] == "mach_0.875", "mach"] = "0.88"
    cases.to_csv(tmp_path / "cases.tsv", sep="\t", index=False)
    jobs = _plan(lean_run, {**LEAN, "cases": str(tmp_path / "cases.tsv")}, tmp_path)
    point = "results/cfd/M0.88_a1_V293.744/"
    assert [j.startswith(point) for j in jobs["cfd_steady"]] == [True]
    assert len(jobs["cfd_unsteady"]) == 1  # its 4 forced runs in one job (cfd.batch: auto)
    assert all(j.startswith(point) for j in jobs["cfd_unsteady"])
    assert jobs["identify_gaf"] == ["results/aero/M0.88_a1_V293.744/gaf.h5"]
    assert jobs["stability"] == ["results/stability/mach_0.875/poles.csv"]


@pytest.fixture(scope="module")
def deleted_cp_run(small_run, tmp_path_factory):
    """A copy of the normal small campaign (results and Snakemake's records, times kept)
    whose Cp histories the user deleted by hand."""
    d = tmp_path_factory.mktemp("deleted_cp") / "run"
    shutil.copytree(small_run, d, symlinks=True)
    for p in _cp_histories(d):
        p.unlink()
    return d


@pytest.mark.parametrize(
    "overlay,rerun",
    [
        ({}, set()),
        ({"flutter": {"tolerance": 1e-11}}, FLUTTER_ON),
        ({"gaf": {"max_decay": 0.02}}, GAF_ON),
        ({"motion": {"amplitude": 0.3}}, FORCED_RUNS_ON),
        ({"cfd": {"density_kg_m3": 0.9}}, CFD_ON),
    ],
    ids=["nothing", "flutter", "gaf", "motion", "cfd_density"],
)
def test_deleted_cp_histories_a_change_reruns_its_stage_and_dependents_only(
    deleted_cp_run, tmp_path, overlay, rerun
):
    """Normal mode, the Cp histories deleted by hand: nothing asks for them again until a
    change reruns the CFD or the projection."""
    jobs = _plan(deleted_cp_run, merged(SMALL, overlay), tmp_path)
    _assert_whole_stages(jobs, rerun, deleted_cp_run, SMALL, tmp_path)


def test_deleted_cp_histories_an_edited_projection_reruns_the_forced_runs(deleted_cp_run, tmp_path):
    """The projection reads the Cp histories: an edit of its code needs them again."""
    snakefile = workflow_copy(tmp_path)
    path = tmp_path / "scripts/aero/project_forces.py"
    path.write_text(path.read_text() + "\n# edited\n")
    jobs = _plan(deleted_cp_run, SMALL, tmp_path, snakefile=snakefile)
    _assert_whole_stages(jobs, FORCED_RUNS_ON, deleted_cp_run, SMALL, tmp_path)


def test_deleted_cp_histories_are_made_again_by_all_cfd(small_run, tmp_path):
    """`snakemake all_cfd` remakes exactly the deleted raw Cp histories, those of one CFD point
    (the same bit for bit), and no other; being newer than the forces made from them, they then
    rerun the projection onward, no CFD (Snakemake's mtime trigger)."""
    d = tmp_path / "run"
    shutil.copytree(small_run, d, symlinks=True)
    point = sorted(p.name for p in (d / "results/cfd").iterdir() if p.is_dir())[0]
    histories = [p for p in _cp_histories(d) if point in p.parts]
    assert len(histories) == 4  # 4 modes, cp.h5
    for p in histories:
        p.unlink()
    deleted = [p for p in histories if p.name == "cp.h5"]
    cfg = tmp_path / "small.yaml"
    cfg.write_text(yaml.safe_dump(SMALL))
    base = ("--directory", str(d), "--configfile", str(cfg))
    res = snakemake("all_cfd", "-n", *base)
    jobs = planned_jobs(res.stdout + res.stderr, batched_as_per_run=False)
    # the point's forced runs: one job (cfd.batch: auto), the first of them its first output
    assert set(jobs) == {"cfd_forced_runs_of_point"}
    assert jobs["cfd_forced_runs_of_point"] == [str(sorted(deleted)[0].relative_to(d))]
    snakemake("all_cfd", "--cores", "2", *base)
    for p in deleted:
        assert_same_h5(small_run / p.relative_to(d), p, what=str(p.relative_to(d)))
    res = snakemake("-n", *base)
    jobs = planned_jobs(res.stdout + res.stderr, batched_as_per_run=False)
    assert {"cfd_steady", "cfd_forced_runs_of_point"}.isdisjoint(jobs)
    forces = str(sorted(deleted)[0].relative_to(d)).replace("cfd/", "aero/")
    assert jobs["project_forces_of_point"] == [forces.replace("cp.h5", "forces.h5")]
    assert {"identify_gaf", "stability"} <= set(jobs)


def test_lean_the_linearity_check_reads_forces_and_reruns_no_cfd_for_the_gaf(lean_run, tmp_path):
    """Lean mode with stability.use_linearity (the reference case's poles): the runs at the
    second amplitude go through the same subtraction and projection, their Cp histories are
    removed too, and the check reads their forces; a GAF setting then reruns the GAF and the
    check, no forced run of either amplitude, while a motion change reruns both."""
    target = "results/stability/reference/poles.csv"
    d = tmp_path / "run"
    shutil.copytree(lean_run, d, symlinks=True)
    cfg = merged(LEAN, {"stability": {"use_linearity": True}})
    (tmp_path / "linearity.yaml").write_text(yaml.safe_dump(cfg))
    snakemake(
        target, "--directory", str(d), "--configfile", str(tmp_path / "linearity.yaml"),
        "--cores", "2",
    )  # fmt: skip
    assert _cp_histories(d) == []  # cp_linearity.h5 included
    assert len(list((d / "results/aero").glob("*/mode_*/forces_linearity.h5"))) == 4
    assert _plan(d, cfg, tmp_path, target) == {}
    jobs = _plan(d, merged(cfg, {"gaf": {"max_decay": 0.02}}), tmp_path, target)
    assert set(jobs) == {"identify_gaf", "linearity_check", "stability_reference"}, sorted(jobs)
    jobs = _plan(d, merged(cfg, {"motion": {"amplitude": 0.3}}), tmp_path, target)
    second = {f"{r}_second_amplitude" for r in ("cfd_unsteady", "project_forces")}
    forced = {"cfd_unsteady", "project_forces"}
    assert set(jobs) == forced | second | {"identify_gaf", "linearity_check", "stability_reference"}
    # the point's forced runs and projections, at either amplitude, one job each (cfd.batch:
    # auto on the surrogate)
    assert all(len(jobs[r]) == 1 for r in forced | second)
