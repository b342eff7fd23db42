"""Mode expansion from the beam axis to surface points (rigid cross-sections)."""

from __future__ import annotations

from types import SimpleNamespace

import meshio
import numpy as np
import pytest

from scripts.common.h5io import read_h5, units_of
from scripts.mesh.modes_on_surface import main
from scripts.mesh.rigid_sections import expand_rigid_sections
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes

RNG = np.random.default_rng(7)
X_NODES = np.sort(np.r_[0.0, RNG.uniform(0.0, 10.0, 17), 10.0])


def random_points(n: int = 200) -> np.ndarray:
    """Arbitrary 3-D points, including some beyond both ends of the beam."""
    return np.column_stack(
        [RNG.uniform(-1.0, 11.0, n), RNG.uniform(-2.0, 2.0, n), RNG.uniform(-2.0, 2.0, n)]
    )


def test_rigid_translation_is_exact():
    t = np.array([0.3, -1.2, 2.5])
    shapes = np.zeros((1, X_NODES.size, 6))
    shapes[0, :, :3] = t
    p = random_points()
    d = expand_rigid_sections(X_NODES, shapes, p)
    assert d.shape == (1, p.shape[0], 3)
    np.testing.assert_allclose(d[0], np.broadcast_to(t, p.shape), atol=1e-12)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_rigid_rotation_is_exact(axis):
    theta = np.zeros(3)
    theta[axis] = 0.37
    axis_points = np.column_stack([X_NODES, np.zeros_like(X_NODES), np.zeros_like(X_NODES)])
    shapes = np.zeros((1, X_NODES.size, 6))
    shapes[0, :, :3] = np.cross(theta, axis_points)  # u = theta x (x_node, 0, 0)
    shapes[0, :, 3:] = theta
    p = random_points()
    d = expand_rigid_sections(X_NODES, shapes, p)
    np.testing.assert_allclose(d[0], np.cross(theta, p), atol=1e-12)


def test_single_mode_2d_input_and_shape_check():
    shapes = np.zeros((X_NODES.size, 6))
    shapes[:, 0] = 1.0
    d = expand_rigid_sections(X_NODES, shapes, random_points(5))
    assert d.shape == (5, 3)
    with pytest.raises(ValueError, match="shapes"):
        expand_rigid_sections(X_NODES, np.zeros((2, 3, 6)), random_points(5))


@pytest.fixture(scope="module")
def beam_modes():
    structure = {
        "elements_per_metre": 2,
        "sections": [
            {"x_start_m": 0.0, "x_end_m": 4.0, "mass_kg": 400.0, "EI_Nm2": 2e7, "radius_m": 0.5},
            {"x_start_m": 4.0, "x_end_m": 10.0, "mass_kg": 900.0, "EI_Nm2": 5e7, "radius_m": 0.6},
        ],
        "payloads": [{"x_m": 3.0, "mass_kg": 50.0, "lateral_stiffness_N_m": 2e6}],
    }
    return free_free_modes(build_beam_model(structure))


def test_sections_stay_plane_and_rigid(beam_modes):
    # a combination of bending (both planes), torsion and axial modes
    shapes = beam_modes.shapes[:12]
    for x in (0.0, 1.3, 4.0, 5.77, 9.99, 10.0):
        ang = RNG.uniform(0, 2 * np.pi, 9)
        rad = RNG.uniform(0.2, 1.5, 9)
        p = np.column_stack([np.full(9, x), rad * np.cos(ang), rad * np.sin(ang)])
        d = expand_rigid_sections(beam_modes.beam_x_m, shapes, p)
        centre = expand_rigid_sections(beam_modes.beam_x_m, shapes, np.array([[x, 0.0, 0.0]]))
        # recover theta from the field: d_i - d_0 = theta x (p_i - p_0) for all pairs
        dp = p[1:] - p[0]
        for m in range(shapes.shape[0]):
            dd = d[m, 1:] - d[m, 0]
            # least-squares theta from dd = -[dp]_x theta
            A = np.concatenate([-_skew(v) for v in dp])
            theta, *_ = np.linalg.lstsq(A, dd.ravel(), rcond=None)
            np.testing.assert_allclose(dd, np.cross(theta, dp), atol=1e-12)
            np.testing.assert_allclose(
                d[m, 0] - centre[m, 0], np.cross(theta, p[0] - [x, 0, 0]), atol=1e-12
            )


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def test_interpolation_reproduces_nodes_and_section_rotations(beam_modes):
    x = beam_modes.beam_x_m
    sh = beam_modes.shapes[:10]
    axis = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    d = expand_rigid_sections(x, sh, axis)
    np.testing.assert_allclose(d, sh[..., :3], atol=1e-12)
    # a point at z = 1 on the section at a node moves by u + theta x (0,0,1):
    # dx = ry, dy = -rx (ry = -duz/dx, rz = duy/dx carried by the Hermite derivative)
    d1 = expand_rigid_sections(x, sh, axis + [0.0, 0.0, 1.0])
    np.testing.assert_allclose(d1[..., 0] - sh[..., 0], sh[..., 4], atol=1e-12)
    np.testing.assert_allclose(d1[..., 1] - sh[..., 1], -sh[..., 3], atol=1e-12)
    d2 = expand_rigid_sections(x, sh, axis + [0.0, 1.0, 0.0])
    np.testing.assert_allclose(d2[..., 0] - sh[..., 0], -sh[..., 5], atol=1e-12)


def test_hermite_between_nodes_matches_cubic():
    # a cubic w(x) is reproduced exactly by Hermite interpolation, in both planes
    x = np.linspace(0.0, 6.0, 7)
    c = np.array([0.1, -0.2, 0.03, 0.004])

    def w(t):
        return c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3

    def dw(t):
        return c[1] + 2 * c[2] * t + 3 * c[3] * t**2

    shapes = np.zeros((2, x.size, 6))
    shapes[0, :, 2], shapes[0, :, 4] = w(x), -dw(x)  # pitch: ry = -duz/dx
    shapes[1, :, 1], shapes[1, :, 5] = w(x), dw(x)  # yaw: rz = +duy/dx
    xs = np.linspace(0.0, 6.0, 61)
    p = np.column_stack([xs, np.zeros_like(xs), np.full_like(xs, 0.5)])
    d = expand_rigid_sections(x, shapes, p)
    # pitch: uz = w, point at z = 0.5 moves in x by ry * 0.5 = -0.5 w'
    np.testing.assert_allclose(d[0, :, 2], w(xs), atol=1e-12)
    np.testing.assert_allclose(d[0, :, 0], -0.5 * dw(xs), atol=1e-12)
    np.testing.assert_allclose(d[1, :, 1], w(xs), atol=1e-12)


def _cylinder_vtu(path, length=10.0, radius=0.5, nx=21, nt=16):
    xs = np.linspace(0.0, length, nx)
    th = np.linspace(0.0, 2 * np.pi, nt, endpoint=False)
    X, T = np.meshgrid(xs, th, indexing="ij")
    pts = np.column_stack([X.ravel(), radius * np.cos(T.ravel()), radius * np.sin(T.ravel())])
    idx = np.arange(nx * nt).reshape(nx, nt)
    quads = np.stack(
        [idx[:-1, :], idx[1:, :], np.roll(idx[1:, :], -1, 1), np.roll(idx[:-1, :], -1, 1)], -1
    ).reshape(-1, 4)
    tris = np.array([[0, 1, 2]]) + 0  # a triangle block too
    meshio.write(path, meshio.Mesh(pts, [("quad", quads), ("triangle", tris)]))
    return pts, quads.shape[0] + 1


def test_main_writes_h5_and_vtu(tmp_path, beam_modes):
    modes = select_modes(beam_modes, n_modes=4, strain_energy_threshold=0.2)
    modes_h5 = tmp_path / "modes.h5"
    modes.to_h5(modes_h5, params={})
    surface = tmp_path / "surface.vtu"
    pts, n_panels = _cylinder_vtu(surface)
    out = SimpleNamespace(
        h5=str(tmp_path / "mesh" / "modes_on_surface.h5"),
        vtu=str(tmp_path / "mesh" / "modes_on_surface.vtu"),
    )
    smk = SimpleNamespace(
        input=SimpleNamespace(modes=str(modes_h5), surface=str(surface)),
        output=out,
        log=[str(tmp_path / "log.txt")],
    )
    main(smk)
    data, attrs = read_h5(out.h5)
    assert attrs["step"] == "modes_on_surface"
    assert list(data["mode_id"]) == list(modes.mode_id)
    assert data["psi_nodes_m"].shape == (4, pts.shape[0], 3)
    assert data["psi_centroids_m"].shape == (4, n_panels, 3)
    np.testing.assert_allclose(
        data["psi_nodes_m"], expand_rigid_sections(modes.beam_x_m, modes.shapes, pts), atol=0
    )
    assert units_of(out.h5)["psi_nodes_m"] == "m"
    mesh = meshio.read(out.vtu)
    assert set(mesh.point_data) == set(modes.mode_id)
    np.testing.assert_allclose(mesh.point_data[modes.mode_id[0]], data["psi_nodes_m"][0])
    assert not list((tmp_path / "mesh").glob(".*partial*"))
