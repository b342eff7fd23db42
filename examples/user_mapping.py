"""An example of a user's mode mapping (``mapping: {method: user_mapping:nozzle_follows_section}``).

The contract (docs/mode_mapping.md): ``function(points_m, modes, **parameters)`` receives

- ``points_m``: ndarray (n_points, 3), the surface nodes then the panel centroids, in m, in the
  vehicle frame (x from the nose along the axis);
- ``modes``: :class:`scripts.structure.modal_data.Modes`, the selected modes at unit modal mass
  (``beam_x_m``, ``shapes`` (n_modes, n_nodes, 6: ux uy uz rx ry rz, m and rad), ``mode_id``,
  ``frequency_hz``, ``payload_x_m``, ``payload_shapes``, and an imported model's surface grids
  ``surface_xyz_m`` (n, 3) and ``surface_shapes`` (n_modes, n, 3), empty for a stick model, ...);
- ``parameters``: the keyword arguments of ``mapping.parameters``;

and returns an ndarray (n_modes, n_points, 3) of finite displacements in m per unit modal
coordinate. The module must be importable where the jobs run (installed, or its folder on
PYTHONPATH); a change of its file reruns the mapping and everything after it.

This one moves the surface by rigid cross-sections, except aft of ``x_rigid_m``, where the
surface (a nozzle, a skirt) moves as one rigid body with the section at ``x_rigid_m``.
"""

from __future__ import annotations

import numpy as np

from scripts.mesh.rigid_sections import expand_rigid_sections


def section_motion(modes, x_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Translation u and rotation theta (n_modes, 3) of the cross-section at station ``x_m``,
    read back from the rigid-section expansion of the axis point and two unit offsets."""
    probe = np.array([[x_m, 0.0, 0.0], [x_m, 1.0, 0.0], [x_m, 0.0, 1.0]])
    d = expand_rigid_sections(modes.beam_x_m, modes.shapes, probe)
    u = d[:, 0]
    dy, dz = d[:, 1] - u, d[:, 2] - u  # theta x e_y = (-tz, 0, tx); theta x e_z = (ty, -tx, 0)
    theta = np.column_stack([dy[:, 2], dz[:, 0], -dy[:, 0]])
    return u, theta


def nozzle_follows_section(points_m, modes, x_rigid_m: float):
    """Rigid cross-sections up to ``x_rigid_m``; aft of it one rigid body with that section."""
    p = np.asarray(points_m, dtype=float)
    d = expand_rigid_sections(modes.beam_x_m, modes.shapes, p)
    aft = p[:, 0] > x_rigid_m
    if aft.any():
        u, theta = section_motion(modes, float(x_rigid_m))
        arm = p[aft] - np.array([x_rigid_m, 0.0, 0.0])
        d[:, aft] = u[:, None, :] + np.cross(theta[:, None, :], arm[None, :, :])
    return d
