"""Snakemake step: free-free modes of the stick model -> results/structure/fe_modes.h5.

Params: ``structure`` (the vehicle's ``structure:`` mapping), optional ``rigid_tolerance_hz``
(default 0.05 Hz). The selection is not a parameter here, so changing it reruns only
``select_modes``.
"""

import logging

from scripts.logs import setup_logging
from scripts.structure import build_beam_model, format_strain_energy_table, free_free_modes

log = logging.getLogger("fe_modes")


def main(snakemake) -> None:
    setup_logging(snakemake)
    structure = dict(snakemake.params.structure)
    tol = float(getattr(snakemake.params, "rigid_tolerance_hz", None) or 0.05)
    model = build_beam_model(structure)
    log.info(
        "stick model: %d beam nodes, %d payloads, %d dof, length %.3f m, mass %.1f kg",
        model.n_nodes,
        model.n_payloads,
        model.n_dof,
        model.length_m,
        model.total_mass_kg,
    )
    fe = free_free_modes(model, rigid_tolerance_hz=tol)
    log.info(
        "rigid-body frequencies [Hz]: %s", ", ".join(f"{f:.3g}" for f in fe.rigid_frequency_hz)
    )
    log.info(
        "elastic modes and strain-energy split:\n%s",
        format_strain_energy_table(fe),
    )
    fe.to_h5(
        snakemake.output[0],
        params={"structure": structure, "rigid_tolerance_hz": tol},
    )
    log.info("wrote %s (%d elastic modes)", snakemake.output[0], fe.n_modes)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
