"""Free-free stick model: elements against analytic beams, the Vega-like case, selection, I/O."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from scripts.common.h5io import read_h5, units_of
from scripts.structure.structure import (
    FEModes,
    Modes,
    assemble,
    build_beam_model,
    format_strain_energy_table,
    free_free_modes,
    select_modes,
    selected_mode_ids,
)

ROOT = Path(__file__).resolve().parents[2]
VEGA = ROOT / "config" / "vehicles" / "vega_like.yaml"

L, EI, MPL, R = 10.0, 1.0e7, 100.0, 0.5
BETA_L = np.array([4.7300408, 7.8532046, 10.9956078])


def uniform_structure(**overrides) -> dict:
    sec = {
        "name": "tube",
        "x_start_m": 0.0,
        "x_end_m": L,
        "mass_kg": MPL * L,
        "EI_Nm2": EI,
        "radius_m": R,
    }
    sec.update(overrides)
    return {"elements_per_metre": 4, "sections": [sec]}


@pytest.fixture(scope="module")
def uniform() -> FEModes:
    return free_free_modes(build_beam_model(uniform_structure()))


@pytest.fixture(scope="module")
def vega_structure() -> dict:
    return yaml.safe_load(VEGA.read_text())["structure"]


@pytest.fixture(scope="module")
def vega(vega_structure) -> FEModes:
    return free_free_modes(build_beam_model(vega_structure))


def test_uniform_grid_and_matrices():
    model = build_beam_model(uniform_structure())
    assert model.n_nodes == 41
    np.testing.assert_allclose(np.diff(model.node_x_m), 0.25)
    K, M, K_ext, K_int, dm = assemble(model)
    assert K.shape == M.shape == (246, 246)
    np.testing.assert_allclose(K, K.T, atol=0)
    np.testing.assert_allclose(M, M.T, atol=0)
    assert not K_int.any()
    np.testing.assert_array_equal(K, K_ext)
    assert dm["beam"].shape == (41, 6) and dm["payload"].shape == (0, 3)
    # rigid translation along each axis carries the total mass
    for j in range(3):
        t = np.zeros(246)
        t[dm["beam"][:, j]] = 1.0
        assert t @ M @ t == pytest.approx(MPL * L, rel=1e-12)
        np.testing.assert_allclose(K @ t, 0.0, atol=1e-6)


def test_uniform_beam_bending_against_analytic(uniform):
    assert uniform.n_rigid == 6
    scale = np.sqrt(EI / (MPL * L**4)) / (2 * np.pi)
    f_exact = BETA_L**2 * scale
    for plane in ("pitch", "yaw"):
        f = uniform.frequency_hz[uniform.plane == plane][:3]
        np.testing.assert_allclose(f, f_exact, rtol=5e-3)
    # ids: Nastran-like numbering including the 6 rigid modes
    assert list(uniform.mode_id[:2]) == ["m07_pitch", "m08_yaw"]


def test_uniform_beam_axial_and_torsion(uniform):
    ea, gj = 2 * EI / R**2, EI / 1.3
    f_ax = (np.pi / L) * np.sqrt(ea / MPL) / (2 * np.pi)
    f_tor = (np.pi / L) * np.sqrt(gj / (MPL * R**2)) / (2 * np.pi)
    axial = uniform.frequency_hz[uniform.kind == "axial"]
    torsion = uniform.frequency_hz[uniform.kind == "torsion"]
    assert axial[0] == pytest.approx(f_ax, rel=5e-3)
    assert torsion[0] == pytest.approx(f_tor, rel=5e-3)
    assert all(i.endswith("_axial") for i in uniform.mode_id[uniform.kind == "axial"])
    assert set(uniform.plane[uniform.kind != "bending"]) == {""}


def test_modes_normalised_plane_pure_and_signed(uniform):
    np.testing.assert_array_equal(uniform.modal_mass, 1.0)
    np.testing.assert_allclose(uniform.modal_stiffness, uniform.omega_rad_s**2)
    ke = uniform.kinetic_energy_fraction
    np.testing.assert_allclose(ke.sum(axis=1), 1.0, rtol=1e-10)
    bending = uniform.kind == "bending"
    pitch_frac = ke[bending, 2] / (ke[bending, 2] + ke[bending, 3])
    assert np.all((pitch_frac > 0.999) | (pitch_frac < 0.001))
    # pitch modes move in z only, yaw modes in y only
    sh = uniform.shapes
    assert np.abs(sh[uniform.plane == "pitch"][..., [1, 5]]).max() < 1e-8
    assert np.abs(sh[uniform.plane == "yaw"][..., [2, 4]]).max() < 1e-8
    # sign convention: the largest own-kind component is positive
    for j in np.flatnonzero(bending):
        c = 2 if uniform.plane[j] == "pitch" else 1
        v = sh[j, :, c]
        assert v[np.argmax(np.abs(v))] > 0
    # Hermite sign conventions: ry = -duz/dx, rz = +duy/dx (check on the first pair)
    x = uniform.beam_x_m
    for j, (u, r, sgn) in ((0, (2, 4, -1.0)), (1, (1, 5, 1.0))):
        slope = np.gradient(sh[j, :, u], x)
        inner = slice(2, -2)
        np.testing.assert_allclose(
            sgn * slope[inner], sh[j, inner, r], atol=2e-3 * np.abs(sh[j, :, r]).max()
        )


def test_rigid_tolerance_above_first_elastic_raises(uniform):
    model = build_beam_model(uniform_structure())
    with pytest.raises(ValueError, match="rigid_tolerance_hz"):
        free_free_modes(model, rigid_tolerance_hz=1.01 * uniform.frequency_hz[0])
    with pytest.raises(ValueError, match="rigid"):
        free_free_modes(model, rigid_tolerance_hz=1e-12)


def test_vega_like_frequencies_and_selection(vega, vega_structure):
    print()
    print(format_strain_energy_table(vega, n_modes=8, strain_energy_threshold=0.2))
    method = np.array([4.00, 9.69, 15.24, 19.73])
    for plane in ("pitch", "yaw"):
        f = vega.frequency_hz[vega.plane == plane][:4]
        # NOTE: the yaml as written (section ends at 7.9, 11.8, 19.3, 20.3 m honoured by nodes)
        # converges to 3.99, 9.82, 15.21, 19.59 Hz: the second pair is 1.4 % above METHOD.md,
        # whose numbers come from a uniform 0.25 m grid that moves those ends to the nearest
        # node (8.0, 11.75, 19.25, 20.25 m); see test_vega_like_method_grid below.
        np.testing.assert_allclose(f[[0, 2, 3]], method[[0, 2, 3]], rtol=1e-2)
        np.testing.assert_allclose(f[1], method[1], rtol=1.5e-2)
    modes = select_modes(vega, n_modes=8, strain_energy_threshold=0.2)
    assert isinstance(modes, Modes)
    assert modes.n_modes == 8
    assert list(modes.plane).count("pitch") == 4 and list(modes.plane).count("yaw") == 4
    assert set(modes.kind) == {"bending"}
    assert np.all(np.diff(modes.frequency_hz) >= 0)
    # payload-coupled third and fourth pairs (METHOD.md: payload carries 52 % / 38 %)
    pitch = modes.plane == "pitch"
    payload_ke = 1070.0 * np.sum(modes.payload_shapes[pitch] ** 2, axis=(1, 2))
    assert payload_ke[0] < 0.1 and payload_ke[2] > 0.3 and payload_ke[3] > 0.3
    ids = selected_mode_ids(vega_structure, {"n_modes": 8, "strain_energy_threshold": 0.2})
    assert ids == list(modes.mode_id)


def test_vega_like_method_grid(vega_structure):
    """With the section ends where METHOD.md's 0.25 m grid put them, its numbers come back."""
    s = copy.deepcopy(vega_structure)
    ends = [0.0, 8.0, 11.75, 19.25, 20.25, 30.0]
    for i, sec in enumerate(s["sections"]):
        old = float(sec["x_end_m"]) - float(sec["x_start_m"])
        sec["mass_kg"] = float(sec["mass_kg"]) * (ends[i + 1] - ends[i]) / old
        sec["x_start_m"], sec["x_end_m"] = ends[i], ends[i + 1]
    fe = free_free_modes(build_beam_model(s))
    f = fe.frequency_hz[fe.plane == "pitch"][:4]
    np.testing.assert_allclose(f, [4.00, 9.69, 15.24, 19.73], rtol=2e-3)


def test_selection_rules(vega):
    with pytest.raises(ValueError, match="n_modes = 20: only 8"):
        select_modes(vega, n_modes=20, strain_energy_threshold=0.2, max_frequency_hz=30.0)
    # a high threshold drops the payload-coupled pairs
    strict = select_modes(vega, n_modes=4, strain_energy_threshold=0.7)
    assert not set(strict.mode_id) & {"m13_pitch", "m14_yaw", "m16_pitch", "m17_yaw"}
    picked = select_modes(vega, n_modes=2, include=["m09_torsion", "m07_pitch"])
    assert list(picked.mode_id) == ["m07_pitch", "m09_torsion"]
    with pytest.raises(ValueError, match="m07_pich"):
        select_modes(vega, n_modes=2, include=["m07_pitch", "m07_pich"])
    table = format_strain_energy_table(vega, n_modes=8)
    assert "torsion mode" in table and "axial mode" in table and "selected" in table
    assert "beyond the first n_modes = 8" in table
    # without a mode count (the fe_modes log) nothing claims to be selected yet
    plain = format_strain_energy_table(vega)
    assert "passes the criterion" in plain and " selected" not in plain


def test_payload_springs_are_internal(vega):
    model_lines = vega.strain_energy_external_fraction
    assert np.all((model_lines > 0) & (model_lines <= 1 + 1e-12))
    kinds = dict(zip(vega.mode_id, vega.kind, strict=True))
    assert kinds["m09_torsion"] == "torsion"


def _with(structure: dict, path: tuple, value) -> dict:
    s = copy.deepcopy(structure)
    d = s
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return s


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("sections", 2, "EI_Nm2"), -1.0, r"structure\.sections\[2\]\.EI_Nm2 = -1\.0: must be > 0"),
        (("sections", 0, "mass_kg"), 0.0, r"structure\.sections\[0\]\.mass_kg"),
        (("sections", 1, "EA_N"), -5.0, r"structure\.sections\[1\]\.EA_N"),
        (("sections", 4, "GJ_Nm2"), 0.0, r"structure\.sections\[4\]\.GJ_Nm2"),
        (("sections", 3, "radius_m"), 0.0, r"structure\.sections\[3\]\.radius_m"),
        (("sections", 1, "x_start_m"), 8.0, r"structure\.sections\[1\]\.x_start_m = 8\.0"),
        (("sections", 1, "x_start_m"), 7.5, r"structure\.sections\[1\]\.x_start_m = 7\.5"),
        (("sections", 0, "x_start_m"), 0.5, r"structure\.sections\[0\]\.x_start_m"),
        (("lumped_masses", 0, "x_m"), 31.0, r"structure\.lumped_masses\[0\]\.x_m = 31\.0"),
        (("lumped_masses", 0, "x_m"), -0.1, r"structure\.lumped_masses\[0\]\.x_m"),
        (("payloads", 0, "x_m"), 40.0, r"structure\.payloads\[0\]\.x_m = 40\.0"),
        (
            ("payloads", 0, "lateral_stiffness_N_m"),
            -1.0,
            r"structure\.payloads\[0\]\.lateral_stiffness_N_m",
        ),
        (
            ("payloads", 0, "axial_stiffness_N_m"),
            0.0,
            r"structure\.payloads\[0\]\.axial_stiffness_N_m",
        ),
        (("payloads", 0, "mass_kg"), -3.0, r"structure\.payloads\[0\]\.mass_kg"),
        (("elements_per_metre",), 0, r"structure\.elements_per_metre"),
    ],
)
def test_bad_inputs_name_the_field(vega_structure, path, value, field):
    with pytest.raises(ValueError, match=field) as err:
        build_beam_model(_with(vega_structure, path, value))
    assert "\n" not in str(err.value)


def test_missing_field_named(vega_structure):
    s = copy.deepcopy(vega_structure)
    del s["sections"][2]["EI_Nm2"]
    with pytest.raises(ValueError, match=r"structure\.sections\[2\]\.EI_Nm2 is missing"):
        build_beam_model(s)


def test_grid_has_nodes_at_stations(vega_structure):
    model = build_beam_model(vega_structure)
    for x in (0.0, 7.0, 7.5, 7.9, 11.8, 19.3, 20.3, 30.0):
        assert np.min(np.abs(model.node_x_m - x)) < 1e-12
    assert np.diff(model.node_x_m).max() <= 0.25 + 1e-12
    assert model.node_x_m[model.lumped_node[0]] == pytest.approx(7.0)
    assert model.node_x_m[model.payload_node[0]] == pytest.approx(7.5)
    assert model.payload_axial_N_m[0] == model.payload_lateral_N_m[0]
    assert model.total_mass_kg == pytest.approx(940 + 12000 + 26000 + 1500 + 78600 + 1044 + 1070)


def test_h5_round_trip(tmp_path, vega):
    path = tmp_path / "fe_modes.h5"
    vega.to_h5(path, params={"structure": "test"})
    back = FEModes.from_h5(path)
    for name in (
        "beam_x_m",
        "frequency_hz",
        "omega_rad_s",
        "shapes",
        "payload_shapes",
        "modal_mass",
        "strain_energy_external_fraction",
        "kinetic_energy_fraction",
    ):
        np.testing.assert_array_equal(getattr(back, name), getattr(vega, name))
    for name in ("mode_id", "kind", "plane"):
        assert list(getattr(back, name)) == list(getattr(vega, name))
    assert back.n_rigid == 6
    units = units_of(path)
    assert units["beam_x_m"] == "m" and units["frequency_hz"] == "Hz"
    assert units["omega_rad_s"] == "rad/s" and units["modal_mass"] == "kg m^2"
    assert units["modal_stiffness"] == "N m" and units["shapes"] == "m"
    assert all(u is not None for u in units.values())
    _, attrs = read_h5(path)
    assert attrs["step"] == "fe_modes"

    modes = select_modes(vega, n_modes=8)
    mpath = tmp_path / "modes.h5"
    modes.to_h5(mpath, params={})
    data, attrs = read_h5(mpath)
    assert attrs["step"] == "select_modes"
    np.testing.assert_allclose(data["modal_stiffness"], modes.omega_rad_s**2)
    assert list(Modes.from_h5(mpath).mode_id) == list(modes.mode_id)


def test_step_mains(tmp_path, vega_structure):
    from types import SimpleNamespace

    from scripts.structure import fe_modes
    from scripts.structure import select_modes as select_step

    selection = {"n_modes": 8, "strain_energy_threshold": 0.2, "max_frequency_hz": None}
    expected = selected_mode_ids(vega_structure, selection)
    params = SimpleNamespace(structure=vega_structure, selection=selection, expected=expected)
    fe_path = tmp_path / "structure" / "fe_modes.h5"
    fe_modes.main(
        SimpleNamespace(
            params=params, input=[], output=[str(fe_path)], log=[str(tmp_path / "fe.log")]
        )
    )
    assert "m07_pitch" in (tmp_path / "fe.log").read_text()
    m_path = tmp_path / "structure" / "modes.h5"
    select_step.main(
        SimpleNamespace(
            params=params,
            input=[str(fe_path)],
            output=[str(m_path)],
            log=[str(tmp_path / "sel.log")],
        )
    )
    modes = Modes.from_h5(m_path)
    assert list(modes.mode_id) == expected
    assert "selected" in (tmp_path / "sel.log").read_text()
    # a stale fe_modes.h5 (ids other than the parse-time ones) stops the step
    stale = SimpleNamespace(structure=vega_structure, selection=selection, expected=["m99_yaw"])
    with pytest.raises(RuntimeError, match="stale"):
        select_step.main(
            SimpleNamespace(
                params=stale,
                input=[str(fe_path)],
                output=[str(tmp_path / "x.h5")],
                log=[str(tmp_path / "sel2.log")],
            )
        )
    assert not (tmp_path / "x.h5").exists()
