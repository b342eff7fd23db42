"""A small default campaign, run once for the workflow tests (and its lean variant, the Cp
histories as temp files, for the storage tests)."""

import sys
from pathlib import Path

import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from workflow_helpers import SMALL, snakemake  # noqa: E402


@pytest.fixture(scope="session")
def small_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("campaign")
    cfg = d / "small.yaml"
    cfg.write_text(yaml.safe_dump(SMALL))
    snakemake("--directory", str(d), "--configfile", str(cfg), "--cores", "2")
    return d


@pytest.fixture(scope="session")
def lean_run(tmp_path_factory):
    """The small campaign with storage.keep_cp_histories false."""
    d = tmp_path_factory.mktemp("lean")
    cfg = d / "small.yaml"
    cfg.write_text(yaml.safe_dump({**SMALL, "storage": {"keep_cp_histories": False}}))
    snakemake("--directory", str(d), "--configfile", str(cfg), "--cores", "2")
    return d
