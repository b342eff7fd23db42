"""Logging of workflow steps: everything a step says goes to its Snakemake log file."""

from __future__ import annotations

import logging


def setup_logging(snakemake) -> None:
    """Send the root logger to ``snakemake.log[0]`` (and stderr when there is no log)."""
    handlers: list[logging.Handler] = [logging.StreamHandler()]
    logs = list(getattr(snakemake, "log", []) or [])
    if logs:
        handlers = [logging.FileHandler(logs[0], mode="w")]
    logging.basicConfig(
        level=logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        handlers=handlers,
        force=True,
    )
