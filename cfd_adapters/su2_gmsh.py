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
