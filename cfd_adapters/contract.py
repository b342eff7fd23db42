"""The CFD adapter contract: what every back-end receives and returns.

An adapter sees a surface mesh, a flight condition and, for unsteady runs, a prescribed
surface motion. It knows nothing of structural modes, GAF matrices or flutter: the workflow
turns modes into motions and pressures into generalized forces.

Frame (SU2's 3-D one): x along the axis from the nose to the base, z such that the angle of
attack turns the flow in the x-z plane (pitch plane), y to the side (yaw plane).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

GAMMA_AIR = 1.4
R_AIR_J_KGK = 287.05


@dataclass(frozen=True)
class SurfaceMesh:
    """Aerodynamic surface: nodes and panels (quads and triangles), one wall marker.

    Panels are kept as meshio-like blocks; the panel order everywhere in the workflow is the
    concatenation of the blocks in this order.
    """

    nodes_m: np.ndarray  # (n_nodes, 3)
    blocks: tuple[tuple[str, np.ndarray], ...]  # (("quad", (n, 4)), ("triangle", (n, 3)))
    marker: str = "wall"

    @property
    def n_nodes(self) -> int:
        return int(self.nodes_m.shape[0])

    @property
    def n_panels(self) -> int:
        return int(sum(c.shape[0] for _, c in self.blocks))

    def panel_geometry(self, displacement_m: np.ndarray | None = None) -> PanelGeometry:
        """Centroids, area vectors, unit outward normals and areas of every panel."""
        return panel_geometry(self.nodes_m, self.blocks, displacement_m)

    @classmethod
    def read(cls, path: str | Path, marker: str = "wall") -> SurfaceMesh:
        import meshio

        mesh = meshio.read(path)
        blocks = tuple(
            (b.type, np.asarray(b.data, dtype=np.int64))
            for b in mesh.cells
            if b.type in ("quad", "triangle")
        )
        if not blocks:
            raise ValueError(f"surface mesh {path}: no quad or triangle cells; give a surface mesh")
        return cls(np.asarray(mesh.points, dtype=float), blocks, marker)


@dataclass(frozen=True)
class PanelGeometry:
    centroid_m: np.ndarray  # (n_panels, 3)
    area_vector_m2: np.ndarray  # (n_panels, 3): outward normal times area
    area_m2: np.ndarray  # (n_panels,)

    @property
    def normal(self) -> np.ndarray:
        return self.area_vector_m2 / self.area_m2[:, None]


def panel_area_vectors(nodes_m: np.ndarray, blocks) -> np.ndarray:
    """Area vectors of all panels (outward normal times area), vectorised over panels.

    Quads use half the cross product of the diagonals (exact for planar quads, the mean
    vector area otherwise); triangles half the cross product of two edges. ``nodes_m`` may carry
    leading batch axes (..., n_nodes, 3), e.g. one deformed surface per time step.
    """
    out = []
    for kind, cells in blocks:
        p = nodes_m[..., cells, :]
        if kind == "quad":
            a = 0.5 * np.cross(p[..., 2, :] - p[..., 0, :], p[..., 3, :] - p[..., 1, :])
        else:
            a = 0.5 * np.cross(p[..., 1, :] - p[..., 0, :], p[..., 2, :] - p[..., 0, :])
        out.append(a)
    return np.concatenate(out, axis=-2)


def panel_centroids(nodes_m: np.ndarray, blocks) -> np.ndarray:
    """Vertex-mean centroid of every panel (the zeroth-order quadrature point of Eq. 10)."""
    return np.concatenate([nodes_m[..., cells, :].mean(axis=-2) for _, cells in blocks], axis=-2)


def panel_geometry(nodes_m, blocks, displacement_m=None) -> PanelGeometry:
    x = nodes_m if displacement_m is None else nodes_m + displacement_m
    av = panel_area_vectors(x, blocks)
    return PanelGeometry(panel_centroids(x, blocks), av, np.linalg.norm(av, axis=-1))


@dataclass(frozen=True)
class FlightCondition:
    """Free-stream state at the flight point (SI units, angle in degrees).

    ``reference_length_m`` only scales the reduced frequency k = omega L / V, which the flow
    does not depend on: the workflow's CFD rules leave it out (None), so that a change of it
    reruns the GAF identification and what follows, not the CFD."""

    mach: float
    alpha_deg: float
    speed_m_s: float
    density_kg_m3: float
    reference_length_m: float | None = None

    def __post_init__(self):
        for name in ("mach", "speed_m_s", "density_kg_m3", "reference_length_m"):
            v = getattr(self, name)
            if v is None and name == "reference_length_m":
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"flight.{name} = {v!r}: must be a positive number")
        if not -30.0 <= self.alpha_deg <= 30.0:
            raise ValueError(
                f"flight.alpha_deg = {self.alpha_deg!r}: give the angle of attack in degrees "
                "(|alpha| <= 30)"
            )

    @property
    def alpha_rad(self) -> float:
        return math.radians(self.alpha_deg)

    @property
    def dynamic_pressure_pa(self) -> float:
        return 0.5 * self.density_kg_m3 * self.speed_m_s**2

    @property
    def sound_speed_m_s(self) -> float:
        return self.speed_m_s / self.mach

    @property
    def temperature_k(self) -> float:
        return self.sound_speed_m_s**2 / (GAMMA_AIR * R_AIR_J_KGK)

    @property
    def pressure_pa(self) -> float:
        return self.density_kg_m3 * R_AIR_J_KGK * self.temperature_k

    def as_dict(self) -> dict:
        d = {
            "mach": self.mach,
            "alpha_deg": self.alpha_deg,
            "speed_m_s": self.speed_m_s,
            "density_kg_m3": self.density_kg_m3,
        }
        if self.reference_length_m is not None:
            d["reference_length_m"] = self.reference_length_m
        return d


@dataclass(frozen=True)
class PrescribedMotion:
    """Surface motion x = x0 + sum_m field_m q_m(t), with q sampled on the solver's time grid.

    One input (a forced run per mode): ``field_m`` (n_nodes, 3) and ``q`` (n_steps,), the surface
    at x0 + field q(t). Several inputs moved at once (``motion.excitation: simultaneous``):
    ``field_m`` (n_inputs, n_nodes, 3) and ``q`` (n_steps, n_inputs). :attr:`fields` and
    :attr:`q_inputs` give both cases in the second form, :meth:`displacement` the surface
    displacement of every step.
    """

    field_m: np.ndarray  # (n_nodes, 3) or (n_inputs, n_nodes, 3): displacement per unit q
    time_s: np.ndarray  # (n_steps,), uniform
    q: np.ndarray  # (n_steps,) or (n_steps, n_inputs)

    def __post_init__(self):
        t = np.asarray(self.time_s)
        if t.ndim != 1 or t.size < 4:
            raise ValueError(f"motion.time_s has {t.size} samples: give at least 4 time steps")
        dt = np.diff(t)
        if not np.allclose(dt, dt[0], rtol=1e-9, atol=0.0) or dt[0] <= 0:
            raise ValueError("motion.time_s is not a uniform increasing grid: resample it")
        f_shape = np.shape(self.field_m)
        if len(f_shape) == 3:
            want = (t.size, f_shape[0])
            if np.shape(self.q) != want:
                raise ValueError(
                    f"motion.q has shape {np.shape(self.q)} for {f_shape[0]} fields and "
                    f"{t.size} time steps: give q as (n_steps, n_inputs) = {want}"
                )
        elif np.shape(self.q) != t.shape:
            raise ValueError(
                f"motion.q has shape {np.shape(self.q)} but time_s has {t.shape}: sample q on "
                "the time grid"
            )

    @property
    def dt_s(self) -> float:
        return float(self.time_s[1] - self.time_s[0])

    @property
    def n_inputs(self) -> int:
        return 1 if np.ndim(self.field_m) == 2 else int(np.shape(self.field_m)[0])

    @property
    def fields(self) -> np.ndarray:
        """(n_inputs, n_nodes, 3) displacement fields per unit q (one input: a leading 1)."""
        f = np.asarray(self.field_m, dtype=float)
        return f[None] if f.ndim == 2 else f

    @property
    def q_inputs(self) -> np.ndarray:
        """(n_steps, n_inputs) modal coordinates (one input: a trailing 1)."""
        q = np.asarray(self.q, dtype=float)
        return q[:, None] if q.ndim == 1 else q

    def check_nodes(self, n_nodes: int) -> None:
        """A one-line error unless every field has one 3-D displacement per surface node."""
        if self.fields.shape[1:] != (n_nodes, 3):
            raise ValueError(
                f"motion.field_m has shape {np.shape(self.field_m)}, the surface has "
                f"{n_nodes} nodes: give one 3-D displacement per surface node (per input)"
            )

    def displacement(self, step: int) -> np.ndarray:
        """(n_nodes, 3) surface displacement sum_m field_m q_m at one time step."""
        return np.tensordot(self.q_inputs[step], self.fields, axes=1)


@dataclass
class SteadySolution:
    cp: np.ndarray  # (n_panels,)
    history: dict[str, np.ndarray] = field(default_factory=dict)  # convergence history
    converged: bool = True
    # other per-panel fields of the solution, kept in steady.h5 under fields/ (su2:
    # wall_total_pressure_ratio, the isentropic total pressure over the free stream's)
    fields: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class UnsteadySolution:
    time_s: np.ndarray  # (n_steps,)
    cp: np.ndarray  # (n_steps, n_panels)
    inner_residual: np.ndarray | None = None  # (n_steps,) final inner residual per step
    converged: bool = True


class CFDAdapter(abc.ABC):
    """Base class of every CFD back-end (see DESIGN.md section 4).

    Subclasses set ``name`` and ``version`` and implement :meth:`steady` and :meth:`unsteady`.
    ``options`` are the adapter's own settings from the configuration (``cfd.<name>``).
    """

    name: str = "abstract"
    version: str = "0"

    def __init__(self, **options):
        self.options = options

    @classmethod
    def resources(cls, kind: str, **options) -> dict:
        """Resources one job of ``kind`` ("steady" or "unsteady") needs."""
        return {"threads": 1, "mpi_tasks": 1, "mem_mb": 2000, "runtime_min": 30}

    @classmethod
    def runs_in_seconds(cls, **options) -> bool:
        """Whether a forced run with these options costs seconds, less than a job's start-up:
        then ``cfd.batch: auto`` puts all the forced runs of a CFD point in one job (and their
        projections in another) instead of one job per run. False (the default) for a real CFD
        code, whose every run is its own job (on a cluster, its own SLURM job)."""
        return False

    @classmethod
    def mirror_symmetric(cls, **options) -> bool | None:
        """Whether a symmetric surface mesh and flow give a flow solution mirror-symmetric about
        the x-z plane with these options (``motion.excitation: mirror_pairs`` refuses False at
        parse time); None: not known before a run (the steady Cp is checked then)."""
        return None

    @classmethod
    def exact_history(cls, **options) -> bool:
        """Whether every time step of a forced run's Cp history is the solution of its time
        step to round-off (no inner iterations, no residual left), so that storing every n-th
        step (``motion.store_every: auto``) loses nothing but what the input's spectrum puts
        above the stored Nyquist frequency. False (the default) for an iterative CFD code: the
        inner iterations' residual left in each step is broad-band, and keeping one step in n
        would fold n times its in-band power into the band; ``auto`` then keeps every step."""
        return False

    @abc.abstractmethod
    def steady(self, surface: SurfaceMesh, flight: FlightCondition) -> SteadySolution:
        """Steady Cp per panel at the flight point."""

    @abc.abstractmethod
    def unsteady(
        self,
        surface: SurfaceMesh,
        flight: FlightCondition,
        motion: PrescribedMotion,
        steady: SteadySolution,
    ) -> UnsteadySolution:
        """Cp per panel per time step for the prescribed surface motion."""
