"""Nastran models as users have them. Coordinate systems (CORD2R/C/S on GRID CP and CD,
chained through RID) resolved to the basic system: closed-form points and vectors, and the same
beam written in basic and in local systems (tests/data/free_beam_5node_local.*) imported to the
same modes. Element strain energies (ESE) of the .f06 used by the selection
(tests/data/vega_like_stick_ese.f06). The test files are written by tests/data/make_fe_files.py
in Nastran's card layouts, not by Nastran."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from scripts.structure.fe_import import import_fe_modes
from scripts.structure.nastran_files import read_bulk_grids, read_coord_systems, read_punch

DATA = Path(__file__).resolve().parents[2] / "tests" / "data"


def test_chained_cylindrical_and_spherical_systems_closed_form(tmp_path):
    """System 1: rectangular, origin (1, 2, 3), rotated 90 deg about basic z (e1 = +y,
    e2 = -x). System 2: cylindrical, defined in system 1 with its origin at local (1, 0, 0)
    and the same axes. System 3: spherical in system 2 coordinates (a chain of three)."""
    bdf = tmp_path / "s.bdf"
    bdf.write_text(
        "CORD2R,1,0,1.,2.,3.,1.,2.,4.,+A\n"
        "+A,1.,3.,3.\n"
        "CORD2C,2,1,1.,0.,0.,1.,0.,1.,+B\n"
        "+B,2.,0.,0.\n"
        # in system 2 (cylindrical) coordinates: origin r = 1, theta = 90 deg, z = 0
        "CORD2S,3,2,1.,90.,0.,1.,90.,1.,+C\n"
        "+C,2.,90.,0.\n"
        "GRID,10,2,2.,90.,5.,2\n"  # r = 2, theta = 90 deg, z = 5 in system 2
        "GRID,11,3,1.,90.,0.,3\n"  # r = 1, theta = 90 deg (equator), phi = 0 in system 3
    )
    s = read_coord_systems(bdf)
    np.testing.assert_allclose(s[1].origin, [1, 2, 3])
    np.testing.assert_allclose(s[1].axes, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # system 2: origin at local-1 (1, 0, 0) = basic (1, 3, 3), same axes as 1
    np.testing.assert_allclose(s[2].origin, [1, 3, 3])
    np.testing.assert_allclose(s[2].axes, s[1].axes, atol=1e-15)
    g = read_bulk_grids(bdf)
    # grid 10: local-2 rect (0, 2, 5) -> basic origin + 0 e1 + 2 e2 + 5 e3 = (1 - 2, 3, 8)
    np.testing.assert_allclose(g.xyz[10], [-1.0, 3.0, 8.0], atol=1e-14)
    # its CD (cylindrical) components (1, 0, 0) are along r at theta = 90 deg: e2 = -x basic
    out = g.displacements_to_basic(np.array([10]), np.array([[[1.0, 0, 0, 0, 1.0, 0]]]))
    np.testing.assert_allclose(out[0, 0], [-1, 0, 0, 0, -1, 0], atol=1e-15)
    # system 3 origin: system-2 point (1, 90 deg, 0) = basic (1, 3, 3) + e2 = (0, 3, 3)
    np.testing.assert_allclose(s[3].origin, [0.0, 3.0, 3.0], atol=1e-14)
    # its axes are those of system 2 (B - A along e3, C - A along e2 of system 2 ... checked
    # through a point: r = 1 on the equator at phi = 0 is origin + e1 of system 3
    np.testing.assert_allclose(g.xyz[11], s[3].origin + s[3].axes[:, 0], atol=1e-14)
    # a vector along theta-hat at the equator is -e3 of system 3; phi-hat is +e2
    out = g.displacements_to_basic(np.array([11]), np.array([[[0, 1.0, 0, 0, 0, 2.0]]]))
    np.testing.assert_allclose(out[0, 0, :3], -s[3].axes[:, 2], atol=1e-14)
    np.testing.assert_allclose(out[0, 0, 3:], 2 * s[3].axes[:, 1], atol=1e-14)


@pytest.mark.parametrize(
    "text,message",
    [
        ("GRID           1       2      0.      0.      0.\n", "GRID 1 has CP = 2, a coordinate"),
        ("GRID,1,,0.,0.,0.,7\n", "GRID 1 has CD = 7, a coordinate system not defined"),
        ("CORD2R,1,5,0.,0.,0.,0.,0.,1.,+A\n+A,1.,0.,0.\n", "CORD2R 1 has RID = 5"),
        (
            "CORD2R,1,2,0.,0.,0.,0.,0.,1.,+A\n+A,1.,0.,0.\nCORD2R,2,1,0.,0.,0.,0.,0.,1.,+B\n"
            "+B,1.,0.,0.\n",
            "refer to each other in a cycle",
        ),
        ("CORD2R,1,0,0.,0.,0.,0.,0.,1.,+A\n+A,0.,0.,2.\n", "coincident or collinear"),
        ("CORD1R,1,1,2,3\n", "CORD1R (a system defined by grid points) is not read"),
    ],
)
def test_bad_coordinate_systems_are_one_line(tmp_path, text, message):
    bdf = tmp_path / "bad.bdf"
    bdf.write_text(text + "GRID,99,,0.,0.,0.\n")
    with pytest.raises(ValueError, match=re.escape(message)) as err:
        read_bulk_grids(bdf)
    assert "\n" not in str(err.value)


def test_local_systems_file_resolves_to_the_basic_grids():
    g = read_bulk_grids(DATA / "free_beam_5node_local.bdf")
    assert g.cd == {1: 10, 2: 20, 3: 30, 4: 0, 5: 20}
    for gid in range(1, 6):
        np.testing.assert_allclose(g.xyz[gid], [gid - 1.0, 0.0, 0.0], atol=1e-9)
    # every displacement system is a rotation at each grid (orthonormal, right-handed)
    for cd in (10, 20, 30):
        ax = g.systems[cd].component_axes(np.stack([g.xyz[i] for i in range(1, 6)]))
        np.testing.assert_allclose(
            ax @ np.swapaxes(ax, 1, 2), np.broadcast_to(np.eye(3), ax.shape), atol=1e-14
        )
        np.testing.assert_allclose(np.linalg.det(ax), 1.0, atol=1e-14)


def test_same_beam_in_local_systems_gives_the_same_modes_in_basic():
    """The same model written in basic (free_beam_5node) and in rotated, cylindrical (chained)
    and spherical systems (free_beam_5node_local) imports to the same modes."""
    common = {
        "source": "nastran_punch",
        "eigenvalues_f06": str(DATA / "free_beam_5node.f06"),
        "units": {"length": "m", "mass": "kg"},
    }
    basic = import_fe_modes(
        {
            **common,
            "path": str(DATA / "free_beam_5node.pch"),
            "grids": str(DATA / "free_beam_5node.bdf"),
        }
    )
    local = import_fe_modes(
        {
            **common,
            "path": str(DATA / "free_beam_5node_local.pch"),
            "grids": str(DATA / "free_beam_5node_local.bdf"),
        }
    )
    assert list(local.mode_id) == list(basic.mode_id)
    np.testing.assert_array_equal(local.frequency_hz, basic.frequency_hz)
    np.testing.assert_allclose(local.beam_x_m, basic.beam_x_m, rtol=0, atol=1e-9)
    # the punch holds 7 significant digits of each component in either system; a mode's sign
    # is arbitrary (the plane-pure rotation of a degenerate pair may take either)
    peak = np.abs(basic.shapes).max(axis=(1, 2))[:, None, None]
    sign = np.sign(np.einsum("mij,mij->m", local.shapes, basic.shapes))[:, None, None]
    np.testing.assert_allclose(sign * local.shapes / peak, basic.shapes / peak, rtol=0, atol=2e-6)
    np.testing.assert_allclose(
        local.strain_energy_external_fraction, basic.strain_energy_external_fraction
    )
    np.testing.assert_allclose(
        local.kinetic_energy_fraction, basic.kinetic_energy_fraction, atol=1e-9
    )
    # and the local punch really is in other components than the basic one
    raw_b = read_punch(DATA / "free_beam_5node.pch").shapes
    raw_l = read_punch(DATA / "free_beam_5node_local.pch").shapes
    assert np.abs(raw_l - raw_b).max() > 0.5 * np.abs(raw_b).max()


# --------------------------------------------------------------------------------------------
# element strain energies (ESE) of the .f06 in the selection
# --------------------------------------------------------------------------------------------

ROOT = DATA.parents[1]


def _vega_nastran_structure() -> dict:
    import yaml

    v = yaml.safe_load((ROOT / "config/vehicles/vega_like_nastran.yaml").read_text())
    s = v["structure"]
    for k in ("path", "grids"):
        s[k] = str(ROOT / s[k])
    return s


def test_ese_tables_are_read():
    from scripts.structure.nastran_files import read_f06_strain_energy

    t = read_f06_strain_energy(DATA / "vega_like_stick_ese.f06")
    pch = read_punch(DATA / "vega_like_stick.pch")
    assert sorted(t) == [int(n) for n in pch.mode_number[6:]]  # the elastic modes
    for n, lam in zip(pch.mode_number[6:], pch.eigenvalue[6:], strict=True):
        total, per_element = t[int(n)]
        # unit modal mass: the total strain energy of a mode is omega^2 / 2
        assert total == pytest.approx(0.5 * lam, rel=1e-6)
        assert sum(per_element.values()) == pytest.approx(total, rel=1e-5)
        assert {2001, 2002, 2003} <= set(per_element)


def test_ese_external_fraction_matches_the_springs_and_the_stick_model():
    """From the .f06 element strain energies with the payload's CELAS2 springs as the internal
    structure, the external fraction is the one of the exact spring formula and of the stick
    model's own K_external / K split."""
    from scripts.structure.structure import compute_fe_modes

    springs = import_fe_modes(_vega_nastran_structure())
    s = _vega_nastran_structure()
    s.pop("internal_springs")
    s["strain_energy_f06"] = str(DATA / "vega_like_stick_ese.f06")
    s["internal_elements"] = [2001, 2002, 2003]
    ese = import_fe_modes(s)
    assert list(ese.mode_id) == list(springs.mode_id)
    np.testing.assert_allclose(
        ese.strain_energy_external_fraction, springs.strain_energy_external_fraction, atol=2e-6
    )
    import yaml

    v = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    v["structure"].pop("thrust", None)
    v["structure"]["elements_per_metre"] = 1
    stick = compute_fe_modes(v["structure"])
    n = ese.n_modes
    np.testing.assert_allclose(
        ese.strain_energy_external_fraction, stick.strain_energy_external_fraction[:n], atol=2e-6
    )
    assert ese.strain_energy_external_fraction.min() < 0.9  # the springs do matter somewhere


@pytest.mark.parametrize(
    "edit,message",
    [
        ({"internal_elements": None}, "structure.internal_elements = None: with"),
        ({"internal_elements": [77]}, "elements [77] are not in the strain-energy tables"),
        (
            {"internal_springs": [{"grid": 1001, "to_grid": 9, "stiffness_N_m": 1.0}]},
            "structure.internal_springs is given with structure.strain_energy_f06",
        ),
    ],
)
def test_ese_bad_input_is_one_line(edit, message):
    s = _vega_nastran_structure()
    s.pop("internal_springs")
    s["strain_energy_f06"] = str(DATA / "vega_like_stick_ese.f06")
    s["internal_elements"] = [2001, 2002, 2003]
    s.update(edit)
    with pytest.raises(ValueError, match=re.escape(message)) as err:
        import_fe_modes(s)
    assert "\n" not in str(err.value)
