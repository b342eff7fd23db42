"""motion.excitation: mirror_pairs on the surrogate: one forced run of a pitch and a yaw mode,
the two responses told apart by the mirror image of the pressure (scripts/mesh/mirror.py).

Checked against the per-mode chain (the theory is linear, so the paired GAF is the per-mode one
to round-off) and against the surrogate's exact E(i omega); the building blocks against what
the symmetry requires: an involutive mirror map, the parity of rigid-section modes, the split
of a field into its even and odd parts, the refusals and their tolerances."""

import numpy as np
import pytest
from surrogate_chain import mirror_pair_runs

from scripts.aero.identify_gaf import identify_gaf
from scripts.mesh.mirror import (
    FIELD_TOLERANCE,
    FLOW_TOLERANCE,
    MIRROR,
    MirrorMap,
    mirror_pairs,
)
from scripts.mesh.surface_mesh import build_surface_mesh


@pytest.fixture(scope="module")
def mirror(surface):
    return MirrorMap(surface)


@pytest.fixture(scope="module")
def paired(modes, surface, psi, flight):
    runs, n_runs = mirror_pair_runs(modes, surface, psi, flight)
    gaf = identify_gaf(runs, flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, 1e-2)
    return gaf, n_runs


def test_mirror_map_is_the_mirror_image(surface, mirror):
    cents = surface.panel_geometry().centroid_m
    assert np.array_equal(mirror.panels[mirror.panels], np.arange(surface.n_panels))
    assert np.abs(cents[mirror.panels] - cents * MIRROR).max() < 1e-12
    assert np.abs(surface.nodes_m[mirror.nodes] - surface.nodes_m * MIRROR).max() < 1e-12
    assert (mirror.panels != np.arange(surface.n_panels)).sum() > 0.9 * surface.n_panels


def test_an_unsymmetric_mesh_is_refused(vehicle, surface):
    odd = build_surface_mesh(vehicle["geometry"], 1.0, 15, 4)  # 15 panels around
    with pytest.raises(ValueError, match="not mirror-symmetric about the x-z plane"):
        MirrorMap(odd)
    nodes = surface.nodes_m.copy()
    nodes[100, 1] += 1e-6  # one node moved by 1 um: 3.3e-8 of the body length
    moved = type(surface)(nodes, surface.blocks, surface.marker)
    with pytest.raises(ValueError, match="tolerance 1e-09 of the body length"):
        MirrorMap(moved)


def test_rigid_section_modes_have_their_plane_parity(modes, psi, mirror):
    """The beam's modes on the surface are even (pitch) or odd (yaw) to their plane purity
    (measured up to 3e-8 of the largest displacement: what the plane-pure rotation of a
    degenerate pair leaves of the other plane), well inside FIELD_TOLERANCE."""
    for mid, field in zip(modes.mode_id, psi[0], strict=True):
        plane = str(mid).rsplit("_", 1)[1]
        right = mirror.parity_residual(field, 1 if plane == "pitch" else -1)
        wrong = mirror.parity_residual(field, -1 if plane == "pitch" else 1)
        assert right < 0.1 * FIELD_TOLERANCE and wrong > 1.0, (mid, right, wrong)
        mirror.check_field(field, str(mid), plane)
    yaw_as_pitch = psi[0][[str(m).endswith("_yaw") for m in modes.mode_id]][0]
    with pytest.raises(ValueError, match=f"is not even .* > {FIELD_TOLERANCE:g}"):
        mirror.check_field(yaw_as_pitch, "m08_yaw", "pitch")
    with pytest.raises(ValueError, match="only pitch and yaw modes are paired"):
        mirror.check_field(yaw_as_pitch, "m05_axial", "axial")


def test_even_and_odd_parts(surface, mirror, flight):
    rng = np.random.default_rng(3)
    f = rng.standard_normal((5, surface.n_panels))
    even, odd = mirror.part(f, 1), mirror.part(f, -1)
    assert np.allclose(even + odd, f, rtol=0, atol=1e-15)
    assert np.array_equal(even[:, mirror.panels], even)
    assert np.array_equal(odd[:, mirror.panels], -odd)
    assert np.abs(mirror.part(odd, 1)).max() == 0


def test_an_unsymmetric_flow_is_refused(surface, mirror, flight):
    from cfd_adapters.surrogate import SurrogateAdapter

    cp = SurrogateAdapter().steady(surface, flight).cp
    mirror.check_flow(cp)  # incidence in the x-z plane: symmetric
    y = surface.panel_geometry().centroid_m[:, 1]
    with pytest.raises(ValueError, match=f"> {FLOW_TOLERANCE:g}"):
        mirror.check_flow(cp + 1e-5 * y)  # a sideslip-like odd part


def test_pairs_in_id_order():
    ids = ["m07_pitch", "m08_yaw", "m09_pitch", "m10_yaw", "m11_pitch", "m12_axial"]
    pairs, alone = mirror_pairs(ids)
    assert pairs == [("m07_pitch", "m08_yaw"), ("m09_pitch", "m10_yaw")]
    assert alone == ["m11_pitch", "m12_axial"]


def test_paired_gaf_is_the_per_mode_gaf(paired, identified, surface, flight, psi):
    """Half the forced runs (4 for 8 modes), the same GAF: every in-plane entry to 1e-7 of its
    size over the band (measured 2.3e-8: the modes' plane purity, 3e-8, above), the
    cross-plane entries below 1e-8 of the largest, as in the per-mode GAF, and both within the
    chain's 1 % of the exact response."""
    gaf, n_runs = paired
    ref, adapter = identified
    assert n_runs == 4 and len(gaf.mode_ids) == 8
    assert np.array_equal(gaf.omega_rad_s, ref.omega_rad_s)
    band = (ref.k > 0) & (ref.k <= 1.1)
    plane = np.array([str(m).rsplit("_", 1)[1] for m in ref.mode_ids])
    same = plane[:, None] == plane[None, :]
    size = np.abs(ref.E[band]).max(axis=0)
    rel = np.abs(gaf.E[band] - ref.E[band]).max(axis=0) / size
    assert rel[same].max() < 1e-7, rel[same].max()
    assert np.abs(gaf.E[band][:, ~same]).max() < 1e-8 * size.max()
    assert np.abs(ref.E[band][:, ~same]).max() < 1e-8 * size.max()
    exact = adapter.frequency_response(surface, flight, psi[0], 1j * gaf.omega_rad_s[band])
    err = np.abs(gaf.E[band] - exact).max(axis=0)[same] / np.abs(exact).max(axis=0)[same]
    assert err.max() < 0.01, err.max()
