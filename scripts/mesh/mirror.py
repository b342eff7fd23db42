"""Mirror symmetry about the wind plane (x-z, y -> -y), for ``motion.excitation: mirror_pairs``.

The body, the surface mesh and the flow (incidence in the x-z plane, no sideslip) are symmetric
about y = 0. A pitch mode's shape is even under the mirror M = diag(1, -1, 1), M Psi(M x) =
Psi(x), a yaw mode's odd, M Psi(M x) = -Psi(x); so is the pressure each one makes. One forced
run that moves a pitch mode p and a yaw mode y together, x = x0 + (Psi_p + Psi_y) q(t), then
carries both responses, told apart by the mirror image of the run's pressure:

    dCp_p(P) = (dCp(P) + dCp(M P)) / 2,   dCp_y(P) = (dCp(P) - dCp(M P)) / 2

with M P the mirror panel of panel P. Exact for a linear response on a symmetric mesh; what a
nonlinear response adds is second order in the amplitude (the products q_p q_y of the two
modes' terms), which the linearity check bounds. The cross-plane entries (pitch force from yaw
motion and back) vanish by the same symmetry: a paired run cannot measure them, and on a
symmetric mesh a per-mode run finds them zero to round-off.

Tolerances (module constants, named in every refusal): the mirror image of every node and
panel centroid within ``GEOMETRY_TOLERANCE`` of the body length of a node or centroid; each mode
even or odd within ``FIELD_TOLERANCE`` of its largest displacement; the steady Cp even within
``FLOW_TOLERANCE`` (absolute, Cp units).
"""

import numpy as np

from cfd_adapters.contract import SurfaceMesh

GEOMETRY_TOLERANCE = 1e-9  # of the body length
FIELD_TOLERANCE = 1e-6  # of the field's largest displacement
FLOW_TOLERANCE = 1e-6  # absolute, Cp
MIRROR = np.array([1.0, -1.0, 1.0])
#: the parity of each plane's modes under the mirror
PARITY = {"pitch": 1, "yaw": -1}


def mirror_partner(points: np.ndarray, length_m: float, what: str) -> np.ndarray:
    """Index j(i) of the mirror image of every point: points[j] = M points[i] within
    ``GEOMETRY_TOLERANCE * length_m``, or a one-line ValueError naming the worst point."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    dist, j = cKDTree(points).query(points * MIRROR)
    tol = GEOMETRY_TOLERANCE * length_m
    worst = int(np.argmax(dist))
    if dist[worst] > tol:
        raise ValueError(
            f"{what}: not mirror-symmetric about the x-z plane (the mirror image of point "
            f"{tuple(np.round(points[worst], 6))} is {dist[worst]:.3g} m from the nearest "
            f"point; tolerance {GEOMETRY_TOLERANCE:g} of the body length): "
            "motion.excitation: mirror_pairs needs a symmetric mesh (an even "
            "mesh.n_circumferential); use per_mode"
        )
    if not np.array_equal(j[j], np.arange(j.size)):
        raise ValueError(f"{what}: the mirror map is not one-to-one; use per_mode")
    return j


class MirrorMap:
    """The node and panel mirror maps of a surface mesh (checked symmetric)."""

    def __init__(self, surface: SurfaceMesh):
        nodes = np.asarray(surface.nodes_m, dtype=float)
        length = float(np.ptp(nodes[:, 0]))
        self.nodes = mirror_partner(nodes, length, "surface mesh nodes")
        centroids = surface.panel_geometry().centroid_m
        self.panels = mirror_partner(centroids, length, "surface mesh panels")

    def parity_residual(self, field_m: np.ndarray, parity: int) -> float:
        """max |M Psi(M x) - parity Psi(x)| / max |Psi| of a node field (n_nodes, 3)."""
        field_m = np.asarray(field_m, dtype=float)
        scale = np.abs(field_m).max()
        if scale == 0:
            return 0.0
        return float(np.abs(field_m[self.nodes] * MIRROR - parity * field_m).max() / scale)

    def check_field(self, field_m: np.ndarray, mode_id: str, plane: str) -> None:
        """A one-line ValueError unless the mode has its plane's parity."""
        if plane not in PARITY:
            raise ValueError(
                f"mode {mode_id} ({plane}): only pitch and yaw modes are paired; "
                "use motion.excitation: per_mode"
            )
        r = self.parity_residual(field_m, PARITY[plane])
        if r > FIELD_TOLERANCE:
            raise ValueError(
                f"mode {mode_id} ({plane}) is not {'even' if PARITY[plane] > 0 else 'odd'} "
                f"about the x-z plane on the surface (residual {r:.3g} of its largest "
                f"displacement > {FIELD_TOLERANCE:g}): a mapping or an FE model that is not "
                "symmetric; use motion.excitation: per_mode"
            )

    def check_flow(self, steady_cp: np.ndarray) -> None:
        """A one-line ValueError unless the steady Cp is even about the x-z plane."""
        d = float(np.abs(steady_cp - steady_cp[self.panels]).max())
        if d > FLOW_TOLERANCE:
            raise ValueError(
                f"steady Cp is not mirror-symmetric about the x-z plane (max |Cp(P) - Cp(M P)| "
                f"= {d:.3g} > {FLOW_TOLERANCE:g}): the flow (sideslip) or the CFD's volume mesh "
                "is not symmetric; motion.excitation: mirror_pairs needs both, use per_mode"
            )

    def part(self, dcp: np.ndarray, parity: int) -> np.ndarray:
        """The even (parity +1) or odd (-1) part of a panel field (..., n_panels)."""
        return 0.5 * (dcp + parity * dcp[..., self.panels])


def mirror_pairs(mode_ids: list[str]) -> tuple[list[tuple[str, str]], list[str]]:
    """Pitch and yaw modes paired in the order of their ids (FE numbers, so frequency): the
    k-th pitch mode with the k-th yaw mode; ([(pitch, yaw), ...], modes left alone)."""
    pitch = [m for m in mode_ids if m.endswith("_pitch")]
    yaw = [m for m in mode_ids if m.endswith("_yaw")]
    pairs = list(zip(pitch, yaw, strict=False))
    paired = {m for p in pairs for m in p}
    return pairs, [m for m in mode_ids if m not in paired]


def pair_name(pair: tuple[str, str]) -> str:
    """The run's name (its folder and wildcard): ``<pitch>+<yaw>``."""
    return "+".join(pair)
