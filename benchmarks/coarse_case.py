"""The cases the excitation benchmarks share (benchmarks/excitation.py, benchmarks/mirror_pairs.py):
the reference flight point, the default vehicle's selected modes on a surface mesh, and the
coarse real-SU2 case of tests/workflow/test_su2_workflow.py (about 9,500 tetrahedra, pulse
window 0.03 s, record 0.07 s = 281 steps, 25 inner iterations)."""

import os
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

from scripts.mesh.rigid_sections import expand_rigid_sections  # noqa: E402
from scripts.mesh.surface_mesh import build_surface_mesh  # noqa: E402
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes  # noqa: E402

FLIGHT = dict(
    mach=0.855, alpha_deg=1.0, speed_m_s=287.03, density_kg_m3=0.842, reference_length_m=2.526
)
SU2_MOTION = dict(law="gaussian", amplitude=0.325, window_s=0.03, kappa=0.18)
SU2_MOTION |= dict(time_step_s=2.5e-4, record_s=0.07)
SU2_OPTIONS = {
    "volume_mesh": {"farfield_body_lengths": 4, "growth": 0.5},
    "steady": {"max_iter": 400, "residual_minval": -8},
    "unsteady": {"inner_iter": 25, "residual_minval": -6},
}


def case(n_modes, mesh):
    """(modes, surface, (psi at the nodes, psi at the centroids)): the default vehicle's first
    ``n_modes`` selected modes, rigid sections, on the surface mesh ``mesh`` (axial spacing,
    points around, nose cells)."""
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    modes = select_modes(
        free_free_modes(build_beam_model(veh["structure"])), n_modes, strain_energy_threshold=0.2
    )
    surface = build_surface_mesh(veh["geometry"], *mesh)
    psi = tuple(
        expand_rigid_sections(modes.beam_x_m, modes.shapes, x)
        for x in (surface.nodes_m, surface.panel_geometry().centroid_m)
    )
    return modes, surface, psi


def su2_environment():
    """SU2 as the tests find it: ``$SU2_RUN``, else ../shared/su2/bin; importable here and in
    the worker processes."""
    shared = ROOT.parent / "shared" / "su2" / "bin"
    if "SU2_RUN" not in os.environ and shared.is_dir():
        os.environ["SU2_RUN"] = str(shared)
    if "SU2_RUN" in os.environ:  # the worker processes import pysu2 from there
        b = os.environ["SU2_RUN"]
        sys.path.insert(0, b)
        os.environ["PYTHONPATH"] = os.pathsep.join(
            p for p in (b, os.environ.get("PYTHONPATH")) if p
        )
