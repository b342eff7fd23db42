"""Interrupted runs (issue 12, item 6): a campaign killed by SIGTERM or by SIGKILL (the whole
process group: Snakemake, its job's shell and the step) while a surrogate CFD job runs, and its
rerun killed again while a step writes its outputs, leaves nothing that a rerun accepts; the
rerun completes, and every HDF5 dataset is bit for bit an uninterrupted run's (``small_run``).

What Snakemake 9 does (measured here): on SIGTERM the step dies, Snakemake removes the outputs
that the job had already renamed into place, clears its incomplete markers and its lock, and
exits 1; the plain command then reruns. On SIGKILL nothing runs a handler: the job's outputs
already in place stay (each complete: every output is written through ``h5io.atomic_path``),
with the temporary file it was writing, the job's incomplete markers and the directory lock. The
plain command then refuses at once and changes nothing: IncompleteFilesException (naming the
files and --rerun-incomplete) when the killed job had left outputs, then the lock
(LockException, naming --unlock). With ``--unlock`` once and ``--rerun-incomplete`` it redoes
the killed job; the temporary files go with the next write of their target.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from workflow_helpers import ROOT, assert_same_h5, planned_jobs, snakemake

from scripts.common.h5io import read_h5

POINT = "M0.855_a1_V287.03"
TARGETS = [f"results/aero/{POINT}/gaf.h5", "results/stability/reference/poles.h5"]
STABILITY = "results/stability/reference"
# the outputs of the reference case's stability job (rule stability_reference) in the order
# scripts/stability/stability.py writes them
STABILITY_OUTPUTS = [
    "eigenvectors.csv",
    "poles.h5",
    "poles.png",
    "eigenvectors.png",
    "poles.csv",
]
POLL_S = 0.005


def _args(d):
    return ["--directory", str(d), "--configfile", str(d / "small.yaml"), "--cores", "1"]


# Loaded by every Python process of the runs the test starts (Snakemake and each step): every
# file a step opens for writing, by Python's audit hook (pandas, matplotlib, meshio, open();
# HDF5 is written in C, all of it through h5io.write_h5). Test-only, made in the test's folder.
_AUDIT = """
import os, sys

def _hook(event, args, _log=os.environ.get("LVAE_WRITE_AUDIT")):
    if event != "open" or isinstance(args[0], int) or args[0] is None:
        return
    path, mode, flags = os.path.abspath(os.fsdecode(args[0])), args[1], args[2]
    if path == _log:
        return
    if isinstance(mode, str) and any(c in mode for c in "wax+") or (
        mode is None and flags & (os.O_WRONLY | os.O_RDWR)
    ):
        fd = os.open(_log, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        os.write(fd, (path + "\\n").encode())
        os.close(fd)

if "LVAE_WRITE_AUDIT" in os.environ:
    sys.addaudithook(_hook)
"""


def _written_in_place(d):
    """The files under results/ (logs aside) that a step opened for writing by their own name."""
    audit = d / "audit" / "writes.txt"
    paths = {Path(p) for p in audit.read_text().splitlines()} if audit.exists() else set()
    results = d.resolve() / "results"
    outputs = {p.relative_to(results) for p in paths if p.is_relative_to(results)}
    outputs = {p for p in outputs if p.parts[0] != "logs"}
    assert any(".partial-" in p.name for p in outputs), "the audit saw no write"
    return sorted(p for p in outputs if ".partial-" not in p.name)


def _start(d, name, flags=()):
    """The command on the targets, in its own process group (signalled as a whole)."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile")]
    site = d / "audit"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(_AUDIT)
    env = {
        **os.environ,
        "HDF5_USE_FILE_LOCKING": "FALSE",
        "LVAE_WRITE_AUDIT": str((site / "writes.txt").resolve()),
        "PYTHONPATH": os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")])),
    }
    out = open(d / f"{name}.out", "w")  # noqa: SIM115 (closed by _kill_when)
    proc = subprocess.Popen(
        [*cmd, *_args(d), *flags, "--", *TARGETS],
        cwd=ROOT,
        stdout=out,
        stderr=subprocess.STDOUT,
        env=env,
        start_new_session=True,
    )
    return proc, out


def _kill_when(proc, out, ready, sig, settle_s=0.0, timeout_s=300):
    """Poll until ``ready()`` (a path that only a running job makes), then ``sig`` to the group."""
    t0 = time.monotonic()
    try:
        while not (hit := ready()):
            if proc.poll() is not None:
                pytest.fail(f"the run ended (rc {proc.returncode}) before the moment to kill it")
            if time.monotonic() - t0 > timeout_s:
                os.killpg(proc.pid, signal.SIGKILL)
                pytest.fail("the moment to kill the run never came")
            time.sleep(POLL_S)
        time.sleep(settle_s)
        os.killpg(proc.pid, sig)
        rc = proc.wait(timeout=60)
    finally:
        out.close()
    return hit, rc


def _text(d, name):
    return (d / f"{name}.out").read_text()


def _partials(d):
    return sorted(p.relative_to(d) for p in (d / "results").rglob(".*.partial-*"))


def _every_output_complete(d):
    """Every file with a target's name opens whole: HDF5 (schema version, datasets), CSV, PNG,
    VTU. Returns the HDF5 files."""
    import meshio
    import pandas as pd

    for path in sorted((d / "results").rglob("*")):
        rel = path.relative_to(d / "results")
        if not path.is_file() or ".partial-" in path.name or rel.parts[0] == "logs":
            continue
        if path.suffix == ".h5":
            data, attrs = read_h5(path)  # raises on a truncated file
            assert data and attrs["step"], path
        elif path.suffix == ".csv":
            assert path.read_text().endswith("\n") and len(pd.read_csv(path)), path
        elif path.suffix == ".png":
            png = path.read_bytes()
            assert png.startswith(b"\x89PNG\r\n\x1a\n") and png.endswith(b"IEND\xaeB`\x82"), path
        elif path.suffix == ".vtu":
            assert len(meshio.read(path).points), path
        else:
            pytest.fail(f"an output of a kind the test does not check: {path}")
    return sorted((d / "results").rglob("[!.]*.h5"))


def _stamps(d, rels):
    return {r: (s.st_ino, s.st_mtime_ns) for r in rels if (s := _stat(d / r)) is not None}


def _stat(path):
    try:
        return path.stat()
    except FileNotFoundError:
        return None


def _files(d):
    return {
        p: (s.st_ino, s.st_mtime_ns, s.st_size)
        for p in (d / "results").rglob("*")
        if (s := _stat(p)) and p.is_file()
    }


def _do_what_snakemake_says(d, outputs_left):
    """After SIGKILL the plain command refuses at once, changes nothing and names its fix:
    first the outputs of the killed job that are there (IncompleteFilesException:
    --rerun-incomplete), then the directory lock (--unlock). Returns the flags the rerun needs,
    after the unlock."""
    before = _files(d)
    flags = []
    while True:
        res = snakemake(*_args(d), *flags, "--", *TARGETS, check=False)
        text = res.stdout + res.stderr
        assert res.returncode != 0, "the plain command went on after SIGKILL"
        assert _files(d) == before, "a refused command changed the results"
        if "IncompleteFilesException" not in text:
            break
        assert "--rerun-incomplete" in text and not flags, text[-3000:]
        assert all(o in text for o in outputs_left), text[-3000:]
        flags.append("--rerun-incomplete")
    assert "LockException" in text and "--unlock" in text, text[-3000:]
    snakemake(*_args(d), "--unlock")
    return flags


def _profile_reruns_incomplete():
    text = (ROOT / "profiles" / "default" / "config.yaml").read_text()
    return any(line.split("#")[0].strip() == "rerun-incomplete: true" for line in text.splitlines())


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_run_killed_in_its_cfd_and_while_writing_reruns_to_identical_results(
    small_run, tmp_path, sig
):
    d = tmp_path
    (d / "small.yaml").write_text((small_run / "small.yaml").read_text())
    killed_rc = 1 if sig == signal.SIGTERM else -signal.SIGKILL

    # 1. killed while a forced (surrogate) CFD run computes: its job has opened its log, and
    # neither its cp.h5 nor the temporary file beside it is there yet
    proc, out = _start(d, "run1")
    logs = d / "results" / "logs" / "cfd" / POINT
    # (the point's forced runs are one job, cfd.batch: auto, with its log forced_runs.log)
    log, rc = _kill_when(
        proc, out, lambda: next(iter(sorted(logs.glob("forced_runs.log"))), None), sig,
        settle_s=0.05,
    )  # fmt: skip
    assert rc == killed_rc, _text(d, "run1")[-3000:]
    assert "steps of" not in log.read_text(), "the kill came after a CFD run had returned"
    point = d / "results" / "cfd" / POINT
    assert not list(point.glob("mode_*/cp.h5")) and not list(point.glob("mode_*/.cp.partial-*"))
    _every_output_complete(d)
    flags = []
    if sig == signal.SIGKILL:
        flags = _do_what_snakemake_says(d, [])
        assert flags == []  # the killed job left no output: the lock alone stops the rerun
    else:
        assert not (d / ".snakemake" / "locks").exists()
        assert not os.listdir(d / ".snakemake" / "incomplete")

    # 2. the rerun, killed while the stability step writes: its first two outputs are in place
    # and a figure is half written
    proc, out = _start(d, "run2", flags)
    png = d / STABILITY / "poles.png"
    _, rc = _kill_when(
        proc, out, lambda: png.exists() or list(png.parent.glob(".poles.partial-*.png")), sig
    )
    assert rc == killed_rc, _text(d, "run2")[-3000:]
    # every output of every step of both runs (structure, mesh, CFD, aero, stability) was
    # written under another name and renamed into place
    assert _written_in_place(d) == []
    _every_output_complete(d)
    left = [f"{STABILITY}/{n}" for n in STABILITY_OUTPUTS if (d / STABILITY / n).exists()]
    assert _partials(d), "the killed writer left no temporary file: it was not writing"
    killed = _stamps(d, left)
    if sig == signal.SIGTERM:
        assert left == [], "Snakemake removes the outputs of a job that failed"
        assert "Removing output files of failed job stability_reference" in _text(d, "run2")
        assert not (d / ".snakemake" / "locks").exists()
        flags = []
    else:
        # a mix: complete files of the killed job beside missing ones, all marked incomplete
        assert left == [f"{STABILITY}/eigenvectors.csv", f"{STABILITY}/poles.h5"]
        _killed_after_its_last_write_is_not_accepted(d, small_run)
        flags = _do_what_snakemake_says(d, left)
        assert flags == ([] if _profile_reruns_incomplete() else ["--rerun-incomplete"])

    # 3. the rerun completes; nothing of the killed jobs is kept, no temporary file is left
    snakemake(*_args(d), *flags, "--", *TARGETS)
    assert _partials(d) == []
    assert not [r for r, st in _stamps(d, left).items() if st == killed[r]], "kept, not redone"
    files = [p.relative_to(d) for p in _every_output_complete(d)]
    assert len(files) >= 12  # mesh, structure, steady, 4 forced runs and their chain, GAF, poles
    for rel in files:
        assert_same_h5(small_run / rel, d / rel, what=str(rel))
    for name in ("poles.csv", "eigenvectors.csv"):
        rel = f"{STABILITY}/{name}"
        assert (d / rel).read_text() == (small_run / rel).read_text(), rel


def _killed_after_its_last_write_is_not_accepted(d, small_run):
    """SIGKILL after the job's last rename and before Snakemake recorded the job as finished
    (a window too short to hit by polling): all outputs are there, each complete, and the job
    is still marked incomplete. Made here by putting the missing outputs in place (new mtime);
    the plain dry run must not accept them: it stops naming them and --rerun-incomplete, or
    plans the job. The state after the real kill is then restored."""
    missing = [n for n in STABILITY_OUTPUTS if not (d / STABILITY / n).exists()]
    for n in missing:
        shutil.copy(small_run / STABILITY / n, d / STABILITY / n)
    try:
        res = snakemake(*_args(d), "-n", "--", *TARGETS, check=False)
        text = res.stdout + res.stderr
        if res.returncode != 0:
            assert "IncompleteFilesException" in text and "--rerun-incomplete" in text, text[-3000:]
            assert all(f"{STABILITY}/{n}" in text for n in STABILITY_OUTPUTS), text[-3000:]
        else:
            assert "stability_reference" in planned_jobs(res.stdout), text[-3000:]
    finally:
        for n in missing:
            (d / STABILITY / n).unlink()
