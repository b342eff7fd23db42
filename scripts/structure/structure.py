"""The structural stage: free-free modes of a vehicle's ``structure:``, whatever its source.

The stick model's eigen-solve (with optional thrust softening) and the glue from the vehicle
file to :class:`~scripts.structure.modal_data.FEModes` and the selected mode ids. The pieces live in
:mod:`scripts.structure.beam_model` (model, elements, assembly), :mod:`scripts.structure.thrust`
(axial load, geometric stiffness), :mod:`scripts.structure.modal_data` (FEModes, Modes, mode ids),
:mod:`scripts.structure.mode_classification` (eigenvectors to classified modes),
:mod:`scripts.structure.mode_selection` (the strain-energy criterion),
:mod:`scripts.structure.structure_config`
(checked ``structure:`` values) and :mod:`scripts.structure.fe_import` (imported FE modes); their
public names are importable from here too.
"""

from __future__ import annotations

import numpy as np

from scripts.structure.beam_model import POISSON, BeamModel, assemble, build_beam_model, dof_map
from scripts.structure.modal_data import DOF_NAMES, KE_GROUPS, N_RIGID, FEModes, Modes, mode_ids
from scripts.structure.mode_classification import finish_modes, group_masks, quad_forms
from scripts.structure.mode_selection import (
    format_strain_energy_table,
    select_modes,
    selection_kwargs,
    selection_status,
)
from scripts.structure.structure_config import SOURCES, rigid_tolerance_of, structure_source
from scripts.structure.thrust import axial_compression, geometric_stiffness, thrust_options


def _match_modes(phi_ref: np.ndarray, phi: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Column order of ``phi`` that best matches ``phi_ref`` (mass-weighted MAC)."""
    from scipy.optimize import linear_sum_assignment

    mac = np.abs(phi_ref.T @ (mass @ phi)) ** 2
    mac /= np.outer(quad_forms(phi_ref, mass), quad_forms(phi, mass))
    rows, cols = linear_sum_assignment(-mac)
    return cols[np.argsort(rows)]


def free_free_modes(
    model: BeamModel,
    rigid_tolerance_hz: float = 0.05,
    axial_compression_N: np.ndarray | None = None,
    use_softened: bool = False,
) -> FEModes:
    """Solve the free-free eigenproblem and classify the elastic modes.

    Parameters
    ----------
    model : BeamModel
    rigid_tolerance_hz : float
        Modes below this frequency are rigid-body modes; there must be exactly 6.
    axial_compression_N : ndarray, shape (n_nodes - 1,), optional
        Per-element axial compression (:func:`axial_compression`). The loaded problem
        ``(K - K_G) phi = omega^2 M phi`` is solved in the elastic subspace (spanned by all
        unloaded elastic modes, i.e. M-orthogonal to the rigid-body modes: the mean-axis
        constraint), because ``K_G`` would otherwise turn the rigid rotations into spurious
        negative eigenvalues. Softened modes are matched to the unloaded ones by
        mass-weighted MAC and keep their ids.
    use_softened : bool
        With ``axial_compression_N``: report the softened frequencies and shapes in
        ``frequency_hz`` and ``shapes`` (default False: the unloaded ones; the softened
        frequencies are stored in ``frequency_softened_hz`` either way).

    Returns
    -------
    FEModes
        Elastic modes sorted by unloaded frequency. Degenerate clusters (frequencies agreeing
        to a relative 1e-6) are rotated to the M-orthonormal basis that diagonalises the pitch
        kinetic-energy form, so pitch/yaw pairs come out plane-pure (pitch first). Each mode
        has unit modal mass and its largest own-kind beam component (uz for pitch, uy for yaw,
        ux for axial, rx for torsion) positive.

    Raises
    ------
    ValueError
        If the number of modes below ``rigid_tolerance_hz`` is not 6, or the axial load
        buckles the vehicle.
    """
    import scipy.sparse

    K, M, K_ext, _, dm = assemble(model)
    lam, phi, f_all = _free_free_eigenpairs(K, M, rigid_tolerance_hz)
    masks = group_masks(dm)
    un = finish_modes(phi[:, N_RIGID:], lam[N_RIGID:], M, masks, dm)
    f_soft = np.full(un["freq"].size, np.nan)
    used = un
    if axial_compression_N is not None:
        soft = _softened_modes(model, axial_compression_N, un, M, masks, dm)
        f_soft = soft["freq"]
        if use_softened:
            used = {**soft, "kind": un["kind"], "plane": un["plane"]}
    se_frac = quad_forms(used["phi"], scipy.sparse.csr_array(K_ext)) / quad_forms(
        used["phi"], scipy.sparse.csr_array(K)
    )
    freq = used["freq"]
    ids = mode_ids(np.arange(freq.size) + N_RIGID + 1, un["kind"], un["plane"])
    return FEModes(
        beam_x_m=model.node_x_m.copy(),
        frequency_hz=freq.copy(),
        omega_rad_s=2 * np.pi * freq,
        mode_id=ids,
        kind=un["kind"],
        plane=un["plane"],
        shapes=used["shapes"],
        payload_shapes=used["payload_shapes"],
        payload_x_m=model.payload_x_m.copy(),
        modal_mass=np.ones(freq.size),
        strain_energy_external_fraction=se_frac,
        kinetic_energy_fraction=used["ke"],
        n_rigid=N_RIGID,
        rigid_frequency_hz=f_all[:N_RIGID].copy(),
        frequency_unloaded_hz=un["freq"].copy(),
        frequency_softened_hz=f_soft,
    )


def _free_free_eigenpairs(
    K: np.ndarray, M: np.ndarray, rigid_tolerance_hz: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All eigenvalues, eigenvectors and signed frequencies of ``K phi = lambda M phi``,
    checked to hold exactly ``N_RIGID`` rigid-body modes below ``rigid_tolerance_hz``."""
    import scipy.linalg

    lam, phi = scipy.linalg.eigh(K, M)
    f_all = np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
    n_rigid = int(np.count_nonzero(f_all < rigid_tolerance_hz))
    if n_rigid != N_RIGID:
        lowest = ", ".join(f"{f:.4g}" for f in f_all[: N_RIGID + 2])
        raise ValueError(
            f"rigid_tolerance_hz = {rigid_tolerance_hz!r}: {n_rigid} modes lie below it, a "
            f"free-free vehicle has exactly {N_RIGID} rigid-body modes (lowest frequencies "
            f"{lowest} Hz); with more the model is a mechanism (check for zero stiffness or "
            "disconnected parts) or the tolerance is above the first elastic mode, with fewer "
            "it is over-constrained or the tolerance is too small"
        )
    return lam, phi, f_all


def _softened_modes(
    model: BeamModel,
    axial_compression_N: np.ndarray,
    un: dict[str, np.ndarray],
    M: np.ndarray,
    masks: np.ndarray,
    dm: dict[str, np.ndarray],
) -> dict[str, np.ndarray]:
    """The loaded problem ``(K - K_G) phi = omega^2 M phi`` in the span of the unloaded
    elastic modes ``un``, finished as they are and put in their order (MAC matching)."""
    import scipy.linalg
    import scipy.sparse

    kg = scipy.sparse.csr_array(geometric_stiffness(model, axial_compression_N))
    pe = un["phi"]
    kr = np.diag(un["lam"]) - pe.T @ (kg @ pe)
    lam_s, q = scipy.linalg.eigh(0.5 * (kr + kr.T), driver="evd")
    if lam_s[0] <= 0:
        raise ValueError(
            f"structure.thrust: the axial load buckles the vehicle (lowest loaded "
            f"eigenvalue {lam_s[0]:.4g} (rad/s)^2); lower thrust_N or "
            "axial_acceleration_m_s2"
        )
    soft = finish_modes(pe @ q, lam_s, M, masks, dm)
    order = _match_modes(pe, soft["phi"], scipy.sparse.csr_array(M))
    return {
        k: v[..., order] if k == "phi" else v[order] for k, v in soft.items() if k != "transform"
    }


# --------------------------------------------------------------------------------------------
# Vehicle file
# --------------------------------------------------------------------------------------------


def compute_fe_modes(structure: dict, geometry: dict | None = None) -> FEModes:
    """All elastic modes of a vehicle's ``structure:`` mapping, whatever its source.

    Parameters
    ----------
    structure : dict
        ``source: beam`` (default): the stick model of :func:`build_beam_model`, with optional
        ``thrust`` (:func:`thrust_options`); ``source: nastran_punch`` or ``neutral``: modes
        imported by :func:`scripts.structure.fe_import.import_fe_modes` (docs/fe_import.md).
        Optional ``rigid_tolerance_hz`` (default 0.05).
    geometry : dict, optional
        The vehicle's ``geometry:``; an imported model's length is checked against it (a unit
        mismatch shows as a length off by a factor).

    Returns
    -------
    FEModes
    """
    src = structure_source(structure)
    tol = rigid_tolerance_of(structure)
    if src != "beam":
        from scripts.structure.fe_import import import_fe_modes

        return import_fe_modes(structure, geometry=geometry, rigid_tolerance_hz=tol)
    model = build_beam_model(structure)
    thrust = thrust_options(structure)
    if thrust is None:
        return free_free_modes(model, rigid_tolerance_hz=tol)
    return free_free_modes(
        model,
        rigid_tolerance_hz=tol,
        axial_compression_N=axial_compression(model, thrust),
        use_softened=thrust["use_softened"],
    )


def selected_mode_ids(structure: dict, selection: dict) -> list[str]:
    """Ids of the selected modes, cheap enough for Snakemake parse time.

    Parameters
    ----------
    structure : dict
        The ``structure:`` mapping of the vehicle file (any ``source``; an imported file is
        read, which takes milliseconds for a stick model).
    selection : dict
        ``n_modes``, ``strain_energy_threshold``, optional ``max_frequency_hz`` and
        ``include``.
    """
    args = selection_kwargs(selection)
    thrust = thrust_options(structure)
    if thrust is not None and not thrust["use_softened"]:
        # ids, kinds and the criterion come from the unloaded modes: skip the softened solve
        structure = {k: v for k, v in structure.items() if k != "thrust"}
    fe = compute_fe_modes(structure)
    return [str(i) for i in select_modes(fe, **args).mode_id]


__all__ = [
    "BeamModel",
    "DOF_NAMES",
    "FEModes",
    "KE_GROUPS",
    "Modes",
    "N_RIGID",
    "POISSON",
    "SOURCES",
    "assemble",
    "axial_compression",
    "build_beam_model",
    "compute_fe_modes",
    "dof_map",
    "format_strain_energy_table",
    "free_free_modes",
    "geometric_stiffness",
    "mode_ids",
    "rigid_tolerance_of",
    "select_modes",
    "selected_mode_ids",
    "selection_kwargs",
    "selection_status",
    "structure_source",
    "thrust_options",
]
