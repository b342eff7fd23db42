"""A small default campaign, run once for the workflow tests."""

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
