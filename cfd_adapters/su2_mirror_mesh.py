"""A volume mesh mirror-symmetric about the x-z plane (``cfd.options.su2.volume_mesh.mirror``),
for ``motion.excitation: mirror_pairs``: the half domain y >= 0 meshed with gmsh and mirrored.

1. The half wall: the surface triangles on y >= 0 (the surface mesh must have nodes on y = 0,
   4k points around, so that no triangle straddles the plane); its edge on the plane is the
   body's profile, one closed polygon through the nose tip and the base centre.
2. gmsh's built-in kernel meshes, in one 2-D model, the far-field hemisphere (four spherical
   patches) and the symmetry plane between the far-field circle and the profile (every
   profile segment one mesh edge, so the plane meets the wall's own nodes).
3. gmsh meshes the half volume between the three discrete surfaces, with the size field of
   :func:`cfd_adapters.su2_mesh.build_volume_mesh`.
4. Mirror: nodes on the plane (|y| <= 1e-9 of the body length) set to y = 0 and shared, every
   other node and every tetrahedron copied with y -> -y (two nodes swapped to keep the
   orientation). The volume's first nodes are the surface mesh's, in its order, as for the
   unsymmetric mesh; the wall marker is the whole surface, the far field both hemispheres.

The mesh is symmetric to the bit: the mirror of every node is a node and of every element an
element (tests/adapters/test_su2_mesh.py).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from cfd_adapters.contract import SurfaceMesh
from cfd_adapters.su2_gmsh import renumbered, size_formula, tetrahedra_between

log = logging.getLogger(__name__)
PLANE_TOLERANCE = 1e-9  # of the body length: nodes that lie on the plane y = 0


def _half_wall(surface: SurfaceMesh, wall: np.ndarray, tol: float):
    """The wall triangles on y >= 0 and the closed profile polygon where they meet y = 0 (node
    ids of the surface, in loop order), or a one-line ValueError when triangles straddle y = 0."""
    y = surface.nodes_m[:, 1]
    up, down = (y[wall] >= -tol).all(axis=1), (y[wall] <= tol).all(axis=1)
    if not np.all(up | down):
        raise ValueError(
            "cfd.options.su2.volume_mesh.mirror: surface triangles straddle the plane y = 0; "
            "give mesh.n_circumferential a multiple of 4 (nodes on the x-z plane)"
        )
    if np.any(up & down):
        raise ValueError("cfd.options.su2.volume_mesh.mirror: a wall triangle lies in y = 0")
    half = wall[up]
    edges = np.sort(np.concatenate([half[:, [0, 1]], half[:, [1, 2]], half[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(edges, axis=0, return_counts=True)
    boundary = uniq[count == 1]
    if not (np.abs(y[boundary]) <= tol).all():
        raise ValueError("cfd.options.su2.volume_mesh.mirror: the half wall is not closed on y = 0")
    nxt: dict[int, list[int]] = {}
    for a, b in boundary:
        nxt.setdefault(int(a), []).append(int(b))
        nxt.setdefault(int(b), []).append(int(a))
    if any(len(v) != 2 for v in nxt.values()):
        raise ValueError("cfd.options.su2.volume_mesh.mirror: the profile on y = 0 is not a loop")
    start = int(boundary[0, 0])
    loop, prev = [start], None
    while True:
        a = loop[-1]
        b = nxt[a][0] if nxt[a][0] != prev else nxt[a][1]
        if b == start:
            break
        loop.append(b)
        prev = a
    if len(loop) != len(nxt):
        raise ValueError("cfd.options.su2.volume_mesh.mirror: the profile on y = 0 is not one loop")
    return half, np.asarray(loop)


def _plane_and_hemisphere(gmsh, profile_xyz, centre, radius, h_wall, h_far):
    """gmsh's 2-D mesh of the far-field hemisphere y >= 0 and of the symmetry plane between its
    circle and the profile polygon: (node xyz, hemisphere triangles, plane triangles), node
    indices 0.. with the profile's nodes first, in its order."""
    geo = gmsh.model.geo
    c = geo.addPoint(*centre, h_far)
    pole = geo.addPoint(centre[0], centre[1] + radius, centre[2], h_far)
    eq = [
        geo.addPoint(centre[0] + radius * math.cos(a), 0.0, centre[2] + radius * math.sin(a), h_far)
        for a in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi)
    ]
    arcs = [geo.addCircleArc(eq[i], c, eq[(i + 1) % 4]) for i in range(4)]
    meridians = [geo.addCircleArc(pole, c, e) for e in eq]
    patches = []
    for i in range(4):
        loop = geo.addCurveLoop([arcs[i], -meridians[(i + 1) % 4], meridians[i]])
        patches.append(geo.addSurfaceFilling([loop], sphereCenterTag=c))
    pts = [geo.addPoint(*p, h_wall) for p in profile_xyz]
    lines = [geo.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    plane = geo.addPlaneSurface([geo.addCurveLoop(arcs), geo.addCurveLoop(lines)])
    geo.synchronize()
    for ln in lines:  # one mesh edge per profile segment: the wall's own nodes
        gmsh.model.mesh.setTransfiniteCurve(ln, 2)
    gmsh.model.mesh.generate(2)
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    lookup = np.zeros(int(np.max(tags)) + 1, dtype=np.int64)  # gmsh tag -> position in tags
    lookup[np.asarray(tags, dtype=np.int64)] = np.arange(len(tags))
    conn = {
        surf: lookup[np.asarray(gmsh.model.mesh.getElements(2, surf)[2][0], dtype=np.int64)]
        for surf in (*patches, plane)
    }
    first = np.array([lookup[int(gmsh.model.mesh.getNodes(0, p)[0][0])] for p in pts])
    # the profile's nodes first, then the others the triangles use (not the arcs' centre)
    rest = np.setdiff1d(np.unique(np.concatenate(list(conn.values()))), first)
    order = np.concatenate([first, rest])
    new = np.full(len(tags), -1, dtype=np.int64)
    new[order] = np.arange(order.size)

    def tris(surfaces):
        return np.concatenate([new[conn[surf]].reshape(-1, 3) for surf in surfaces])

    return xyz[order], tris(patches), tris([plane])


def _mirror_partner(points: np.ndarray, tol: float) -> np.ndarray:
    """Index of every point's mirror image (y -> -y) among ``points``, within ``tol``."""
    from scipy.spatial import cKDTree

    dist, j = cKDTree(points).query(points * np.array([1.0, -1.0, 1.0]))
    if dist.max() > tol:
        raise ValueError(
            "cfd.options.su2.volume_mesh.mirror: the surface mesh is not mirror-symmetric about "
            f"the x-z plane (a node's mirror image is {dist.max():.3g} m from the nearest node); "
            "give an even mesh.n_circumferential, a multiple of 4"
        )
    return j


def mirrored_volume(surface: SurfaceMesh, wall: np.ndarray, opt, h_wall: float):
    """The mirror-symmetric volume of the module docstring: (points, tetrahedra (VTK 10 node
    order), wall triangles, far-field triangles), from the surface's ``wall`` triangles and the
    :class:`cfd_adapters.su2_mesh.VolumeMeshOptions` ``opt``, wall cell size ``h_wall``."""
    import gmsh

    nodes = np.asarray(surface.nodes_m, dtype=float)
    n_s = nodes.shape[0]
    length = float(np.ptp(nodes[:, 0]))
    tol = PLANE_TOLERANCE * length
    partner = _mirror_partner(nodes, tol)
    half, profile = _half_wall(surface, wall, tol)
    centre = np.array([nodes[:, 0].min() + 0.5 * length, 0.0, 0.0])
    radius = opt.farfield_body_lengths * length
    h_far = opt.farfield_size_m or radius / 6.0
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("su2_symmetry_plane")
        xyz2, hemi, plane = _plane_and_hemisphere(
            gmsh, nodes[profile] * np.array([1.0, 0.0, 1.0]), centre, radius, h_wall, h_far
        )
    except Exception as exc:
        raise RuntimeError(f"gmsh could not mesh the symmetry plane: {exc}") from exc
    finally:
        gmsh.finalize()
    # the half boundary B: the half wall's nodes (surface ids wall_ids), then the 2-D mesh's
    # nodes off the profile; the 2-D mesh's index t maps to B by to_b
    wall_ids = np.unique(half)
    n_w = wall_ids.size
    local = np.full(n_s, -1, dtype=np.int64)
    local[wall_ids] = np.arange(n_w)
    n_prof = profile.size
    to_b = np.concatenate([local[profile], n_w + np.arange(xyz2.shape[0] - n_prof)])
    b_points = np.concatenate([nodes[wall_ids], xyz2[n_prof:]])
    b_points[np.abs(b_points[:, 1]) <= tol, 1] = 0.0
    size = size_formula(nodes, opt, h_wall, h_far)
    tags, xyz, etypes, econn = tetrahedra_between(
        gmsh, b_points, [local[half], to_b[hemi], to_b[plane]], size
    )
    xyz, index = renumbered(tags, xyz, b_points.shape[0])  # H: B first, then the interior
    if np.abs(xyz[: b_points.shape[0]] - b_points).max() > tol:
        raise RuntimeError("gmsh moved or renumbered the boundary nodes of the half volume")
    on_plane = np.abs(xyz[:, 1]) <= tol
    xyz[on_plane, 1] = 0.0
    n_h = xyz.shape[0]
    # the final numbering: the surface's nodes in its order (y >= 0 from H, y < 0 their
    # mirrors), then H's other nodes, then the mirrors of those off the plane
    rest = np.arange(n_w, n_h)
    final = np.concatenate([wall_ids, n_s + np.arange(rest.size)])
    mirrored = np.concatenate([partner[wall_ids], final[n_w:]])
    off = rest[~on_plane[rest]]
    mirrored[off] = n_s + rest.size + np.arange(off.size)
    n_total = n_s + rest.size + off.size
    points = np.empty((n_total, 3))
    points[mirrored] = xyz * np.array([1.0, -1.0, 1.0])
    points[final] = xyz
    points[:n_s] = nodes  # the surface's own coordinates, bit for bit
    if [int(t) for t in etypes] != [4]:  # gmsh type 4: 4-node tetrahedra, VTK's node order
        raise RuntimeError(f"gmsh meshed the half volume with element types {list(etypes)}")
    h = index[np.asarray(econn[0], dtype=np.int64)].reshape(-1, 4)
    image = mirrored[h]
    image[:, [0, 1]] = image[:, [1, 0]]  # a mirror turns the orientation: swap two nodes
    tets = np.concatenate([final[h], image])
    far = to_b[hemi]  # B = the first nodes of H
    # outward from the sphere's centre, as the unsymmetric mesh's icosphere faces
    p0, p1, p2 = (b_points[far[:, i]] for i in range(3))
    inward = np.einsum("ij,ij->i", np.cross(p1 - p0, p2 - p0), p0 + p1 + p2 - 3 * centre) < 0
    far[inward] = far[inward][:, [1, 0, 2]]
    far_all = np.concatenate([final[far], mirrored[far][:, [1, 0, 2]]])
    # the wall marker: the half wall and its mirror image (a mirrored quad is split along its
    # other diagonal, so these are the volume mesh's faces, not wall_triangles' on y < 0)
    hw = local[half]
    wall = np.concatenate([final[hw], mirrored[hw][:, [1, 0, 2]]])
    log.info(
        "mirrored volume mesh: %d nodes (%d on the plane y = 0), %d tetrahedra, far field %.1f m",
        n_total,
        int(on_plane.sum()),
        tets.shape[0],
        radius,
    )
    return points, tets, wall, far_all
