"""Snakemake step: the modes of the stability analysis -> results/structure/modes.h5.

Reads the free-free modes from ``input[0]`` (fe_modes.h5), applies ``params.selection``
(``n_modes``, ``strain_energy_threshold``, optional ``max_frequency_hz`` and ``include``: the
paper's criterion, axial and torsion modes discarded by their classification) and writes the
selected subset with modal mass and modal stiffness. The strain-energy table in the log says
why every mode was kept or dropped.
"""

import logging

from scripts.structure.modal_data import FEModes
from scripts.structure.mode_selection import (
    format_strain_energy_table,
    select_modes,
    selection_kwargs,
)

log = logging.getLogger("select_modes")


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    selection = dict(snakemake.params.selection or {})
    args = selection_kwargs(selection)
    fe = FEModes.from_h5(snakemake.input[0])
    log.info("selection %s:\n%s", args, format_strain_energy_table(fe, **args))
    modes = select_modes(fe, **args)
    if list(modes.mode_id) != list(snakemake.params.expected):
        raise RuntimeError(
            f"selected modes {list(modes.mode_id)} differ from the parse-time ids "
            f"{list(snakemake.params.expected)}: fe_modes.h5 is stale; delete it and rerun"
        )
    for mid, f in zip(modes.mode_id, modes.frequency_hz, strict=True):
        log.info("selected %s  f = %.4f Hz", mid, f)
    modes.to_h5(snakemake.output[0], params={"selection": selection})


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
