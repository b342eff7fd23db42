"""Issue 3 on the stick model: Table 1 of the paper, stable ids, thrust softening against the
closed form, the vehicle schema."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import yaml

from scripts.common.config_check import validate
from scripts.structure.structure import (
    FEModes,
    assemble,
    axial_compression,
    build_beam_model,
    compute_fe_modes,
    format_strain_energy_table,
    free_free_modes,
    geometric_stiffness,
    select_modes,
    selected_mode_ids,
    thrust_options,
)

ROOT = Path(__file__).resolve().parents[2]
VEGA = ROOT / "config" / "vehicles" / "vega_like.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "vehicle.schema.yaml"
TABLE_1 = np.array([1.00, 2.42, 3.84, 4.90])


@pytest.fixture(scope="module")
def vehicle() -> dict:
    return yaml.safe_load(VEGA.read_text())


@pytest.fixture(scope="module")
def vega(vehicle) -> FEModes:
    return compute_fe_modes(vehicle["structure"], vehicle["geometry"])


# --------------------------------------------------------------------------------------------
# the default vehicle against the paper
# --------------------------------------------------------------------------------------------


def test_vega_like_matches_table_1_and_third_pair_is_payload_coupled(vega):
    modes = select_modes(vega, n_modes=8, strain_energy_threshold=0.2)
    for plane in ("pitch", "yaw"):
        sel = modes.plane == plane
        f = modes.frequency_hz[sel]
        assert 3.8 < f[0] < 4.2  # "first frequency about 4 Hz"
        np.testing.assert_allclose(f / f[0], TABLE_1, rtol=0.03)
        # payload share of the modal kinetic energy (unit modal mass: m_p |phi_p|^2)
        payload_ke = 1070.0 * np.sum(modes.payload_shapes[sel] ** 2, axis=(1, 2))
        assert payload_ke[0] < 0.05 and payload_ke[1] < 0.05
        assert payload_ke[2] > 0.3  # Table 1's "2 B-PL"
    # the pairs are degenerate and the planes named
    np.testing.assert_allclose(
        modes.frequency_hz[modes.plane == "pitch"], modes.frequency_hz[modes.plane == "yaw"]
    )
    assert [i.split("_")[1] for i in modes.mode_id] == ["pitch", "yaw"] * 4


def test_rigid_modes_are_removed_by_a_tolerance(vega):
    assert vega.n_rigid == 6
    assert np.abs(vega.rigid_frequency_hz).max() < 1e-3  # round-off of exact rigid motions
    assert vega.frequency_hz.min() > 3.0  # no rigid mode left among the elastic ones
    assert not {"rigid", ""} & set(vega.kind)


def test_ids_do_not_depend_on_the_selection(vega, vehicle):
    """An id names the same mode (same frequency and plane) whatever is selected."""
    f_of = dict(zip(vega.mode_id, vega.frequency_hz, strict=True))
    selections = [
        {"n_modes": 8},
        {"n_modes": 2},
        {"n_modes": 4, "strain_energy_threshold": 0.7},
        {"n_modes": 6, "max_frequency_hz": 16.0},
        {"include": ["m16_pitch", "m12_axial", "m08_yaw"]},
    ]
    for sel in selections:
        ids = selected_mode_ids(vehicle["structure"], sel)
        modes = select_modes(vega, **{"n_modes": 8, **sel})
        assert ids == list(modes.mode_id)
        for mid, f in zip(modes.mode_id, modes.frequency_hz, strict=True):
            assert f == f_of[mid]
            assert mid.endswith(("_pitch", "_yaw", "_axial", "_torsion"))
    assert selected_mode_ids(vehicle["structure"], {"n_modes": 2}) == ["m07_pitch", "m08_yaw"]
    assert selected_mode_ids(vehicle["structure"], {"n_modes": 8})[4:6] == [
        "m13_pitch",
        "m14_yaw",
    ]


# --------------------------------------------------------------------------------------------
# thrust softening
# --------------------------------------------------------------------------------------------

L_SS, EI_SS, MPL_SS = 10.0, 1.0e7, 100.0


def _ss_frequencies(compression: float, plane: str) -> np.ndarray:
    """omega^2 of the simply supported beam with a uniform axial compression (FE)."""
    model = build_beam_model(
        {
            "elements_per_metre": 4,
            "sections": [
                {
                    "x_start_m": 0.0,
                    "x_end_m": L_SS,
                    "mass_kg": MPL_SS * L_SS,
                    "EI_Nm2": EI_SS,
                    "radius_m": 0.5,
                }
            ],
        }
    )
    K, M, _, _, dm = assemble(model)
    KG = geometric_stiffness(model, np.full(model.n_nodes - 1, compression))
    beam = dm["beam"]
    w, r = (2, 4) if plane == "pitch" else (1, 5)
    dofs = np.r_[beam[1:-1, w], beam[:, r]]  # w = 0 at both ends, slopes free
    sub = np.ix_(dofs, dofs)
    return scipy.linalg.eigh((K - KG)[sub], M[sub], eigvals_only=True)


@pytest.mark.parametrize("plane", ["pitch", "yaw"])
@pytest.mark.parametrize("load_factor", [0.5, 0.9, -1.0])
def test_geometric_stiffness_simply_supported_closed_form(plane, load_factor):
    """omega_n^2 = [EI (n pi/l)^4 - N (n pi/l)^2] / mu within 0.5 % (N > 0 compressive)."""
    n_cr = np.pi**2 * EI_SS / L_SS**2
    N = load_factor * n_cr
    lam = _ss_frequencies(N, plane)[:4]
    k = np.arange(1, 5) * np.pi / L_SS
    exact = (EI_SS * k**4 - N * k**2) / MPL_SS
    err = np.abs(lam / exact - 1.0)
    print(f"\n{plane} N/N_cr = {load_factor}: relative error of omega^2 {err}")
    assert err.max() < 5e-3
    assert err.max() < 1e-4  # what 40 Hermite elements actually give (measured 1.4e-5)


def test_axial_load_from_the_inertia_distribution():
    # uniform beam: P(x) = T x / L at the element midpoints
    s = {
        "elements_per_metre": 2,
        "sections": [
            {"x_start_m": 0, "x_end_m": 10, "mass_kg": 1000, "EI_Nm2": 1e7, "radius_m": 1}
        ],
    }
    m = build_beam_model(s)
    P = axial_compression(m, {"thrust_N": 5e4})
    mid = 0.5 * (m.node_x_m[:-1] + m.node_x_m[1:])
    np.testing.assert_allclose(P, 5e4 * mid / 10.0, rtol=1e-12)
    # a nose mass and a payload are ahead of every element: P = a (m_nose + m_pl + m' x)
    s2 = copy.deepcopy(s)
    s2["lumped_masses"] = [{"x_m": 0.0, "mass_kg": 200.0}]
    s2["payloads"] = [{"x_m": 0.0, "mass_kg": 300.0, "lateral_stiffness_N_m": 1e6}]
    m2 = build_beam_model(s2)
    P2 = axial_compression(m2, {"axial_acceleration_m_s2": 20.0})
    np.testing.assert_allclose(P2, 20.0 * (500.0 + 100.0 * mid), rtol=1e-12)
    assert axial_compression(m2, {"thrust_N": 20.0 * 1500.0})[-1] < 20.0 * 1500.0


def test_thrust_softening_on_the_vehicle(vehicle, vega, tmp_path):
    s = vehicle["structure"]
    assert s["thrust"]["use_softened"] is False
    bend = vega.kind == "bending"
    # unloaded frequencies are what the analysis uses by default (the paper)
    np.testing.assert_array_equal(vega.frequency_hz, vega.frequency_unloaded_hz)
    plain = free_free_modes(build_beam_model(s))
    np.testing.assert_allclose(vega.frequency_hz, plain.frequency_hz, rtol=1e-12)
    assert list(vega.mode_id) == list(plain.mode_id)
    # softened: bending lower (first pair by about 1 %), axial and torsion untouched
    drop = 1 - vega.frequency_softened_hz / vega.frequency_unloaded_hz
    assert np.all(drop[bend] > 0) and 0.005 < drop[bend][0] < 0.02
    np.testing.assert_allclose(drop[~bend], 0.0, atol=1e-6)
    # the first pair's drop against a Rayleigh estimate: delta(omega^2) = phi^T K_G phi
    model = build_beam_model(s)
    kg = geometric_stiffness(model, axial_compression(model, thrust_options(s)))
    from scripts.structure.structure import dof_map

    beam = dof_map(model)["beam"]
    phi = np.zeros(model.n_dof)
    phi[beam.ravel()] = vega.shapes[0].ravel()
    phi[dof_map(model)["payload"].ravel()] = vega.payload_shapes[0].ravel()
    om2 = (2 * np.pi * vega.frequency_unloaded_hz[0]) ** 2
    rayleigh = np.sqrt((om2 - phi @ kg @ phi) / om2)
    assert vega.frequency_softened_hz[0] / vega.frequency_unloaded_hz[0] == pytest.approx(
        rayleigh, abs=2e-3
    )
    # stored in fe_modes.h5 and shown in the table
    path = tmp_path / "fe_modes.h5"
    vega.to_h5(path)
    back = FEModes.from_h5(path)
    np.testing.assert_array_equal(back.frequency_softened_hz, vega.frequency_softened_hz)
    np.testing.assert_array_equal(back.frequency_unloaded_hz, vega.frequency_unloaded_hz)
    assert "f_T [Hz]" in format_strain_energy_table(vega)
    # use_softened: frequency_hz is the softened one, ids unchanged, unit modal mass
    s_on = copy.deepcopy(s)
    s_on["thrust"]["use_softened"] = True
    on = compute_fe_modes(s_on)
    np.testing.assert_allclose(on.frequency_hz, vega.frequency_softened_hz, rtol=1e-12)
    assert list(on.mode_id) == list(vega.mode_id)
    K, M, *_ = assemble(model)
    phi_on = np.zeros(model.n_dof)
    phi_on[beam.ravel()] = on.shapes[0].ravel()
    phi_on[dof_map(model)["payload"].ravel()] = on.payload_shapes[0].ravel()
    assert phi_on @ M @ phi_on == pytest.approx(1.0, rel=1e-10)
    assert (phi_on @ (K - kg) @ phi_on) == pytest.approx((2 * np.pi * on.frequency_hz[0]) ** 2)


def test_thrust_errors(vehicle):
    s = copy.deepcopy(vehicle["structure"])
    for bad, field in [
        ({"use_softened": True}, "structure.thrust"),
        ({"thrust_N": 1e6, "axial_acceleration_m_s2": 9.0}, "structure.thrust"),
        ({"thrust_N": -1.0}, r"structure\.thrust\.thrust_N = -1\.0"),
    ]:
        s["thrust"] = bad
        with pytest.raises(ValueError, match=field) as err:
            compute_fe_modes(s)
        assert "\n" not in str(err.value)
    s["thrust"] = {"thrust_N": 1e10}
    with pytest.raises(ValueError, match="buckles"):
        compute_fe_modes(s)


# --------------------------------------------------------------------------------------------
# vehicle schema
# --------------------------------------------------------------------------------------------


def test_vehicle_files_validate():
    for path in sorted((ROOT / "config" / "vehicles").glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        before = copy.deepcopy(data)
        validate(data, SCHEMA, "vehicle")
        assert data == before  # no defaults filled in: the rules see the file as written


def test_yaml_exponent_without_sign_is_caught(vehicle):
    text = VEGA.read_text().replace("EI_Nm2: 2.152e+9", "EI_Nm2: 2.152e9", 1)
    data = yaml.safe_load(text)
    assert data["structure"]["sections"][1]["EI_Nm2"] == "2.152e9"  # PyYAML: a string
    with pytest.raises(ValueError) as err:
        validate(data, SCHEMA, "vehicle")
    msg = str(err.value)
    assert "vehicle.structure.sections.1.EI_Nm2 = '2.152e9'" in msg
    assert "1.6e+8" in msg and "\n" not in msg


@pytest.mark.parametrize(
    ("path", "value", "expect"),
    [
        (("structure", "source"), "nastran", "vehicle.structure.source = 'nastran'"),
        (("structure", "sections", 0, "EI"), 1.0, "'EI' was unexpected"),
        (("structure", "sections", 0, "mass_kg"), -5.0, "vehicle.structure.sections.0.mass_kg"),
        (("structure", "units"), {"length": "km", "mass": "kg"}, "vehicle.structure.units.length"),
        (("structure", "thrust", "use_softened"), "yes", "use_softened = 'yes'"),
        (("geometry", "segments", 0, "kind"), "sphere", "vehicle.geometry.segments.0.kind"),
        (("colour",), "red", "'colour' was unexpected"),
    ],
)
def test_vehicle_schema_errors(vehicle, path, value, expect):
    data = copy.deepcopy(vehicle)
    d = data
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    with pytest.raises(ValueError) as err:
        validate(data, SCHEMA, "vehicle")
    assert expect in str(err.value) and "\n" not in str(err.value)
