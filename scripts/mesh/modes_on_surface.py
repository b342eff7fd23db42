"""Step of the mapping stage: every selected mode onto the surface by the configured ``mapping``
method (:mod:`scripts.mesh.mode_mapping`: ``rigid_sections``, the default,
:func:`scripts.mesh.rigid_sections.expand_rigid_sections`; ``rbf``; or a user's
``module:function``).

Snakemake step: inputs ``modes`` (modes.h5) and ``surface`` (.vtu), params ``mapping`` (the
checked ``mapping:`` settings of :meth:`scripts.mesh.mode_mapping.Mapping.rule_params`); outputs
``h5`` (results/mesh/modes_on_surface.h5: mode_id, frequency_hz, psi_nodes_m, psi_centroids_m, and
the FE grid points the mapping used, fe_points_m and fe_displacement_m) and ``vtu`` (the surface
with one point vector field per mode, for ParaView).
"""

import logging

import numpy as np

log = logging.getLogger("modes_on_surface")


def main(snakemake) -> None:
    import meshio

    from cfd_adapters.contract import SurfaceMesh
    from scripts.common.h5io import atomic_path, write_h5
    from scripts.common.logs import setup_logging
    from scripts.mesh.mode_mapping import Mapping, map_modes
    from scripts.structure.modal_data import Modes

    setup_logging(snakemake)
    params = getattr(snakemake, "params", None)
    mapping = Mapping.from_params(getattr(params, "mapping", None))
    modes = Modes.from_h5(snakemake.input.modes)
    surface = SurfaceMesh.read(snakemake.input.surface)
    centroids = surface.panel_geometry().centroid_m
    mapped = map_modes(mapping, modes, surface.nodes_m, centroids)
    psi_nodes, psi_centroids = mapped.psi_nodes_m, mapped.psi_centroids_m
    log.info("mapping: %s", mapped.description)
    ids = [str(i) for i in modes.mode_id]
    for i, mid in enumerate(ids):
        log.info(
            "%s: f = %.4f Hz, max |psi| on the surface %.4g m",
            mid,
            modes.frequency_hz[i],
            float(np.max(np.linalg.norm(psi_nodes[i], axis=-1))),
        )
    write_h5(
        snakemake.output.h5,
        {
            "mode_id": (np.asarray(ids, dtype=str), "1"),
            "frequency_hz": (modes.frequency_hz, "Hz"),
            "psi_nodes_m": (psi_nodes, "m"),
            "psi_centroids_m": (psi_centroids, "m"),
            "fe_points_m": (mapped.fe_points_m, "m"),
            "fe_displacement_m": (mapped.fe_displacement_m, "m"),
        },
        step="modes_on_surface",
        params={
            "modes": str(snakemake.input.modes),
            "surface": str(snakemake.input.surface),
            "expansion": mapped.description,
            "mapping": mapping.rule_params(),
        },
        compress=True,
    )
    mesh = meshio.Mesh(
        surface.nodes_m,
        [(kind, cells) for kind, cells in surface.blocks],
        point_data={mid: psi_nodes[i] for i, mid in enumerate(ids)},
    )
    with atomic_path(snakemake.output.vtu) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    log.info(
        "wrote %s and %s (%d modes, %d nodes, %d panels)",
        snakemake.output.h5,
        snakemake.output.vtu,
        len(ids),
        surface.n_nodes,
        surface.n_panels,
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
