"""The spatial mapping of the modes onto the surface (scripts/mesh/mode_mapping.py): rigid-body
motion reproduced exactly by the RBF mapping from arbitrary and from stick-model grid points,
a rigid-section field reproduced at the grid points and converging between them against a
closed form, the user's module:function contract, and the one-line errors."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import meshio
import numpy as np
import pytest

from scripts.common.h5io import read_h5
from scripts.mesh.mode_mapping import (
    Mapping,
    map_modes,
    rbf_interpolate,
    section_augmented_points,
)
from scripts.mesh.rigid_sections import expand_rigid_sections

ROOT = Path(__file__).resolve().parents[2]
RNG = np.random.default_rng(11)
KERNELS = ["thin_plate_spline", "wendland_c2"]


def rigid_fields(points: np.ndarray) -> np.ndarray:
    """The 6 linearised rigid-body motions (3 translations, 3 rotations) at ``points``,
    (6, n, 3), with arbitrary amplitudes."""
    out = []
    for k in range(3):
        t = np.zeros(3)
        t[k] = 0.3 + k
        out.append(np.broadcast_to(t, points.shape))
    for k in range(3):
        th = np.zeros(3)
        th[k] = 0.05 * (k + 1)
        out.append(np.cross(th, points))
    return np.stack(out)


def cylinder_points(n: int, length: float = 30.0, radius: float = 1.5) -> np.ndarray:
    x = RNG.uniform(-1.0, length + 1.0, n)
    a = RNG.uniform(0, 2 * np.pi, n)
    return np.column_stack([x, radius * np.cos(a), radius * np.sin(a)])


@pytest.mark.parametrize("kernel", KERNELS)
def test_rigid_body_modes_from_arbitrary_grid_points_are_exact(kernel):
    src = np.column_stack([RNG.uniform(0, 30, 150), RNG.normal(0, 1, 150), RNG.normal(0, 1, 150)])
    tgt = cylinder_points(400)
    f_src = rigid_fields(src)  # (6, n_src, 3)
    values = np.moveaxis(f_src, 0, 1).reshape(src.shape[0], -1)
    out = rbf_interpolate(src, values, tgt, kernel).reshape(tgt.shape[0], 6, 3)
    exact = np.moveaxis(rigid_fields(tgt), 0, 1)
    scale = np.abs(exact).max()
    assert np.abs(out - exact).max() <= 1e-12 * scale


def stick_modes(x: np.ndarray, shapes: np.ndarray):
    """A minimal Modes-like object: what the mapping reads."""
    n = shapes.shape[0]
    return SimpleNamespace(
        beam_x_m=x,
        shapes=shapes,
        frequency_hz=np.arange(1.0, n + 1.0),
        mode_id=np.array([f"m{7 + i:02d}_pitch" for i in range(n)]),
    )


def rigid_stick_shapes(x: np.ndarray) -> np.ndarray:
    """The 6 rigid-body modes of a stick: node translations u = t + Theta x (x, 0, 0) and
    rotations Theta."""
    axis = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    sh = np.zeros((6, x.size, 6))
    sh[:, :, :3] = rigid_fields(axis)
    for k in range(3):
        sh[3 + k, :, 3 + k] = 0.05 * (k + 1)
    return sh


@pytest.mark.parametrize("kernel", KERNELS)
def test_rigid_body_modes_of_a_stick_model_are_exact(kernel):
    """The beam grid is a line: the nodes' rotations enter through the section points, and
    the six rigid-body motions come out exact at the surface (as rigid sections give them)."""
    x = np.linspace(0.0, 30.0, 16)
    modes = stick_modes(x, rigid_stick_shapes(x))
    nodes, cents = cylinder_points(300), cylinder_points(200, radius=1.4)
    m = Mapping.from_params({"method": "rbf", "kernel": kernel, "section_points": 4})
    got = map_modes(m, modes, nodes, cents)
    for psi, p in ((got.psi_nodes_m, nodes), (got.psi_centroids_m, cents)):
        exact = rigid_fields(p)
        assert np.abs(psi - exact).max() <= 1e-12 * np.abs(exact).max()
        rs = expand_rigid_sections(x, modes.shapes, p)
        assert np.abs(rs - exact).max() <= 1e-12 * np.abs(exact).max()


def test_a_line_of_grid_points_is_refused():
    x = np.linspace(0.0, 10.0, 11)
    line = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    with pytest.raises(ValueError, match="lie on a line or in a plane.*section_points"):
        rbf_interpolate(line, line, line)


def analytic_pitch_mode(x_nodes: np.ndarray, length: float):
    """uz = w(x) = cos(2 pi x / L), ry = -w'(x): nodal shapes and the exact rigid-section field
    d(p) = (-w'(x) z, 0, w(x)) at any point p = (x, y, z)."""
    k = 2 * np.pi / length

    def w(t):
        return np.cos(k * t)

    def dw(t):
        return -k * np.sin(k * t)

    sh = np.zeros((1, x_nodes.size, 6))
    sh[0, :, 2], sh[0, :, 4] = w(x_nodes), -dw(x_nodes)

    def exact(p):
        return np.stack([-dw(p[:, 0]) * p[:, 2], np.zeros(len(p)), w(p[:, 0])], axis=-1)[None]

    return sh, exact


@pytest.mark.parametrize("kernel", KERNELS)
def test_rigid_section_field_reproduced_at_the_grid_points_and_converging(kernel):
    """At the section points (the FE grid of the mapping) the rbf field is the rigid-section
    field to round-off; between them it converges to the closed-form rigid-section field of a
    smooth mode as the beam is refined."""
    length, radius = 30.0, 1.5
    targets = np.column_stack(
        [
            np.linspace(0.0, length, 301),
            radius * np.cos(np.linspace(0, 7, 301)),
            radius * np.sin(np.linspace(0, 7, 301)),
        ]
    )
    errors = []
    for n_nodes in (11, 21, 41):
        x = np.linspace(0.0, length, n_nodes)
        sh, exact = analytic_pitch_mode(x, length)
        modes = stick_modes(x, sh)
        m = Mapping.from_params({"method": "rbf", "kernel": kernel, "section_points": 8})
        grid, disp = section_augmented_points(x, sh, radius, 8)
        got = map_modes(m, modes, grid, targets)
        np.testing.assert_allclose(got.fe_points_m, grid)
        # at the grid points: the rigid-section field of the nodes (exact at the nodes)
        np.testing.assert_allclose(got.psi_nodes_m, disp, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            got.psi_nodes_m, expand_rigid_sections(x, sh, grid), rtol=0, atol=1e-12
        )
        errors.append(float(np.abs(got.psi_centroids_m - exact(targets)).max()))
    assert errors[0] < 0.05, errors  # 11 nodes over one wavelength: a few per cent
    assert errors[2] < errors[1] < errors[0] and errors[2] < errors[0] / 8, errors


def test_rbf_field_is_close_to_rigid_sections_on_a_real_mode(modes, surface):
    """On the Vega-like modes the two mappings agree where the surface meets the section
    circle and stay close elsewhere (the measured figures are in docs/mode_mapping.md)."""
    cents = surface.panel_geometry().centroid_m
    rs = map_modes(Mapping(), modes, surface.nodes_m, cents)
    rbf = map_modes(Mapping(method="rbf"), modes, surface.nodes_m, cents)
    assert rbf.fe_points_m.shape == (modes.beam_x_m.size * 9, 3)
    peak = np.abs(rs.psi_nodes_m).max(axis=(1, 2))
    rel = np.abs(rbf.psi_nodes_m - rs.psi_nodes_m).max(axis=(1, 2)) / peak
    assert np.all(rel < 0.05), rel


def test_rigid_sections_method_is_the_expansion_bit_for_bit(modes, surface):
    cents = surface.panel_geometry().centroid_m
    got = map_modes(Mapping.from_params({}), modes, surface.nodes_m, cents)
    assert np.array_equal(
        got.psi_nodes_m, expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.nodes_m)
    )
    assert np.array_equal(
        got.psi_centroids_m, expand_rigid_sections(modes.beam_x_m, modes.shapes, cents)
    )
    assert got.fe_points_m.shape == (modes.beam_x_m.size, 3)
    np.testing.assert_array_equal(got.fe_displacement_m, modes.shapes[..., :3])


@pytest.fixture
def example_on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "examples"))


def test_user_function_contract_with_the_example(example_on_path, modes, surface):
    cents = surface.panel_geometry().centroid_m
    m = Mapping.from_params(
        {"method": "user_mapping:nozzle_follows_section", "parameters": {"x_rigid_m": 25.0}}
    )
    assert m.source_hash() and m.rule_params()["parameters"] == {"x_rigid_m": 25.0}
    got = map_modes(m, modes, surface.nodes_m, cents)
    rs = expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.nodes_m)
    fore = surface.nodes_m[:, 0] <= 25.0
    np.testing.assert_array_equal(got.psi_nodes_m[:, fore], rs[:, fore])
    # aft: one rigid body per mode, an affine field d = a + B p with B skew-symmetric
    aft = surface.nodes_m[~fore]
    design = np.column_stack([np.ones(len(aft)), aft])
    for d in got.psi_nodes_m[:, ~fore]:
        coef, *_ = np.linalg.lstsq(design, d, rcond=None)
        scale = np.abs(d).max()
        assert np.abs(design @ coef - d).max() <= 1e-10 * scale
        b = coef[1:].T  # d_i = a_i + B_ij p_j
        assert np.abs(b + b.T).max() <= 1e-10 * scale
    # continuous with the sections at the station itself
    ring = surface.nodes_m[np.abs(surface.nodes_m[:, 0] - 25.0) < 0.2][:4]
    probe = np.column_stack([np.full(4, 25.0 + 1e-9), ring[:, 1:]])
    np.testing.assert_allclose(
        map_modes(m, modes, probe, probe[:1]).psi_nodes_m,
        expand_rigid_sections(modes.beam_x_m, modes.shapes, probe),
        atol=1e-9 * np.abs(rs).max(),
    )


def test_user_function_bad_return_is_one_line(tmp_path, monkeypatch, modes, surface):
    (tmp_path / "bad_mapping.py").write_text(
        "def points_only(points_m, modes):\n    return points_m\n"
        "def needs_more(points_m, modes, gain):\n    return points_m\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    m = Mapping.from_params({"method": "bad_mapping:points_only"})
    with pytest.raises(ValueError, match=r"returned shape \(15, 3\).*= \(8, 15, 3\)") as err:
        map_modes(m, modes, surface.nodes_m[:10], surface.nodes_m[:5])
    assert "\n" not in str(err.value)
    m = Mapping.from_params({"method": "bad_mapping:needs_more"})
    with pytest.raises(ValueError, match="calling it .* failed \\(TypeError") as err:
        map_modes(m, modes, surface.nodes_m[:10], surface.nodes_m[:5])
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "params,message",
    [
        ({"method": "nonsense"}, "mapping.method = 'nonsense': use rigid_sections, rbf or"),
        ({"method": "nosuch:f"}, "mapping.method = 'nosuch:f': cannot import it"),
        ({"kernel": "gauss"}, "mapping.kernel = 'gauss': use one of"),
        ({"section_points": 2}, "mapping.section_points = 2: give an integer >= 3"),
        ({"section_radius_m": -1.0}, "mapping.section_radius_m = -1.0: give a length > 0"),
        ({"smoothing": -1}, "mapping.smoothing = -1: give a number >= 0"),
    ],
)
def test_bad_mapping_settings_are_one_line(params, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")) as err:
        Mapping.from_params(params)
    assert "\n" not in str(err.value)


def test_rule_params_hold_only_what_the_method_uses():
    assert Mapping.from_params({"kernel": "wendland_c2"}).rule_params() == {
        "method": "rigid_sections"
    }
    p = Mapping.from_params({"method": "rbf", "support_radius_m": 3.0}).rule_params()
    assert "support_radius_m" not in p and p["kernel"] == "thin_plate_spline"
    p = replace(Mapping(method="rbf", kernel="wendland_c2"), support_radius_m=3.0).rule_params()
    assert p["support_radius_m"] == 3.0


def test_step_writes_the_grid_points_of_the_mapping(tmp_path, modes, vehicle):
    from scripts.mesh.modes_on_surface import main
    from scripts.mesh.surface_mesh import build_surface_mesh

    surface = build_surface_mesh(vehicle["geometry"], 0.6, 12, 4)  # coarse: the step only

    modes_h5 = tmp_path / "modes.h5"
    modes.to_h5(modes_h5, params={})
    surf = tmp_path / "surface.vtu"
    meshio.write(surf, meshio.Mesh(surface.nodes_m, list(surface.blocks)), file_format="vtu")
    out = SimpleNamespace(h5=str(tmp_path / "m.h5"), vtu=str(tmp_path / "m.vtu"))
    smk = SimpleNamespace(
        input=SimpleNamespace(modes=str(modes_h5), surface=str(surf)),
        output=out,
        params=SimpleNamespace(mapping={"method": "rbf", "kernel": "wendland_c2"}),
        log=[str(tmp_path / "log.txt")],
    )
    main(smk)
    data, attrs = read_h5(out.h5)
    assert data["fe_points_m"].shape == (modes.beam_x_m.size * 9, 3)
    assert data["fe_displacement_m"].shape == (modes.n_modes, modes.beam_x_m.size * 9, 3)
    assert "rbf wendland_c2" in attrs["params_json"]
