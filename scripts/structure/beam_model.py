"""3-D beam (stick) model of a launch vehicle: the model, its finite elements and assembly.

Frame (the CFD contract's): x along the axis from the nose (x = 0) to the base, y the yaw
plane, z the pitch plane. Each beam node carries 6 dof in the order ``ux, uy, uz, rx, ry, rz``
(right-hand rotations). Bending in the x-z (pitch) plane uses ``(uz, ry)`` with
``ry = -duz/dx``; bending in the x-y (yaw) plane uses ``(uy, rz)`` with ``rz = +duy/dx``.

Elements: Euler-Bernoulli Hermite beams with consistent mass (no rotary inertia, no shear),
linear bars (EA) and linear torsion elements (GJ, polar mass moment per length ``m' r^2`` of a
thin tube). Lumped masses sit on the translations of a beam node; a payload is an extra node
with three translations tied to a beam node by springs (the "internal" structure of the
strain-energy criterion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from scripts.structure.modal_data import dof_layout
from scripts.structure.structure_config import checked_number, required_key

POISSON = 0.3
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
    starts, ends, props, names = _read_sections(sections)
    length = ends[-1]
    lumped = _read_lumped_masses(structure.get("lumped_masses") or [], length)
    payloads = _read_payloads(structure.get("payloads") or [], length)
    node_x = _grid(starts, ends, np.asarray(lumped["x"] + payloads["x"], dtype=float), epm)
    # each element takes the properties of the section holding its midpoint
    mid = 0.5 * (node_x[:-1] + node_x[1:])
    sec_idx = np.clip(np.searchsorted(np.asarray(ends), mid), 0, len(ends) - 1)
    p = np.asarray(props)[sec_idx]
    return BeamModel(
        node_x_m=node_x,
        element_EI_Nm2=p[:, 0].copy(),
        element_EA_N=p[:, 1].copy(),
        element_GJ_Nm2=p[:, 2].copy(),
        element_mass_per_length_kg_m=p[:, 3].copy(),
        element_polar_inertia_kg_m=p[:, 4].copy(),
        element_section=sec_idx.astype(int),
        section_names=names,
        lumped_node=np.asarray([_node_at(node_x, x) for x in lumped["x"]], dtype=int),
        lumped_mass_kg=np.asarray(lumped["mass"], dtype=float),
        lumped_names=lumped["names"],
        payload_node=np.asarray([_node_at(node_x, x) for x in payloads["x"]], dtype=int),
        payload_x_m=np.asarray(payloads["x"], dtype=float),
        payload_mass_kg=np.asarray(payloads["mass"], dtype=float),
        payload_lateral_N_m=np.asarray(payloads["lateral"], dtype=float),
        payload_axial_N_m=np.asarray(payloads["axial"], dtype=float),
        payload_names=payloads["names"],
    )


def _read_sections(
    sections: list | tuple,
) -> tuple[list[float], list[float], list[tuple[float, ...]], list[str]]:
    """Start and end stations, properties ``(EI, EA, GJ, m', m' r^2)`` and names of the
    sections, checked to be contiguous from x = 0."""
    starts, ends, props, names = [], [], [], []
    x_prev = 0.0
    for i, sec in enumerate(sections):
        x0, x1, prop = _read_section(sec, i, x_prev)
        starts.append(x0)
        ends.append(x1)
        props.append(prop)
        names.append(str(sec.get("name", f"section_{i}")))
        x_prev = x1
    return starts, ends, props, names


def _read_section(
    sec: dict, i: int, x_prev: float
) -> tuple[float, float, tuple[float, float, float, float, float]]:
    """One section: its stations (starting at ``x_prev``, the previous section's end) and its
    properties, EA and GJ defaulting to those of a thin-walled tube."""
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
    return x0, x1, (ei, ea, gj, mpl, mpl * r**2)


def _station(entry: Any, where: str, length: float) -> float:
    """The ``x_m`` of a lumped mass or payload, on the vehicle (clipped to [0, length])."""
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


def _read_lumped_masses(lumped: list, length: float) -> dict[str, list]:
    """Stations ``x``, masses ``mass`` and ``names`` of the lumped masses."""
    out: dict[str, list] = {"x": [], "mass": [], "names": []}
    for i, lm in enumerate(lumped):
        w = f"structure.lumped_masses[{i}]"
        out["x"].append(_station(lm, w, length))
        out["mass"].append(
            checked_number(
                f"{w}.mass_kg",
                required_key(lm, "mass_kg", w, "give the mass in kg"),
                "give the mass in kg",
            )
        )
        out["names"].append(str(lm.get("name", f"lumped_{i}")))
    return out


def _read_payloads(payloads: list, length: float) -> dict[str, list]:
    """Stations ``x``, masses ``mass``, ``lateral`` and ``axial`` spring stiffnesses (the axial
    one defaulting to the lateral) and ``names`` of the payloads."""
    out: dict[str, list] = {"x": [], "mass": [], "lateral": [], "axial": [], "names": []}
    for i, pl in enumerate(payloads):
        w = f"structure.payloads[{i}]"
        out["x"].append(_station(pl, w, length))
        out["mass"].append(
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
        out["lateral"].append(kl)
        out["axial"].append(ka)
        out["names"].append(str(pl.get("name", f"payload_{i}")))
    return out


def _grid(starts: list[float], ends: list[float], stations: np.ndarray, epm: float) -> np.ndarray:
    """Node stations: break points at section ends and ``stations``, uniform elements of at
    most ``1 / epm`` in between."""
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
    return np.asarray(xs)


def _node_at(node_x: np.ndarray, x: float) -> int:
    return int(np.argmin(np.abs(node_x - x)))


# --------------------------------------------------------------------------------------------
# Assembly
# --------------------------------------------------------------------------------------------


def hermite_matrices(le: float, ei: float, mpl: float) -> tuple[np.ndarray, np.ndarray]:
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


BAR_K = np.array([[1.0, -1.0], [-1.0, 1.0]])
_BAR_M = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
PITCH_SIGN = np.array([1.0, -1.0, 1.0, -1.0])  # (uz, ry) -> (w, w') with w' = -ry


def dof_map(model: BeamModel) -> dict[str, np.ndarray]:
    """Global dof numbers: ``beam`` (n_nodes, 6) in ux..rz order, ``payload`` (n_payloads, 3)."""
    return dof_layout(model.n_nodes, model.n_payloads)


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
    n = model.n_dof
    K_ext = np.zeros((n, n))
    K_int = np.zeros((n, n))
    M = np.zeros((n, n))
    _add_beam_elements(K_ext, M, model, dm["beam"])
    _add_lumped_masses(M, model, dm["beam"])
    _add_payloads(K_int, M, model, dm)
    return K_ext + K_int, M, K_ext, K_int, dm


def _add_beam_elements(
    K_ext: np.ndarray, M: np.ndarray, model: BeamModel, beam: np.ndarray
) -> None:
    """Add each element's bending (yaw and pitch), axial bar and torsion matrices, in place."""
    le_all = np.diff(model.node_x_m)
    for e, le in enumerate(le_all):
        a, b = beam[e], beam[e + 1]
        kb, mb = hermite_matrices(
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
        K_ext[np.ix_(ax, ax)] += model.element_EA_N[e] / le * BAR_K
        M[np.ix_(ax, ax)] += model.element_mass_per_length_kg_m[e] * le * _BAR_M
        tor = np.array([a[3], b[3]])
        K_ext[np.ix_(tor, tor)] += model.element_GJ_Nm2[e] / le * BAR_K
        M[np.ix_(tor, tor)] += model.element_polar_inertia_kg_m[e] * le * _BAR_M


def _add_lumped_masses(M: np.ndarray, model: BeamModel, beam: np.ndarray) -> None:
    """Add the lumped masses on the translations of their beam nodes, in place."""
    if model.lumped_node.size:
        t = beam[model.lumped_node, :3]  # (n_lumped, 3)
        np.add.at(M, (t.ravel(), t.ravel()), np.repeat(model.lumped_mass_kg, 3))


def _add_payloads(
    K_int: np.ndarray, M: np.ndarray, model: BeamModel, dm: dict[str, np.ndarray]
) -> None:
    """Add each payload's mass and its springs (axial, lateral, lateral) to its beam node,
    in place."""
    beam = dm["beam"]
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
