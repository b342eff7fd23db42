"""Surface grids of an FE model (``structure.surface_grids``) and the rbf mapping from them
(``mapping.points: fe_grids``).

The model is tests/data/shell_tube.*: written by tests/data/make_fe_files.py in Nastran's real
card layouts (not a Nastran run): a stick of CBARs with a ring of skin grids at every beam grid
tied to it by an RBE2, skin grids in a cylindrical CORD2C (CP) and, on every other ring, in it
as CD. Its skin moves as rigid cross-sections, so

- the imported skin translations must equal ``u + theta x (p - p_node)`` of the imported beam
  shapes (the same unit-mass scaling, plane-pure rotation and sign went through both);
- the rbf field from the skin grids must reproduce the rigid-section field on the surface to
  the interpolation tolerance derived below;
- an ovalling added to the skin of one mode (a field no rigid section can carry) must reach the
  mapped surface field with its amplitude, where the rigid sections and the beam-section rbf
  give none.
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from scripts.mesh.mode_mapping import Mapping, map_modes
from scripts.mesh.rigid_sections import expand_rigid_sections
from scripts.structure.fe_import import import_fe_modes, write_neutral
from scripts.structure.modal_data import FEModes, Modes
from scripts.structure.nastran_files import read_punch
from scripts.structure.structure import select_modes

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
sys.path.insert(0, str(DATA))
from make_fe_files import (  # noqa: E402
    SHELL_L,
    SHELL_R,
    SHELL_RING,
    ovalling_field,
    rigid_skin_shapes,
    shell_tube_modes,
    write_shell_tube_punch,
)

KERNELS = ["thin_plate_spline", "wendland_c2"]
H_X = SHELL_L / 12  # axial spacing of the skin rings (the beam grids)
H_S = 2 * np.pi * SHELL_R / SHELL_RING  # arc between skin grids of a ring


def shell(**extra) -> dict:
    s = {
        "source": "nastran_punch",
        "path": str(DATA / "shell_tube.pch"),
        "grids": str(DATA / "shell_tube.bdf"),
        "eigenvalues_f06": str(DATA / "shell_tube.f06"),
        "units": {"length": "m", "mass": "kg"},
        "classification_radius_m": SHELL_R,
        "surface_grids": ["101 THRU 1308"],
    }
    s.update(extra)
    return s


@pytest.fixture(scope="module")
def fe() -> FEModes:
    return import_fe_modes(shell())


def tube_points(n_x: int = 49, n_phi: int = 40, radius: float = SHELL_R) -> np.ndarray:
    """Targets on the tube between and at the skin rings (azimuths offset from the grids')."""
    x, ph = np.meshgrid(np.linspace(0.0, SHELL_L, n_x), 0.1 + 2 * np.pi * np.arange(n_phi) / n_phi)
    x, ph = x.ravel(), ph.ravel()
    return np.column_stack([x, radius * np.cos(ph), radius * np.sin(ph)])


def interpolation_bound(field, n_x: int = 601, n_phi: int = 360) -> np.ndarray:
    """Per mode, the error bound of piecewise-linear interpolation of ``field`` (points ->
    (n_modes, n, 3)) on the skin grid, ``h_x^2 / 8 max |d2 f / dx2| + h_s^2 / 8 max |d2 f / ds2|``
    (x along the axis, s the arc on the tube), the second derivatives by central differences on
    a fine grid of the tube. An interpolant from these grids that is exact for linear fields and
    no rougher than the field (the thin-plate spline minimises the bending energy) is held to it.
    """
    dx, dphi = SHELL_L / (n_x - 1), 2 * np.pi / n_phi
    x, ph = np.meshgrid(np.linspace(0.0, SHELL_L, n_x), dphi * np.arange(n_phi), indexing="ij")
    pts = np.column_stack([x.ravel(), SHELL_R * np.cos(ph.ravel()), SHELL_R * np.sin(ph.ravel())])
    f = field(pts).reshape(-1, n_x, n_phi, 3)
    fxx = np.abs(f[:, 2:] - 2 * f[:, 1:-1] + f[:, :-2]).max(axis=(1, 2, 3)) / dx**2
    f_s = np.abs(np.roll(f, 1, 2) - 2 * f + np.roll(f, -1, 2)).max(axis=(1, 2, 3))
    fss = f_s / (SHELL_R * dphi) ** 2
    return H_X**2 / 8 * fxx + H_S**2 / 8 * fss


# --------------------------------------------------------------------------------------------
# the import
# --------------------------------------------------------------------------------------------


def test_skin_grids_are_read_in_basic_and_move_with_the_beam(fe):
    assert fe.beam_x_m.size == 13 and fe.n_surface == 104
    assert fe.surface_shapes.shape == (fe.n_modes, 104, 3)
    ids = np.asarray(fe.surface_id)
    k, j = ids // 100 - 1, ids % 100 - 1
    phi = 2 * np.pi * j / SHELL_RING
    # CP: the cylindrical CORD2C 100 resolved (8-character fields: 6 digits)
    want = np.column_stack([fe.beam_x_m[k], SHELL_R * np.cos(phi), SHELL_R * np.sin(phi)])
    np.testing.assert_allclose(fe.surface_xyz_m, want, rtol=0, atol=1e-6)
    # CD on odd rings, unit-mass scaling, the plane-pure rotation of the 30-degree mixed pairs
    # and the signs: the skin translations are the rigid-section motion of the imported beam
    rigid = rigid_skin_shapes(fe.shapes, k, fe.surface_xyz_m, fe.beam_x_m)[..., :3]
    peak = np.abs(rigid).max(axis=(1, 2))[:, None, None]  # torsion: no beam translation
    np.testing.assert_allclose(fe.surface_shapes / peak, rigid / peak, rtol=0, atol=2e-6)
    # and the punch really holds other components than basic ones on the CD 100 rings
    raw = read_punch(DATA / "shell_tube.pch").shapes[:, 13:21]  # grids 101-108, CD 100
    basic = shell_tube_modes()["skin"][:, :8]
    assert np.abs(raw - basic).max() > 0.5 * np.abs(basic).max()
    # the rule 'off_axis' selects the same grids
    off = import_fe_modes(shell(surface_grids="off_axis"))
    np.testing.assert_array_equal(off.surface_id, fe.surface_id)
    np.testing.assert_array_equal(off.surface_shapes, fe.surface_shapes)
    np.testing.assert_array_equal(off.shapes, fe.shapes)


def test_selection_and_h5_carry_the_skin_with_the_modes(fe, tmp_path):
    modes = select_modes(fe, n_modes=4)
    idx = [list(fe.mode_id).index(m) for m in modes.mode_id]
    np.testing.assert_array_equal(modes.surface_shapes, fe.surface_shapes[idx])
    np.testing.assert_array_equal(modes.surface_xyz_m, fe.surface_xyz_m)
    modes.to_h5(tmp_path / "modes.h5", params={})
    back = Modes.from_h5(tmp_path / "modes.h5")
    for name in ("surface_xyz_m", "surface_id", "surface_shapes", "shapes"):
        np.testing.assert_array_equal(getattr(back, name), getattr(modes, name))
    # a stick model's file has no surface datasets (its layout is unchanged)
    import h5py

    stick = import_fe_modes(
        shell(
            surface_grids=None,
            path=str(DATA / "free_beam_5node.pch"),
            grids=str(DATA / "free_beam_5node.bdf"),
            eigenvalues_f06=str(DATA / "free_beam_5node.f06"),
        )
    )
    assert stick.n_surface == 0 and stick.surface_shapes.shape == (stick.n_modes, 0, 3)
    stick.to_h5(tmp_path / "stick.h5", params={})
    with h5py.File(tmp_path / "stick.h5", "r") as f:
        assert not any(k.startswith("surface") for k in f)
    assert FEModes.from_h5(tmp_path / "stick.h5").n_surface == 0


def test_neutral_file_surface_grids(fe, tmp_path):
    """The neutral file in mm carries the same surface grids (elastic modes only)."""
    path = tmp_path / "shell.h5"
    write_neutral(
        path,
        fe.beam_x_m * 1e3,
        fe.frequency_hz,
        fe.shapes * np.r_[1e3, 1e3, 1e3, 1, 1, 1],
        np.ones(fe.n_modes) * 1e6,  # kg mm^2 of the unit-mass shapes in mm
        length_unit="mm",
        mode_number=[int(m[1:3]) for m in fe.mode_id],
        surface_xyz=fe.surface_xyz_m * 1e3,
        surface_id=fe.surface_id,
        surface_shapes=fe.surface_shapes * 1e3,
    )
    back = import_fe_modes(
        {
            "source": "neutral",
            "path": str(path),
            "rigid_modes": 0,
            "classification_radius_m": SHELL_R,
        }
    )
    np.testing.assert_allclose(back.surface_xyz_m, fe.surface_xyz_m, rtol=1e-12)
    peak = np.abs(fe.surface_shapes).max()
    np.testing.assert_allclose(back.surface_shapes, fe.surface_shapes, rtol=0, atol=1e-9 * peak)
    with pytest.raises(ValueError, match="surface_grids = 'off_axis' with source neutral"):
        import_fe_modes(
            {"source": "neutral", "path": str(path), "rigid_modes": 0, "surface_grids": "off_axis"}
        )


@pytest.mark.parametrize(
    "extra,message",
    [
        ({"surface_grids": ["101 TO 1308"]}, r"item '101 TO 1308' is not a grid id or"),
        ({"surface_grids": ["5000 THRU 6000"]}, r"'5000 THRU 6000' selects no punched grid"),
        ({"surface_grids": [101, 102, 103]}, r"3 punched grids selected; the rbf mapping needs"),
        ({"surface_grids": ["101 THRU 108"], "internal_grids": [101]}, r"\[101\] are also"),
        ({"surface_grids": ["101 THRU 1208"]}, r"grid 13\d\d at \(y, z\).*or in surface_grids"),
    ],
)
def test_bad_surface_grids_are_one_line(extra, message):
    with pytest.raises(ValueError, match=message) as err:
        import_fe_modes(shell(**extra))
    assert "\n" not in str(err.value)


# --------------------------------------------------------------------------------------------
# the rbf mapping from the skin grids
# --------------------------------------------------------------------------------------------


def _rigid_fields(points: np.ndarray) -> np.ndarray:
    t = np.array([[0.3, 0.0, 0.0], [0.0, 1.3, 0.0], [0.0, 0.0, 2.3]])
    th = np.array([[0.05, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.15]])
    return np.stack(
        [np.broadcast_to(v, points.shape) for v in t] + [np.cross(v, points) for v in th]
    )


@pytest.mark.parametrize("kernel", KERNELS)
def test_rigid_body_modes_from_skin_grids_are_exact(fe, kernel):
    grid = fe.surface_xyz_m
    modes = SimpleNamespace(
        beam_x_m=fe.beam_x_m,
        shapes=np.zeros((6, fe.beam_x_m.size, 6)),
        frequency_hz=np.arange(1.0, 7.0),
        surface_xyz_m=grid,
        surface_shapes=_rigid_fields(grid),
    )
    nodes = tube_points(25, 16)
    off = tube_points(13, 8, radius=0.6 * SHELL_R)  # inside the skin, as panel centroids are
    got = map_modes(Mapping(method="rbf", kernel=kernel, points="fe_grids"), modes, nodes, off)
    for psi, p in ((got.psi_nodes_m, nodes), (got.psi_centroids_m, off)):
        exact = _rigid_fields(p)
        assert np.abs(psi - exact).max() <= 1e-12 * np.abs(exact).max()
    np.testing.assert_array_equal(got.fe_points_m, grid)
    assert "104 surface grids of the FE model" in got.description


@pytest.mark.parametrize("kernel,support", [("thin_plate_spline", None), ("wendland_c2", SHELL_L)])
def test_skin_grids_reproduce_the_rigid_section_field(fe, kernel, support):
    """The skin grids carry the rigid-section motion: the rbf field from them matches the rigid
    sections at the grids to round-off and, between them, within the piecewise-linear
    interpolation bound of the rigid-section field on that grid (:func:`interpolation_bound`:
    5.1 % of the field's peak for the first bending pair, 13 % for the second; measured
    0.39 % and 0.40 % with the thin-plate spline, 0.66 % and 0.32 % with Wendland C2 of
    support 3 m. Wendland's default support here, 0.75 m, is 6.4 %: above the bound, so the
    test gives the support)."""
    modes = select_modes(fe, n_modes=4)
    m = Mapping(method="rbf", kernel=kernel, support_radius_m=support, points="fe_grids")
    tgt = tube_points()
    got = map_modes(m, modes, modes.surface_xyz_m, tgt)
    rigid_at = expand_rigid_sections(modes.beam_x_m, modes.shapes, tgt)
    peak = np.abs(rigid_at).max(axis=(1, 2))
    # at the grids: interpolation (7 printed digits in the punch)
    np.testing.assert_allclose(got.psi_nodes_m, modes.surface_shapes, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        got.psi_nodes_m / peak[:, None, None],
        expand_rigid_sections(modes.beam_x_m, modes.shapes, modes.surface_xyz_m)
        / peak[:, None, None],
        rtol=0,
        atol=2e-6,
    )
    err = np.abs(got.psi_centroids_m - rigid_at).max(axis=(1, 2))
    bound = interpolation_bound(lambda p: expand_rigid_sections(modes.beam_x_m, modes.shapes, p))
    assert np.all(err <= bound), (err / peak, bound / peak)


def _radial_harmonic(psi: np.ndarray, pts: np.ndarray, n: int, n_x: int, n_phi: int) -> np.ndarray:
    """(n_modes, n_x): the cos(n phi) coefficient of the radial displacement on each target
    ring of :func:`tube_points`."""
    ph = np.arctan2(pts[:, 2], pts[:, 1])
    w = psi[..., 1] * np.cos(ph) + psi[..., 2] * np.sin(ph)
    c = (w * np.cos(n * ph)).reshape(psi.shape[0], n_phi, n_x)
    return 2.0 / n_phi * c.sum(axis=1)


def test_ovalling_of_the_skin_reaches_the_surface(tmp_path):
    """The torsion mode's skin carries an n = 2 ovalling (tests' own punch, 30 % of the
    mode's largest component): the rbf field from the skin shows its amplitude along the tube,
    to the interpolation bound; rigid sections and the beam-section rbf show none."""
    amp = 0.3
    m = write_shell_tube_punch(tmp_path / "oval.pch", ovalling_m=amp)
    fe = import_fe_modes(shell(path=str(tmp_path / "oval.pch")))
    torsion = [i for i, k in zip(fe.mode_id, fe.kind, strict=True) if k == "torsion"][0]
    modes = select_modes(fe, n_modes=1, include=[torsion])
    # the import's scaling and sign of this mode, from the beam's rotations alone
    file_rx = read_punch(tmp_path / "oval.pch").shapes[m["torsion"], :13, 3]
    k = int(np.argmax(np.abs(file_rx)))
    scale = modes.shapes[0, k, 3] / file_rx[k]
    n_x, n_phi = 49, 40
    tgt = tube_points(n_x, n_phi)
    xs = tgt[:n_x, 0]
    expected = scale * amp * np.sin(np.pi * xs / SHELL_L)

    def exact(p):
        ph = np.arctan2(p[:, 2], p[:, 1])
        rigid = expand_rigid_sections(modes.beam_x_m, modes.shapes, p)
        return rigid + scale * ovalling_field(p, ph, amp)[None]

    # tolerance: what piecewise-linear interpolation from the skin grids guarantees for this
    # harmonic: around a ring of N grids it keeps sinc^2(pi n / N) of the cos(n phi)
    # coefficient (the hat function's Fourier transform; 0.81 for n = 2, N = 8), along x it
    # is off by at most h_x^2 / 8 A'' = (h_x pi / L)^2 / 8 A: 19.8 % of the amplitude in all
    # (the thin-plate spline's measured error: 4.5 %)
    a_max = np.abs(expected).max()
    tol = (1 - np.sinc(2 / SHELL_RING) ** 2 + (H_X * np.pi / SHELL_L) ** 2 / 8) * a_max
    got = map_modes(Mapping(method="rbf", points="fe_grids"), modes, tgt[:1], tgt)
    c2 = _radial_harmonic(got.psi_centroids_m, tgt, 2, n_x, n_phi)[0]
    assert np.abs(c2 - expected).max() <= tol, (np.abs(c2 - expected).max(), tol)
    # the rest of the field is the rigid sections' (the torsion's rotation of the sections)
    ph = np.arctan2(tgt[:, 2], tgt[:, 1])
    rest = got.psi_centroids_m - scale * ovalling_field(tgt, ph, amp)[None]
    rigid = expand_rigid_sections(modes.beam_x_m, modes.shapes, tgt)
    assert np.abs(rest - rigid).max() <= interpolation_bound(exact)[0]
    for other in (Mapping(), Mapping(method="rbf")):
        c2o = _radial_harmonic(
            map_modes(other, modes, tgt[:1], tgt).psi_centroids_m, tgt, 2, n_x, n_phi
        )[0]
        assert np.abs(c2o).max() <= 1e-9 * a_max, (other.method, np.abs(c2o).max() / a_max)


def test_fe_grids_settings_and_missing_grids_are_one_line():
    for params, message in (
        ({"points": "skin"}, "mapping.points = 'skin': use beam_sections"),
        ({"points": "fe_grids"}, "mapping.points = 'fe_grids' with mapping.method = "),
    ):
        with pytest.raises(ValueError, match=message) as err:
            Mapping.from_params(params)
        assert "\n" not in str(err.value)
    stick = SimpleNamespace(
        beam_x_m=np.linspace(0, 3, 4),
        shapes=np.zeros((1, 4, 6)),
        frequency_hz=np.ones(1),
        surface_xyz_m=np.zeros((0, 3)),
        surface_shapes=np.zeros((1, 0, 3)),
    )
    with pytest.raises(ValueError, match="the modes carry no surface grids; give structure"):
        map_modes(Mapping(method="rbf", points="fe_grids"), stick, np.ones((3, 3)), np.ones((1, 3)))
    p = Mapping.from_params({"method": "rbf", "points": "fe_grids"}).rule_params()
    assert p["points"] == "fe_grids" and "section_points" not in p
    assert "points" not in Mapping.from_params({"method": "rbf"}).rule_params()
    assert Mapping.from_params({"points": "beam_sections"}).rule_params() == {
        "method": "rigid_sections"
    }


def test_parse_time_check_of_fe_grids(tmp_path, fe):
    """mapping.points: fe_grids needs a structure with surface grids: checked when the
    workflow is parsed (workflow/rules/common.smk), one line each."""
    from scripts.structure.fe_import import check_surface_grids_given

    check_surface_grids_given(shell())  # a punch with surface_grids
    bad_neutral = tmp_path / "no_skin.h5"
    write_neutral(bad_neutral, fe.beam_x_m, fe.frequency_hz, fe.shapes, np.ones(fe.n_modes))
    for structure, message in (
        ({"source": "beam"}, "the stick model \\(structure.source: beam\\) has no surface"),
        (shell(surface_grids=None), "structure.surface_grids is not set"),
        (
            {"source": "neutral", "path": str(bad_neutral)},
            "the neutral file no_skin.h5 has no surface_xyz",
        ),
    ):
        with pytest.raises(ValueError, match="mapping.points = 'fe_grids': " + message) as err:
            check_surface_grids_given(structure)
        assert "\n" not in str(err.value)
