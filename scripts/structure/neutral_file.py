"""The neutral modal file of an FE import (``structure.source: neutral``,
:mod:`scripts.structure.fe_import`).

An HDF5 file with the beam stations, 6-dof shapes, frequencies and modal masses, each
dataset with a ``units`` attribute (written by :func:`write_neutral`; layout in
docs/fe_import.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from scripts.structure.modal_data import DOF_NAMES
from scripts.structure.structure_config import LENGTH_UNITS, MASS_UNITS, unit_factor

NEUTRAL_FORMAT = "lv-aeroelastic-neutral-modes"
NEUTRAL_VERSION = 1


def write_neutral(
    path: str | Path,
    node_x: np.ndarray,
    frequency_hz: np.ndarray,
    shapes: np.ndarray,
    modal_mass: np.ndarray,
    *,
    length_unit: str = "m",
    mass_unit: str = "kg",
    mode_number: np.ndarray | None = None,
    node_id: np.ndarray | None = None,
    node_mass: np.ndarray | None = None,
    internal_x: np.ndarray | None = None,
    internal_id: np.ndarray | None = None,
    internal_shapes: np.ndarray | None = None,
    strain_energy_external_fraction: np.ndarray | None = None,
    surface_xyz: np.ndarray | None = None,
    surface_id: np.ndarray | None = None,
    surface_shapes: np.ndarray | None = None,
) -> None:
    """Write a neutral modal file (layout in docs/fe_import.md).

    Shapes are translations in ``length_unit`` and rotations in rad per unit modal
    coordinate; ``modal_mass`` is ``phi^T M phi`` in ``mass_unit length_unit^2``. Optional
    surface grids (a shell's skin): positions ``surface_xyz`` (n, 3) and translations
    ``surface_shapes`` (n_modes, n, 3) in ``length_unit``, global rectangular components.
    """
    import h5py

    def ds(f, name, value, units):
        if value is not None:
            f.create_dataset(name, data=np.asarray(value)).attrs["units"] = units

    with h5py.File(path, "w", locking=False) as f:
        f.attrs["format"] = NEUTRAL_FORMAT
        f.attrs["format_version"] = NEUTRAL_VERSION
        f.attrs["dof_order"] = " ".join(DOF_NAMES)
        ds(f, "node_x", node_x, length_unit)
        ds(f, "frequency", frequency_hz, "Hz")
        ds(f, "shapes", shapes, length_unit)
        ds(f, "modal_mass", modal_mass, f"{mass_unit} {length_unit}^2")
        ds(f, "mode_number", mode_number, "1")
        ds(f, "node_id", node_id, "1")
        ds(f, "node_mass", node_mass, mass_unit)
        ds(f, "internal_x", internal_x, length_unit)
        ds(f, "internal_id", internal_id, "1")
        ds(f, "internal_shapes", internal_shapes, length_unit)
        ds(f, "strain_energy_external_fraction", strain_energy_external_fraction, "1")
        ds(f, "surface_xyz", surface_xyz, length_unit)
        ds(f, "surface_id", surface_id, "1")
        ds(f, "surface_shapes", surface_shapes, length_unit)


def read_neutral(path: str | Path) -> dict[str, Any]:
    """Read a neutral modal file and convert it to SI.

    Returns
    -------
    dict
        ``node_x_m``, ``node_id``, ``frequency_hz``, ``shapes`` (m, rad), ``modal_mass``
        (kg m^2), ``mode_number`` (or None), optional ``node_mass_kg``, ``internal_x_m``,
        ``internal_id``, ``internal_shapes`` (m), ``strain_energy_external_fraction``,
        ``surface_xyz_m``, ``surface_id``, ``surface_shapes`` (m).

    Raises
    ------
    ValueError
        One line naming the file, the dataset, the value and the fix: wrong format, missing
        dataset, missing or unknown units, wrong shape (missing dofs).
    """
    from scripts.common.h5io import open_input

    path = Path(path)
    name = path.name
    with open_input(path, "structure.path", "a neutral modal file (docs/fe_import.md)") as f:
        if f.attrs.get("format") != NEUTRAL_FORMAT:
            raise ValueError(
                f"{name}: attribute format = {f.attrs.get('format')!r}, expected "
                f"{NEUTRAL_FORMAT!r}; write the file with scripts.structure.fe_import.write_neutral"
            )
        out = _modes_in_si(f, name)
        n_modes, n_nodes = out["frequency_hz"].size, out["node_x_m"].size
        out.update(_node_data(f, name, n_nodes))
        out.update(_internal_points(f, name, n_modes, n_nodes))
        out.update(_surface_grids(f, name, n_modes))
        se, _ = _dataset(f, name, "strain_energy_external_fraction", required=False)
        if se is not None:
            if se.shape != (n_modes,) or np.any((se < -1e-9) | (se > 1 + 1e-9)):
                raise ValueError(
                    f"{name}: strain_energy_external_fraction must hold {n_modes} fractions "
                    "in [0, 1]"
                )
            out["strain_energy_external_fraction"] = se.astype(float)
    return out


def _dataset(f: Any, name: str, key: str, required: bool = True) -> tuple[Any, Any]:
    """Values and ``units`` of dataset ``key``, or ``(None, None)`` for an absent optional one."""
    if key not in f:
        if required:
            raise ValueError(f"{name}: dataset {key} is missing; add it (docs/fe_import.md)")
        return None, None
    d = f[key]
    u = d.attrs.get("units")
    u = u.decode() if isinstance(u, bytes) else u
    if u is None:
        raise ValueError(f"{name}: dataset {key} has no units attribute; add units (e.g. 'm')")
    return np.asarray(d[()]), str(u)


def _modes_in_si(f: Any, name: str) -> dict[str, Any]:
    """The required datasets, checked and in SI: ``frequency_hz``, ``node_x_m``, ``shapes``
    (m, rad), ``modal_mass`` (kg m^2)."""
    x, ux = _dataset(f, name, "node_x")
    fr, uf = _dataset(f, name, "frequency")
    sh, us = _dataset(f, name, "shapes")
    mm, um = _dataset(f, name, "modal_mass")
    out: dict[str, Any] = {}
    lx = unit_factor(LENGTH_UNITS, ux, f"{name}: node_x units")
    ls = unit_factor(LENGTH_UNITS, us, f"{name}: shapes units")
    if uf == "Hz":
        out["frequency_hz"] = fr.astype(float)
    elif uf == "rad/s":
        out["frequency_hz"] = fr.astype(float) / (2 * np.pi)
    else:
        raise ValueError(f"{name}: frequency units = {uf!r}: use 'Hz' or 'rad/s'")
    parts = um.replace("^2", "").split()
    if len(parts) != 2 or not um.endswith("^2"):
        raise ValueError(
            f"{name}: modal_mass units = {um!r}: give '<mass> <length>^2', e.g. 'kg m^2'"
        )
    mf = unit_factor(MASS_UNITS, parts[0], f"{name}: modal_mass mass unit")
    lm = unit_factor(LENGTH_UNITS, parts[1], f"{name}: modal_mass length unit")
    n_modes, n_nodes = fr.size, x.size
    if sh.shape != (n_modes, n_nodes, 6):
        raise ValueError(
            f"{name}: shapes has shape {sh.shape}, expected (n_modes, n_nodes, 6) = "
            f"({n_modes}, {n_nodes}, 6) (missing dofs?); give ux uy uz rx ry rz of every node"
        )
    if mm.shape != (n_modes,):
        raise ValueError(f"{name}: modal_mass has shape {mm.shape}, expected ({n_modes},)")
    shapes = sh.astype(float).copy()
    shapes[..., :3] *= ls
    out["node_x_m"] = x.astype(float) * lx
    out["shapes"] = shapes
    out["modal_mass"] = mm.astype(float) * mf * lm**2
    return out


def _node_data(f: Any, name: str, n_nodes: int) -> dict[str, Any]:
    """``mode_number`` (or None), ``node_id`` (default 1..n_nodes), optional ``node_mass_kg``."""
    out: dict[str, Any] = {}
    num, _ = _dataset(f, name, "mode_number", required=False)
    out["mode_number"] = None if num is None else num.astype(int)
    nid, _ = _dataset(f, name, "node_id", required=False)
    out["node_id"] = np.arange(1, n_nodes + 1) if nid is None else nid.astype(int)
    nm, unm = _dataset(f, name, "node_mass", required=False)
    if nm is not None:
        out["node_mass_kg"] = nm.astype(float) * unit_factor(MASS_UNITS, unm, f"{name}: node_mass")
    return out


def _internal_points(f: Any, name: str, n_modes: int, n_nodes: int) -> dict[str, Any]:
    """``internal_x_m``, ``internal_shapes`` (m) and ``internal_id`` (default after the node
    ids), if the file has internal points."""
    ix, uix = _dataset(f, name, "internal_x", required=False)
    if ix is None:
        return {}
    ish, uis = _dataset(f, name, "internal_shapes")
    if ish.shape != (n_modes, ix.size, 3):
        raise ValueError(
            f"{name}: internal_shapes has shape {ish.shape}, expected "
            f"({n_modes}, {ix.size}, 3); give ux uy uz of every internal point"
        )
    iid, _ = _dataset(f, name, "internal_id", required=False)
    return {
        "internal_x_m": ix.astype(float) * unit_factor(LENGTH_UNITS, uix, f"{name}: internal_x"),
        "internal_shapes": ish.astype(float)
        * unit_factor(LENGTH_UNITS, uis, f"{name}: internal_shapes"),
        "internal_id": n_nodes + 1 + np.arange(ix.size) if iid is None else iid.astype(int),
    }


def _surface_grids(f: Any, name: str, n_modes: int) -> dict[str, Any]:
    """``surface_xyz_m`` (n, 3), ``surface_shapes`` (n_modes, n, 3) in m and ``surface_id``
    (default 1..n), if the file has surface grids."""
    xyz, uxyz = _dataset(f, name, "surface_xyz", required=False)
    if xyz is None:
        return {}
    sh, ush = _dataset(f, name, "surface_shapes")
    if xyz.ndim != 2 or xyz.shape[1] != 3 or sh.shape != (n_modes, xyz.shape[0], 3):
        raise ValueError(
            f"{name}: surface_xyz has shape {xyz.shape} and surface_shapes {sh.shape}, expected "
            f"(n, 3) and ({n_modes}, n, 3); give x y z and ux uy uz of every surface grid"
        )
    sid, _ = _dataset(f, name, "surface_id", required=False)
    return {
        "surface_xyz_m": xyz.astype(float)
        * unit_factor(LENGTH_UNITS, uxyz, f"{name}: surface_xyz"),
        "surface_shapes": sh.astype(float)
        * unit_factor(LENGTH_UNITS, ush, f"{name}: surface_shapes"),
        "surface_id": np.arange(1, xyz.shape[0] + 1) if sid is None else sid.astype(int),
    }
