"""Import free-free modes from an FE code into the workflow's
:class:`~scripts.structure.modal_data.FEModes`.

Two sources (the vehicle file's ``structure.source``; the full description, with examples, is
``docs/fe_import.md``):

``nastran_punch``
    Nastran SOL 103 eigenvectors punched with ``DISPLACEMENT(PUNCH) = ALL`` (real format), the
    grid positions from the ``GRID`` cards of the bulk data, and optionally the generalized
    masses from the ``REAL EIGENVALUES`` table of the ``.f06`` (readers and the layouts they
    read: :mod:`scripts.structure.nastran_files`).

``neutral``
    An HDF5 file with the beam stations, 6-dof shapes, frequencies and modal masses, each
    dataset with a ``units`` attribute (:mod:`scripts.structure.neutral_file`).

What the import does (the same as the stick model, so an imported model runs the same DAG):
rigid-body modes are found by ``rigid_tolerance_hz`` and their number is checked; shapes are
converted to SI and renormalised to unit modal mass with the generalized masses of the file;
degenerate pairs (frequencies agreeing to ``degenerate_rtol``) are rotated to plane-pure pitch /
yaw modes; each mode is classified (axial, torsion, bending pitch/yaw) by its kinetic-energy
split and named ``m<FE mode number>_<plane or kind>``. The classification weights are a lumped
approximation of the mass (tributary length of each beam grid, ``classification_radius_m``
squared on the torsion rotation, or the neutral file's ``node_mass``): an FE result file carries
no mass matrix. Grid positions and punched displacements in local coordinate systems (GRID CP
and CD) are converted to the basic system. The external strain-energy fraction of the selection
criterion comes from the ``.f06`` element strain energies (``strain_energy_f06`` with
``internal_elements``), the neutral file's ``strain_energy_external_fraction``, or from
``internal_springs`` (translational
springs, N/m, of the internal structure: ``1 - sum k du^2 / omega^2`` for a unit-mass mode,
exact), or is 1 (everything external).

Surface grids (``structure.surface_grids`` of a Nastran model: grid ids and ``THRU`` ranges as
in a case-control SET, or ``off_axis``; the neutral file's ``surface_xyz``/``surface_shapes``):
grids of a shell skin that are neither beam nodes nor internal points. Their 3 translations per
mode (CD resolved to the basic system) follow the beam shapes through the import: the same
unit-mass scaling, plane-pure rotation of degenerate pairs and sign (the transform that
:func:`~scripts.structure.mode_classification.finish_modes` returns), and the same selection later.
They take no part in the classification (an FE result carries no mass for them). The rbf mapping
uses them with ``mapping.points: fe_grids`` (docs/mode_mapping.md).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from scripts.structure.modal_data import N_RIGID, FEModes, dof_layout, mode_ids
from scripts.structure.mode_classification import finish_modes, group_masks
from scripts.structure.nastran_files import (
    PunchModes,
    read_bulk_grids,
    read_f06_eigenvalues,
    read_f06_strain_energy,
    read_grids,
    read_punch,
    write_punch,
)
from scripts.structure.neutral_file import read_neutral, write_neutral
from scripts.structure.structure_config import (
    LENGTH_UNITS,
    MASS_UNITS,
    checked_number,
    rigid_tolerance_of,
    structure_source,
    unit_factor,
)

ROOT = Path(__file__).resolve().parents[2]
LENGTH_TOLERANCE = 0.10  # relative mismatch of the imported length and the geometry's
_AXIS_TOL = 1e-6  # off-axis tolerance of beam grids, relative to the beam length


# --------------------------------------------------------------------------------------------
# Paths
# --------------------------------------------------------------------------------------------


def resolve_path(path: str | Path, field: str) -> Path:
    """An input file named in the vehicle file: absolute, relative to the working directory,
    or else relative to the workflow directory (as ``config.vehicle``).

    Raises
    ------
    ValueError
        One line naming ``field`` when the file exists in neither place.
    """
    p = Path(str(path))
    if p.is_absolute():
        if p.exists():
            return p
    elif p.exists():
        return p
    elif (ROOT / p).exists():
        return ROOT / p
    raise ValueError(
        f"{field} = {str(path)!r}: file not found (relative paths are taken from the working "
        f"directory, then from {ROOT}); give the path of the file"
    )


def source_files(structure: dict) -> list[str]:
    """The files an imported model is read from (empty for ``source: beam``), resolved.

    Used by the ``fe_modes`` rule as its input, so a changed file reruns the structure stage.
    """
    src = structure_source(structure)
    if src == "beam":
        return []
    keys = (
        ["path", "grids", "eigenvalues_f06", "strain_energy_f06"]
        if src == "nastran_punch"
        else ["path"]
    )
    return [
        str(resolve_path(structure[k], f"structure.{k}"))
        for k in keys
        if structure.get(k) is not None
    ]


# --------------------------------------------------------------------------------------------
# Import
# --------------------------------------------------------------------------------------------


def geometry_length_m(geometry: dict | None) -> float | None:
    """Length of the vehicle's aerodynamic body (last ``x_end_m`` of its segments)."""
    try:
        return float(geometry["segments"][-1]["x_end_m"])  # type: ignore[index]
    except (TypeError, KeyError, IndexError, ValueError):
        return None


def _raw_nastran(structure: dict) -> dict[str, Any]:
    """Punch + grids (+ f06) in SI, unnormalised: the same keys as :func:`read_neutral`."""
    lf, mf = _nastran_units(structure)
    if structure.get("grids") is None:
        raise ValueError(
            "structure.grids is missing: give the bulk-data file with the GRID cards of the "
            "punched grids"
        )
    pch = read_punch(resolve_path(structure["path"], "structure.path"))
    bulk = read_bulk_grids(resolve_path(structure["grids"], "structure.grids"))
    missing = [int(g) for g in pch.grid_id if int(g) not in bulk.xyz]
    if missing:
        raise ValueError(
            f"structure.grids = {structure['grids']!r}: no GRID card for punched grids "
            f"{missing[:5]}; give the bulk-data file of the same model"
        )
    xyz = np.stack([bulk.xyz[int(g)] for g in pch.grid_id]) * lf
    # the punch gives each grid's displacements in its CD system: to the basic system
    shapes = bulk.displacements_to_basic(pch.grid_id, pch.shapes)
    shapes[..., :3] *= lf
    mu = _punch_generalized_masses(structure, pch)
    freq = np.sign(pch.eigenvalue) * np.sqrt(np.abs(pch.eigenvalue)) / (2 * np.pi)
    is_int = _internal_grid_mask(structure, pch)
    is_surf = surface_grid_mask(structure, pch.grid_id, xyz, is_int)
    beam = ~is_int & ~is_surf
    out = {
        "node_xyz_m": xyz[beam],
        "node_id": pch.grid_id[beam],
        "frequency_hz": freq,
        "shapes": shapes[:, beam],
        "modal_mass": mu * mf * lf**2,
        "mode_number": pch.mode_number,
    }
    if is_int.any():
        out["internal_x_m"] = xyz[is_int, 0]
        out["internal_id"] = pch.grid_id[is_int]
        out["internal_shapes"] = shapes[:, is_int, :3]
    if is_surf.any():
        out["surface_xyz_m"] = xyz[is_surf]
        out["surface_id"] = pch.grid_id[is_surf]
        out["surface_shapes"] = shapes[:, is_surf, :3]
    return out


SURFACE_RULES = ("off_axis",)
_THRU = re.compile(r"^\s*(\d+)(?:\s+THRU\s+(\d+)(?:\s+BY\s+(\d+))?)?\s*$", re.IGNORECASE)


def _grid_set_item(item: Any, spec: Any) -> tuple[int, int, int]:
    """One item of ``structure.surface_grids``: a grid id or ``'a THRU b [BY n]'`` (Nastran's
    SET syntax) as (first, last, step)."""
    if isinstance(item, (int, np.integer)) and not isinstance(item, bool):
        return int(item), int(item), 1
    m = _THRU.match(item) if isinstance(item, str) else None
    if m is None or (m.group(2) is not None and int(m.group(2)) < int(m.group(1))):
        raise ValueError(
            f"structure.surface_grids = {spec!r}: item {item!r} is not a grid id or "
            "'<first> THRU <last> [BY <step>]' with first <= last; give grid ids and ranges as "
            "in a Nastran SET, or off_axis"
        )
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) else lo
    step = int(m.group(3)) if m.group(3) else 1
    if step < 1:
        raise ValueError(f"structure.surface_grids: {item!r} has BY {step}; give a step >= 1")
    return lo, hi, step


def surface_grid_mask(
    structure: dict, grid_id: np.ndarray, xyz_m: np.ndarray, is_internal: np.ndarray
) -> np.ndarray:
    """Which punched grids are ``structure.surface_grids`` (the skin grids whose translations
    the rbf mapping may use), checked.

    ``surface_grids`` is a list of grid ids and ``'<first> THRU <last> [BY <step>]'`` ranges (as
    a case-control SET; ids of a range that are not punched are skipped, a range with none is an
    error), or ``off_axis``: every punched grid that is not an internal grid and lies off the x
    axis (by the beam grids' axis tolerance). Absent or empty: none."""
    spec = structure.get("surface_grids")
    grid_id = np.asarray(grid_id, dtype=int)
    mask = np.zeros(grid_id.size, dtype=bool)
    if spec is None or (isinstance(spec, (list, tuple)) and not spec):
        return mask
    if isinstance(spec, str) and spec.strip().lower() in SURFACE_RULES:
        x = xyz_m[:, 0]
        length = float(np.ptp(x)) if x.size else 0.0
        mask = (np.hypot(xyz_m[:, 1], xyz_m[:, 2]) > _AXIS_TOL * length) & ~is_internal
    else:
        items = list(spec) if isinstance(spec, (list, tuple)) else [spec]
        for item in items:
            lo, hi, step = _grid_set_item(item, spec)
            sel = (grid_id >= lo) & (grid_id <= hi) & ((grid_id - lo) % step == 0)
            if not sel.any():
                raise ValueError(
                    f"structure.surface_grids: {item!r} selects no punched grid; give ids of "
                    "grids in the punch (DISPLACEMENT(PUNCH) of a SET that holds them)"
                )
            mask |= sel
        both = grid_id[mask & is_internal]
        if both.size:
            raise ValueError(
                f"structure.surface_grids: grids {both[:5].tolist()} are also internal_grids; a "
                "grid is a surface grid or an internal point, remove it from one of the lists"
            )
    if mask.sum() < 4:
        raise ValueError(
            f"structure.surface_grids = {spec!r}: {int(mask.sum())} punched grids selected; the "
            "rbf mapping needs at least 4 surface grids not in one plane, give the skin grids"
        )
    return mask


def _nastran_units(structure: dict) -> tuple[float, float]:
    """Length and mass factors to SI of ``structure.units`` (a Nastran file carries none)."""
    units = structure.get("units")
    if not isinstance(units, dict) or "length" not in units or "mass" not in units:
        raise ValueError(
            f"structure.units = {units!r}: give the FE model's units, e.g. "
            "{length: m, mass: kg} (or {length: mm, mass: t}); Nastran files carry none"
        )
    lf = unit_factor(LENGTH_UNITS, units["length"], "structure.units.length")
    mf = unit_factor(MASS_UNITS, units["mass"], "structure.units.mass")
    return lf, mf


def _punch_generalized_masses(structure: dict, pch: PunchModes) -> np.ndarray:
    """Generalized masses of the punched modes, in the model's units: from the ``.f06``
    eigenvalue table, 1 (``generalized_mass: mass``, EIGRL NORM = MASS) or one value per mode."""
    gm = structure.get("generalized_mass", "mass")
    if structure.get("eigenvalues_f06") is not None:
        table = read_f06_eigenvalues(
            resolve_path(structure["eigenvalues_f06"], "structure.eigenvalues_f06")
        )
        absent = [int(n) for n in pch.mode_number if int(n) not in table]
        if absent:
            raise ValueError(
                f"structure.eigenvalues_f06 = {structure['eigenvalues_f06']!r}: modes "
                f"{absent[:5]} of the punch are not in its eigenvalue table; give the .f06 of "
                "the same run"
            )
        return np.asarray([table[int(n)][1] for n in pch.mode_number])
    if gm == "mass":
        return np.ones(pch.mode_number.size)  # EIGRL NORM = MASS (the default)
    if isinstance(gm, (list, tuple)) and len(gm) == pch.mode_number.size:
        return np.asarray(
            [
                checked_number(f"structure.generalized_mass[{i}]", v, "give it")
                for i, v in enumerate(gm)
            ]
        )
    raise ValueError(
        f"structure.generalized_mass = {gm!r}: use 'mass' (EIGRL NORM = MASS) or one value "
        f"per punched mode ({pch.mode_number.size}), or give structure.eigenvalues_f06"
    )


def _internal_grid_mask(structure: dict, pch: PunchModes) -> np.ndarray:
    """Which punched grids are ``internal_grids`` (payloads, not beam nodes), checked."""
    internal = [int(g) for g in (structure.get("internal_grids") or [])]
    unknown = [g for g in internal if g not in set(pch.grid_id.tolist())]
    if unknown:
        raise ValueError(
            f"structure.internal_grids = {internal!r}: grids {unknown} are not in the punch; "
            "list punched grid ids"
        )
    return np.isin(pch.grid_id, internal)


def import_fe_modes(
    structure: dict, geometry: dict | None = None, rigid_tolerance_hz: float = 0.05
) -> FEModes:
    """Free-free modes from an FE result file, as
    :func:`scripts.structure.structure.free_free_modes`.

    Parameters
    ----------
    structure : dict
        The vehicle's ``structure:`` with ``source`` (``nastran_punch`` or ``neutral``),
        ``path`` and the keys of docs/fe_import.md (``grids``, ``units``,
        ``eigenvalues_f06``, ``generalized_mass``, ``internal_grids``, ``internal_springs``,
        ``x_offset_m``, ``rigid_modes``, ``degenerate_rtol``, ``classification_radius_m``).
    geometry : dict, optional
        The vehicle's ``geometry:``; the imported beam length must match its length within
        10 % (else the units are wrong).
    rigid_tolerance_hz : float
        Modes below it are rigid-body modes; their number must be ``rigid_modes`` (6).

    Returns
    -------
    FEModes
        Elastic modes in file order (frequency order), unit modal mass, plane-pure pairs,
        ids from the FE mode numbers.

    Raises
    ------
    ValueError
        One line naming the field, the value and the fix.
    """
    src = _checked_import_source(structure)
    raw, xyz = _read_raw(structure, src)
    x_off = float(structure.get("x_offset_m", 0.0) or 0.0)
    x, ids_b, order = _beam_grids(
        structure, geometry, xyz + np.array([x_off, 0.0, 0.0]), raw["node_id"]
    )
    freq_all, rigid, n_rigid_expected = _rigid_body_modes(structure, raw, rigid_tolerance_hz)
    el = ~rigid
    mu = _generalized_masses(structure, raw, el)
    numbers = _mode_numbers(raw, el, n_rigid_expected)
    # elastic modes at unit modal mass, beam grids in increasing x
    shapes = raw["shapes"][:, order][el] / np.sqrt(mu)[:, None, None]
    int_shapes = raw.get("internal_shapes")
    if int_shapes is not None:
        int_shapes = int_shapes[el] / np.sqrt(mu)[:, None, None]
    fin = _classified_modes(structure, raw, x, order, freq_all[el], shapes, int_shapes)
    surface = _surface_modes(raw, el, mu, fin["transform"], x_off)
    freq = fin["freq"]
    omega = 2 * np.pi * freq
    se = _external_strain_energy(structure, raw, el, ids_b, fin, numbers)
    int_x = raw.get("internal_x_m")
    return FEModes(
        beam_x_m=x,
        frequency_hz=freq,
        omega_rad_s=omega,
        mode_id=mode_ids(numbers, fin["kind"], fin["plane"]),
        kind=fin["kind"],
        plane=fin["plane"],
        shapes=fin["shapes"],
        payload_shapes=fin["payload_shapes"],
        payload_x_m=np.zeros(0) if int_x is None else np.asarray(int_x, dtype=float) + x_off,
        modal_mass=np.ones(freq.size),
        strain_energy_external_fraction=se,
        kinetic_energy_fraction=fin["ke"],
        n_rigid=int(rigid.sum()),
        rigid_frequency_hz=freq_all[rigid],
        **surface,
    )


def _surface_modes(
    raw: dict[str, Any], el: np.ndarray, mu: np.ndarray, transform: np.ndarray, x_off: float
) -> dict[str, np.ndarray]:
    """The surface grids' positions (vehicle frame), ids and translations of the elastic modes:
    scaled to unit modal mass and put through the beam shapes' ``transform`` (plane-pure
    rotations and signs: ``phi_out = phi_in @ transform``); empty if the file has none."""
    if raw.get("surface_shapes") is None:
        return {}
    surf = np.asarray(raw["surface_shapes"], dtype=float)[el] / np.sqrt(mu)[:, None, None]
    return {
        "surface_xyz_m": np.asarray(raw["surface_xyz_m"], dtype=float) + [x_off, 0.0, 0.0],
        "surface_id": np.asarray(raw["surface_id"], dtype=np.int64),
        "surface_shapes": np.einsum("ij,igk->jgk", transform, surf),
    }


def _checked_import_source(structure: dict) -> str:
    """The ``source`` of an imported model, with a file and without stick-model keys."""
    src = structure_source(structure)
    if src == "beam":
        raise ValueError("structure.source = 'beam': nothing to import; use free_free_modes")
    if structure.get("path") is None:
        raise ValueError(f"structure.path is missing: give the {src} file to import")
    if structure.get("thrust") is not None:
        raise ValueError(
            f"structure.thrust = {structure['thrust']!r}: thrust softening needs the stick "
            "model (source: beam); remove it, or include the preload in the FE run"
        )
    for key in ("sections", "lumped_masses", "payloads", "elements_per_metre"):
        if structure.get(key):
            raise ValueError(
                f"structure.{key} is given with source {src!r}: the imported file replaces the "
                "stick model; remove it or set source: beam"
            )
    return src


def _read_raw(structure: dict, src: str) -> tuple[dict[str, Any], np.ndarray]:
    """The file's data in SI, unnormalised (:func:`read_neutral` keys), and the (n, 3)
    positions of its beam grids."""
    if src == "nastran_punch":
        raw = _raw_nastran(structure)
        return raw, raw["node_xyz_m"]
    if structure.get("surface_grids"):
        raise ValueError(
            f"structure.surface_grids = {structure['surface_grids']!r} with source neutral: the "
            "neutral file's surface_xyz and surface_shapes are its surface grids; remove the key"
        )
    raw = read_neutral(resolve_path(structure["path"], "structure.path"))
    return raw, np.column_stack([raw["node_x_m"], np.zeros((raw["node_x_m"].size, 2))])


def _beam_grids(
    structure: dict, geometry: dict | None, xyz: np.ndarray, node_id: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stations and ids of the beam grids in increasing x, and the order that sorts them;
    checked to lie on the x axis, apart, and (with ``geometry``) as long as the vehicle."""
    ids_b = np.asarray(node_id, dtype=int)
    order = np.argsort(xyz[:, 0], kind="stable")
    xyz, ids_b = xyz[order], ids_b[order]
    x = xyz[:, 0]
    length = float(x[-1] - x[0]) if x.size else 0.0
    if x.size < 2 or length <= 0:
        raise ValueError(
            f"structure.path = {structure['path']!r}: {x.size} beam grids; a stick model needs "
            "at least 2 grids along x"
        )
    off = np.hypot(xyz[:, 1], xyz[:, 2])
    if np.any(off > _AXIS_TOL * length):
        k = int(np.argmax(off))
        raise ValueError(
            f"structure.internal_grids: grid {ids_b[k]} at (y, z) = ({xyz[k, 1]:g}, "
            f"{xyz[k, 2]:g}) m is off the x axis; list it in internal_grids (a payload), or "
            "in surface_grids (a skin grid), or give a stick model along x"
        )
    dup = np.flatnonzero(np.diff(x) <= 1e-9 * length)
    if dup.size:
        a, b = ids_b[dup[0]], ids_b[dup[0] + 1]
        raise ValueError(
            f"structure.internal_grids: grids {a} and {b} coincide at x = {x[dup[0]]:g} m; "
            "list the one that is not a beam node (e.g. a payload) in internal_grids"
        )
    glen = geometry_length_m(geometry)
    if glen is not None and abs(length - glen) > LENGTH_TOLERANCE * glen:
        unit = (structure.get("units") or {}).get("length", "the file's")
        raise ValueError(
            f"structure.units.length = {unit!r}: the imported beam is {length:.6g} m long but the "
            f"geometry is {glen:g} m (ratio {length / glen:.4g}); give the length unit of the "
            "FE model (m, mm, in, ...)"
        )
    return x, ids_b, order


def _rigid_body_modes(
    structure: dict, raw: dict[str, Any], rigid_tolerance_hz: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """All frequencies, the mask of the rigid-body modes and their expected number
    (``rigid_modes``), checked against each other and for frequency order."""
    freq_all = np.asarray(raw["frequency_hz"], dtype=float)
    n_rigid_expected = int(structure.get("rigid_modes", N_RIGID))
    rigid = freq_all < rigid_tolerance_hz
    n_rigid = int(rigid.sum())
    if n_rigid != n_rigid_expected:
        lowest = ", ".join(f"{f:.4g}" for f in np.sort(freq_all)[: n_rigid_expected + 2])
        raise ValueError(
            f"structure.rigid_tolerance_hz = {rigid_tolerance_hz!r}: {n_rigid} imported modes "
            f"lie below it, expected rigid_modes = {n_rigid_expected} (lowest {lowest} Hz); "
            "adjust the tolerance, or set structure.rigid_modes to the number of rigid-body "
            "modes in the file (0 if it holds elastic modes only)"
        )
    if np.any(np.diff(freq_all) < -1e-9 * np.abs(freq_all[1:])):
        raise ValueError(
            f"structure.path = {structure['path']!r}: modes are not in increasing frequency; "
            "export them in eigenvalue order"
        )
    return freq_all, rigid, n_rigid_expected


def _generalized_masses(structure: dict, raw: dict[str, Any], el: np.ndarray) -> np.ndarray:
    """The generalized masses of the elastic modes ``el``, checked positive."""
    mu = np.asarray(raw["modal_mass"], dtype=float)[el]
    if np.any(~np.isfinite(mu) | (mu <= 0)):
        raise ValueError(
            f"structure.path = {structure['path']!r}: non-positive generalized masses "
            f"{mu[mu <= 0][:3]}; give the generalized masses of the run (eigenvalues_f06 or "
            "generalized_mass)"
        )
    return mu


def _mode_numbers(raw: dict[str, Any], el: np.ndarray, n_rigid_expected: int) -> np.ndarray:
    """FE mode numbers of the elastic modes: the file's, or numbered as an FE code would,
    rigid modes first."""
    numbers = raw["mode_number"]
    if numbers is None:
        numbers = np.arange(el.size) + 1 + (N_RIGID - n_rigid_expected)
    return np.asarray(numbers, dtype=int)[el]


def _classified_modes(
    structure: dict,
    raw: dict[str, Any],
    x: np.ndarray,
    order: np.ndarray,
    freq: np.ndarray,
    shapes: np.ndarray,
    int_shapes: np.ndarray | None,
) -> dict[str, np.ndarray]:
    """:func:`~scripts.structure.mode_classification.finish_modes` of the unit-mass elastic modes,
    as global vectors in the stick model's dof layout with lumped classification weights."""
    n_modes, n_nodes = freq.size, x.size
    n_int = 0 if int_shapes is None else int_shapes.shape[1]
    dm = dof_layout(n_nodes, n_int)
    n_dof = 6 * n_nodes + 3 * n_int
    phi = np.zeros((n_dof, n_modes))
    phi[dm["beam"].ravel()] = shapes.reshape(n_modes, -1).T
    if n_int:
        phi[dm["payload"].ravel()] = int_shapes.reshape(n_modes, -1).T
    w = _classification_weights(structure, raw, x, order, dm)
    masks = group_masks(dm)
    rtol = checked_number(
        "structure.degenerate_rtol",
        structure.get("degenerate_rtol", 1e-4),
        "give the relative frequency agreement of a degenerate pair, e.g. 1e-4",
    )
    return finish_modes(
        phi, (2 * np.pi * freq) ** 2, np.diag(w), masks, dm, orthonormalise=False, cluster_rtol=rtol
    )


def _classification_weights(
    structure: dict, raw: dict[str, Any], x: np.ndarray, order: np.ndarray, dm: dict
) -> np.ndarray:
    """Per-dof weights standing in for the mass matrix (an FE result file carries none): the
    file's ``node_mass`` or the tributary length of each beam grid, times
    ``classification_radius_m`` squared on the torsion rotation, their mean on the internal
    points."""
    n_nodes, n_int = dm["beam"].shape[0], dm["payload"].shape[0]
    node_mass = raw.get("node_mass_kg")
    if node_mass is not None:
        wt = np.asarray(node_mass, dtype=float)[order]
    else:
        wt = np.zeros(n_nodes)
        dx = np.diff(x)
        wt[:-1] += 0.5 * dx
        wt[1:] += 0.5 * dx
    r_cls = checked_number(
        "structure.classification_radius_m",
        structure.get("classification_radius_m", 1.0),
        "give a typical section radius in m",
    )
    w = np.zeros(6 * n_nodes + 3 * n_int)
    b = dm["beam"]
    w[b[:, :3].ravel()] = np.repeat(wt, 3)
    w[b[:, 3]] = wt * r_cls**2
    if n_int:
        w[dm["payload"].ravel()] = float(np.mean(wt))
    return w


def _external_strain_energy(
    structure: dict,
    raw: dict[str, Any],
    el: np.ndarray,
    ids_b: np.ndarray,
    fin: dict[str, np.ndarray],
    numbers: np.ndarray,
) -> np.ndarray:
    """External strain-energy fraction of each mode: the neutral file's, or
    ``1 - sum k du^2 / omega^2`` of the ``internal_springs``, or 1 (everything external)."""
    se = raw.get("strain_energy_external_fraction")
    springs = structure.get("internal_springs") or []
    if structure.get("strain_energy_f06") is not None:
        if springs:
            raise ValueError(
                "structure.internal_springs is given with structure.strain_energy_f06; remove "
                "one of them (the .f06 strain energies include the springs)"
            )
        return _ese_external_fraction(structure, numbers)
    if se is not None:
        if springs:
            raise ValueError(
                "structure.internal_springs is given but the neutral file carries "
                "strain_energy_external_fraction; remove one of them"
            )
        return np.asarray(se, dtype=float)[el]
    if not springs:
        return np.ones(fin["freq"].size)
    freq = fin["freq"]
    e_int = _spring_strain_energy(springs, ids_b, raw.get("internal_id"), fin)
    ratio = e_int / (2 * np.pi * freq) ** 2
    if np.any(ratio > 1.0 + 1e-3):
        j = int(np.argmax(ratio))
        raise ValueError(
            f"structure.internal_springs: the springs would hold {100 * ratio[j]:.4g} % of the "
            f"strain energy of mode {numbers[j]} ({freq[j]:.4g} Hz); check stiffness_N_m (N/m) "
            "and structure.units"
        )
    return 1.0 - np.minimum(ratio, 1.0)


def _ese_external_fraction(structure: dict, numbers: np.ndarray) -> np.ndarray:
    """``1 - sum_internal E_e / E_total`` per elastic mode from the ``.f06`` element strain
    energies (ESE) and ``structure.internal_elements`` (the elements of the internal structure:
    payload adapters, equipment springs)."""
    key = "strain_energy_f06"
    field = f"structure.{key}"
    internal = structure.get("internal_elements")
    if not internal:
        raise ValueError(
            f"structure.internal_elements = {internal!r}: with {field} list the element ids of "
            "the internal structure (payload springs, adapters), e.g. [2001, 2002, 2003]"
        )
    table = read_f06_strain_energy(resolve_path(structure[key], field))
    absent = [int(n) for n in numbers if int(n) not in table]
    if absent:
        raise ValueError(
            f"{field} = {structure[key]!r}: modes {absent[:5]} have no strain-energy table; "
            "give the .f06 of the same run (ESE = ALL)"
        )
    ids = {int(e) for e in internal}
    known = set().union(*(set(table[int(n)][1]) for n in numbers))
    unknown = sorted(ids - known)
    if unknown:
        raise ValueError(
            f"structure.internal_elements: elements {unknown[:5]} are not in the strain-energy "
            f"tables of {structure[key]!r}; list element ids of the model"
        )
    out = np.empty(len(numbers))
    for k, n in enumerate(numbers):
        total, per_element = table[int(n)]
        if not total > 0:
            raise ValueError(
                f"{field}: mode {int(n)} has total strain energy {total!r}; an elastic mode "
                "must have a positive one (rigid modes in the table?)"
            )
        out[k] = 1.0 - sum(per_element.get(e, 0.0) for e in ids) / total
    return out


def _spring_strain_energy(
    springs: list, ids_b: np.ndarray, int_ids: np.ndarray | None, fin: dict[str, np.ndarray]
) -> np.ndarray:
    """``sum k du^2`` of the internal springs for each unit-mass mode of ``fin``."""
    where_id: dict[int, tuple[str, int]] = {int(g): ("beam", k) for k, g in enumerate(ids_b)}
    if int_ids is not None:
        where_id.update({int(g): ("internal", k) for k, g in enumerate(int_ids)})

    def trans(gid: Any, field: str) -> np.ndarray:
        try:
            kind, k = where_id[int(gid)]
        except (KeyError, TypeError, ValueError):
            raise ValueError(
                f"{field} = {gid!r}: no such grid in the imported file; give a grid id of "
                f"the model ({sorted(where_id)[:6]} ...)"
            ) from None
        return fin["shapes"][:, k, :3] if kind == "beam" else fin["payload_shapes"][:, k]

    e_int = np.zeros(fin["freq"].size)
    for i, sp in enumerate(springs):
        wsp = f"structure.internal_springs[{i}]"
        if not isinstance(sp, dict):
            raise ValueError(f"{wsp} = {sp!r}: give {{grid, to_grid, stiffness_N_m}}")
        k3 = sp.get("stiffness_N_m")
        k3 = [k3] * 3 if not isinstance(k3, (list, tuple)) else list(k3)
        if len(k3) != 3:
            raise ValueError(f"{wsp}.stiffness_N_m = {k3!r}: give one value or [kx, ky, kz]")
        kk = np.asarray(
            [
                checked_number(
                    f"{wsp}.stiffness_N_m",
                    v,
                    "give the spring stiffness in N/m",
                    positive=False,
                )
                for v in k3
            ]
        )
        du = trans(sp.get("grid"), f"{wsp}.grid") - trans(sp.get("to_grid"), f"{wsp}.to_grid")
        e_int += np.sum(kk[None, :] * du**2, axis=1)
    return e_int


def check_surface_grids_given(structure: dict) -> None:
    """Parse-time check for ``mapping.points: fe_grids``: the structure has surface grids (a
    ``nastran_punch`` model with ``surface_grids``, or a neutral file with ``surface_xyz``).

    Raises
    ------
    ValueError
        One line naming ``mapping.points``, the structure's source and the fix.
    """
    src = structure_source(structure)
    fix = (
        "give structure.surface_grids of a nastran_punch model (docs/fe_import.md), or use "
        "mapping.points: beam_sections"
    )
    if src == "beam":
        raise ValueError(
            f"mapping.points = 'fe_grids': the stick model (structure.source: beam) has no "
            f"surface grids; {fix}"
        )
    if src == "nastran_punch" and not structure.get("surface_grids"):
        raise ValueError(f"mapping.points = 'fe_grids': structure.surface_grids is not set; {fix}")
    if src == "neutral":
        import h5py

        path = resolve_path(structure["path"], "structure.path")
        with h5py.File(path, "r", locking=False) as f:
            if "surface_xyz" not in f:
                raise ValueError(
                    f"mapping.points = 'fe_grids': the neutral file {path.name} has no "
                    "surface_xyz / surface_shapes; add them (write_neutral(surface_xyz=..., "
                    "surface_shapes=...)) or use mapping.points: beam_sections"
                )


def check_against_geometry(structure: dict, geometry: dict | None) -> None:
    """Parse-time check of an imported model against the vehicle geometry (units, length)."""
    if structure_source(structure) != "beam":
        import_fe_modes(
            structure, geometry=geometry, rigid_tolerance_hz=rigid_tolerance_of(structure)
        )


__all__ = [
    "LENGTH_UNITS",
    "MASS_UNITS",
    "PunchModes",
    "check_against_geometry",
    "check_surface_grids_given",
    "import_fe_modes",
    "read_f06_eigenvalues",
    "read_f06_strain_energy",
    "read_grids",
    "read_neutral",
    "read_punch",
    "resolve_path",
    "source_files",
    "surface_grid_mask",
    "write_neutral",
    "write_punch",
]
