"""Running the workflow through its command line from tests."""

import os
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from scripts.common.reuse_map import (  # noqa: F401
    BATCH_RULES,
    EVERYTHING,
    FORCED_RUNS_ON,
    GAF_ON,
    MODES_ON,
    REUSE_MAP,
)

ROOT = Path(__file__).resolve().parents[2]
SMALL = {
    "mesh": {"axial_spacing_m": 0.5, "n_circumferential": 16, "nose_cells": 6},
    "selection": {"n_modes": 4},
    "sensitivity": {"uncertainty": {"samples": 40}},
}


#: the rules of each stage and of the stages after it: the reuse map of scripts/common/reuse_map.py,
#: which tests/workflow/test_reuse_map.py checks against Snakemake's dry runs
CFD_RULES = ("cfd_steady", "cfd_unsteady", "project_forces", "identify_gaf")
FLUTTER_ON = REUSE_MAP["flutter.tolerance"]


def merged(base, over):
    """``over`` merged into a copy of ``base``, mapping by mapping."""
    import copy

    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def workflow_copy(dest):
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


def snakemake(*args, cwd=ROOT, check=True, env=None):
    """``python -m snakemake`` on the project's Snakefile; ``env`` replaces the environment
    (default: this process's)."""
    env = {**(os.environ if env is None else env), "HDF5_USE_FILE_LOCKING": "FALSE"}
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"), *args]
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env, timeout=1200)
    if check and res.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
    return res


def planned_jobs(dry_run_output: str, batched_as_per_run: bool = True) -> dict[str, list[str]]:
    """{rule: [first output of every job]} from the text of a dry run. ``batched_as_per_run``:
    a job of cfd.batch: point (all forced runs of a point, or all their projections) is listed
    under the per-run rule it takes the place of (scripts/common/reuse_map.py BATCH_RULES),
    with its first output."""
    jobs: dict[str, list[str]] = defaultdict(list)
    rule = None
    for line in dry_run_output.splitlines():
        m = re.match(r"^(?:local)?rule (\w+):", line.strip())
        if m:
            rule = m.group(1)
            if batched_as_per_run:
                rule = BATCH_RULES.get(rule, rule)
            continue
        m = re.match(r"^output: (\S+?),?$", line.strip()) or re.match(
            r"^output: (\S+?),", line.strip()
        )
        if m and rule:
            jobs[rule].append(m.group(1))
            rule = None
    return dict(jobs)


def assert_same_h5(path_a, path_b, attrs=True, what=""):
    """Two HDF5 artefacts with the same datasets, bit for bit, and (``attrs``) the same file
    attributes but the creation time."""
    import numpy as np

    from scripts.common.h5io import read_h5

    a, attrs_a = read_h5(path_a)
    b, attrs_b = read_h5(path_b)
    assert a.keys() == b.keys(), what
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=f"{what}:{name}")
    if attrs:
        attrs_a.pop("created_utc"), attrs_b.pop("created_utc")
        assert attrs_a == attrs_b, what
