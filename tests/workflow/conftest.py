"""A small default campaign, run once for the workflow tests (and its lean variant, the Cp
histories as temp files, for the storage tests)."""

import sys
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from workflow_helpers import SMALL, snakemake  # noqa: E402


def _run(d, config):
    cfg = d / "small.yaml"
    cfg.write_text(yaml.safe_dump(config))
    snakemake("--directory", str(d), "--configfile", str(cfg), "--cores", "2")
    return d


@pytest.fixture(scope="session")
def _campaigns(request, tmp_path_factory):
    """The small campaign and, where a test of this session asks for it, its lean variant, run
    side by side (each a Snakemake of its own): their jobs fill the cores that one campaign's
    short jobs leave idle. {name: folder}."""
    from concurrent.futures import ThreadPoolExecutor

    runs = {"small": SMALL}
    if any("lean_run" in getattr(item, "fixturenames", ()) for item in request.session.items):
        runs["lean"] = {**SMALL, "storage": {"keep_cp_histories": False}}
    dirs = {name: tmp_path_factory.mktemp(name) for name in runs}
    with ThreadPoolExecutor(max_workers=len(runs)) as pool:
        done = {name: pool.submit(_run, dirs[name], runs[name]) for name in runs}
        return {name: future.result() for name, future in done.items()}


@pytest.fixture(scope="session")
def small_run(_campaigns):
    return _campaigns["small"]


@pytest.fixture(scope="session")
def lean_run(_campaigns, tmp_path_factory):
    """The small campaign with storage.keep_cp_histories false."""
    if "lean" in _campaigns:
        return _campaigns["lean"]
    return _run(tmp_path_factory.mktemp("lean"), {**SMALL, "storage": {"keep_cp_histories": False}})
