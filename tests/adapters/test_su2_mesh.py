"""The .su2 writer and reader against the mesh SU2 8.1 used, and the gmsh volume mesh."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from cfd_adapters.su2_mesh import (
    VolumeMesh,
    VolumeMeshOptions,
    build_volume_mesh,
    icosphere,
    read_su2,
    su2_text,
    write_su2,
)
from scripts.mesh.surface_mesh import build_surface_mesh

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "tests" / "data" / "su2-reference"  # real SU2 8.1 files (README there)


@pytest.fixture(scope="module")
def vehicle_geometry():
    return yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())["geometry"]


@pytest.fixture(scope="module")
def small_surface():
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    return build_surface_mesh(veh["geometry"], 1.0, 8, 4)


def test_reference_mesh_structure():
    m = read_su2(REF / "mesh.su2")
    assert m.ndime == 2 and m.points.shape == (5233, 2)
    assert list(m.elements) == [5] and m.elements[5].shape == (10216, 3)
    assert list(m.markers) == ["airfoil", "farfield"]
    assert m.markers["airfoil"][3].shape == (200, 2) and m.markers["farfield"][3].shape == (50, 2)
    assert m.marker_nodes("airfoil").size == 200
    assert m.elements[5].min() == 0 and m.elements[5].max() == 5232


def test_writer_reproduces_reference_file(tmp_path):
    """Read and write back: the text SU2 wrote, line for line."""
    m = read_su2(REF / "mesh.su2")
    out = tmp_path / "mesh.su2"
    write_su2(m, out)
    assert out.read_text() == (REF / "mesh.su2").read_text()
    assert not list(tmp_path.glob(".*partial*"))


def test_round_trip_3d_mixed_elements(tmp_path):
    pts = np.random.default_rng(0).random((12, 3))
    m = VolumeMesh(
        pts,
        {
            10: np.array([[0, 1, 2, 3], [4, 5, 6, 7]]),
            12: np.arange(8)[None, :] + 4,
            13: np.array([[0, 1, 2, 3, 4, 5]]),
            14: np.array([[0, 1, 2, 3, 11]]),
        },
        {
            "wall": {5: np.array([[0, 1, 2]]), 9: np.array([[0, 1, 2, 3]])},
            "farfield": {5: np.array([[8, 9, 10]])},
        },
    )
    write_su2(m, tmp_path / "m.su2")
    r = read_su2(tmp_path / "m.su2")
    np.testing.assert_allclose(r.points, pts, rtol=1e-15)
    assert set(r.elements) == {10, 12, 13, 14} and r.n_elements == 5
    for k in m.elements:
        np.testing.assert_array_equal(r.elements[k], m.elements[k])
    assert list(r.markers) == ["wall", "farfield"]
    np.testing.assert_array_equal(r.markers["wall"][9], [[0, 1, 2, 3]])
    np.testing.assert_array_equal(r.marker_nodes("wall"), [0, 1, 2, 3])
    text = su2_text(m)
    assert "NDIME= 3\nNELEM= 5\n" in text and "MARKER_TAG= farfield\nMARKER_ELEMS= 1\n" in text


def test_bad_inputs_are_one_line_errors(tmp_path):
    m = VolumeMesh(
        np.zeros((3, 3)), {5: np.array([[0, 1, 2]])}, {"my wall": {3: np.array([[0, 1]])}}
    )
    with pytest.raises(ValueError, match="without spaces"):
        su2_text(m)
    bad = tmp_path / "bad.su2"
    bad.write_text("NDIME= 3\nNELEM= 2\n10\t0\t1\t2\t3\t0\n")
    with pytest.raises(ValueError, match="expected 2 element lines"):
        read_su2(bad)
    with pytest.raises(KeyError, match="wall_marker"):
        VolumeMesh(np.zeros((1, 3)), {}, {}).marker_nodes("wall")


def test_icosphere_is_closed_and_outward():
    v, f = icosphere(2)
    assert v.shape == (162, 3) and f.shape == (320, 3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0)
    p = v[f]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all((n * p.mean(1)).sum(1) > 0)
    # closed: every edge in exactly two triangles
    e = np.sort(np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    assert np.all(counts == 2)


def test_generated_volume_mesh(small_surface, tmp_path):
    pytest.importorskip("gmsh")
    opt = VolumeMeshOptions(farfield_body_lengths=4.0, growth=0.5)
    m = build_volume_mesh(small_surface, opt)
    n0 = small_surface.n_nodes
    # the wall is the surface mesh: same nodes, same order
    np.testing.assert_array_equal(m.points[:n0], small_surface.nodes_m)
    np.testing.assert_array_equal(m.marker_nodes("wall"), np.arange(n0))
    assert set(m.markers) == {"wall", "farfield"} and list(m.elements) == [10]
    quads = small_surface.blocks[0][1].shape[0]
    tris = small_surface.blocks[1][1].shape[0]
    assert m.markers["wall"][5].shape[0] == 2 * quads + tris
    tet = m.points[m.elements[10]]
    vol = (
        np.einsum(
            "ij,ij->i",
            np.cross(tet[:, 1] - tet[:, 0], tet[:, 2] - tet[:, 0]),
            tet[:, 3] - tet[:, 0],
        )
        / 6
    )
    assert np.all(vol > 0)  # VTK orientation, no inverted cell
    far = m.points[m.marker_nodes("farfield")]
    length = np.ptp(small_surface.nodes_m[:, 0])
    np.testing.assert_allclose(
        np.linalg.norm(far - [length / 2, 0, 0], axis=1), 4.0 * length, rtol=1e-9
    )
    write_su2(m, tmp_path / "v.su2")
    r = read_su2(tmp_path / "v.su2")
    assert r.n_elements == m.n_elements and set(r.markers) == {"wall", "farfield"}


def _faces(tets):
    f = np.concatenate(
        [tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]]
    )
    return np.sort(f, axis=1)


@pytest.mark.parametrize("base_spacing", [None, 0.5])
def test_mirrored_volume_mesh_is_symmetric(small_surface, vehicle_geometry, base_spacing):
    """volume_mesh.mirror: the half domain meshed and mirrored (cfd_adapters/su2_mirror_mesh.py):
    every node's mirror image is a node (to round-off: the surface's own coordinates), every
    tetrahedron's is a tetrahedron, no cell inverted, the markers are exactly the boundary
    faces, the wall's nodes are the surface's, first and in order; with the base in one fan or
    in rings (mesh.base_spacing_m). A surface with no nodes on y = 0 (points around not a
    multiple of 4) is refused in one line."""
    pytest.importorskip("gmsh")
    from scipy.spatial import cKDTree

    # 12 around: nodes on y = 0
    surface = build_surface_mesh(vehicle_geometry, 1.0, 12, 4, base_spacing_m=base_spacing)
    m = build_volume_mesh(surface, VolumeMeshOptions(4.0, 0.5, mirror=True))
    n0 = surface.n_nodes
    np.testing.assert_array_equal(m.points[:n0], surface.nodes_m)
    np.testing.assert_array_equal(m.marker_nodes("wall"), np.arange(n0))
    dist, image = cKDTree(m.points).query(m.points * [1.0, -1.0, 1.0])
    assert dist.max() < 1e-12
    tets = m.elements[10]
    assert set(map(tuple, np.sort(tets, axis=1))) == set(map(tuple, np.sort(image[tets], axis=1)))
    p = m.points[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    assert np.all(vol > 0)
    faces, count = np.unique(_faces(tets), axis=0, return_counts=True)
    assert count.max() == 2
    boundary = set(map(tuple, faces[count == 1]))
    markers = np.concatenate([m.markers["wall"][5], m.markers["farfield"][5]])
    assert boundary == set(map(tuple, np.sort(markers, axis=1)))
    assert len(markers) == len(boundary)
    far = m.points[m.markers["farfield"][5]]
    centre = [np.ptp(surface.nodes_m[:, 0]) / 2, 0, 0]
    out = np.einsum(
        "ij,ij->i", np.cross(far[:, 1] - far[:, 0], far[:, 2] - far[:, 0]), far.mean(1) - centre
    )
    assert np.all(out > 0)  # outward, as the icosphere's faces
    with pytest.raises(ValueError, match="multiple of 4"):
        build_volume_mesh(
            build_surface_mesh(vehicle_geometry, 1.0, 10, 4), VolumeMeshOptions(mirror=True)
        )


def test_volume_mesh_options_are_checked():
    with pytest.raises(ValueError, match="farfield_body_lengths"):
        VolumeMeshOptions(farfield_body_lengths=1.0)
    with pytest.raises(ValueError, match="growth"):
        VolumeMeshOptions(growth=-1)
    with pytest.raises(ValueError, match="wake_length_m = -1"):
        VolumeMeshOptions(wake_length_m=-1)
    with pytest.raises(ValueError, match="wake_radius_m = 0"):
        VolumeMeshOptions(wake_radius_m=0)


@pytest.mark.parametrize("mirror", [False, True])
def test_wake_refinement_keeps_the_wall_size_behind_the_base(small_surface, mirror):
    """volume_mesh.wake_length_m: the cells in the cylinder of 1.5 base radii behind the base
    have the wall size (their mean edge within 50 % of it; gmsh's tets of a uniform size have a
    mean edge of 1.29 times it), where without the option they grow with the distance to the
    base; without it the size formula is the plain one (so existing meshes are unchanged), and
    the cells ahead of the base plane are the same in number."""
    pytest.importorskip("gmsh")
    from cfd_adapters.su2_gmsh import size_formula

    h, length = 0.6, 8.0
    nodes = small_surface.nodes_m
    x_base = nodes[:, 0].max()
    r_wake = 1.5 * np.hypot(nodes[:, 1], nodes[:, 2]).max()
    plain = VolumeMeshOptions(4.0, 0.5, wall_size_m=h, mirror=mirror)
    assert size_formula(nodes, plain, h, 10.0) == "Min(0.6 + 0.5 * F{d}, 10)"

    def cells(opt):
        m = build_volume_mesh(small_surface, opt)
        p = m.points[m.elements[10]]
        c = p.mean(axis=1)
        inside = (c[:, 0] > x_base + h) & (c[:, 0] < x_base + length - h)
        inside &= np.hypot(c[:, 1], c[:, 2]) < r_wake - h
        edge = np.linalg.norm(p[:, [0, 0, 0, 1, 1, 2]] - p[:, [1, 2, 3, 2, 3, 3]], axis=-1)
        return edge[inside].mean(), np.sum(c[:, 0] < x_base - 2 * h), m.n_elements

    e0, ahead0, n0 = cells(plain)
    e1, ahead1, n1 = cells(
        VolumeMeshOptions(4.0, 0.5, wall_size_m=h, mirror=mirror, wake_length_m=length)
    )
    assert e1 < 1.5 * h and e0 > 2.5 * e1  # measured 0.81, 0.87 m (mirrored); 2.58 m without
    assert n1 > n0 and abs(ahead1 - ahead0) < 0.1 * ahead0
