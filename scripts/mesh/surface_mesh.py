"""Vehicle geometry -> structured quad surface mesh of a body of revolution (meshio .vtu).

The body is described from the nose (x = 0) aft by segments: a tangent ogive or a cone for the
nose, cones for interstages, flares and boat-tails, cylinders; a flat base closes it. Rings of
``n_circumferential`` nodes sit at every axial station (phi from +y towards +z: y = R cos phi,
z = R sin phi); the nose tip and the base centre are single nodes joined by triangles, every
other panel is a quad, all with outward normals. Segment junctions are always stations.
"""

import logging
import math
from dataclasses import dataclass

import numpy as np

from cfd_adapters.contract import SurfaceMesh

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Segment:
    kind: str  # "ogive", "cone" or "cylinder"
    x0: float
    x1: float
    r0: float
    r1: float

    def radius(self, x: np.ndarray) -> np.ndarray:
        if self.kind == "cylinder":
            return np.full_like(x, self.r0)
        if self.kind == "cone":
            return self.r0 + (self.r1 - self.r0) * (x - self.x0) / (self.x1 - self.x0)
        # tangent ogive from the tip (r0 = 0) to (x1, r1), tangent to a cylinder at x1
        ln, r = self.x1 - self.x0, self.r1
        rho = (r**2 + ln**2) / (2.0 * r)
        return np.sqrt(np.maximum(rho**2 - (ln - (x - self.x0)) ** 2, 0.0)) + r - rho


def parse_geometry(geometry: dict) -> list[Segment]:
    """Validate the ``geometry`` mapping of a vehicle file and return its segments."""
    segs = geometry.get("segments")
    if not segs:
        raise ValueError("geometry.segments is empty: list the nose, cones and cylinders")
    if geometry.get("base", "flat") != "flat":
        raise ValueError(f"geometry.base = {geometry.get('base')!r}: only 'flat' is supported")
    out: list[Segment] = []
    x0, r0 = 0.0, 0.0
    for i, s in enumerate(segs):
        kind = s.get("kind")
        where = f"geometry.segments[{i}]"
        if kind not in ("ogive", "cone", "cylinder"):
            raise ValueError(f"{where}.kind = {kind!r}: use ogive, cone or cylinder")
        x1 = s.get("x_end_m")
        if not isinstance(x1, (int, float)) or x1 <= x0:
            raise ValueError(f"{where}.x_end_m = {x1!r}: must exceed the previous end {x0}")
        if kind == "cylinder":
            if i == 0:
                raise ValueError(f"{where}.kind = 'cylinder': the body must start with a nose")
            r1 = r0
        else:
            r1 = s.get("radius_end_m")
            if not isinstance(r1, (int, float)) or r1 <= 0:
                raise ValueError(f"{where}.radius_end_m = {r1!r}: must be > 0")
        if kind == "ogive" and i != 0:
            raise ValueError(f"{where}.kind = 'ogive': an ogive is only supported as the nose")
        if i == 0 and kind == "cone" and r0 != 0.0:
            raise ValueError(f"{where}: the nose must start at the axis")
        out.append(Segment(kind, float(x0), float(x1), float(r0), float(r1)))
        x0, r0 = float(x1), float(r1)
    return out


def body_radius(segments: list[Segment], x: np.ndarray) -> np.ndarray:
    """R(x) of the body of revolution."""
    x = np.asarray(x, dtype=float)
    r = np.zeros_like(x)
    for s in segments:
        m = (x >= s.x0) & (x <= s.x1)
        r[m] = s.radius(x[m])
    return r


def axial_stations(segments: list[Segment], spacing_m: float, nose_cells: int) -> np.ndarray:
    """Stations: uniform per segment at about ``spacing_m``, junctions included; the nose
    segment gets at least ``nose_cells`` intervals, graded towards the tip (cosine spacing)."""
    xs = [np.array([0.0])]
    for i, s in enumerate(segments):
        n = max(1, math.ceil((s.x1 - s.x0) / spacing_m - 1e-9))
        if i == 0:
            n = max(n, nose_cells)
            u = 1.0 - np.cos(0.5 * np.pi * np.linspace(0.0, 1.0, n + 1))
            xs.append(s.x0 + (s.x1 - s.x0) * u[1:])
        else:
            xs.append(np.linspace(s.x0, s.x1, n + 1)[1:])
    return np.concatenate(xs)


def build_surface_mesh(
    geometry: dict,
    axial_spacing_m: float,
    n_circumferential: int,
    nose_cells: int = 8,
    base_spacing_m: float | None = None,
) -> SurfaceMesh:
    """Structured surface mesh of the vehicle: quads on the lateral surface, triangles at the
    nose tip and on the base. The base is one fan of triangles from its centre to the edge ring,
    or, with ``base_spacing_m``, concentric rings at about that radial spacing (quads between
    them, the fan only inside the innermost), so that a volume mesh grown from the wall resolves
    the base edge from both sides."""
    if not (isinstance(axial_spacing_m, (int, float)) and axial_spacing_m > 0):
        raise ValueError(f"mesh.axial_spacing_m = {axial_spacing_m!r}: must be > 0")
    if not (isinstance(n_circumferential, int) and n_circumferential >= 8):
        raise ValueError(
            f"mesh.n_circumferential = {n_circumferential!r}: give an integer >= 8 "
            "(the ring harmonics need it)"
        )
    segs = parse_geometry(geometry)
    x = axial_stations(segs, axial_spacing_m, nose_cells)
    r = body_radius(segs, x)
    nc = n_circumferential
    phi = 2.0 * np.pi * np.arange(nc) / nc
    xr, rr = x[1:], r[1:]  # rings (the tip is a single node)
    ring = np.stack(
        [
            np.repeat(xr, nc),
            (rr[:, None] * np.cos(phi)[None, :]).ravel(),
            (rr[:, None] * np.sin(phi)[None, :]).ravel(),
        ],
        axis=1,
    )
    tip = np.array([[0.0, 0.0, 0.0]])
    base_c = np.array([[x[-1], 0.0, 0.0]])
    nodes = np.vstack([tip, ring, base_c])
    nr = xr.size
    ring_id = 1 + np.arange(nr * nc).reshape(nr, nc)
    k, k1 = np.arange(nc), (np.arange(nc) + 1) % nc
    # quads (j,k) (j,k+1) (j+1,k+1) (j+1,k): the diagonal cross product points outward
    quads = np.stack(
        [ring_id[:-1, k], ring_id[:-1, k1], ring_id[1:, k1], ring_id[1:, k]], axis=-1
    ).reshape(-1, 4)
    nose = np.stack([np.zeros(nc, dtype=int), ring_id[0, k1], ring_id[0, k]], axis=-1)
    edge = ring_id[-1]
    base_quads = np.zeros((0, 4), dtype=int)
    if base_spacing_m is not None:
        if not (isinstance(base_spacing_m, (int, float)) and base_spacing_m > 0):
            raise ValueError(f"mesh.base_spacing_m = {base_spacing_m!r}: must be > 0")
        n_rings = max(1, math.ceil(rr[-1] / base_spacing_m - 1e-9))
        radii = rr[-1] * (1.0 - np.arange(1, n_rings) / n_rings)  # inner rings, outer first
        inner = np.stack(
            [
                np.full(radii.size * nc, xr[-1]),
                (radii[:, None] * np.cos(phi)[None, :]).ravel(),
                (radii[:, None] * np.sin(phi)[None, :]).ravel(),
            ],
            axis=1,
        )
        ids = nodes.shape[0] - 1 + np.arange(radii.size * nc).reshape(radii.size, nc)
        nodes = np.vstack([nodes[:-1], inner, nodes[-1:]])
        rings_b = np.vstack([edge[None, :], ids])  # edge ring, then inward
        # (inner k, outer k, outer k+1, inner k+1): +x, as the fan's triangles
        base_quads = np.stack(
            [rings_b[1:, k], rings_b[:-1, k], rings_b[:-1, k1], rings_b[1:, k1]], axis=-1
        ).reshape(-1, 4)
        edge = rings_b[-1]
    ib = nodes.shape[0] - 1
    base = np.stack([np.full(nc, ib), edge[k], edge[k1]], axis=-1)
    tris = np.vstack([nose, base])
    mesh = SurfaceMesh(
        nodes, (("quad", np.vstack([quads, base_quads])), ("triangle", tris)), "wall"
    )
    geom = mesh.panel_geometry()
    outward = (geom.area_vector_m2[:, 1] * geom.centroid_m[:, 1]) + (
        geom.area_vector_m2[:, 2] * geom.centroid_m[:, 2]
    )
    lateral = np.ones(mesh.n_panels, dtype=bool)
    lateral[quads.shape[0] : quads.shape[0] + base_quads.shape[0]] = False
    lateral[mesh.n_panels - nc :] = False
    lateral_ok = (outward[lateral] > 0).all()
    base_ok = (geom.normal[~lateral, 0] > 1.0 - 1e-12).all()
    if not (lateral_ok and base_ok) or np.any(geom.area_m2 <= 0):
        raise RuntimeError("surface mesh: inward or degenerate panel (a bug in the generator)")
    return mesh


def write_surface_vtu(mesh: SurfaceMesh, path) -> None:
    """Write the surface as .vtu with per-panel area, outward normal and centroid (atomic)."""
    import meshio

    from scripts.common.h5io import atomic_path

    geom = mesh.panel_geometry()
    sizes = np.cumsum([0] + [c.shape[0] for _, c in mesh.blocks])
    cells = [(kind, c) for kind, c in mesh.blocks]
    split = lambda a: [a[sizes[i] : sizes[i + 1]] for i in range(len(mesh.blocks))]  # noqa: E731
    out = meshio.Mesh(
        mesh.nodes_m,
        cells,
        cell_data={
            "area_m2": split(geom.area_m2),
            "normal": split(geom.normal),
            "centroid_m": split(geom.centroid_m),
        },
    )
    with atomic_path(path) as tmp:
        out.write(tmp)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    mesh = build_surface_mesh(
        p.geometry,
        p.mesh["axial_spacing_m"],
        p.mesh["n_circumferential"],
        p.mesh["nose_cells"],
        p.mesh.get("base_spacing_m"),
    )
    geom = mesh.panel_geometry()
    log.info(
        "surface mesh: %d nodes, %d panels, wetted area %.3f m2, length %.3f m",
        mesh.n_nodes,
        mesh.n_panels,
        geom.area_m2.sum(),
        np.ptp(mesh.nodes_m[:, 0]),
    )
    write_surface_vtu(mesh, snakemake.output[0])


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
