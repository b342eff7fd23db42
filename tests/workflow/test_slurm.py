"""The campaign through a real SLURM (``--workflow-profile profiles/slurm`` and
snakemake-executor-plugin-slurm): a small campaign (one point, two modes) ends with the same
poles.csv and GAF as a local run, bit for bit, in five grouped SLURM jobs.

The cluster is a real one-node SLURM: ``bash .ci/slurm.sh start`` (``.ci/run`` starts it when it
runs as root, and stops what it started). Without a running SLURM the test skips, saying so.
Without accounting storage ``sacct`` cannot answer; the plugin asks ``squeue`` (the cluster keeps
finished jobs visible to it for 10 minutes, MinJobAge).
"""

import copy
import filecmp
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from workflow_helpers import ROOT, assert_same_h5, planned_jobs, snakemake


def _slurm_node_state() -> str | None:
    if shutil.which("sinfo") is None:
        return None
    try:
        res = subprocess.run(
            ["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, timeout=20
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return res.stdout.strip() if res.returncode == 0 else None


STATE = _slurm_node_state()
pytestmark = pytest.mark.skipif(
    not STATE or not re.match(r"(idle|mix|alloc)", STATE),
    reason=f"no SLURM running here (sinfo: {STATE!r}); start one with `bash .ci/slurm.sh start`",
)

CASES = "case\tmach\talpha_deg\tspeed_m_s\tdensity_kg_m3\nreference\t0.855\t1.0\t287.03\t0.842\n"
CONFIG = {
    "mesh": {"axial_spacing_m": 0.5, "n_circumferential": 16, "nose_cells": 6},
    "selection": {"n_modes": 2},
    "sweeps": [],
}
TARGET = "results/stability/reference/poles.csv"
GAF = "results/aero/M0.855_a1_V287.03/gaf.h5"
# the plugin's status query: squeue (no accounting storage), first look after 1 s
SLURM_ARGS = [
    "--workflow-profile",
    str(ROOT / "profiles/slurm"),
    "--slurm-status-command",
    "squeue",
    "--slurm-init-seconds-before-status-checks",
    "1",
    "--latency-wait",
    "5",
]


def _campaign_args(d):
    return ["--directory", str(d), "--configfile", str(d / "small.yaml")]


def _campaign(d):
    d.mkdir()
    (d / "cases.tsv").write_text(CASES)
    (d / "small.yaml").write_text(yaml.safe_dump({**CONFIG, "cases": str(d / "cases.tsv")}))
    return _campaign_args(d)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("slurm")
    local = base / "local"
    snakemake(*_campaign(local), "--cores", "2", "--", TARGET)
    cluster = base / "cluster"
    res = snakemake(*_campaign(cluster), *SLURM_ARGS, "--", TARGET)
    return local, cluster, res.stdout + res.stderr


def test_the_campaign_through_slurm_gives_the_local_poles_bit_for_bit(runs):
    local, cluster, _ = runs
    assert filecmp.cmp(local / TARGET, cluster / TARGET, shallow=False)
    assert_same_h5(local / GAF, cluster / GAF, attrs=False, what=GAF)


def test_short_steps_travel_in_groups(runs):
    """Four SLURM jobs, not nine: structure, steady, the point's forced runs (cfd.batch: auto
    puts the surrogate's runs of a point in one step), the analysis; the shortest steps (surface
    mesh, mode selection, mode mapping, projection, GAF) are local rules of the submitting
    Snakemake (scripts/common/in_process.py)."""
    _, _, out = runs
    submitted = re.findall(r"has been submitted with SLURM jobid (\d+)", out)
    assert len(submitted) == 4, out[-3000:]
    assert "9 of 9 steps (100%) done" in out
    for rule in ("surface_mesh", "select_modes", "modes_on_surface", "project_forces_of_point"):
        assert re.search(rf"localrule {rule}:", out), rule
    for group in ("forced_run", "analysis"):
        assert f"Group job {group}" in out


def test_a_rerun_through_slurm_has_nothing_to_do(runs):
    _, cluster, _ = runs
    res = snakemake(*_campaign_args(cluster), *SLURM_ARGS, "-n", "--", TARGET)
    assert "Nothing to be done" in res.stdout + res.stderr


def _state(jobid):
    res = subprocess.run(
        ["squeue", "-h", "-t", "all", "-j", jobid, "-o", "%T"],
        capture_output=True,
        text=True,
        timeout=20,
    )
    return res.stdout.strip()


def test_a_cancelled_job_leaves_nothing_and_the_rerun_completes(runs):
    """scancel of a forced run (its SLURM job, found from what Snakemake printed) while it
    runs: Snakemake reports the job failed, removes its output, leaves no temporary file, and
    the campaign's command completes again with the local poles bit for bit."""
    import threading

    local, cluster, _ = runs
    forced = sorted((cluster / "results/cfd").glob("*/mode_*/cp.h5"))[0].relative_to(cluster)
    cmd = [*_campaign_args(cluster), *SLURM_ARGS, "--force", "--", str(forced)]
    env = {**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"), *cmd],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    deadline = time.monotonic() + 300
    cancelled = None
    while cancelled is None and time.monotonic() < deadline and proc.poll() is None:
        ids = [
            m.group(1)
            for line in list(lines)
            if "group_forced_run" in line
            and (m := re.search(r"submitted with SLURM jobid (\d+)", line))
        ]
        if ids and _state(ids[0]) == "RUNNING":
            cancelled = ids[0]
            subprocess.run(["scancel", cancelled], check=True, timeout=20)
        time.sleep(0.5)
    proc.wait(timeout=600)
    reader.join(timeout=30)
    out = "".join(lines)
    assert cancelled, out[-3000:]
    assert proc.returncode != 0, out[-3000:]
    assert f"/{cancelled}.log" in out, out[-3000:]
    assert "Error in rule cfd_forced_runs_of_point" in out, out[-3000:]
    assert not list((cluster / "results").rglob("*.partial-*"))
    assert not (cluster / forced).exists()
    # the same command without --force redoes the cancelled run, bit for bit the local one
    res = snakemake(*_campaign_args(cluster), *SLURM_ARGS, "--", str(forced))
    assert "Nothing to be done" not in res.stdout + res.stderr
    assert_same_h5(local / forced, cluster / forced, attrs=False, what=str(forced))
    # and the campaign's poles, made again from it, are the local ones
    snakemake(*_campaign_args(cluster), *SLURM_ARGS, "--", TARGET)
    assert filecmp.cmp(local / TARGET, cluster / TARGET, shallow=False)


SLOW_ADAPTER = '''
import os
import time

from cfd_adapters.surrogate import SurrogateAdapter


class SlowSurrogate(SurrogateAdapter):
    """The surrogate, its forced runs held SLOW_SURROGATE_S seconds (a long CFD run)."""

    def unsteady(self, *args, **kwargs):
        time.sleep(float(os.environ.get("SLOW_SURROGATE_S", "0")))
        return super().unsteady(*args, **kwargs)
'''


def test_a_job_over_its_time_limit_leaves_nothing_and_the_rerun_completes(tmp_path):
    """A forced run that outlives its SLURM time limit (1 min) is killed by SLURM (TIMEOUT):
    Snakemake reports the job failed and leaves neither its output nor a temporary file;
    the same command, the run now within its limit, redoes it bit for bit as a local run.
    Its own campaign (no shared fixture), so that this test, which mostly waits for the time
    limit, runs in a lane of its own (tests/conftest.py)."""
    (tmp_path / "slow_surrogate.py").write_text(SLOW_ADAPTER)
    d = tmp_path / "campaign"
    args = _campaign(d)
    cfg = yaml.safe_load((d / "small.yaml").read_text())
    # a long CFD run: one job per run (cfd.batch: run), as SU2's
    cfg["cfd"] = {"adapter": "slow_surrogate:SlowSurrogate", "batch": "run"}
    (d / "small.yaml").write_text(yaml.safe_dump(cfg))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    res = snakemake(*args, "-n", "all_cfd", env=env)
    forced = sorted(planned_jobs(res.stdout + res.stderr)["cfd_unsteady"])[0]
    # what the forced run needs, locally (fast); then the forced run itself, locally, in a copy
    snakemake(*args, "--cores", "2", "--omit-from", "cfd_unsteady", "--", forced, env=env)
    local = tmp_path / "local"
    shutil.copytree(d, local, symlinks=True)
    snakemake(*_campaign_args(local), "--cores", "1", "--", forced, env=env)
    slow = {**env, "SLOW_SURROGATE_S": "600"}
    limit = ["--set-resources", "cfd_unsteady:runtime=1"]
    t0 = time.monotonic()
    res = snakemake(*args, *SLURM_ARGS, *limit, "--", forced, check=False, env=slow)
    out = res.stdout + res.stderr
    assert res.returncode != 0, out[-3000:]
    assert "Error in rule cfd_unsteady" in out, out[-3000:]
    jobid = re.search(r"submitted with SLURM jobid (\d+)", out).group(1)
    assert _state(jobid) == "TIMEOUT", out[-3000:]  # killed by SLURM, not by an error
    assert time.monotonic() - t0 < 400, "SLURM did not enforce the time limit"
    assert not (d / forced).exists()
    assert not list((d / "results").rglob("*.partial-*"))
    # the same command again, the run now short: done, bit for bit the local one
    res = snakemake(*args, *SLURM_ARGS, *limit, "--", forced, env=env)
    assert "Nothing to be done" not in res.stdout + res.stderr
    assert_same_h5(local / forced, d / forced, attrs=False, what=forced)


SU2_MPI = os.environ.get("SU2_MPI_RUN")  # tests/conftest.py: $SU2_MPI_RUN or ../shared/su2-mpi


@pytest.mark.skipif(
    not SU2_MPI
    or importlib.util.find_spec("mpi4py") is None
    or importlib.util.find_spec("gmsh") is None,
    reason="no MPI build of SU2 (../shared/su2-mpi or $SU2_MPI_RUN), mpi4py or gmsh",
)
def test_su2_on_two_mpi_ranks_inside_a_slurm_job(tmp_path):
    """The SU2 adapter in a SLURM job: with mpi_tasks 2, launcher auto picks srun (SLURM_JOB_ID
    is set), the adapter's tasks, memory and runtime reach sbatch, and the coarse steady case
    of tests/workflow/test_su2_workflow.py converges on two ranks of the MPI build."""
    from test_su2_workflow import CASES as SU2_CASES
    from test_su2_workflow import CONFIG as SU2_CONFIG
    from test_su2_workflow import POINT

    from cfd_adapters.su2 import SU2Adapter
    from scripts.common.h5io import read_h5

    cfg = copy.deepcopy(SU2_CONFIG)
    cfg["cfd"]["options"]["su2"]["mpi_tasks"] = 2
    d = tmp_path / "campaign"
    d.mkdir()
    (d / "cases.tsv").write_text(SU2_CASES)
    (d / "su2.yaml").write_text(yaml.safe_dump(cfg))
    env = {
        **os.environ,
        "SU2_RUN": SU2_MPI,
        "PYTHONPATH": os.pathsep.join([SU2_MPI, str(ROOT)]),
        "OMPI_ALLOW_RUN_AS_ROOT": "1",
        "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    }
    steady = f"results/cfd/{POINT}/steady.h5"
    args = ["--directory", str(d), "--configfile", str(d / "su2.yaml"), *SLURM_ARGS]
    res = snakemake(*args, "--", steady, env=env)
    out = res.stdout + res.stderr
    log = (d / f"results/logs/cfd/{POINT}/steady.log").read_text()
    assert re.search(r"launching \S*srun --overlap -n 2 ", log), log[-3000:]
    for rank in (0, 1):
        assert f"[su2_worker] rank {rank} of 2: steady solve" in log, log[-3000:]
    assert log.count("Calling ParMETIS") == 1  # one partitioned run, not two serial ones
    # the steady job's sbatch request is the adapter's
    want = SU2Adapter.resources("steady", **cfg["cfd"]["options"]["su2"])
    ids = re.findall(r"submitted with SLURM jobid (\d+)", out)
    job = subprocess.run(
        ["scontrol", "show", "job", ids[-1]], capture_output=True, text=True, timeout=20
    ).stdout
    assert f"NumTasks={want['mpi_tasks']} " in job and "JobState=COMPLETED" in job, job
    assert f"TimeLimit={want['runtime_min'] // 60:02d}:{want['runtime_min'] % 60:02d}:00" in job
    assert re.search(rf"mem={want['mem_mb']}M", job), job
    data, attrs = read_h5(d / steady)
    assert attrs["adapter"] == "su2" and np.isfinite(data["cp"]).all()
