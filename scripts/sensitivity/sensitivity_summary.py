"""Step: pole shifts of every case against the reference, their ranking, and the figures in the
form of the paper's Figs. 15-18 (reference vs perturbed poles, nondimensional)."""

import logging
from pathlib import Path

import numpy as np

from scripts.common.h5io import atomic_path, read_h5
from scripts.stability.sensitivity import plot_comparison, pole_frame, ranking, shift_table

log = logging.getLogger(__name__)


def load_poles(path):
    d, _ = read_h5(path)
    return pole_frame(d["mode_id"], d["plane"], d["s_rad_s"], float(d["reference_omega1_rad_s"]))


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
    for fig in snakemake.output.figures:
        case = Path(fig).name.removesuffix("_vs_reference.png")
        d = p.descriptions[case]
        plot_comparison(fig, ref, frames[case], f"{case} vs {p.reference}: {d}")
    if not np.isfinite(shifts.select_dtypes("number").to_numpy()).all():
        raise RuntimeError("sensitivity: a pole shift is not finite")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
