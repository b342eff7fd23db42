"""FE import: Nastran punch (+ GRID cards, f06 eigenvalue table) and the neutral HDF5 format.

The shipped files in tests/data are in Nastran's real card layouts (see make_fe_files.py for
how they were made). Numbers are checked against the closed-form free-free beam, against exact
rigid-body/unit-mass identities and against the stick model of the same structure.
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from scripts.structure.fe_import import (
    import_fe_modes,
    read_f06_eigenvalues,
    read_grids,
    read_punch,
    source_files,
    write_neutral,
    write_punch,
)
from scripts.structure.structure import (
    FEModes,
    assemble,
    build_beam_model,
    compute_fe_modes,
    dof_map,
    free_free_modes,
    select_modes,
    selected_mode_ids,
)

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
sys.path.insert(0, str(DATA))
from make_fe_files import I_AREA, NU, RHO, A, E, L, R, free_beam_structure  # noqa: E402

PCH = DATA / "free_beam_5node.pch"
BDF = DATA / "free_beam_5node.bdf"
F06 = DATA / "free_beam_5node.f06"
NASTRAN_VEHICLE = ROOT / "config" / "vehicles" / "vega_like_nastran.yaml"


def free_beam(**extra) -> dict:
    s = {
        "source": "nastran_punch",
        "path": str(PCH),
        "grids": str(BDF),
        "eigenvalues_f06": str(F06),
        "units": {"length": "m", "mass": "kg"},
    }
    s.update(extra)
    return s


@pytest.fixture(scope="module")
def imported() -> FEModes:
    return import_fe_modes(free_beam())


def _global(model, fe: FEModes, j: int) -> np.ndarray:
    dm = dof_map(model)
    v = np.zeros(model.n_dof)
    v[dm["beam"].ravel()] = fe.shapes[j].ravel()
    v[dm["payload"].ravel()] = fe.payload_shapes[j].ravel()
    return v


# --------------------------------------------------------------------------------------------
# readers on the shipped real-format files
# --------------------------------------------------------------------------------------------


def test_shipped_punch_layout_and_reader():
    lines = PCH.read_text().splitlines()
    assert all(len(line) == 80 for line in lines)  # 72 columns + sequence number
    assert [int(line[72:]) for line in lines[:9]] == list(range(1, 10))
    assert lines[6].startswith("$EIGENVALUE =") and "MODE =     1" in lines[6]
    assert lines[7][17] == "G" and lines[8].startswith("-CONT-")
    p = read_punch(PCH)
    assert list(p.mode_number) == list(range(1, 17))
    assert list(p.grid_id) == [1, 2, 3, 4, 5] and p.shapes.shape == (16, 5, 6)
    # NORM = MAX: the largest component of every mode is +-1 (to the printed digits)
    np.testing.assert_allclose(np.abs(p.shapes).reshape(16, -1).max(axis=1), 1.0, atol=1e-6)
    grids = read_grids(BDF)
    np.testing.assert_array_equal(np.stack([grids[g] for g in range(1, 6)])[:, 0], range(5))
    table = read_f06_eigenvalues(F06)
    assert sorted(table) == list(range(1, 17))
    np.testing.assert_allclose([table[m][0] for m in range(1, 17)], p.eigenvalue, rtol=1e-6)


def test_bulk_data_field_formats(tmp_path):
    bdf = tmp_path / "g.bdf"
    bdf.write_text(
        "$ comment\n"
        "GRID           1              0.      0.      0.\n"
        "GRID,2,,1.5+3,0.,0.\n"
        f"{'GRID*':<8}{3:>16d}{'':>16}{'2.5D-1':>16}{'0.':>16}\n"
        f"{'*':<8}{'0.':>16}\n"
        "GRID           4            1.-2      0.      0.        $ trailing comment\n"
    )
    g = read_grids(bdf)
    np.testing.assert_allclose(
        [g[1][0], g[2][0], g[3][0], g[4][0]], [0.0, 1500.0, 0.25, 0.01], rtol=1e-12
    )
    bdf.write_text("GRID           1       2      0.      0.      0.\n")
    with pytest.raises(ValueError, match="GRID 1 has CP = 2"):
        read_grids(bdf)


# --------------------------------------------------------------------------------------------
# the imported free-free beam
# --------------------------------------------------------------------------------------------


def test_imported_beam_against_closed_form(imported):
    fe = imported
    assert fe.n_rigid == 6 and np.all(np.abs(fe.rigid_frequency_hz) < 1e-3)
    assert list(fe.mode_id[:6]) == [
        "m07_pitch",
        "m08_yaw",
        "m09_pitch",
        "m10_yaw",
        "m11_torsion",
        "m12_pitch",
    ]
    ei, mpl, ea, gj = E * I_AREA, RHO * A, E * A, E / (2 * (1 + NU)) * 2 * I_AREA
    beta_l = np.array([4.7300408, 7.8532046, 10.9956078])
    f_bend = beta_l**2 / (2 * np.pi * L**2) * np.sqrt(ei / mpl)
    for plane in ("pitch", "yaw"):
        f = fe.frequency_hz[fe.plane == plane][:3]
        # four Hermite elements: +0.1 %, +0.6 %, +0.8 % (consistent mass is an upper bound)
        assert np.all(f >= f_bend) and np.all(f / f_bend - 1 < 0.01)
    f_ax = np.sqrt(ea / mpl) / (2 * L)
    f_tor = np.sqrt(gj / (mpl * R**2)) / (2 * L)
    assert fe.frequency_hz[fe.kind == "axial"][0] == pytest.approx(f_ax, rel=0.03)
    assert fe.frequency_hz[fe.kind == "torsion"][0] == pytest.approx(f_tor, rel=0.03)


def test_imported_modes_unit_mass_plane_pure_and_orthogonal(imported):
    fe = imported
    model = build_beam_model(free_beam_structure())  # the structure the deck describes
    _, M, *_ = assemble(model)
    phi = np.stack([_global(model, fe, j) for j in range(fe.n_modes)], axis=1)
    gram = phi.T @ M @ phi
    # renormalised from the f06 generalized masses (NORM = MAX in the file)
    np.testing.assert_allclose(gram, np.eye(fe.n_modes), atol=2e-5)
    np.testing.assert_array_equal(fe.modal_mass, 1.0)
    # the file's pairs are mixed by 30 degrees; the import makes them plane-pure again
    sh = fe.shapes
    scale = np.abs(sh).max()
    assert np.abs(sh[fe.plane == "pitch"][..., [1, 5]]).max() < 1e-5 * scale
    assert np.abs(sh[fe.plane == "yaw"][..., [2, 4]]).max() < 1e-5 * scale
    # same modes as the stick-model solver of the same structure, up to the printed digits
    ref = free_free_modes(model)
    n = fe.n_modes
    np.testing.assert_allclose(fe.frequency_hz, ref.frequency_hz[:n], rtol=1e-6)
    assert list(fe.mode_id) == list(ref.mode_id[:n])
    # up to sign: a symmetric beam's end values tie, the printed digits pick the peak
    sign = np.sign(np.sum(fe.shapes * ref.shapes[:n], axis=(1, 2)))
    np.testing.assert_allclose(fe.shapes * sign[:, None, None], ref.shapes[:n], atol=2e-5 * scale)


def test_generalized_mass_renormalisation(tmp_path, imported):
    """NORM = MAX + f06 masses == the same vectors scaled to unit mass (generalized_mass)."""
    p = read_punch(PCH)
    table = read_f06_eigenvalues(F06)
    gm = np.array([table[m][1] for m in p.mode_number])
    unit = tmp_path / "unit.pch"
    write_punch(unit, p.grid_id, p.shapes / np.sqrt(gm)[:, None, None], p.eigenvalue)
    fe = import_fe_modes(free_beam(path=str(unit), eigenvalues_f06=None, generalized_mass="mass"))
    np.testing.assert_allclose(fe.shapes, imported.shapes, atol=1e-6 * np.abs(fe.shapes).max())
    scaled = tmp_path / "scaled.pch"
    write_punch(scaled, p.grid_id, 2.0 * p.shapes / np.sqrt(gm)[:, None, None], p.eigenvalue)
    fe2 = import_fe_modes(
        free_beam(path=str(scaled), eigenvalues_f06=None, generalized_mass=[4.0] * 16)
    )
    np.testing.assert_allclose(fe2.shapes, imported.shapes, atol=1e-6 * np.abs(fe.shapes).max())


def test_units_conversion_and_mismatch(tmp_path, imported):
    """The same model in mm and tonnes imports to the same SI modes; declared m it fails."""
    p = read_punch(PCH)
    table = read_f06_eigenvalues(F06)
    gm = np.array([table[m][1] for m in p.mode_number])
    sh = p.shapes / np.sqrt(gm)[:, None, None]  # unit modal mass in kg m^2
    sh_mm = sh.copy()
    sh_mm[..., :3] *= 1e3  # translations in mm; 1 kg m^2 = 1e3 t mm^2 -> generalized mass 1e3
    pch = tmp_path / "mm.pch"
    write_punch(pch, p.grid_id, sh_mm, p.eigenvalue)
    bdf = tmp_path / "mm.bdf"
    bdf.write_text(
        "".join(
            f"GRID    {g:>8d}        {1000.0 * (g - 1):>8.1f}      0.      0.\n" for g in p.grid_id
        )
    )
    geometry = {
        "segments": [
            {"kind": "ogive", "x_end_m": 1.0, "radius_end_m": 0.1},
            {"kind": "cylinder", "x_end_m": 4.0},
        ]
    }
    s = free_beam(
        path=str(pch),
        grids=str(bdf),
        eigenvalues_f06=None,
        units={"length": "mm", "mass": "t"},
        generalized_mass=[1e3] * 16,
    )
    fe = import_fe_modes(s, geometry=geometry)
    np.testing.assert_allclose(fe.beam_x_m, [0, 1, 2, 3, 4])
    np.testing.assert_allclose(fe.frequency_hz, imported.frequency_hz)
    np.testing.assert_allclose(fe.shapes, imported.shapes, atol=1e-6 * np.abs(fe.shapes).max())
    wrong = {**s, "units": {"length": "m", "mass": "t"}}
    with pytest.raises(ValueError, match=r"structure\.units\.length = 'm'.*4000 m.*mm") as err:
        import_fe_modes(wrong, geometry=geometry)
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match=r"structure\.units = None"):
        import_fe_modes({**s, "units": None})
    with pytest.raises(ValueError, match=r"structure\.units\.length = 'km'"):
        import_fe_modes({**s, "units": {"length": "km", "mass": "t"}})


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        ("drop_cont", r"grid 3 of mode 7 has no -CONT- line .*missing dofs"),
        ("drop_grid", r"mode 9 lacks grids \[4\]"),
        ("complex", "complex eigenvalue"),
        ("bad_number", r"'1\.0000x0E\+00' is not a number"),
        ("empty", "no \\$EIGENVECTOR block"),
    ],
)
def test_bad_punch_is_a_one_line_error(tmp_path, edit, match):
    lines = PCH.read_text().splitlines()
    start = {
        int(line.split("MODE =")[1][:6]): i
        for i, line in enumerate(lines)
        if line.startswith("$EIGENVALUE")
    }
    if edit == "drop_cont":
        del lines[start[7] + 6]  # the -CONT- line of grid 3
    elif edit == "drop_grid":
        del lines[start[9] + 7 : start[9] + 9]  # grid 4 of mode 9
    elif edit == "complex":
        lines[start[7]] = "$EIGENVALUE = ( 1.0E+00, 2.0E+00) MODE =     7"
    elif edit == "bad_number":
        lines[start[7] + 1] = (
            lines[start[7] + 1][:18] + "      1.0000x0E+00" + lines[start[7] + 1][36:]
        )
    else:
        lines = lines[:6]
    bad = tmp_path / "bad.pch"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=match) as err:
        import_fe_modes(free_beam(path=str(bad)))
    assert "\n" not in str(err.value)


def test_import_input_errors(tmp_path):
    cases = [
        (free_beam(path="nowhere.pch"), r"structure\.path = 'nowhere\.pch': file not found"),
        (free_beam(grids=None), r"structure\.grids is missing"),
        (free_beam(rigid_modes=0), r"6 imported modes lie below it, expected rigid_modes = 0"),
        (free_beam(rigid_tolerance_hz=100.0), "rigid"),
        (free_beam(thrust={"thrust_N": 1.0}), r"structure\.thrust"),
        (free_beam(sections=[{}]), r"structure\.sections is given with source 'nastran_punch'"),
        (free_beam(internal_grids=[77]), r"structure\.internal_grids = \[77\]"),
        (
            free_beam(generalized_mass=[1.0], eigenvalues_f06=None),
            r"structure\.generalized_mass = \[1\.0\]",
        ),
        (
            free_beam(internal_springs=[{"grid": 1, "to_grid": 99, "stiffness_N_m": 1e3}]),
            r"structure\.internal_springs\[0\]\.to_grid = 99",
        ),
    ]
    for s, match in cases:
        tol = s.pop("rigid_tolerance_hz", 0.05)
        with pytest.raises(ValueError, match=match) as err:
            import_fe_modes(s, rigid_tolerance_hz=tol)
        assert "\n" not in str(err.value), str(err.value)


# --------------------------------------------------------------------------------------------
# the imported Vega-like vehicle: internal springs, parse-time ids, the workflow
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def nastran_vehicle() -> dict:
    return yaml.safe_load(NASTRAN_VEHICLE.read_text())


def test_internal_springs_give_the_strain_energy_split(nastran_vehicle):
    fe = compute_fe_modes(nastran_vehicle["structure"], nastran_vehicle["geometry"])
    # the stick model the files were made from (1 element per metre)
    s = copy.deepcopy(yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text()))
    st = s["structure"]
    st.pop("thrust")
    st["elements_per_metre"] = 1
    ref = free_free_modes(build_beam_model(st))
    n = fe.n_modes
    assert list(fe.mode_id) == list(ref.mode_id[:n])
    np.testing.assert_allclose(fe.frequency_hz, ref.frequency_hz[:n], rtol=1e-6)
    # spring energy sum k du^2 / omega^2 against the stick model's phi^T K_ext phi / phi^T K phi
    np.testing.assert_allclose(
        fe.strain_energy_external_fraction, ref.strain_energy_external_fraction[:n], atol=1e-5
    )
    np.testing.assert_allclose(fe.payload_x_m, [7.5])
    # the third pair is the payload-coupled one (Table 1), ratios within 3 %
    modes = select_modes(fe, n_modes=8)
    pitch = modes.plane == "pitch"
    f = modes.frequency_hz[pitch]
    np.testing.assert_allclose(f / f[0], [1.00, 2.42, 3.84, 4.90], rtol=0.03)
    payload_ke = 1070.0 * np.sum(modes.payload_shapes[pitch] ** 2, axis=(1, 2))
    assert payload_ke[2] > 0.3 and payload_ke[0] < 0.05
    # a spring 1000 times too stiff holds more than the mode's strain energy: an error
    bad = copy.deepcopy(nastran_vehicle["structure"])
    bad["internal_springs"][0]["stiffness_N_m"] = 1.179e10
    with pytest.raises(ValueError, match=r"structure\.internal_springs: the springs would hold"):
        compute_fe_modes(bad)


def test_parse_time_ids_and_step_main(nastran_vehicle, tmp_path):
    from scripts.structure import fe_modes as fe_step

    sel = {"n_modes": 8, "strain_energy_threshold": 0.2}
    ids = selected_mode_ids(nastran_vehicle["structure"], sel)
    vega = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    assert ids == selected_mode_ids(vega["structure"], sel)
    files = source_files(nastran_vehicle["structure"])
    assert [Path(f).name for f in files] == ["vega_like_stick.pch", "vega_like_stick.bdf"]
    out = tmp_path / "fe_modes.h5"
    params = SimpleNamespace(
        structure=nastran_vehicle["structure"], geometry=nastran_vehicle["geometry"]
    )
    fe_step.main(
        SimpleNamespace(
            params=params, input=files, output=[str(out)], log=[str(tmp_path / "fe.log")]
        )
    )
    log = (tmp_path / "fe.log").read_text()
    assert "imported FE modes (nastran_punch)" in log and "ext SE %" in log
    fe = FEModes.from_h5(out)
    assert list(select_modes(fe, **{"n_modes": 8}).mode_id) == ids


def test_neutral_round_trip_and_errors(tmp_path):
    import h5py

    model = build_beam_model(
        {
            "elements_per_metre": 1,
            "sections": [
                {"x_start_m": 0, "x_end_m": 6, "mass_kg": 600, "EI_Nm2": 2e7, "radius_m": 0.5}
            ],
            "payloads": [{"x_m": 2.0, "mass_kg": 40.0, "lateral_stiffness_N_m": 3e5}],
        }
    )
    ref = free_free_modes(model)
    n = 14
    path = tmp_path / "modes.h5"
    shapes_mm = ref.shapes[:n].copy()
    shapes_mm[..., :3] *= 1e3
    write_neutral(  # elastic modes only, in mm and kg, modal mass in kg mm^2 (1 kg m^2 = 1e6)
        path,
        model.node_x_m * 1e3,
        ref.frequency_hz[:n],
        shapes_mm * 2.0,
        np.full(n, 4e6),
        length_unit="mm",
        internal_x=model.payload_x_m * 1e3,
        internal_shapes=ref.payload_shapes[:n] * 2e3,
        strain_energy_external_fraction=ref.strain_energy_external_fraction[:n],
    )
    s = {"source": "neutral", "path": str(path), "rigid_modes": 0}
    fe = import_fe_modes(s)
    assert list(fe.mode_id) == list(ref.mode_id[:n])  # numbered as if rigid modes came first
    np.testing.assert_allclose(fe.frequency_hz, ref.frequency_hz[:n], rtol=1e-12)
    np.testing.assert_allclose(fe.shapes, ref.shapes[:n], atol=1e-10)
    np.testing.assert_allclose(fe.payload_shapes, ref.payload_shapes[:n], atol=1e-10)
    np.testing.assert_allclose(
        fe.strain_energy_external_fraction, ref.strain_energy_external_fraction[:n]
    )
    assert [Path(f).name for f in source_files(s)] == ["modes.h5"]
    # internal springs instead of the stored split: the same numbers (exact identity)
    with h5py.File(path, "a") as f:
        del f["strain_energy_external_fraction"]
    fe2 = import_fe_modes(
        {**s, "internal_springs": [{"grid": 8, "to_grid": 3, "stiffness_N_m": 3e5}]}
    )
    np.testing.assert_allclose(
        fe2.strain_energy_external_fraction, ref.strain_energy_external_fraction[:n], atol=1e-10
    )
    # mismatched or missing units, missing dofs
    with h5py.File(path, "a") as f:
        f["frequency"].attrs["units"] = "1/min"
    with pytest.raises(ValueError, match="frequency units = '1/min'"):
        import_fe_modes(s)
    with h5py.File(path, "a") as f:
        f["frequency"].attrs["units"] = "Hz"
        del f["modal_mass"].attrs["units"]
    with pytest.raises(ValueError, match="modal_mass has no units attribute"):
        import_fe_modes(s)
    with h5py.File(path, "a") as f:
        f["modal_mass"].attrs["units"] = "kg mm^2"
        data = f["shapes"][()]
        del f["shapes"]
        f.create_dataset("shapes", data=data[..., :5]).attrs["units"] = "mm"
    with pytest.raises(ValueError, match=r"shapes has shape \(14, 7, 5\).*missing dofs") as err:
        import_fe_modes(s)
    assert "\n" not in str(err.value)


def test_imported_vehicle_dry_run(tmp_path):
    env = {**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE"}
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(ROOT / "Snakefile"),
        "-n",
        "--directory",
        str(tmp_path),
        "--config",
        "vehicle=config/vehicles/vega_like_nastran.yaml",
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    assert "vega_like_stick.pch" in out and "vega_like_stick.bdf" in out  # fe_modes inputs
    assert "mode_m13_pitch" in out
    # a bad vehicle file stops the parse with one line naming the field
    bad = tmp_path / "bad.yaml"
    v = yaml.safe_load(NASTRAN_VEHICLE.read_text())
    v["structure"]["units"]["length"] = "mm"
    bad.write_text(yaml.safe_dump(v))
    res = subprocess.run(
        cmd[:-1] + [f"vehicle={bad}"], capture_output=True, text=True, env=env, timeout=600
    )
    assert res.returncode != 0
    assert "structure.units.length = 'mm'" in res.stdout + res.stderr
