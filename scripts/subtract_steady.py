"""Step: steady-state subtraction, dCp_m(t) = Cp_m(t) - Cp_steady (the linear part)."""

import logging

import numpy as np

from scripts.artefacts import SteadyCp, UnsteadyCp

log = logging.getLogger(__name__)


def subtract_steady(run: UnsteadyCp, steady: SteadyCp) -> UnsteadyCp:
    """Remove the steady reference solution from an unsteady Cp history."""
    if run.cp.shape[1] != steady.cp.shape[0]:
        raise ValueError(
            f"cp.h5 of mode {run.mode_id} has {run.cp.shape[1]} panels, steady.h5 has "
            f"{steady.cp.shape[0]}: both must come from the same surface mesh; rerun the CFD"
        )
    dcp = run.cp - steady.cp[None, :]
    return UnsteadyCp(
        run.mode_id,
        run.time_s,
        run.q,
        dcp,
        run.flight,
        run.adapter,
        run.inner_residual,
        "dcp",
        run.window_steps,
    )


def main(snakemake) -> None:
    from scripts.logs import setup_logging

    setup_logging(snakemake)
    run = UnsteadyCp.from_h5(snakemake.input.cp)
    out = subtract_steady(run, SteadyCp.from_h5(snakemake.input.steady))
    # a run that does not start from the steady state shows here: dCp at t = 0 should vanish
    log.info(
        "mode %s: max |dCp| %.3e, |dCp(t=0)| %.3e",
        out.mode_id,
        np.abs(out.cp).max(),
        np.abs(out.cp[0]).max(),
    )
    out.to_h5(snakemake.output[0], params={})


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
