"""Snakemake step: all free-free elastic modes -> results/structure/fe_modes.h5.

Params: ``structure`` (the vehicle's ``structure:`` mapping: a stick model, ``source: beam``,
or an imported FE model, ``source: nastran_punch`` / ``neutral``, see docs/fe_import.md) and
``geometry`` (the vehicle's ``geometry:``, against which an imported model's length is
checked). Input: the imported files, if any. The selection is not a parameter here, so
changing it reruns only ``select_modes``.

The log carries the strain-energy table (why each mode would be kept or dropped) and, with
``structure.thrust``, the unloaded and thrust-softened frequencies side by side.
"""

import logging

import numpy as np

from scripts.common.logs import setup_logging
from scripts.structure.beam_model import build_beam_model
from scripts.structure.mode_selection import format_strain_energy_table
from scripts.structure.structure import compute_fe_modes
from scripts.structure.structure_config import structure_source

log = logging.getLogger("fe_modes")


def main(snakemake) -> None:
    setup_logging(snakemake)
    structure = dict(snakemake.params.structure)
    geometry = getattr(snakemake.params, "geometry", None)
    source = structure_source(structure)
    if source == "beam":
        model = build_beam_model(structure)
        log.info(
            "stick model: %d beam nodes, %d payloads, %d dof, length %.3f m, mass %.1f kg",
            model.n_nodes,
            model.n_payloads,
            model.n_dof,
            model.length_m,
            model.total_mass_kg,
        )
    else:
        log.info("imported FE modes (%s) from %s", source, structure.get("path"))
    fe = compute_fe_modes(structure, geometry=geometry)
    log.info(
        "rigid-body frequencies [Hz]: %s", ", ".join(f"{f:.3g}" for f in fe.rigid_frequency_hz)
    )
    if np.any(np.isfinite(fe.frequency_softened_hz)):
        bend = fe.kind == "bending"
        drop = 1.0 - fe.frequency_softened_hz[bend] / fe.frequency_unloaded_hz[bend]
        log.info(
            "thrust softening: bending frequencies drop by %.3f %% to %.3f %%; "
            "frequency_hz holds the %s ones",
            100 * drop.min(),
            100 * drop.max(),
            "softened" if (structure.get("thrust") or {}).get("use_softened") else "unloaded",
        )
    log.info("elastic modes and strain-energy split:\n%s", format_strain_energy_table(fe))
    fe.to_h5(
        snakemake.output[0],
        params={"structure": structure, "source": source},
    )
    log.info("wrote %s (%d elastic modes)", snakemake.output[0], fe.n_modes)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
