"""Volume meshes for SU2: generation around the vehicle surface, and SU2's native ``.su2`` format.

The volume mesh is built by gmsh (``pip install -e '.[su2]'``) from the *discrete* surface mesh of
the workflow: every quad is split into two triangles, so the wall vertices of the volume mesh are
exactly the nodes of the surface mesh (same coordinates, same order: volume node ``i`` is surface
node ``i`` for ``i < n_surface_nodes``). The displacement field of an unsteady run is then known at
every wall vertex without interpolation, and nodal Cp maps to panels exactly (see
:mod:`cfd_adapters.su2_io`). The far field is a triangulated sphere centred on the body, of radius
``farfield_body_lengths`` body lengths; the cell size grows linearly with the distance to the wall
from the wall size (the mean surface edge) at ``growth`` metres per metre, up to the far-field
edge size.

meshio 5.3.5 cannot write ``.su2`` (its writer stops after the first marker and its reader turns
marker names into integers), so :func:`write_su2` and :func:`read_su2` are small, vectorised and
tested against a mesh SU2 itself used. Element type ids are VTK's, as in SU2.
"""

import io
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cfd_adapters.contract import SurfaceMesh
from cfd_adapters.su2_gmsh import renumbered, size_formula, tetrahedra_between

log = logging.getLogger(__name__)

#: VTK element type id -> number of nodes, for the types SU2 reads
VTK_NODES = {3: 2, 5: 3, 9: 4, 10: 4, 12: 8, 13: 6, 14: 5}
#: gmsh element type id -> VTK type id (first-order elements, same node order)
GMSH_TO_VTK = {1: 3, 2: 5, 3: 9, 4: 10, 5: 12, 6: 13, 7: 14}


@dataclass
class VolumeMesh:
    """An SU2 mesh: points, volume elements and named boundary markers (0-based node ids).

    Attributes
    ----------
    points : ndarray, shape (n_points, ndime)
        Node coordinates in metres.
    elements : dict of int to ndarray
        Volume (or, in 2-D, surface) elements per VTK type id, each ``(n_elem, n_nodes_of_type)``.
    markers : dict of str to dict of int to ndarray
        Boundary elements per marker name, per VTK type id.
    """

    points: np.ndarray
    elements: dict[int, np.ndarray]
    markers: dict[str, dict[int, np.ndarray]] = field(default_factory=dict)

    @property
    def ndime(self) -> int:
        return int(self.points.shape[1])

    @property
    def n_elements(self) -> int:
        return int(sum(c.shape[0] for c in self.elements.values()))

    def marker_nodes(self, marker: str) -> np.ndarray:
        """Sorted unique node ids of a marker; raises ``KeyError`` naming the known markers."""
        if marker not in self.markers:
            raise KeyError(
                f"marker {marker!r} not in the mesh (markers: {sorted(self.markers)}); "
                "name the wall marker with cfd.options.su2.wall_marker"
            )
        return np.unique(np.concatenate([c.ravel() for c in self.markers[marker].values()]))


def _rows(table: np.ndarray, fmt: str) -> str:
    """Text of a 2-D table, one line per row (``np.savetxt`` into memory)."""
    if table.shape[0] == 0:
        return ""
    buf = io.StringIO()
    np.savetxt(buf, table, fmt=fmt, delimiter="\t")
    return buf.getvalue()


def _element_block(elems: dict[int, np.ndarray], with_index: bool, start: int = 0) -> str:
    out, k = [], start
    for vtk, conn in elems.items():
        conn = np.asarray(conn, dtype=np.int64)
        if conn.ndim != 2 or conn.shape[1] != VTK_NODES[vtk]:
            raise ValueError(
                f"elements of VTK type {vtk}: shape {conn.shape}, expected (n, {VTK_NODES[vtk]})"
            )
        n = conn.shape[0]
        cols = [np.full((n, 1), vtk, dtype=np.int64), conn]
        if with_index:
            cols.append(np.arange(k, k + n, dtype=np.int64)[:, None])
        k += n
        out.append(_rows(np.hstack(cols), "%d"))
    return "".join(out)


def su2_text(mesh: VolumeMesh) -> str:
    """The ``.su2`` text of a mesh (the layout SU2 writes: tabs, element and point indices)."""
    n_pts = mesh.points.shape[0]
    parts = [f"NDIME= {mesh.ndime}\n", f"NELEM= {mesh.n_elements}\n"]
    parts.append(_element_block(mesh.elements, with_index=True))
    parts.append(f"NPOIN= {n_pts}\n")
    fmt = "\t" + "\t".join(["%.15e"] * mesh.ndime) + "\t%d"
    table = np.hstack([np.asarray(mesh.points, dtype=float), np.arange(n_pts)[:, None]])
    if n_pts:
        buf = io.StringIO()
        np.savetxt(buf, table, fmt=fmt)
        parts.append(buf.getvalue())
    parts.append(f"NMARK= {len(mesh.markers)}\n")
    for name, elems in mesh.markers.items():
        if not name or any(c.isspace() for c in name):
            raise ValueError(f"marker name {name!r}: give a non-empty name without spaces")
        parts.append(f"MARKER_TAG= {name}\n")
        parts.append(f"MARKER_ELEMS= {sum(c.shape[0] for c in elems.values())}\n")
        parts.append(_element_block(elems, with_index=False))
    return "".join(parts)


def write_su2(mesh: VolumeMesh, path: str | Path) -> None:
    """Write ``mesh`` in SU2's native format, atomically (a partial file never has the name)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    try:
        tmp.write_text(su2_text(mesh))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _int_table(lines: list[str], ncols: int) -> np.ndarray:
    return np.array(" ".join(lines).split(), dtype=np.int64).reshape(-1, ncols)


def _read_elements(lines: list[str], n: int, start: int, where: str) -> tuple[dict, int]:
    """Parse ``n`` element lines from ``start``; group by VTK type (one pass per type)."""
    block = lines[start : start + n]
    if len(block) != n:
        raise ValueError(f"{where}: expected {n} element lines, found {len(block)}")
    types = np.array([ln.split(None, 1)[0] for ln in block], dtype=np.int64)
    out: dict[int, np.ndarray] = {}
    for vtk in np.unique(types):
        if int(vtk) not in VTK_NODES:
            raise ValueError(f"{where}: unknown VTK element type {vtk}")
        sel = [block[i] for i in np.flatnonzero(types == vtk)]
        width = len(sel[0].split())
        tab = _int_table(sel, width)
        out[int(vtk)] = tab[:, 1 : 1 + VTK_NODES[int(vtk)]]
    return out, start + n


def read_su2(path: str | Path) -> VolumeMesh:
    """Read a single-zone ``.su2`` mesh (any element types, named markers).

    Raises
    ------
    ValueError
        With one line naming the file and what is wrong, on a malformed or multi-zone file.
    """
    path = Path(path)
    lines = [ln.split("%", 1)[0].strip() for ln in path.read_text().splitlines()]
    lines = [ln for ln in lines if ln]

    def keyval(i: int, key: str) -> str:
        if i >= len(lines) or not lines[i].upper().startswith(key):
            got = lines[i] if i < len(lines) else "end of file"
            raise ValueError(f"{path}: expected '{key}' at line {i + 1} of content, got {got!r}")
        return lines[i].split("=", 1)[1].strip()

    if any(ln.upper().startswith("NZONE") for ln in lines):
        raise ValueError(f"{path}: multi-zone meshes are not supported; give a single-zone mesh")
    i = 0
    ndime = int(keyval(i, "NDIME="))
    nelem = int(keyval(i + 1, "NELEM="))
    elements, i = _read_elements(lines, nelem, i + 2, f"{path} NELEM")
    npoin = int(keyval(i, "NPOIN=").split()[0])
    tab = np.array(" ".join(lines[i + 1 : i + 1 + npoin]).split(), dtype=float)
    width = tab.size // max(npoin, 1)
    if npoin and (tab.size % npoin or width < ndime):
        raise ValueError(f"{path}: NPOIN block does not hold {npoin} points of {ndime} coordinates")
    points = tab.reshape(npoin, width)[:, :ndime] if npoin else np.zeros((0, ndime))
    i += 1 + npoin
    nmark = int(keyval(i, "NMARK="))
    i += 1
    markers: dict[str, dict[int, np.ndarray]] = {}
    for _ in range(nmark):
        name = keyval(i, "MARKER_TAG=")
        n = int(keyval(i + 1, "MARKER_ELEMS="))
        markers[name], i = _read_elements(lines, n, i + 2, f"{path} marker {name}")
    return VolumeMesh(points, elements, markers)


# --------------------------------------------------------------------------- generation
def icosphere(level: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit icosphere: vertices (n, 3) and outward triangles (m, 3), ``level`` subdivisions."""
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=float,
    )
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    for _ in range(level):
        edges = np.sort(np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        mid = v.shape[0] + inv.reshape(3, -1).T  # (m, 3): midpoints of edges 01, 12, 20
        v = np.vstack([v, 0.5 * (v[uniq[:, 0]] + v[uniq[:, 1]])])
        a, b, c = f.T
        ab, bc, ca = mid.T
        f = np.vstack([np.c_[a, ab, ca], np.c_[b, bc, ab], np.c_[c, ca, bc], np.c_[ab, bc, ca]])
    return v / np.linalg.norm(v, axis=1)[:, None], f


def wall_triangles(surface: SurfaceMesh) -> np.ndarray:
    """The surface panels as triangles (each quad split along its 0-2 diagonal), node ids."""
    tris = []
    for kind, cells in surface.blocks:
        if kind == "quad":
            tris += [cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]]
        elif kind == "triangle":
            tris.append(cells)
        else:
            raise ValueError(f"surface block {kind!r}: only quads and triangles are supported")
    return np.vstack(tris).astype(np.int64)


def mean_edge_length(surface: SurfaceMesh) -> float:
    """Mean edge length of the wall triangulation (the default wall cell size)."""
    t = wall_triangles(surface)
    p = surface.nodes_m[t]
    return float(np.linalg.norm(p - np.roll(p, 1, axis=1), axis=-1).mean())


@dataclass(frozen=True)
class VolumeMeshOptions:
    """Settings of the generated volume mesh (``cfd.options.su2.volume_mesh``).

    Attributes
    ----------
    farfield_body_lengths : float
        Far-field sphere radius in body lengths (centred on the body mid-length).
    growth : float
        Cell size growth with distance to the wall, metres per metre.
    wall_size_m : float or None
        Cell size at the wall; default the mean edge of the surface mesh.
    farfield_size_m : float or None
        Cell size at the far field; default a sixth of the far-field radius.
    wall_marker, farfield_marker : str
        Marker names written to the mesh.
    mirror : bool
        Mesh the half domain y >= 0 and mirror it: a mesh symmetric about the x-z plane, for
        ``motion.excitation: mirror_pairs`` (cfd_adapters/su2_mirror_mesh.py).
    wake_length_m : float
        Keep the wall size in a cylinder behind the base, this long (0: no such cylinder); the
        size grows at ``growth`` from the cylinder as from the wall. For resolving the shear
        layer and the convected wake that a sharp base edge sheds.
    wake_radius_m : float or None
        Radius of that cylinder; default 1.5 times the largest radius of the body's last 5 %.
    """

    farfield_body_lengths: float = 10.0
    growth: float = 0.25
    wall_size_m: float | None = None
    farfield_size_m: float | None = None
    wall_marker: str = "wall"
    farfield_marker: str = "farfield"
    mirror: bool = False
    wake_length_m: float = 0.0
    wake_radius_m: float | None = None

    def __post_init__(self):
        for key in ("farfield_body_lengths", "growth"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"cfd.options.su2.volume_mesh.{key} = {v!r}: must be > 0")
        v = self.wake_length_m
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ValueError(
                f"cfd.options.su2.volume_mesh.wake_length_m = {v!r}: give a length >= 0 in "
                "metres (0: no wake refinement)"
            )
        v = self.wake_radius_m
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(
                f"cfd.options.su2.volume_mesh.wake_radius_m = {v!r}: give a radius > 0 in "
                "metres, or leave it out for 1.5 base radii"
            )
        if self.farfield_body_lengths < 2:
            raise ValueError(
                f"cfd.options.su2.volume_mesh.farfield_body_lengths = "
                f"{self.farfield_body_lengths!r}: give at least 2 body lengths (10 or more for "
                "a far field that does not reflect)"
            )


def build_volume_mesh(surface: SurfaceMesh, options: VolumeMeshOptions | None = None) -> VolumeMesh:
    """Tetrahedral volume mesh between the vehicle surface and a spherical far field (gmsh).

    Parameters
    ----------
    surface : SurfaceMesh
        The workflow's closed surface mesh; its nodes become volume nodes ``0..n_nodes-1``.
    options : VolumeMeshOptions, optional
        Far-field distance, sizes and marker names.

    Returns
    -------
    VolumeMesh
        Tetrahedra (VTK 10), and the wall and far-field markers as triangles (VTK 5).

    Raises
    ------
    ImportError
        When gmsh is not installed, naming how to install it.
    RuntimeError
        When gmsh fails to mesh the volume.
    """
    try:
        import gmsh
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the su2 adapter builds its volume mesh with gmsh, which is not installed: "
            "pip install -e '.[su2]' (or give cfd.options.su2.mesh_file)"
        ) from exc
    opt = options or VolumeMeshOptions()
    if opt.mirror:
        from cfd_adapters.su2_mirror_mesh import mirrored_volume

        wall = wall_triangles(surface)
        points, tets, wall_faces, far_faces = mirrored_volume(
            surface, wall, opt, opt.wall_size_m or mean_edge_length(surface)
        )
        return VolumeMesh(
            points,
            {10: tets},
            {opt.wall_marker: {5: wall_faces}, opt.farfield_marker: {5: far_faces}},
        )
    nodes = np.asarray(surface.nodes_m, dtype=float)
    wall = wall_triangles(surface)
    length = float(np.ptp(nodes[:, 0]))
    centre = np.array([nodes[:, 0].min() + 0.5 * length, 0.0, 0.0])
    radius = opt.farfield_body_lengths * length
    h_wall = opt.wall_size_m or mean_edge_length(surface)
    h_far = opt.farfield_size_m or radius / 6.0
    level = int(np.clip(math.ceil(math.log2(1.05 * radius / h_far)), 1, 7))
    sv, sf = icosphere(level)
    sv = centre + radius * sv
    n0 = nodes.shape[0]
    tags, xyz, etypes, econn = tetrahedra_between(
        gmsh,
        np.concatenate([nodes, sv]),
        [wall, sf + n0],
        size_formula(nodes, opt, h_wall, h_far),
    )
    xyz, index = renumbered(tags, xyz, n0)
    elements: dict[int, np.ndarray] = {}
    for et, conn in zip(etypes, econn, strict=True):
        vtk = GMSH_TO_VTK[int(et)]
        elements[vtk] = index[np.asarray(conn, dtype=np.int64)].reshape(-1, VTK_NODES[vtk])
    mesh = VolumeMesh(
        xyz,
        elements,
        {opt.wall_marker: {5: wall}, opt.farfield_marker: {5: index[sf + n0 + 1]}},
    )
    log.info(
        "volume mesh: %d nodes, %d cells, far field %.1f m (%g body lengths), wall size %.3g m,"
        " wake refined over %g m",
        xyz.shape[0],
        mesh.n_elements,
        radius,
        opt.farfield_body_lengths,
        h_wall,
        opt.wake_length_m,
    )
    return mesh


def main(snakemake) -> None:  # pragma: no cover - run by Snakemake
    """Rule ``su2_volume_mesh``: the surface of the workflow -> ``results/mesh/volume.su2``."""
    import logging as _logging

    _logging.basicConfig(
        filename=str(snakemake.log[0]),
        level=_logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    surface = SurfaceMesh.read(snakemake.input.surface)
    write_su2(
        build_volume_mesh(surface, VolumeMeshOptions(**snakemake.params.options)),
        snakemake.output[0],
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
