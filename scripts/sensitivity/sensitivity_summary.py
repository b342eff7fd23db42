"""Step: pole shifts of every case against the reference and their ranking (the figure of each
case against the reference, the paper's Figs. 15-18, is drawn by the case's stability job,
scripts/stability/stability.py)."""

import logging

import numpy as np

from scripts.common.h5io import atomic_path
from scripts.sensitivity.shifts import ranking, shift_table
from scripts.stability.comparison import load_poles

log = logging.getLogger(__name__)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    frames = {c: load_poles(f) for c, f in zip(p.cases, snakemake.input.poles, strict=True)}
    ref = frames.pop(p.reference)
    shifts = shift_table(ref, frames)
    rank = ranking(shifts)
    log.info("pole shifts:\n%s", shifts.to_string(index=False))
    with atomic_path(snakemake.output.summary) as tmp:
        shifts.to_csv(tmp, index=False, float_format="%.8g")
    with atomic_path(snakemake.output.ranking) as tmp:
        rank.to_csv(tmp, index=False, float_format="%.6g")
    if not np.isfinite(shifts.select_dtypes("number").to_numpy()).all():
        raise RuntimeError("sensitivity: a pole shift is not finite")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
