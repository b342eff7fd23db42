"""Mode expansion from the beam axis to the aerodynamic surface by rigid cross-sections (the
default ``mapping.method``, :mod:`scripts.mesh.mode_mapping`).

Each cross-section moves as a rigid body with the axis (linearised kinematics): at the axial
station x of a surface point p the axis translation u(x) and section rotation theta(x) are
interpolated from the beam nodes and the point moves by ``d = u + theta x (p - (x, 0, 0))``.
Lateral translations use the beam's own cubic Hermite interpolation (nodal slopes
``duz/dx = -ry``, ``duy/dx = +rz``) and the section rotations are its exact derivatives
(``ry = -duz/dx``, ``rz = duy/dx``), so the expanded field is consistent with the element;
``ux`` and ``rx`` are interpolated linearly. Stations outside the beam are clipped to its ends
(the end section is extended rigidly).
"""

import numpy as np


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
