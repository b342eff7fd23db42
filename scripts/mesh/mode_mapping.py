"""Spatial mapping of the FE modes to the aerodynamic surface (the ``mapping:`` configuration).

The forced runs move the surface as ``x = x0 + Psi_m q_m(t)`` and the projection (Eq. 10) weighs
the pressure with ``Psi_m`` at the panel centroids: this module makes ``Psi_m`` at the surface
nodes and centroids from the modes of ``modes.h5``, by one of three methods (docs/mode_mapping.md):

``rigid_sections`` (the default)
    Each cross-section of the beam moves as a rigid body with the axis:
    :func:`scripts.mesh.rigid_sections.expand_rigid_sections`, unchanged.

``rbf``
    Radial basis functions with a degree-1 polynomial (constant + linear in x, y, z) from FE grid
    points: ``d(p) = sum_j w_j phi(|p - p_j|) + c0 + C p``, with ``sum_j w_j = 0`` and
    ``sum_j w_j p_j = 0``, interpolating the grid displacements. Any linear field, hence every
    (linearised) rigid-body motion ``t + theta x p``, is reproduced exactly. Kernels:
    ``thin_plate_spline`` (``r^2 log r``, scipy's ``RBFInterpolator``) or ``wendland_c2``
    (``(1 - r/R)^4 (4 r/R + 1)`` for ``r < R``, compact support, solved here). The grid of a stick
    model is a line of points, on which a 3-D polynomial is not determined (the system is
    singular): each beam node is therefore augmented with ``section_points`` points on a circle of
    ``section_radius_m`` in its cross-section, moved rigidly by the node's translation and
    rotation (``u + theta x r``). The node rotations are thus carried into the mapping, and where
    the surface passes through those points the mapped field is the rigid-section field there.
    That is ``points: beam_sections`` (the default). With ``points: fe_grids`` the grid is the
    FE model's own surface grids instead (``structure.surface_grids`` of an imported model,
    carried in modes.h5 as ``surface_xyz_m`` / ``surface_shapes``): a shell's skin motion,
    ovalling and local deformation included, reaches the surface as the FE model has it.

``module:function``
    A user's function ``function(points_m, modes, **parameters) -> (n_modes, n_points, 3)`` called
    once with the surface nodes and centroids stacked (``points_m`` of shape ``(n_points, 3)``)
    and the :class:`scripts.structure.modal_data.Modes`; ``parameters`` are ``mapping.parameters``.
"""

from __future__ import annotations

import importlib
import inspect
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from scripts.common.code_hash import file_hash

METHODS = ("rigid_sections", "rbf")
KERNELS = ("thin_plate_spline", "wendland_c2")
POINTS = ("beam_sections", "fe_grids")
# default Wendland support radius: a quarter of the grid's extent, and at least 3 times the
# largest gap from a point to its nearest grid point (a fixed support converges as the grid is
# refined; one proportional to the spacing does not)
_WENDLAND_SUPPORT_FRACTION = 0.25
_WENDLAND_SUPPORT_GAPS = 3.0


@dataclass(frozen=True)
class Mapping:
    """The ``mapping:`` configuration, checked (:meth:`from_params`)."""

    method: str = "rigid_sections"
    kernel: str = "thin_plate_spline"
    support_radius_m: float | None = None
    section_points: int = 8
    section_radius_m: float | None = None
    smoothing: float = 0.0
    parameters: dict = field(default_factory=dict)
    points: str = "beam_sections"

    @classmethod
    def from_params(cls, p: dict | None) -> Mapping:
        """From the ``mapping`` config mapping; raises ValueError with one line naming the
        field, the value and the fix (a user function is imported here)."""
        p = dict(p or {})
        m = cls(
            method=str(p.get("method", "rigid_sections")),
            kernel=str(p.get("kernel", "thin_plate_spline")),
            support_radius_m=p.get("support_radius_m"),
            section_points=p.get("section_points", 8),
            section_radius_m=p.get("section_radius_m"),
            smoothing=p.get("smoothing", 0.0),
            parameters=dict(p.get("parameters") or {}),
            points=p.get("points", "beam_sections"),
        )
        m.validate()
        return m

    def validate(self) -> None:
        if self.method not in METHODS and ":" not in self.method:
            raise ValueError(
                f"mapping.method = {self.method!r}: use rigid_sections, rbf or module:function"
            )
        if self.kernel not in KERNELS:
            raise ValueError(f"mapping.kernel = {self.kernel!r}: use one of {', '.join(KERNELS)}")
        for name in ("support_radius_m", "section_radius_m"):
            v = getattr(self, name)
            if v is not None and not (_is_number(v) and math.isfinite(v) and v > 0):
                raise ValueError(
                    f"mapping.{name} = {v!r}: give a length > 0 in m, or null for the default"
                )
        sp = self.section_points
        if isinstance(sp, bool) or not isinstance(sp, (int, np.integer)) or sp < 3:
            raise ValueError(
                f"mapping.section_points = {sp!r}: give an integer >= 3 (points per beam "
                "cross-section of the rbf mapping)"
            )
        if not (_is_number(self.smoothing) and math.isfinite(self.smoothing)) or (
            self.smoothing < 0
        ):
            raise ValueError(
                f"mapping.smoothing = {self.smoothing!r}: give a number >= 0 (0: interpolation)"
            )
        if self.points not in POINTS:
            raise ValueError(
                f"mapping.points = {self.points!r}: use beam_sections (the beam nodes with "
                "points in each cross-section) or fe_grids (the FE model's surface grids)"
            )
        if self.points == "fe_grids" and self.method != "rbf":
            raise ValueError(
                f"mapping.points = 'fe_grids' with mapping.method = {self.method!r}: the FE "
                "surface grids are used by the rbf mapping only; set mapping.method: rbf, or "
                "remove mapping.points"
            )
        if self.is_user:
            self.user_function()

    @property
    def is_user(self) -> bool:
        return self.method not in METHODS

    def rule_params(self) -> dict[str, Any]:
        """The values the mapping depends on, for the rule's ``params`` (so a key that the
        method does not use reruns nothing)."""
        if self.method == "rigid_sections":
            return {"method": self.method}
        if self.method == "rbf" and self.points == "fe_grids":
            out: dict[str, Any] = {
                "method": self.method,
                "kernel": self.kernel,
                "points": self.points,
                "smoothing": float(self.smoothing),
            }
            if self.kernel == "wendland_c2":
                out["support_radius_m"] = self.support_radius_m
            return out
        if self.method == "rbf":
            # beam_sections, the default, is not named: the same params as before the key
            out = {
                "method": self.method,
                "kernel": self.kernel,
                "section_points": int(self.section_points),
                "section_radius_m": self.section_radius_m,
                "smoothing": float(self.smoothing),
            }
            if self.kernel == "wendland_c2":
                out["support_radius_m"] = self.support_radius_m
            return out
        return {"method": self.method, "parameters": self.parameters}

    def user_function(self):
        module, _, func = self.method.partition(":")
        try:
            f = getattr(importlib.import_module(module), func)
        except (ImportError, AttributeError) as exc:
            raise ValueError(
                f"mapping.method = {self.method!r}: cannot import it ({type(exc).__name__}: "
                f"{_first_line(exc)}); give module:function of an importable module"
            ) from None
        if not callable(f):
            raise ValueError(f"mapping.method = {self.method!r}: not a function")
        return f

    def source_hash(self) -> str:
        """sha256 of the source file of a user function's module ("" otherwise): the mapping
        depends on that file's content, not only on the function's name."""
        if not self.is_user:
            return ""
        module = importlib.import_module(self.method.partition(":")[0])
        path = inspect.getsourcefile(module) if hasattr(module, "__file__") else None
        return file_hash(path) if path else f"{module.__name__} (no source file)"


def _first_line(exc: Exception, limit: int = 160) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)


# --------------------------------------------------------------------------------------------
# FE grid points
# --------------------------------------------------------------------------------------------


def beam_grid_points(modes) -> tuple[np.ndarray, np.ndarray]:
    """The beam nodes on the axis, ``(n_nodes, 3)``, and their translations
    ``(n_modes, n_nodes, 3)``: the FE grid of a stick model."""
    x = np.asarray(modes.beam_x_m, dtype=float)
    xyz = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    return xyz, np.asarray(modes.shapes, dtype=float)[..., :3]


def fe_surface_grid_points(modes) -> tuple[np.ndarray, np.ndarray]:
    """The FE model's surface grids ``(n_grid, 3)`` and their translations
    ``(n_modes, n_grid, 3)`` (modes.h5 ``surface_xyz_m`` / ``surface_shapes``).

    Raises
    ------
    ValueError
        One line when the modes carry no surface grids.
    """
    xyz = getattr(modes, "surface_xyz_m", None)
    disp = getattr(modes, "surface_shapes", None)
    if xyz is None or disp is None or np.shape(xyz)[0] == 0:
        raise ValueError(
            "mapping.points = 'fe_grids': the modes carry no surface grids; give "
            "structure.surface_grids of a nastran_punch model (or surface_xyz/surface_shapes in "
            "a neutral file, docs/fe_import.md), or use mapping.points: beam_sections"
        )
    return np.asarray(xyz, dtype=float), np.asarray(disp, dtype=float)


def section_augmented_points(
    beam_x_m: np.ndarray, shapes: np.ndarray, radius_m: float, n_section: int
) -> tuple[np.ndarray, np.ndarray]:
    """Each beam node and ``n_section`` points on a circle of ``radius_m`` in its cross-section,
    moved rigidly by the node: ``d = u + theta x (p - p_node)``.

    Returns ``xyz`` of shape ``(n_nodes * (1 + n_section), 3)`` (node-major: the node, then its
    circle from angle 0) and ``disp`` of shape ``(n_modes, n_points, 3)``.
    """
    x = np.asarray(beam_x_m, dtype=float)
    phi = np.asarray(shapes, dtype=float)
    ang = 2.0 * np.pi * np.arange(n_section) / n_section
    ring = np.column_stack([np.zeros(n_section), radius_m * np.cos(ang), radius_m * np.sin(ang)])
    arm = np.concatenate([np.zeros((1, 3)), ring])  # (1 + n_section, 3), the node first
    xyz = (np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])[:, None, :] + arm).reshape(
        -1, 3
    )
    u = phi[..., None, :3]  # (n_modes, n_nodes, 1, 3)
    theta = phi[..., None, 3:6]
    disp = u + np.cross(theta, np.broadcast_to(arm, (*phi.shape[:2], *arm.shape)))
    return xyz, disp.reshape(phi.shape[0], -1, 3)


# --------------------------------------------------------------------------------------------
# Radial basis functions
# --------------------------------------------------------------------------------------------


def _wendland_c2(r_over_support: np.ndarray) -> np.ndarray:
    t = np.clip(1.0 - r_over_support, 0.0, None)
    return t**4 * (4.0 * r_over_support + 1.0)


def default_support_radius(source_xyz: np.ndarray, target_xyz: np.ndarray) -> float:
    """The Wendland support radius when none is given: a quarter of the grid's largest extent,
    and at least 3 times the largest distance from a target (or a grid point) to its nearest
    other grid point, so every point sees several."""
    from scipy.spatial import cKDTree

    tree = cKDTree(source_xyz)
    gap_t = tree.query(target_xyz, k=1)[0].max() if len(target_xyz) else 0.0
    gap_s = tree.query(source_xyz, k=2)[0][:, 1].max() if len(source_xyz) > 1 else 0.0
    extent = float(np.ptp(source_xyz, axis=0).max()) if len(source_xyz) else 0.0
    return max(
        _WENDLAND_SUPPORT_FRACTION * extent, _WENDLAND_SUPPORT_GAPS * float(max(gap_t, gap_s))
    )


def rbf_interpolate(
    source_xyz: np.ndarray,
    source_values: np.ndarray,
    target_xyz: np.ndarray,
    kernel: str = "thin_plate_spline",
    support_radius_m: float | None = None,
    smoothing: float = 0.0,
) -> np.ndarray:
    """RBF interpolation with a degree-1 polynomial part (linear fields reproduced exactly).

    Parameters
    ----------
    source_xyz : ndarray, shape (n_src, 3)
        FE grid points; they must not all lie in one plane (the polynomial part needs 4
        points in general position).
    source_values : ndarray, shape (n_src, k)
        Any number of value columns (e.g. 3 displacement components of every mode).
    target_xyz : ndarray, shape (n_t, 3)
    kernel : "thin_plate_spline" or "wendland_c2"
    support_radius_m : float, optional
        Wendland support radius (default :func:`default_support_radius`).
    smoothing : float
        0 interpolates; > 0 is a least-squares fit (added to the kernel matrix's diagonal).

    Returns
    -------
    ndarray, shape (n_t, k)
    """
    src = np.asarray(source_xyz, dtype=float)
    val = np.asarray(source_values, dtype=float)
    tgt = np.asarray(target_xyz, dtype=float)
    _check_spans_3d(src)
    if kernel == "thin_plate_spline":
        from scipy.interpolate import RBFInterpolator

        return RBFInterpolator(src, val, kernel="thin_plate_spline", degree=1, smoothing=smoothing)(
            tgt
        )
    if kernel != "wendland_c2":
        raise ValueError(f"mapping.kernel = {kernel!r}: use one of {', '.join(KERNELS)}")
    return _wendland_interpolate(src, val, tgt, support_radius_m, smoothing)


def _check_spans_3d(src: np.ndarray) -> None:
    centred = src - src.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False) if len(src) else np.zeros(3)
    if len(src) < 4 or sv.size < 3 or sv[2] <= 1e-9 * max(sv[0], 1e-300):
        raise ValueError(
            f"mapping: the {len(src)} FE grid points of the rbf mapping lie on a line or in a "
            "plane, where a 3-D linear part is not determined; use mapping.section_points >= 3 "
            "with a stick model, or give grid points spanning 3-D"
        )


def _wendland_interpolate(
    src: np.ndarray,
    val: np.ndarray,
    tgt: np.ndarray,
    support_radius_m: float | None,
    smoothing: float,
) -> np.ndarray:
    """Wendland C2 RBF with a degree-1 polynomial: the saddle-point system
    ``[[Phi + s I, P], [P^T, 0]] [w; c] = [f; 0]`` solved densely, evaluated sparsely."""
    import scipy.sparse
    from scipy.spatial import cKDTree

    support = support_radius_m or default_support_radius(src, tgt)
    shift = src.mean(axis=0)
    scale = float(np.ptp(src, axis=0).max()) or 1.0

    def poly(p: np.ndarray) -> np.ndarray:
        return np.column_stack([np.ones(len(p)), (p - shift) / scale])

    tree = cKDTree(src)
    kss = tree.sparse_distance_matrix(tree, support, output_type="coo_matrix")
    n = len(src)
    phi = np.zeros((n, n))
    phi[kss.row, kss.col] = _wendland_c2(kss.data / support)
    phi[np.diag_indices(n)] = 1.0 + smoothing  # r = 0, plus the smoothing
    p = poly(src)
    lhs = np.block([[phi, p], [p.T, np.zeros((4, 4))]])
    rhs = np.vstack([val, np.zeros((4, val.shape[1]))])
    coef = np.linalg.solve(lhs, rhs)
    w, c = coef[:n], coef[n:]
    ktg = cKDTree(tgt).sparse_distance_matrix(tree, support, output_type="coo_matrix")
    # the coo output keeps pairs at zero distance (phi(0) = 1): coincident points count
    vals = _wendland_c2(ktg.data / support)
    kt = scipy.sparse.coo_matrix((vals, (ktg.row, ktg.col)), shape=(len(tgt), n)).tocsr()
    return kt @ w + poly(tgt) @ c


# --------------------------------------------------------------------------------------------
# The mapping of every mode
# --------------------------------------------------------------------------------------------


@dataclass
class MappedModes:
    """``psi_nodes_m`` (n_modes, n_nodes, 3), ``psi_centroids_m`` (n_modes, n_panels, 3), and the
    FE grid points the mapping used with their displacements, for the figure:
    ``fe_points_m`` (n_grid, 3), ``fe_displacement_m`` (n_modes, n_grid, 3)."""

    psi_nodes_m: np.ndarray
    psi_centroids_m: np.ndarray
    fe_points_m: np.ndarray
    fe_displacement_m: np.ndarray
    description: str


def map_modes(mapping: Mapping, modes, nodes_m: np.ndarray, centroids_m: np.ndarray) -> MappedModes:
    """Every mode of ``modes`` (:class:`scripts.structure.modal_data.Modes`) at the surface nodes
    and panel centroids, by ``mapping``."""
    nodes_m = np.asarray(nodes_m, dtype=float)
    centroids_m = np.asarray(centroids_m, dtype=float)
    if mapping.method == "rigid_sections":
        from scripts.mesh.rigid_sections import expand_rigid_sections

        xyz, disp = beam_grid_points(modes)
        return MappedModes(
            expand_rigid_sections(modes.beam_x_m, modes.shapes, nodes_m),
            expand_rigid_sections(modes.beam_x_m, modes.shapes, centroids_m),
            xyz,
            disp,
            "rigid cross-sections, Hermite lateral / linear axial and torsion",
        )
    points = np.vstack([nodes_m, centroids_m])
    n_nodes = nodes_m.shape[0]
    n_modes = int(np.asarray(modes.frequency_hz).size)
    if mapping.method == "rbf":
        if mapping.points == "fe_grids":
            xyz, disp = fe_surface_grid_points(modes)
            grid = f"from the {xyz.shape[0]} surface grids of the FE model"
        else:
            radius = mapping.section_radius_m or float(np.hypot(nodes_m[:, 1], nodes_m[:, 2]).max())
            xyz, disp = section_augmented_points(
                modes.beam_x_m, modes.shapes, radius, int(mapping.section_points)
            )
            grid = (
                f"from {modes.beam_x_m.size} beam nodes each with {mapping.section_points} "
                f"points at r = {radius:.6g} m moved rigidly"
            )
        values = np.moveaxis(disp, 0, 1).reshape(xyz.shape[0], -1)  # (n_src, n_modes * 3)
        support = None
        if mapping.kernel == "wendland_c2":
            support = mapping.support_radius_m or default_support_radius(xyz, points)
        field_ = rbf_interpolate(
            xyz, values, points, mapping.kernel, support, float(mapping.smoothing)
        )
        psi = np.moveaxis(field_.reshape(points.shape[0], n_modes, 3), 1, 0)
        desc = (
            f"rbf {mapping.kernel}, degree-1 polynomial, {grid}"
            + (f", support {support:.6g} m" if support else "")
            + (f", smoothing {mapping.smoothing:g}" if mapping.smoothing else "")
        )
    else:
        psi = _user_field(mapping, modes, points, n_modes)
        xyz, disp = beam_grid_points(modes)
        desc = f"user function {mapping.method}"
    return MappedModes(psi[:, :n_nodes], psi[:, n_nodes:], xyz, disp, desc)


def _user_field(mapping: Mapping, modes, points: np.ndarray, n_modes: int) -> np.ndarray:
    f = mapping.user_function()
    try:
        psi = np.asarray(f(points.copy(), modes, **mapping.parameters), dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"mapping.method = {mapping.method!r}: calling it with the surface points, the modes "
            f"and mapping.parameters failed ({type(exc).__name__}: {_first_line(exc)}); fix the "
            "function or its parameters"
        ) from None
    want = (n_modes, points.shape[0], 3)
    if psi.shape != want or not np.all(np.isfinite(psi)):
        raise ValueError(
            f"mapping.method = {mapping.method!r}: returned shape {psi.shape} or non-finite "
            f"values; it must return a finite array of shape (n_modes, n_points, 3) = {want}"
        )
    return psi
