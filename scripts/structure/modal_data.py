"""The FE-mode data model: free-free elastic modes of the stick model or of an FE import.

Each beam node carries 6 dof in the order ``ux, uy, uz, rx, ry, rz`` (the frame of
:mod:`scripts.structure.beam_model`); payloads (internal points) carry 3 translations.

An imported FE model may also carry *surface grids* (``structure.surface_grids``: a shell's skin
grids, docs/fe_import.md): their 3 translations per mode in the vehicle frame, with the same
mode selection, signs, plane-pure rotation and normalisation as the beam shapes. The radial
basis function mapping can use them (``mapping.points: fe_grids``, docs/mode_mapping.md).

Modes are normalised to unit modal mass (``phi^T M phi = 1 kg m^2``), so translations are metres
and rotations radians per unit modal coordinate. Mode ids follow Nastran's numbering: the 1-based
index in the full eigenvalue list including the 6 rigid-body modes, e.g. ``m07_pitch``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

DOF_NAMES: tuple[str, ...] = ("ux", "uy", "uz", "rx", "ry", "rz")
KE_GROUPS: tuple[str, ...] = ("axial", "torsion", "pitch", "yaw")
N_RIGID = 6


def dof_layout(n_nodes: int, n_points: int) -> dict[str, np.ndarray]:
    """Global dof numbers of a mode vector: ``beam`` (n_nodes, 6) in ux..rz order, then
    ``payload`` (n_points, 3), the translations of the payloads (internal points)."""
    beam = np.arange(6 * n_nodes).reshape(n_nodes, 6)
    payload = 6 * n_nodes + np.arange(3 * n_points).reshape(n_points, 3)
    return {"beam": beam, "payload": payload}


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
    surface_xyz_m : ndarray, shape (n_surface, 3)
        Surface grids of an imported model (``structure.surface_grids``), vehicle frame; empty
        (0, 3) for a stick model.
    surface_id : ndarray of int, shape (n_surface,)
        Their FE grid ids.
    surface_shapes : ndarray, shape (n_modes, n_surface, 3)
        Their translations (m per unit modal coordinate).
    """

    STEP: ClassVar[str] = "fe_modes"
    NOT_PER_MODE: ClassVar[tuple[str, ...]] = (
        "beam_x_m",
        "payload_x_m",
        "n_rigid",
        "rigid_frequency_hz",
        "surface_xyz_m",
        "surface_id",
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
    surface_xyz_m: np.ndarray | None = None
    surface_id: np.ndarray | None = None
    surface_shapes: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.surface_xyz_m is None:
            self.surface_xyz_m = np.zeros((0, 3))
        n_s = int(np.shape(self.surface_xyz_m)[0])
        if self.surface_id is None:
            self.surface_id = np.arange(1, n_s + 1)
        if self.surface_shapes is None:
            self.surface_shapes = np.zeros((int(np.size(self.frequency_hz)), n_s, 3))
        if self.frequency_unloaded_hz is None:
            self.frequency_unloaded_hz = np.asarray(self.frequency_hz, dtype=float).copy()
        if self.frequency_softened_hz is None:
            self.frequency_softened_hz = np.full(np.shape(self.frequency_hz), np.nan)

    @property
    def n_modes(self) -> int:
        return int(self.frequency_hz.size)

    @property
    def n_surface(self) -> int:
        """Number of surface grids (0 for a stick model)."""
        return int(np.shape(self.surface_xyz_m)[0])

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
        """Write to ``path`` with :func:`scripts.common.h5io.write_h5` (step ``STEP``)."""
        from scripts.common.h5io import write_h5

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
        if self.n_surface:  # a stick model's files keep their layout (no empty datasets)
            datasets["surface_xyz_m"] = (self.surface_xyz_m, "m")
            datasets["surface_id"] = (np.asarray(self.surface_id, dtype=np.int64), "1")
            datasets["surface_shapes"] = (self.surface_shapes, "m")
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
        from scripts.common.h5io import read_h5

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
            surface_xyz_m=_optional(d, "surface_xyz_m", float),
            surface_id=_optional(d, "surface_id", np.int64),
            surface_shapes=_optional(d, "surface_shapes", float),
        )


def _optional(d: dict, name: str, dtype) -> np.ndarray | None:
    return np.asarray(d[name], dtype=dtype) if name in d else None


@dataclass
class Modes(FEModes):
    """The selected subset of :class:`FEModes` written to modes.h5 (step ``select_modes``)."""

    STEP: ClassVar[str] = "select_modes"


def mode_ids(numbers: np.ndarray, kind: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Readable, stable mode ids ``m<FE number>_<plane or kind>``, e.g. ``m07_pitch``.

    ``numbers`` is the mode's 1-based index in the full FE list (rigid-body modes included,
    as an FE code numbers them), so an id never depends on the selection.
    """
    label = np.where(np.asarray(plane) == "", np.asarray(kind), np.asarray(plane))
    return np.array([f"m{int(i):02d}_{lab}" for i, lab in zip(numbers, label, strict=True)])
