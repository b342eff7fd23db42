"""gmsh steps shared by the SU2 volume meshes (cfd_adapters/su2_mesh.py, the unsymmetric mesh,
and cfd_adapters/su2_mirror_mesh.py, the mirrored one): the tetrahedra inside a closed loop of
discrete triangle surfaces, and gmsh's nodes back in the caller's numbering."""

import numpy as np


def tetrahedra_between(gmsh, points, surfaces, size_formula: str):
    """gmsh's tetrahedra inside the closed loop of discrete triangle ``surfaces`` (index arrays
    into ``points``; node tag = index + 1, each node added with the first surface that uses it,
    so a surface may use only nodes of itself and of the surfaces before it), sized by
    ``size_formula`` of the distance to the first surface (``F{d}`` stands for that field):
    gmsh's node tags and coordinates, element types and connectivities of the volume."""
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("su2_volume")
        owned = np.zeros(points.shape[0], dtype=bool)
        for k, tris in enumerate(surfaces, start=1):
            gmsh.model.addDiscreteEntity(2, k)
            mine = np.unique(tris)
            mine = mine[~owned[mine]]
            owned[mine] = True
            gmsh.model.mesh.addNodes(2, k, mine + 1, points[mine].ravel())
            gmsh.model.mesh.addElementsByType(k, 2, [], (tris + 1).ravel())
        loop = gmsh.model.geo.addSurfaceLoop(list(range(1, len(surfaces) + 1)))
        gmsh.model.geo.addVolume([loop], 1)
        gmsh.model.geo.synchronize()
        fd = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(fd, "SurfacesList", [1])
        fm = gmsh.model.mesh.field.add("MathEval")
        gmsh.model.mesh.field.setString(fm, "F", size_formula.format(d=fd))
        gmsh.model.mesh.field.setAsBackgroundMesh(fm)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.model.mesh.generate(3)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        etypes, _, econn = gmsh.model.mesh.getElements(3, 1)
    except Exception as exc:
        raise RuntimeError(f"gmsh could not mesh the volume: {exc}") from exc
    finally:
        gmsh.finalize()
    return tags, xyz, etypes, econn


def renumbered(tags, xyz, n0: int):
    """Node coordinates in tag order and the map tag -> volume node index, checking that the
    first ``n0`` nodes (the wall's) kept their numbers 0..n0-1."""
    tags = np.asarray(tags, dtype=np.int64)
    order = np.argsort(tags)
    tags, xyz = tags[order], np.asarray(xyz, dtype=float).reshape(-1, 3)[order]
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(tags.size)
    if not np.array_equal(index[1 : n0 + 1], np.arange(n0)):
        raise RuntimeError("gmsh renumbered the wall nodes (a bug in the mesh generator)")
    return xyz, index


def size_formula(nodes: np.ndarray, opt, h_wall: float, h_far: float) -> str:
    """gmsh's MathEval cell size of the volume (``opt`` a ``VolumeMeshOptions`` of
    cfd_adapters/su2_mesh.py): ``h_wall`` growing at ``opt.growth`` with the distance to the wall
    (``F{d}``, the distance field), capped at ``h_far``; with ``opt.wake_length_m`` also at most
    ``h_wall`` growing from a cylinder on the axis behind the base plane (the body's largest x)."""
    size = f"Min({h_wall:.9g} + {opt.growth:.9g} * F{{d}}, {h_far:.9g})"
    if not opt.wake_length_m:
        return size
    x = nodes[:, 0]
    x_base = float(x.max())
    r = np.hypot(nodes[:, 1], nodes[:, 2])
    r_wake = opt.wake_radius_m or 1.5 * float(r[x >= x_base - 0.05 * np.ptp(x)].max())
    x_end = x_base + opt.wake_length_m
    # distance to the cylinder x_base <= x <= x_end, r <= r_wake (0 inside it)
    d = (
        f"Sqrt((Max(0, x - {x_end:.9g}) + Max(0, {x_base:.9g} - x))^2"
        f" + Max(0, Sqrt(y^2 + z^2) - {r_wake:.9g})^2)"
    )
    return f"Min({size}, {h_wall:.9g} + {opt.growth:.9g} * {d})"
