"""Free-free 3-D beam (stick) model of a launch vehicle: finite elements, modes, selection.

Frame (the CFD contract's): x along the axis from the nose (x = 0) to the base, y the yaw
plane, z the pitch plane. Each beam node carries 6 dof in the order ``ux, uy, uz, rx, ry, rz``
(right-hand rotations). Bending in the x-z (pitch) plane uses ``(uz, ry)`` with
``ry = -duz/dx``; bending in the x-y (yaw) plane uses ``(uy, rz)`` with ``rz = +duy/dx``.

Elements: Euler-Bernoulli Hermite beams with consistent mass (no rotary inertia, no shear),
linear bars (EA) and linear torsion elements (GJ, polar mass moment per length ``m' r^2`` of a
thin tube). Lumped masses sit on the translations of a beam node; a payload is an extra node
with three translations tied to a beam node by springs (the "internal" structure of the
strain-energy criterion).

Modes are normalised to unit modal mass (``phi^T M phi = 1 kg m^2``), so translations are metres
and rotations radians per unit modal coordinate. Mode ids follow Nastran's numbering: the 1-based
index in the full eigenvalue list including the 6 rigid-body modes, e.g. ``m07_pitch``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import scipy.linalg
import scipy.sparse

DOF_NAMES: tuple[str, ...] = ("ux", "uy", "uz", "rx", "ry", "rz")
KE_GROUPS: tuple[str, ...] = ("axial", "torsion", "pitch", "yaw")
POISSON = 0.3
N_RIGID = 6
_CLUSTER_RTOL = 1e-6
_STATION_SNAP_M = 1e-9


# --------------------------------------------------------------------------------------------
# Model
# --------------------------------------------------------------------------------------------


@dataclass
class BeamModel:
    """Discretised stick model.

    Attributes
    ----------
    node_x_m : ndarray, shape (n_nodes,)
        Axial station of every beam node, increasing from 0 to ``length_m``.
    element_EI_Nm2, element_EA_N, element_GJ_Nm2 : ndarray, shape (n_nodes - 1,)
        Bending (same in both planes), axial and torsional stiffness of each element.
    element_mass_per_length_kg_m : ndarray, shape (n_nodes - 1,)
        Distributed mass ``m'``.
    element_polar_inertia_kg_m : ndarray, shape (n_nodes - 1,)
        Polar mass moment of inertia per length ``m' r^2`` (thin tube).
    element_section : ndarray of int, shape (n_nodes - 1,)
        Index of the section each element belongs to.
    section_names : list of str
    lumped_node, lumped_mass_kg, lumped_names
        Node index, mass and name of each lumped mass.
    payload_node, payload_x_m, payload_mass_kg, payload_lateral_N_m, payload_axial_N_m,
    payload_names
        Beam node a payload is attached to, its station, mass, spring stiffnesses and name.
    """

    node_x_m: np.ndarray
    element_EI_Nm2: np.ndarray
    element_EA_N: np.ndarray
    element_GJ_Nm2: np.ndarray
    element_mass_per_length_kg_m: np.ndarray
    element_polar_inertia_kg_m: np.ndarray
    element_section: np.ndarray
    section_names: list[str]
    lumped_node: np.ndarray
    lumped_mass_kg: np.ndarray
    lumped_names: list[str]
    payload_node: np.ndarray
    payload_x_m: np.ndarray
    payload_mass_kg: np.ndarray
    payload_lateral_N_m: np.ndarray
    payload_axial_N_m: np.ndarray
    payload_names: list[str]

    @property
    def n_nodes(self) -> int:
        return int(self.node_x_m.size)

    @property
    def n_payloads(self) -> int:
        return int(self.payload_node.size)

    @property
    def n_dof(self) -> int:
        return 6 * self.n_nodes + 3 * self.n_payloads

    @property
    def length_m(self) -> float:
        return float(self.node_x_m[-1])

    @property
    def total_mass_kg(self) -> float:
        le = np.diff(self.node_x_m)
        return float(
            np.sum(self.element_mass_per_length_kg_m * le)
            + self.lumped_mass_kg.sum()
            + self.payload_mass_kg.sum()
        )


def checked_number(where: str, value: Any, fix: str, *, positive: bool = True) -> float:
    """Return ``value`` as a finite float (> 0 if ``positive``) or raise a one-line ValueError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{where} = {value!r}: must be a number; {fix}") from None
    if not math.isfinite(v):
        raise ValueError(f"{where} = {value!r}: must be finite; {fix}")
    if positive and v <= 0:
        raise ValueError(f"{where} = {value!r}: must be > 0; {fix}")
    return v


def required_key(entry: dict, key: str, where: str, fix: str) -> Any:
    if not isinstance(entry, dict):
        raise ValueError(f"{where} = {entry!r}: must be a mapping; {fix}")
    if key not in entry:
        raise ValueError(f"{where}.{key} is missing: {fix}")
    return entry[key]


def build_beam_model(structure: dict) -> BeamModel:
    """Build the stick model from the ``structure:`` mapping of a vehicle file.

    Parameters
    ----------
    structure : dict
        ``elements_per_metre``; ``sections`` (list of ``name``, ``x_start_m``, ``x_end_m``,
        ``mass_kg`` (total, spread uniformly), ``EI_Nm2``, ``radius_m``, optional ``EA_N`` and
        ``GJ_Nm2``), contiguous from x = 0; optional ``lumped_masses`` (``name``, ``x_m``,
        ``mass_kg``) and ``payloads`` (``name``, ``x_m``, ``mass_kg``,
        ``lateral_stiffness_N_m``, optional ``axial_stiffness_N_m``).

    Returns
    -------
    BeamModel

    Notes
    -----
    EA and GJ default to a thin-walled tube of radius r: ``EA = 2 EI / r^2`` and
    ``GJ = EI / (1 + nu)`` with nu = 0.3. A payload's axial spring defaults to its lateral
    stiffness. The grid has a node at every section end and at every lumped-mass and payload
    station; each interval between these break points is split uniformly into
    ``ceil(length * elements_per_metre)`` elements (so no element is longer than
    ``1 / elements_per_metre`` and no sliver elements appear next to inserted stations).

    Raises
    ------
    ValueError
        One line naming the offending field, its value and the fix.
    """
    if not isinstance(structure, dict):
        raise ValueError(f"structure = {structure!r}: must be a mapping with sections")
    epm = checked_number(
        "structure.elements_per_metre",
        required_key(
            structure, "elements_per_metre", "structure", "give elements per metre, e.g. 4"
        ),
        "give elements per metre, e.g. 4",
    )
    sections = required_key(structure, "sections", "structure", "give at least one section")
    if not isinstance(sections, (list, tuple)) or not sections:
        raise ValueError(f"structure.sections = {sections!r}: must be a non-empty list of sections")

    starts, ends, props, names = [], [], [], []
    x_prev = 0.0
    for i, sec in enumerate(sections):
        w = f"structure.sections[{i}]"
        x0 = checked_number(
            f"{w}.x_start_m",
            required_key(sec, "x_start_m", w, "give the start station in metres"),
            "give the start station in metres",
            positive=False,
        )
        x1 = checked_number(
            f"{w}.x_end_m",
            required_key(sec, "x_end_m", w, "give the end station in metres"),
            "give the end station in metres",
            positive=False,
        )
        if abs(x0 - x_prev) > 1e-9:
            before = "0 (the nose)" if i == 0 else f"sections[{i - 1}].x_end_m = {x_prev!r}"
            raise ValueError(
                f"{w}.x_start_m = {x0!r}: must equal {before}; sections must be contiguous "
                "from x = 0 with no gap or overlap"
            )
        if x1 <= x0:
            raise ValueError(f"{w}.x_end_m = {x1!r}: must be > x_start_m = {x0!r}")
        mass = checked_number(
            f"{w}.mass_kg",
            required_key(sec, "mass_kg", w, "give the total section mass in kg"),
            "give the total section mass in kg",
        )
        ei = checked_number(
            f"{w}.EI_Nm2",
            required_key(sec, "EI_Nm2", w, "give the bending stiffness in N m^2"),
            "give the bending stiffness in N m^2",
        )
        r = checked_number(
            f"{w}.radius_m",
            required_key(sec, "radius_m", w, "give the section radius in metres"),
            "give the section radius in metres",
        )
        ea = (
            checked_number(f"{w}.EA_N", sec["EA_N"], "give the axial stiffness in N or omit it")
            if sec.get("EA_N") is not None
            else 2.0 * ei / r**2
        )
        gj = (
            checked_number(f"{w}.GJ_Nm2", sec["GJ_Nm2"], "give the torsional stiffness or omit it")
            if sec.get("GJ_Nm2") is not None
            else ei / (1.0 + POISSON)
        )
        mpl = mass / (x1 - x0)
        starts.append(x0)
        ends.append(x1)
        props.append((ei, ea, gj, mpl, mpl * r**2))
        names.append(str(sec.get("name", f"section_{i}")))
        x_prev = x1
    length = x_prev

    def station(entry: Any, where: str) -> float:
        x = checked_number(
            f"{where}.x_m",
            required_key(entry, "x_m", where, "give the station in metres from the nose"),
            "give the station in metres from the nose",
            positive=False,
        )
        if x < -1e-9 or x > length + 1e-9:
            raise ValueError(
                f"{where}.x_m = {x!r}: must lie on the vehicle, in [0, {length!r}] m; "
                "give a station between the nose and the base"
            )
        return min(max(x, 0.0), length)

    lumped = structure.get("lumped_masses") or []
    payloads = structure.get("payloads") or []
    lm_x, lm_m, lm_names = [], [], []
    for i, lm in enumerate(lumped):
        w = f"structure.lumped_masses[{i}]"
        lm_x.append(station(lm, w))
        lm_m.append(
            checked_number(
                f"{w}.mass_kg",
                required_key(lm, "mass_kg", w, "give the mass in kg"),
                "give the mass in kg",
            )
        )
        lm_names.append(str(lm.get("name", f"lumped_{i}")))
    pl_x, pl_m, pl_kl, pl_ka, pl_names = [], [], [], [], []
    for i, pl in enumerate(payloads):
        w = f"structure.payloads[{i}]"
        pl_x.append(station(pl, w))
        pl_m.append(
            checked_number(
                f"{w}.mass_kg",
                required_key(pl, "mass_kg", w, "give the payload mass in kg"),
                "give the payload mass in kg",
            )
        )
        fix = "give the spring stiffness in N/m"
        kl = checked_number(
            f"{w}.lateral_stiffness_N_m",
            required_key(pl, "lateral_stiffness_N_m", w, fix),
            fix,
        )
        ka = (
            checked_number(
                f"{w}.axial_stiffness_N_m", pl["axial_stiffness_N_m"], fix + " or omit it"
            )
            if pl.get("axial_stiffness_N_m") is not None
            else kl
        )
        pl_kl.append(kl)
        pl_ka.append(ka)
        pl_names.append(str(pl.get("name", f"payload_{i}")))

    # grid: break points at section ends and stations, uniform elements in between
    stations = np.asarray(lm_x + pl_x, dtype=float)
    xs: list[float] = [0.0]
    for x0, x1 in zip(starts, ends, strict=True):
        inner = np.sort(
            stations[(stations > x0 + _STATION_SNAP_M) & (stations < x1 - _STATION_SNAP_M)]
        )
        bps = np.unique(np.concatenate([[x0], inner, [x1]]))
        for a, b in zip(bps[:-1], bps[1:], strict=True):
            n = max(1, math.ceil((b - a) * epm - 1e-9))
            xs.extend(np.linspace(a, b, n + 1)[1:].tolist())
        xs[-1] = x1
    node_x = np.asarray(xs)
    mid = 0.5 * (node_x[:-1] + node_x[1:])
    sec_idx = np.clip(np.searchsorted(np.asarray(ends), mid), 0, len(ends) - 1)
    p = np.asarray(props)[sec_idx]

    def node_at(x: float) -> int:
        return int(np.argmin(np.abs(node_x - x)))

    return BeamModel(
        node_x_m=node_x,
        element_EI_Nm2=p[:, 0].copy(),
        element_EA_N=p[:, 1].copy(),
        element_GJ_Nm2=p[:, 2].copy(),
        element_mass_per_length_kg_m=p[:, 3].copy(),
        element_polar_inertia_kg_m=p[:, 4].copy(),
        element_section=sec_idx.astype(int),
        section_names=names,
        lumped_node=np.asarray([node_at(x) for x in lm_x], dtype=int),
        lumped_mass_kg=np.asarray(lm_m, dtype=float),
        lumped_names=lm_names,
        payload_node=np.asarray([node_at(x) for x in pl_x], dtype=int),
        payload_x_m=np.asarray(pl_x, dtype=float),
        payload_mass_kg=np.asarray(pl_m, dtype=float),
        payload_lateral_N_m=np.asarray(pl_kl, dtype=float),
        payload_axial_N_m=np.asarray(pl_ka, dtype=float),
        payload_names=pl_names,
    )


# --------------------------------------------------------------------------------------------
# Assembly
# --------------------------------------------------------------------------------------------


def _hermite_matrices(le: float, ei: float, mpl: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of a Hermite beam in (w1, w1', w2, w2')."""
    L = le
    k = (ei / L**3) * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    m = (mpl * L / 420.0) * np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L**2, 13 * L, -3 * L**2],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
        ]
    )
    return k, m


_BAR_K = np.array([[1.0, -1.0], [-1.0, 1.0]])
_BAR_M = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
PITCH_SIGN = np.array([1.0, -1.0, 1.0, -1.0])  # (uz, ry) -> (w, w') with w' = -ry


def dof_map(model: BeamModel) -> dict[str, np.ndarray]:
    """Global dof numbers: ``beam`` (n_nodes, 6) in ux..rz order, ``payload`` (n_payloads, 3)."""
    beam = np.arange(6 * model.n_nodes).reshape(model.n_nodes, 6)
    payload = 6 * model.n_nodes + np.arange(3 * model.n_payloads).reshape(model.n_payloads, 3)
    return {"beam": beam, "payload": payload}


def assemble(
    model: BeamModel,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Assemble dense stiffness and mass matrices.

    Parameters
    ----------
    model : BeamModel

    Returns
    -------
    K, M : ndarray, shape (n_dof, n_dof)
        Total stiffness (``K_external + K_internal``) and consistent mass.
    K_external : ndarray
        Beam elements only (the external structure).
    K_internal : ndarray
        Payload springs only.
    dof_map : dict
        ``beam`` (n_nodes, 6) and ``payload`` (n_payloads, 3) global dof indices.
    """
    dm = dof_map(model)
    beam = dm["beam"]
    n = model.n_dof
    K_ext = np.zeros((n, n))
    K_int = np.zeros((n, n))
    M = np.zeros((n, n))
    le_all = np.diff(model.node_x_m)
    for e, le in enumerate(le_all):
        a, b = beam[e], beam[e + 1]
        kb, mb = _hermite_matrices(
            le, model.element_EI_Nm2[e], model.element_mass_per_length_kg_m[e]
        )
        yaw = np.array([a[1], a[5], b[1], b[5]])
        pitch = np.array([a[2], a[4], b[2], b[4]])
        K_ext[np.ix_(yaw, yaw)] += kb
        M[np.ix_(yaw, yaw)] += mb
        sp = np.outer(PITCH_SIGN, PITCH_SIGN)
        K_ext[np.ix_(pitch, pitch)] += kb * sp
        M[np.ix_(pitch, pitch)] += mb * sp
        ax = np.array([a[0], b[0]])
        K_ext[np.ix_(ax, ax)] += model.element_EA_N[e] / le * _BAR_K
        M[np.ix_(ax, ax)] += model.element_mass_per_length_kg_m[e] * le * _BAR_M
        tor = np.array([a[3], b[3]])
        K_ext[np.ix_(tor, tor)] += model.element_GJ_Nm2[e] / le * _BAR_K
        M[np.ix_(tor, tor)] += model.element_polar_inertia_kg_m[e] * le * _BAR_M
    if model.lumped_node.size:
        t = beam[model.lumped_node, :3]  # (n_lumped, 3)
        np.add.at(M, (t.ravel(), t.ravel()), np.repeat(model.lumped_mass_kg, 3))
    for p in range(model.n_payloads):
        pd = dm["payload"][p]
        bd = beam[model.payload_node[p], :3]
        M[pd, pd] += model.payload_mass_kg[p]
        k3 = np.array(
            [model.payload_axial_N_m[p], model.payload_lateral_N_m[p], model.payload_lateral_N_m[p]]
        )
        K_int[bd, bd] += k3
        K_int[pd, pd] += k3
        K_int[bd, pd] -= k3
        K_int[pd, bd] -= k3
    return K_ext + K_int, M, K_ext, K_int, dm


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


def group_masks(model: BeamModel | int, dm: dict[str, np.ndarray]) -> np.ndarray:
    """Boolean (4, n_dof) masks of the kinetic-energy groups axial, torsion, pitch, yaw.

    ``model`` is a :class:`BeamModel` or the number of dof (for imported modes, which have
    the same dof layout: 6 per beam node, then 3 translations per internal point).
    """
    n_dof = model if isinstance(model, (int, np.integer)) else model.n_dof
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


# --------------------------------------------------------------------------------------------
# Modes
# --------------------------------------------------------------------------------------------


@dataclass
class FEModes:
    """Elastic free-free modes (rigid-body modes excluded), unit modal mass.

    Attributes
    ----------
    beam_x_m : ndarray, shape (n_nodes,)
    frequency_hz, omega_rad_s : ndarray, shape (n_modes,)
    mode_id, kind, plane : ndarray of str, shape (n_modes,)
        ``kind`` is "bending", "axial" or "torsion"; ``plane`` is "pitch"/"yaw" for bending
        modes and "" otherwise.
    shapes : ndarray, shape (n_modes, n_nodes, 6)
        Beam-node shapes, dof order ux, uy, uz, rx, ry, rz (m and rad per unit modal coordinate).
    payload_shapes : ndarray, shape (n_modes, n_payloads, 3)
    payload_x_m : ndarray, shape (n_payloads,)
    modal_mass : ndarray, shape (n_modes,)
        All 1 kg m^2.
    strain_energy_external_fraction : ndarray, shape (n_modes,)
        ``phi^T K_external phi / phi^T K phi``.
    kinetic_energy_fraction : ndarray, shape (n_modes, 4)
        Fractions in the groups of :data:`KE_GROUPS` (axial, torsion, pitch, yaw).
    n_rigid : int
        Number of rigid-body modes found and dropped (6).
    rigid_frequency_hz : ndarray, shape (n_rigid,)
        Their frequencies (round-off for an exact free-free model), for the log.
    frequency_unloaded_hz : ndarray, shape (n_modes,)
        Frequencies without thrust softening (equal to ``frequency_hz`` unless the softened
        frequencies are used downstream).
    frequency_softened_hz : ndarray, shape (n_modes,)
        Frequencies with the geometric stiffness of the thrust-induced axial load; NaN when
        no thrust is given. ``frequency_hz`` is one of the two (``structure.thrust.use_softened``).
    """

    STEP: ClassVar[str] = "fe_modes"
    NOT_PER_MODE: ClassVar[tuple[str, ...]] = (
        "beam_x_m",
        "payload_x_m",
        "n_rigid",
        "rigid_frequency_hz",
    )

    beam_x_m: np.ndarray
    frequency_hz: np.ndarray
    omega_rad_s: np.ndarray
    mode_id: np.ndarray
    kind: np.ndarray
    plane: np.ndarray
    shapes: np.ndarray
    payload_shapes: np.ndarray
    payload_x_m: np.ndarray
    modal_mass: np.ndarray
    strain_energy_external_fraction: np.ndarray
    kinetic_energy_fraction: np.ndarray
    n_rigid: int = N_RIGID
    rigid_frequency_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frequency_unloaded_hz: np.ndarray | None = None
    frequency_softened_hz: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.frequency_unloaded_hz is None:
            self.frequency_unloaded_hz = np.asarray(self.frequency_hz, dtype=float).copy()
        if self.frequency_softened_hz is None:
            self.frequency_softened_hz = np.full(np.shape(self.frequency_hz), np.nan)

    @property
    def n_modes(self) -> int:
        return int(self.frequency_hz.size)

    @property
    def modal_stiffness(self) -> np.ndarray:
        """``omega^2 * modal_mass`` in N m."""
        return self.omega_rad_s**2 * self.modal_mass

    def subset(self, index: Any) -> FEModes:
        """Modes ``index`` (int array or mask), same class."""
        idx = np.atleast_1d(np.asarray(index))
        per_mode = {
            f.name: getattr(self, f.name)[idx]
            for f in fields(self)
            if f.name not in self.NOT_PER_MODE
        }
        return replace(self, **per_mode)

    def to_h5(self, path: str | Path, params: dict | None = None) -> None:
        """Write to ``path`` with :func:`scripts.h5io.write_h5` (step ``STEP``)."""
        from scripts.h5io import write_h5

        datasets = {
            "beam_x_m": (self.beam_x_m, "m"),
            "frequency_hz": (self.frequency_hz, "Hz"),
            "omega_rad_s": (self.omega_rad_s, "rad/s"),
            "mode_id": (np.asarray(self.mode_id, dtype=str), "1"),
            "kind": (np.asarray(self.kind, dtype=str), "1"),
            "plane": (np.asarray(self.plane, dtype=str), "1"),
            "shapes": (self.shapes, "m"),
            "payload_shapes": (self.payload_shapes, "m"),
            "payload_x_m": (self.payload_x_m, "m"),
            "modal_mass": (self.modal_mass, "kg m^2"),
            "modal_stiffness": (self.modal_stiffness, "N m"),
            "strain_energy_external_fraction": (self.strain_energy_external_fraction, "1"),
            "kinetic_energy_fraction": (self.kinetic_energy_fraction, "1"),
            "kinetic_energy_groups": (np.asarray(KE_GROUPS, dtype=str), "1"),
            "dof_names": (np.asarray(DOF_NAMES, dtype=str), "1"),
            "n_rigid": (np.int64(self.n_rigid), "1"),
            "rigid_frequency_hz": (self.rigid_frequency_hz, "Hz"),
            "frequency_unloaded_hz": (self.frequency_unloaded_hz, "Hz"),
            "frequency_softened_hz": (self.frequency_softened_hz, "Hz"),
        }
        write_h5(
            path,
            datasets,
            step=self.STEP,
            params=params or {},
            attrs={
                "shapes_note": "dof order ux uy uz rx ry rz; m and rad per unit modal coordinate"
            },
        )

    @classmethod
    def from_h5(cls, path: str | Path) -> FEModes:
        """Read a file written by :meth:`to_h5` (fe_modes.h5 or modes.h5)."""
        from scripts.h5io import read_h5

        d, _ = read_h5(path)
        return cls(
            beam_x_m=np.asarray(d["beam_x_m"], dtype=float),
            frequency_hz=np.asarray(d["frequency_hz"], dtype=float),
            omega_rad_s=np.asarray(d["omega_rad_s"], dtype=float),
            mode_id=np.asarray(d["mode_id"], dtype=str),
            kind=np.asarray(d["kind"], dtype=str),
            plane=np.asarray(d["plane"], dtype=str),
            shapes=np.asarray(d["shapes"], dtype=float),
            payload_shapes=np.asarray(d["payload_shapes"], dtype=float),
            payload_x_m=np.asarray(d["payload_x_m"], dtype=float),
            modal_mass=np.asarray(d["modal_mass"], dtype=float),
            strain_energy_external_fraction=np.asarray(
                d["strain_energy_external_fraction"], dtype=float
            ),
            kinetic_energy_fraction=np.asarray(d["kinetic_energy_fraction"], dtype=float),
            n_rigid=int(d["n_rigid"]),
            rigid_frequency_hz=np.asarray(d["rigid_frequency_hz"], dtype=float),
            frequency_unloaded_hz=(
                np.asarray(d["frequency_unloaded_hz"], dtype=float)
                if "frequency_unloaded_hz" in d
                else None
            ),
            frequency_softened_hz=(
                np.asarray(d["frequency_softened_hz"], dtype=float)
                if "frequency_softened_hz" in d
                else None
            ),
        )


@dataclass
class Modes(FEModes):
    """The selected subset of :class:`FEModes` written to modes.h5 (step ``select_modes``)."""

    STEP: ClassVar[str] = "select_modes"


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
        ``shapes`` (n_modes, n_nodes, 6), ``payload_shapes`` (n_modes, n_payloads, 3).
    """
    phi_e = np.array(phi_e, dtype=float, copy=True)
    lam_e = np.array(lam_e, dtype=float, copy=True)
    freq = np.sqrt(np.maximum(lam_e, 0.0)) / (2 * np.pi)
    pitch_dofs = masks[2]
    mass_dense = mass
    mass = scipy.sparse.csr_array(mass_dense)  # banded: sparse products are O(n)
    m_pitch = scipy.sparse.csr_array(mass_dense[np.ix_(pitch_dofs, pitch_dofs)])
    for c in _clusters(freq, cluster_rtol):
        if c.size < 2:
            continue
        sub = phi_e[:, c]
        if orthonormalise:
            mm = sub.T @ (mass @ sub)
            lchol = np.linalg.cholesky(0.5 * (mm + mm.T))
            sub = sub @ np.linalg.inv(lchol).T
        sp = sub[pitch_dofs]
        a = sp.T @ (m_pitch @ sp)
        w, q = np.linalg.eigh(0.5 * (a + a.T))
        order = np.argsort(-w)  # pitch-dominant first
        phi_e[:, c] = sub @ q[:, order]
        lam_mean = lam_e[c].mean()
        lam_e[c] = lam_mean
        freq[c] = math.sqrt(max(lam_mean, 0.0)) / (2 * np.pi)
    if orthonormalise:
        phi_e /= np.sqrt(quad_forms(phi_e, mass))[None, :]
    total_ke = quad_forms(phi_e, mass)
    ke = np.stack(
        [
            quad_forms(phi_e[g], scipy.sparse.csr_array(mass_dense[np.ix_(g, g)])) / total_ke
            for g in masks
        ],
        axis=1,
    )
    bending = ke[:, 2] + ke[:, 3]
    which = np.argmax(np.stack([ke[:, 0], ke[:, 1], bending], axis=1), axis=1)
    kind = np.array(["axial", "torsion", "bending"])[which]
    plane = np.where(kind == "bending", np.where(ke[:, 2] >= ke[:, 3], "pitch", "yaw"), "")

    beam = dm["beam"]
    n_nodes, n_pay = beam.shape[0], dm["payload"].shape[0]
    n_el = phi_e.shape[1]
    # sign: the largest own-kind beam component is positive
    shapes = phi_e[beam.ravel(), :].T.reshape(n_el, n_nodes, 6)
    comp = np.select([kind == "axial", kind == "torsion", plane == "pitch"], [0, 3, 2], default=1)
    own = shapes[np.arange(n_el), :, comp]
    peak = own[np.arange(n_el), np.argmax(np.abs(own), axis=1)]
    sign = np.where(peak < 0, -1.0, 1.0)
    phi_e *= sign[None, :]
    shapes = phi_e[beam.ravel(), :].T.reshape(n_el, n_nodes, 6)
    pshapes = phi_e[dm["payload"].ravel(), :].T.reshape(n_el, n_pay, 3)
    return {
        "phi": phi_e,
        "lam": lam_e,
        "freq": freq,
        "ke": ke,
        "kind": kind,
        "plane": plane,
        "shapes": shapes,
        "payload_shapes": pshapes,
    }


def mode_ids(numbers: np.ndarray, kind: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Readable, stable mode ids ``m<FE number>_<plane or kind>``, e.g. ``m07_pitch``.

    ``numbers`` is the mode's 1-based index in the full FE list (rigid-body modes included,
    as an FE code numbers them), so an id never depends on the selection.
    """
    label = np.where(np.asarray(plane) == "", np.asarray(kind), np.asarray(plane))
    return np.array([f"m{int(i):02d}_{lab}" for i, lab in zip(numbers, label, strict=True)])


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
    K, M, K_ext, _, dm = assemble(model)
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
    masks = group_masks(model, dm)
    un = finish_modes(phi[:, N_RIGID:], lam[N_RIGID:], M, masks, dm)
    f_soft = np.full(un["freq"].size, np.nan)
    used = un
    if axial_compression_N is not None:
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
        soft = {k: v[..., order] if k == "phi" else v[order] for k, v in soft.items()}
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
        n_rigid=n_rigid,
        rigid_frequency_hz=f_all[:N_RIGID].copy(),
        frequency_unloaded_hz=un["freq"].copy(),
        frequency_softened_hz=f_soft,
    )


# --------------------------------------------------------------------------------------------
# Selection
# --------------------------------------------------------------------------------------------


def selection_status(
    fe: FEModes,
    n_modes: int | None = None,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
) -> list[str]:
    """Per mode: "selected" or the reason it is dropped (the criterion of :func:`select_modes`).

    With ``n_modes=None`` every qualifying mode "passes the criterion" (nothing is selected yet).
    """
    ids = [str(i) for i in fe.mode_id]
    if include:
        unknown = [i for i in include if i not in ids]
        if unknown:
            raise ValueError(
                f"selection.include = {list(include)!r}: unknown mode ids {unknown}; "
                f"choose from {ids}"
            )
        wanted = set(include)
        return ["selected" if i in wanted else "not in selection.include" for i in ids]
    out: list[str] = []
    count = 0
    for j in range(fe.n_modes):
        f = float(fe.frequency_hz[j])
        se = float(fe.strain_energy_external_fraction[j])
        if fe.kind[j] != "bending":
            out.append(f"{fe.kind[j]} mode")
        elif se <= strain_energy_threshold:
            out.append(f"external strain energy <= {100 * strain_energy_threshold:.0f} %")
        elif max_frequency_hz is not None and f > max_frequency_hz:
            out.append(f"f > max_frequency_hz = {max_frequency_hz:g}")
        elif n_modes is not None and count >= n_modes:
            out.append(f"beyond the first n_modes = {n_modes}")
        else:
            # without a mode count this only says the criterion passes (fe_modes.log)
            out.append("selected" if n_modes is not None else "passes the criterion")
            count += 1
    return out


def select_modes(
    fe: FEModes,
    n_modes: int,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
) -> Modes:
    """Select the modes of the stability analysis (the paper's strain-energy criterion).

    Axial and torsion modes are dropped by their classification; bending modes are kept if
    their external strain-energy fraction exceeds ``strain_energy_threshold`` and
    ``f <= max_frequency_hz``; the first ``n_modes`` by frequency are taken. An explicit
    ``include`` list of mode ids overrides all of this (``n_modes`` is then not enforced).

    Parameters
    ----------
    fe : FEModes
    n_modes : int
    strain_energy_threshold : float
    max_frequency_hz : float or None
    include : list of str or None

    Returns
    -------
    Modes
        The selected subset, in frequency order.

    Raises
    ------
    ValueError
        Unknown ids in ``include``, or fewer than ``n_modes`` qualifying modes.
    """
    if not include:
        if not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
            raise ValueError(f"selection.n_modes = {n_modes!r}: must be a positive integer")
    status = selection_status(
        fe, None if include else n_modes, strain_energy_threshold, max_frequency_hz, include
    )
    idx = np.flatnonzero(np.asarray(status) == "selected")
    if not include and idx.size < n_modes:
        raise ValueError(
            f"selection.n_modes = {n_modes}: only {idx.size} bending modes have more than "
            f"{100 * strain_energy_threshold:g} % external strain energy"
            + (f" and f <= {max_frequency_hz:g} Hz" if max_frequency_hz is not None else "")
            + " among the computed modes; lower n_modes, lower strain_energy_threshold, raise "
            "max_frequency_hz or list the modes in selection.include"
        )
    sub = fe.subset(idx)
    return Modes(**{f.name: getattr(sub, f.name) for f in fields(sub)})


def format_strain_energy_table(
    fe: FEModes,
    n_modes: int | None = None,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
    max_rows: int | None = 40,
) -> str:
    """Plain-text table of the elastic modes and the selection.

    Columns: id, f [Hz] (the frequency the analysis uses; with thrust also f0, unloaded, and
    f_T, softened), kind, plane, external strain energy %, kinetic-energy split (axial /
    torsion / pitch / yaw %) and "selected" or the reason the mode is dropped. Arguments as
    :func:`select_modes`; ``max_rows`` limits the rows (at least up to the last selected mode),
    ``None`` prints every mode.
    """
    status = selection_status(fe, n_modes, strain_energy_threshold, max_frequency_hz, include)
    n_rows = fe.n_modes
    if max_rows is not None:
        sel = np.flatnonzero(np.asarray(status) == "selected")
        n_rows = min(fe.n_modes, max(max_rows, int(sel[-1]) + 1 if sel.size else 0))
    soft = bool(np.any(np.isfinite(fe.frequency_softened_hz)))
    extra = f" {'f0 [Hz]':>9} {'f_T [Hz]':>9}" if soft else ""
    head = (
        f"{'id':<14} {'f [Hz]':>9}{extra} {'kind':<8} {'plane':<6} {'ext SE %':>8} "
        f"{'KE ax/tor/pit/yaw %':>21}  status"
    )
    lines = [head, "-" * len(head)]
    for j in range(n_rows):
        ke = "/".join(f"{100 * v:.0f}" for v in fe.kinetic_energy_fraction[j])
        fx = (
            f" {fe.frequency_unloaded_hz[j]:>9.3f} {fe.frequency_softened_hz[j]:>9.3f}"
            if soft
            else ""
        )
        lines.append(
            f"{fe.mode_id[j]:<14} {fe.frequency_hz[j]:>9.3f}{fx} {fe.kind[j]:<8} "
            f"{fe.plane[j]:<6} "
            f"{100 * fe.strain_energy_external_fraction[j]:>8.1f} {ke:>21}  {status[j]}"
        )
    if n_rows < fe.n_modes:
        lines.append(
            f"... {fe.n_modes - n_rows} more modes up to {fe.frequency_hz[-1]:.4g} Hz not shown"
        )
    return "\n".join(lines)


def selection_kwargs(selection: dict | None) -> dict[str, Any]:
    """Keyword arguments of :func:`select_modes` from a ``selection`` config mapping."""
    s = dict(selection or {})
    mf = s.get("max_frequency_hz")
    inc = s.get("include")
    return {
        "n_modes": int(s["n_modes"]) if s.get("n_modes") is not None else None,
        "strain_energy_threshold": float(s.get("strain_energy_threshold", 0.2)),
        "max_frequency_hz": None if mf is None else float(mf),
        "include": None if not inc else [str(i) for i in inc],
    }


SOURCES: tuple[str, ...] = ("beam", "nastran_punch", "neutral")


def structure_source(structure: dict) -> str:
    """The ``structure.source`` of a vehicle file (``beam`` by default), checked."""
    src = structure.get("source", "beam") if isinstance(structure, dict) else "beam"
    if src not in SOURCES:
        raise ValueError(
            f"structure.source = {src!r}: unknown source; use one of {', '.join(SOURCES)}"
        )
    return str(src)


def rigid_tolerance_of(structure: dict) -> float:
    """``structure.rigid_tolerance_hz`` (default 0.05 Hz), checked."""
    v = structure.get("rigid_tolerance_hz") if isinstance(structure, dict) else None
    if v is None:
        return 0.05
    return checked_number(
        "structure.rigid_tolerance_hz", v, "give a frequency in Hz below the first elastic mode"
    )


def compute_fe_modes(structure: dict, geometry: dict | None = None) -> FEModes:
    """All elastic modes of a vehicle's ``structure:`` mapping, whatever its source.

    Parameters
    ----------
    structure : dict
        ``source: beam`` (default): the stick model of :func:`build_beam_model`, with optional
        ``thrust`` (:func:`thrust_options`); ``source: nastran_punch`` or ``neutral``: modes
        imported by :func:`scripts.fe_import.import_fe_modes` (docs/fe_import.md). Optional
        ``rigid_tolerance_hz`` (default 0.05).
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
        from scripts.fe_import import import_fe_modes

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
