"""The reuse map of DESIGN.md, read from the dry-run job table after a full small campaign:
variants that leave the flow alone rerun no CFD; a new Mach number reruns only its point."""

import pandas as pd
import pytest
import yaml
from workflow_helpers import ROOT, SMALL, planned_jobs, snakemake

CFD_RULES = ("cfd_steady", "cfd_unsteady", "subtract_steady", "project_forces", "identify_gaf")


def _dry_run_with_cases(run_dir, edit):
    cases = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#", dtype=str)
    edit(cases)
    path = run_dir / "cases_edited.tsv"
    cases.to_csv(path, sep="\t", index=False)
    res = snakemake(
        "-n",
        "--directory",
        str(run_dir),
        "--configfile",
        str(run_dir / "small.yaml"),
        "--config",
        f"cases={path}",
    )
    return planned_jobs(res.stdout + res.stderr)


@pytest.mark.parametrize(
    "column,case,value",
    [
        ("density_kg_m3", "density_+15", "0.99"),
        ("frequency_scale", "frequency_+5", "1.07"),
        ("modes", "in_plane", "yaw"),
        ("structural_damping_ratio", "reference", "0.005"),
    ],
)
def test_variants_that_leave_the_flow_rerun_no_cfd(small_run, column, case, value):
    def edit(df):
        if column not in df:
            df[column] = ""
        df.loc[df["case"] == case, column] = value

    jobs = _dry_run_with_cases(small_run, edit)
    assert not any(r in jobs for r in CFD_RULES), jobs
    assert jobs["stability"] == [f"results/stability/{case}/poles.csv"]
    if case != "reference":
        assert "pole_sensitivity" not in jobs


def test_new_mach_reruns_only_that_point(small_run):
    def edit(df):
        df.loc[df["case"] == "mach_0.875", "mach"] = "0.88"

    jobs = _dry_run_with_cases(small_run, edit)
    assert len(jobs["cfd_steady"]) == 1
    assert jobs["cfd_steady"][0].startswith("results/cfd/M0.88_a1_V293.744/")
    assert len(jobs["cfd_unsteady"]) == 4
    assert all(j.startswith("results/cfd/M0.88_a1_V293.744/") for j in jobs["cfd_unsteady"])
    assert jobs["identify_gaf"] == ["results/aero/M0.88_a1_V293.744/gaf.h5"]
    assert jobs["stability"] == ["results/stability/mach_0.875/poles.csv"]


def test_changed_adapter_option_reruns_the_cfd_and_nothing_before_it(small_run):
    """A key under cfd.options.<adapter> reaches the CFD rules as a plain param: a change
    reruns every CFD job and what depends on it, and nothing upstream (it used to be a param
    computed from input, which Snakemake does not rerun for: issue #3895)."""
    overlay = small_run / "eta.yaml"
    overlay.write_text(
        yaml.safe_dump({**SMALL, "cfd": {"options": {"surrogate": {"crossflow_eta": 0.5}}}})
    )
    res = snakemake("-n", "--directory", str(small_run), "--configfile", str(overlay))
    jobs = planned_jobs(res.stdout + res.stderr)
    done = planned_jobs(
        snakemake(
            "-n",
            "--directory",
            str(small_run),
            "--configfile",
            str(small_run / "small.yaml"),
            "--forceall",
        ).stdout
    )
    for rule in CFD_RULES + ("stability",):
        assert sorted(jobs[rule]) == sorted(done[rule]), rule
    for rule in ("surface_mesh", "fe_modes", "select_modes", "modes_on_surface"):
        assert rule not in jobs


def _workflow_copy(dest):
    """The workflow's own files, copied: a module can be edited there without touching the
    project (the step code still runs from the installed project; a dry run only compares)."""
    import shutil

    for name in ("Snakefile", "workflow", "scripts", "cfd_adapters", "config", "profiles"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest / "Snakefile"


def _dry_run_with(snakefile, run_dir):
    cmd = ["-n", "--snakefile", str(snakefile), "--directory", str(run_dir)]
    res = snakemake(*cmd, "--configfile", str(run_dir / "small.yaml"))
    return planned_jobs(res.stdout + res.stderr)


def test_editing_an_imported_module_reruns_its_stage_and_dependents_only(small_run, tmp_path):
    """The code hash of a stage follows the imports of its step scripts: scripts/pk.py is
    imported by the stability step only through scripts/case_system.py, never named in a
    rule; editing it reruns the stability stage and what depends on it, no CFD, no GAF."""
    snakefile = _workflow_copy(tmp_path)
    assert _dry_run_with(snakefile, small_run) == {}  # the copy itself changes nothing
    pk = tmp_path / "scripts" / "pk.py"
    pk.write_text(pk.read_text() + "\n# edited\n")
    jobs = _dry_run_with(snakefile, small_run)
    assert "stability" in jobs and "sensitivity_summary" in jobs
    for rule in CFD_RULES + ("surface_mesh", "fe_modes", "modes_on_surface"):
        assert rule not in jobs, jobs
