"""Mode expansion from the beam axis to the aerodynamic surface, and the mapping stage's step.

The step maps every selected mode onto the surface by the configured ``mapping`` method
(:mod:`scripts.mesh.mode_mapping`: ``rigid_sections``, the default and this module's
:func:`expand_rigid_sections`; ``rbf``; or a user's ``module:function``).

Rigid cross-sections:
Each cross-section moves as a rigid body with the axis (linearised kinematics): at the axial
station x of a surface point p the axis translation u(x) and section rotation theta(x) are
interpolated from the beam nodes and the point moves by ``d = u + theta x (p - (x, 0, 0))``.
Lateral translations use the beam's own cubic Hermite interpolation (nodal slopes
``duz/dx = -ry``, ``duy/dx = +rz``) and the section rotations are its exact derivatives
(``ry = -duz/dx``, ``rz = duy/dx``), so the expanded field is consistent with the element;
``ux`` and ``rx`` are interpolated linearly. Stations outside the beam are clipped to its ends
(the end section is extended rigidly).

Snakemake step: inputs ``modes`` (modes.h5) and ``surface`` (.vtu), params ``mapping`` (the
checked ``mapping:`` settings of :meth:`scripts.mesh.mode_mapping.Mapping.rule_params`); outputs
``h5`` (results/mesh/modes_on_surface.h5: mode_id, frequency_hz, psi_nodes_m, psi_centroids_m, and
the FE grid points the mapping used, fe_points_m and fe_displacement_m) and ``vtu`` (the surface
with one point vector field per mode, for ParaView).
"""

import logging

import numpy as np

log = logging.getLogger("modes_on_surface")


def expand_rigid_sections(
    beam_x_m: np.ndarray, shapes: np.ndarray, points_m: np.ndarray
) -> np.ndarray:
    """Displacement of arbitrary points carried by rigid cross-sections of the beam.

    Parameters
    ----------
    beam_x_m : ndarray, shape (n_nodes,)
        Increasing axial stations of the beam nodes.
    shapes : ndarray, shape (n_modes, n_nodes, 6) or (n_nodes, 6)
        Nodal ux, uy, uz, rx, ry, rz of each mode.
    points_m : ndarray, shape (n_points, 3)
        Points (x, y, z) in the vehicle frame.

    Returns
    -------
    ndarray, shape (n_modes, n_points, 3) (or (n_points, 3) for a single 2-D ``shapes``)
    """
    x_nodes = np.asarray(beam_x_m, dtype=float)
    phi = np.asarray(shapes, dtype=float)
    single = phi.ndim == 2
    if single:
        phi = phi[None]
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if phi.shape[1:] != (x_nodes.size, 6):
        raise ValueError(
            f"shapes has shape {np.shape(shapes)}: expected (n_modes, {x_nodes.size}, 6) to "
            "match beam_x_m"
        )
    if x_nodes.size < 2 or np.any(np.diff(x_nodes) <= 0):
        raise ValueError("beam_x_m must hold at least 2 strictly increasing stations")

    xs = np.clip(p[:, 0], x_nodes[0], x_nodes[-1])
    e = np.clip(np.searchsorted(x_nodes, xs, side="right") - 1, 0, x_nodes.size - 2)
    h = x_nodes[e + 1] - x_nodes[e]
    s = (xs - x_nodes[e]) / h

    # cubic Hermite basis and its x-derivative (per point)
    n1 = 1 - 3 * s**2 + 2 * s**3
    n2 = h * (s - 2 * s**2 + s**3)
    n3 = 3 * s**2 - 2 * s**3
    n4 = h * (-(s**2) + s**3)
    d1 = (-6 * s + 6 * s**2) / h
    d2 = 1 - 4 * s + 3 * s**2
    d3 = (6 * s - 6 * s**2) / h
    d4 = -2 * s + 3 * s**2

    a = phi[:, e, :]  # (n_modes, n_points, 6)
    b = phi[:, e + 1, :]
    # yaw plane: w = uy, w' = rz ; pitch plane: w = uz, w' = -ry
    uy = n1 * a[..., 1] + n2 * a[..., 5] + n3 * b[..., 1] + n4 * b[..., 5]
    rz = d1 * a[..., 1] + d2 * a[..., 5] + d3 * b[..., 1] + d4 * b[..., 5]
    uz = n1 * a[..., 2] - n2 * a[..., 4] + n3 * b[..., 2] - n4 * b[..., 4]
    ry = -(d1 * a[..., 2] - d2 * a[..., 4] + d3 * b[..., 2] - d4 * b[..., 4])
    ux = (1 - s) * a[..., 0] + s * b[..., 0]
    rx = (1 - s) * a[..., 3] + s * b[..., 3]

    u = np.stack([ux, uy, uz], axis=-1)
    theta = np.stack([rx, ry, rz], axis=-1)
    arm = p - np.stack([xs, np.zeros_like(xs), np.zeros_like(xs)], axis=-1)
    d = u + np.cross(theta, arm[None, :, :])
    return d[0] if single else d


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
