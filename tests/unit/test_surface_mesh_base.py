"""The flat base of the surface mesh in concentric rings (``build_surface_mesh(...,
base_spacing_m=...)``, the SU2 runs' base-edge study in benchmarks/su2_convergence.py) against
the default fan: the same closed surface and base, and the same surrogate loads."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from cfd_adapters.contract import FlightCondition
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.mesh.surface_mesh import build_surface_mesh

ROOT = Path(__file__).resolve().parents[2]
GEOMETRY = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())["geometry"]


@pytest.mark.parametrize("spacing, rings", [(0.24, 7), (0.5, 3), (1.5, 1), (3.0, 1)])
def test_ringed_base_is_the_fan_base_in_rings(spacing, rings):
    fan = build_surface_mesh(GEOMETRY, 0.3, 24, 8)
    ringed = build_surface_mesh(GEOMETRY, 0.3, 24, 8, base_spacing_m=spacing)
    gf, gr = fan.panel_geometry(), ringed.panel_geometry()
    base_f, base_r = gf.normal[:, 0] > 0.999, gr.normal[:, 0] > 0.999
    # every base panel faces +x, the surface stays closed, the base has the fan's area
    assert base_r.sum() == 24 * rings
    assert np.abs(gr.area_vector_m2.sum(axis=0)).max() < 1e-12 * gr.area_m2.sum()
    assert gr.area_m2[base_r].sum() == pytest.approx(gf.area_m2[base_f].sum(), rel=1e-12)
    # the lateral surface is the fan mesh's, node for node
    lat_f = fan.nodes_m[np.abs(fan.nodes_m[:, 0] - fan.nodes_m[:, 0].max()) > 1e-9]
    lat_r = ringed.nodes_m[np.abs(ringed.nodes_m[:, 0] - ringed.nodes_m[:, 0].max()) > 1e-9]
    assert np.array_equal(lat_f, lat_r)
    # base rings at the radial spacing: the base nodes' distinct radii
    at_base = ringed.nodes_m[np.abs(ringed.nodes_m[:, 0] - ringed.nodes_m[:, 0].max()) < 1e-9]
    radii = np.unique(np.round(np.hypot(at_base[:, 1], at_base[:, 2]), 9))
    assert radii.size == rings + 1  # the centre, the inner rings and the edge ring


def test_ringed_base_leaves_the_surrogate_loads_alone():
    """The surrogate's lateral loads come from the lateral rings; the base carries no unsteady
    pressure: its exact response on either base is the same to round-off."""
    fl = FlightCondition(0.855, 1.0, 287.03, 0.842, 2.526)
    out = []
    for spacing in (None, 0.3):
        mesh = build_surface_mesh(GEOMETRY, 0.3, 16, 8, base_spacing_m=spacing)
        x = mesh.nodes_m[:, 0]
        f = np.zeros((2, mesh.n_nodes, 3))
        f[0, :, 2] = 1.0
        f[1, :, 2] = np.cos(np.pi * x / 30.0)
        f[1, :, 0] = np.pi / 30.0 * np.sin(np.pi * x / 30.0) * mesh.nodes_m[:, 2]
        out.append(SurrogateAdapter().frequency_response(mesh, fl, f, [0.0, 50j]))
    assert np.abs(out[1] - out[0]).max() < 1e-12 * np.abs(out[0]).max()


def test_bad_base_spacing_is_one_line():
    with pytest.raises(ValueError) as err:
        build_surface_mesh(GEOMETRY, 0.3, 16, 8, base_spacing_m=-1.0)
    assert str(err.value) == "mesh.base_spacing_m = -1.0: must be > 0"


def test_the_surface_mesh_step_takes_mesh_base_spacing(tmp_path):
    """config mesh.base_spacing_m reaches the step (scripts/mesh/surface_mesh.py) through its
    params: the written surface has the ringed base."""
    from types import SimpleNamespace

    from cfd_adapters.contract import SurfaceMesh
    from scripts.mesh import surface_mesh

    counts = {}
    for spacing in (None, 0.5):
        mesh = {"axial_spacing_m": 1.0, "n_circumferential": 8, "nose_cells": 2}
        if spacing:
            mesh["base_spacing_m"] = spacing
        out = tmp_path / f"surface_{spacing}.vtu"
        job = SimpleNamespace(
            params=SimpleNamespace(geometry=GEOMETRY, mesh=mesh),
            output=[str(out)],
            log=[str(tmp_path / "log.txt")],
        )
        surface_mesh.main(job)
        g = SurfaceMesh.read(out).panel_geometry()
        counts[spacing] = int((g.normal[:, 0] > 0.999).sum())
    assert counts == {None: 8, 0.5: 24}
