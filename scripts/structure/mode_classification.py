"""Eigenvectors to classified modes: plane-pure degenerate pairs, unit modal mass, sign,
kinetic-energy split and kind (axial, torsion, bending pitch/yaw).

Shared by the stick model (:func:`scripts.structure.structure.free_free_modes`) and the FE import
(:func:`scripts.structure.fe_import.import_fe_modes`): both use the dof layout of
:mod:`scripts.structure.modal_data` (6 per beam node, then 3 translations per payload/internal
point).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # scipy.sparse is imported where it is used (not at the workflow's parse)
    import scipy.sparse

_CLUSTER_RTOL = 1e-6


def group_masks(dm: dict[str, np.ndarray]) -> np.ndarray:
    """Boolean (4, n_dof) masks of the kinetic-energy groups axial, torsion, pitch, yaw.

    ``dm`` holds the dof numbers (:func:`scripts.structure.modal_data.dof_layout`), the same for the
    stick model and imported modes: 6 per beam node, then 3 translations per payload.
    """
    n_dof = dm["beam"].size + dm["payload"].size
    masks = np.zeros((4, int(n_dof)), dtype=bool)
    beam, pay = dm["beam"], dm["payload"]
    masks[0, beam[:, 0]] = True
    masks[0, pay[:, 0]] = True
    masks[1, beam[:, 3]] = True
    masks[2, beam[:, [2, 4]].ravel()] = True
    masks[2, pay[:, 2]] = True
    masks[3, beam[:, [1, 5]].ravel()] = True
    masks[3, pay[:, 1]] = True
    return masks


def _clusters(freq: np.ndarray, rtol: float = _CLUSTER_RTOL) -> list[np.ndarray]:
    """Index groups of consecutive (sorted) frequencies agreeing to a relative ``rtol``."""
    if freq.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(freq) > rtol * np.maximum(np.abs(freq[1:]), 1e-300)) + 1
    return np.split(np.arange(freq.size), breaks)


def quad_forms(phi: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``diag(phi^T a phi)`` for the columns of ``phi``."""
    return np.sum(phi * (a @ phi), axis=0)


def finish_modes(
    phi_e: np.ndarray,
    lam_e: np.ndarray,
    mass: np.ndarray,
    masks: np.ndarray,
    dm: dict[str, np.ndarray],
    *,
    orthonormalise: bool = True,
    cluster_rtol: float = _CLUSTER_RTOL,
) -> dict[str, np.ndarray]:
    """Plane-pure, unit-mass, signed and classified elastic modes from eigenvectors.

    Shared by the stick model and the FE import (same dof layout: 6 per beam node in
    ``dm["beam"]``, 3 translations per payload/internal point in ``dm["payload"]``).

    Parameters
    ----------
    phi_e : ndarray, shape (n_dof, n_modes)
        Elastic eigenvectors, frequency order.
    lam_e : ndarray, shape (n_modes,)
        Eigenvalues omega^2 in (rad/s)^2.
    mass : ndarray, shape (n_dof, n_dof)
        The mass matrix, or (import) positive diagonal weights standing in for it.
    masks : ndarray of bool, shape (4, n_dof)
        Kinetic-energy groups axial, torsion, pitch, yaw (:func:`group_masks`).
    dm : dict
        ``beam`` (n_nodes, 6) and ``payload`` (n_payloads, 3) dof numbers.
    orthonormalise : bool
        True when ``mass`` is the true mass matrix: clusters are re-M-orthonormalised and the
        modes scaled to unit modal mass. False for imported modes already at unit modal mass
        (``mass`` then only weighs the classification; rotations inside a cluster stay
        orthogonal, so M-orthonormality of the input is kept).
    cluster_rtol : float
        Relative frequency agreement of a degenerate cluster.

    Returns
    -------
    dict
        ``phi`` (n_dof, n_modes), ``lam``, ``freq``, ``ke`` (n_modes, 4), ``kind``, ``plane``,
        ``shapes`` (n_modes, n_nodes, 6), ``payload_shapes`` (n_modes, n_payloads, 3), and
        ``transform`` (n_modes, n_modes): ``phi = phi_e @ transform`` (the plane-pure
        rotations, the unit-mass scaling and the signs), so that other dofs of the same modes
        (an import's surface grids) follow them.
    """
    phi_e = np.array(phi_e, dtype=float, copy=True)
    lam_e = np.array(lam_e, dtype=float, copy=True)
    freq = np.sqrt(np.maximum(lam_e, 0.0)) / (2 * np.pi)
    import scipy.sparse

    mass_sparse = scipy.sparse.csr_array(mass)  # banded: sparse products are O(n)
    transform = np.eye(phi_e.shape[1])
    _make_clusters_plane_pure(
        phi_e, lam_e, freq, mass, mass_sparse, masks[2], orthonormalise, cluster_rtol, transform
    )
    if orthonormalise:
        norm = np.sqrt(quad_forms(phi_e, mass_sparse))
        phi_e /= norm[None, :]
        transform /= norm[None, :]
    ke = _kinetic_energy_split(phi_e, mass, mass_sparse, masks)
    kind, plane = _classify(ke)
    transform *= _make_own_component_positive(phi_e, kind, plane, dm["beam"])[None, :]
    shapes, pshapes = _node_shapes(phi_e, dm)
    return {
        "phi": phi_e,
        "lam": lam_e,
        "freq": freq,
        "ke": ke,
        "kind": kind,
        "plane": plane,
        "shapes": shapes,
        "payload_shapes": pshapes,
        "transform": transform,
    }


def _make_clusters_plane_pure(
    phi_e: np.ndarray,
    lam_e: np.ndarray,
    freq: np.ndarray,
    mass: np.ndarray,
    mass_sparse: scipy.sparse.csr_array,
    pitch_dofs: np.ndarray,
    orthonormalise: bool,
    cluster_rtol: float,
    transform: np.ndarray,
) -> None:
    """Rotate each degenerate cluster, in place, to the M-orthonormal basis that diagonalises
    its pitch kinetic energy (pitch-dominant first); its eigenvalues become their mean.
    ``transform`` (n_modes, n_modes) is updated with the same column operations."""
    import scipy.sparse

    m_pitch = scipy.sparse.csr_array(mass[np.ix_(pitch_dofs, pitch_dofs)])
    for c in _clusters(freq, cluster_rtol):
        if c.size < 2:
            continue
        sub = phi_e[:, c]
        t_sub = transform[:, c]
        if orthonormalise:
            mm = sub.T @ (mass_sparse @ sub)
            lchol = np.linalg.cholesky(0.5 * (mm + mm.T))
            sub = sub @ np.linalg.inv(lchol).T
            t_sub = t_sub @ np.linalg.inv(lchol).T
        sp = sub[pitch_dofs]
        a = sp.T @ (m_pitch @ sp)
        w, q = np.linalg.eigh(0.5 * (a + a.T))
        order = np.argsort(-w)  # pitch-dominant first
        phi_e[:, c] = sub @ q[:, order]
        transform[:, c] = t_sub @ q[:, order]
        lam_mean = lam_e[c].mean()
        lam_e[c] = lam_mean
        freq[c] = math.sqrt(max(lam_mean, 0.0)) / (2 * np.pi)


def _kinetic_energy_split(
    phi: np.ndarray, mass: np.ndarray, mass_sparse: scipy.sparse.csr_array, masks: np.ndarray
) -> np.ndarray:
    """(n_modes, 4) fractions of each mode's kinetic energy in the groups of ``masks``."""
    import scipy.sparse

    total_ke = quad_forms(phi, mass_sparse)
    return np.stack(
        [quad_forms(phi[g], scipy.sparse.csr_array(mass[np.ix_(g, g)])) / total_ke for g in masks],
        axis=1,
    )


def _classify(ke: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``kind`` (axial, torsion or bending: the largest kinetic-energy share, pitch and yaw
    together) and ``plane`` (pitch or yaw for a bending mode, else "") of each mode."""
    bending = ke[:, 2] + ke[:, 3]
    which = np.argmax(np.stack([ke[:, 0], ke[:, 1], bending], axis=1), axis=1)
    kind = np.array(["axial", "torsion", "bending"])[which]
    plane = np.where(kind == "bending", np.where(ke[:, 2] >= ke[:, 3], "pitch", "yaw"), "")
    return kind, plane


def _make_own_component_positive(
    phi_e: np.ndarray, kind: np.ndarray, plane: np.ndarray, beam: np.ndarray
) -> np.ndarray:
    """Sign each mode, in place, so that its largest own-kind beam component (ux axial, rx
    torsion, uz pitch, uy yaw) is positive; returns the signs (n_modes,)."""
    n_nodes, n_el = beam.shape[0], phi_e.shape[1]
    shapes = phi_e[beam.ravel(), :].T.reshape(n_el, n_nodes, 6)
    comp = np.select([kind == "axial", kind == "torsion", plane == "pitch"], [0, 3, 2], default=1)
    own = shapes[np.arange(n_el), :, comp]
    peak = own[np.arange(n_el), np.argmax(np.abs(own), axis=1)]
    sign = np.where(peak < 0, -1.0, 1.0)
    phi_e *= sign[None, :]
    return sign


def _node_shapes(phi_e: np.ndarray, dm: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Beam-node shapes (n_modes, n_nodes, 6) and payload shapes (n_modes, n_payloads, 3)."""
    beam, pay = dm["beam"], dm["payload"]
    n_el = phi_e.shape[1]
    shapes = phi_e[beam.ravel(), :].T.reshape(n_el, beam.shape[0], 6)
    pshapes = phi_e[pay.ravel(), :].T.reshape(n_el, pay.shape[0], 3)
    return shapes, pshapes
