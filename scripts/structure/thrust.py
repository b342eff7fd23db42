"""Thrust softening of the stick model: the thrust-induced axial load, its geometric stiffness."""

from __future__ import annotations

from typing import Any

import numpy as np

from scripts.structure.beam_model import PITCH_SIGN, BeamModel, dof_map
from scripts.structure.structure_config import checked_number


def _geometric_matrix(le: float, compression_n: float) -> np.ndarray:
    """Consistent geometric stiffness of a Hermite beam in (w1, w1', w2, w2') for an axial
    compression ``P`` (> 0 compressive): ``P / (30 L) [36, 3L, -36, 3L; ...]``, to be
    subtracted from the elastic stiffness."""
    L = le
    return (compression_n / (30.0 * L)) * np.array(
        [
            [36.0, 3 * L, -36.0, 3 * L],
            [3 * L, 4 * L**2, -3 * L, -(L**2)],
            [-36.0, -3 * L, 36.0, -3 * L],
            [3 * L, -(L**2), -3 * L, 4 * L**2],
        ]
    )


def geometric_stiffness(model: BeamModel, compression_N: np.ndarray) -> np.ndarray:
    """Geometric stiffness of the beam elements for a per-element axial compression.

    Parameters
    ----------
    model : BeamModel
    compression_N : ndarray, shape (n_nodes - 1,)
        Axial compression of each element in N (positive compressive, negative tensile).

    Returns
    -------
    ndarray, shape (n_dof, n_dof)
        ``K_G`` in both bending planes (zero on the axial, torsion and payload dof); the
        loaded stiffness is ``K - K_G``, so a compression softens the bending modes.
    """
    p = np.asarray(compression_N, dtype=float)
    le_all = np.diff(model.node_x_m)
    if p.shape != le_all.shape:
        raise ValueError(
            f"compression_N has shape {p.shape}: expected one value per element {le_all.shape}"
        )
    beam = dof_map(model)["beam"]
    kg = np.zeros((model.n_dof, model.n_dof))
    sp = np.outer(PITCH_SIGN, PITCH_SIGN)
    for e, le in enumerate(le_all):
        a, b = beam[e], beam[e + 1]
        g = _geometric_matrix(le, p[e])
        yaw = np.array([a[1], a[5], b[1], b[5]])
        pitch = np.array([a[2], a[4], b[2], b[4]])
        kg[np.ix_(yaw, yaw)] += g
        kg[np.ix_(pitch, pitch)] += g * sp
    return kg


def thrust_options(structure: dict) -> dict[str, Any] | None:
    """Validated ``structure.thrust`` mapping, or None when thrust softening is off.

    Keys: exactly one of ``thrust_N`` (thrust at the base) or ``axial_acceleration_m_s2``
    (the vehicle's axial acceleration); optional ``use_softened`` (default False: the
    analysis keeps the unloaded frequencies and shapes, as the paper).
    """
    t = structure.get("thrust") if isinstance(structure, dict) else None
    if t is None:
        return None
    if not isinstance(t, dict):
        raise ValueError(
            f"structure.thrust = {t!r}: must be a mapping with thrust_N or "
            "axial_acceleration_m_s2 (and optional use_softened)"
        )
    has_t, has_a = t.get("thrust_N") is not None, t.get("axial_acceleration_m_s2") is not None
    if has_t == has_a:
        raise ValueError(
            f"structure.thrust = {t!r}: give exactly one of thrust_N (N, at the base) or "
            "axial_acceleration_m_s2"
        )
    out: dict[str, Any] = {"use_softened": bool(t.get("use_softened", False))}
    if has_t:
        out["thrust_N"] = checked_number(
            "structure.thrust.thrust_N", t["thrust_N"], "give the thrust at the base in N"
        )
    else:
        out["axial_acceleration_m_s2"] = checked_number(
            "structure.thrust.axial_acceleration_m_s2",
            t["axial_acceleration_m_s2"],
            "give the axial acceleration in m/s^2",
        )
    return out


def axial_compression(model: BeamModel, thrust: dict) -> np.ndarray:
    """Axial compression of each element of a vehicle accelerated by its thrust.

    The thrust ``T`` acts at the base (x = L) and accelerates the free vehicle by
    ``a = T / m_total``; the section at x carries the inertia of the mass ahead of it,
    ``P(x) = a m(0..x)`` (distributed mass, lumped masses and payloads attached ahead), so
    ``P(0) = 0`` and ``P(L-) = T``. Each element gets ``P`` at its midpoint (exact mean for
    its distributed mass). Aerodynamic drag and the follower character of the thrust are
    neglected (the thrust keeps its direction: a conservative load).

    Parameters
    ----------
    model : BeamModel
    thrust : dict
        From :func:`thrust_options`: ``thrust_N`` or ``axial_acceleration_m_s2``.

    Returns
    -------
    ndarray, shape (n_nodes - 1,)
        Compression in N (positive compressive).
    """
    m_tot = model.total_mass_kg
    acc = (
        float(thrust["thrust_N"]) / m_tot
        if thrust.get("thrust_N") is not None
        else float(thrust["axial_acceleration_m_s2"])
    )
    le = np.diff(model.node_x_m)
    m_el = model.element_mass_per_length_kg_m * le
    node_mass = np.zeros(model.n_nodes)
    np.add.at(node_mass, model.lumped_node, model.lumped_mass_kg)
    np.add.at(node_mass, model.payload_node, model.payload_mass_kg)
    # mass ahead of the midpoint of element e: elements before it, half of it, nodes 0..e
    ahead = np.concatenate([[0.0], np.cumsum(m_el)[:-1]]) + 0.5 * m_el
    ahead += np.cumsum(node_mass)[:-1]
    return acc * ahead
