"""The spatial mapping of the modes (config ``mapping``) on the default Vega-like case: the mapped
field against rigid cross-sections, its smoothness, and the effect on the GAF E identified on the
surrogate (the reference flight point, the workflow's own chain: forced runs, Eq. 10, FFT ratio).

Run: .venv/bin/python benchmarks/mapping_effect.py   (prints a table; about a minute on 2 cores)

Figures, per mapping (rbf thin-plate spline and Wendland C2 from the beam nodes augmented with 8
points per cross-section at the surface's largest radius, moved rigidly):

- ``field``: max over the surface nodes of |Psi - Psi_rigid_sections| over max |Psi_rigid|, the
  largest over the modes;
- ``d2_jump``: smoothness along the top generatrix at 22.5 degrees from the pitch plane (between
  the section points), sampled every 1 mm: the largest change of d^2 Psi_z/dx^2 from one sample
  to the next over max |d^2 Psi_z/dx^2|, for the first pitch mode (a field with continuous
  curvature gives O(1 mm) here; rigid sections, cubic Hermite between nodes, jump at every node);
- ``E``: ||E - E_rigid||_F / ||E_rigid||_F over the band 0 < k <= 1.1, and the largest relative
  change of a diagonal entry |E_nn| integrated over the band.

The rows ``fe_grids`` map from an FE model's own surface grids (``mapping.points: fe_grids``):
the same stick written in Nastran's card layouts with a ring of 16 skin grids on the aerodynamic
surface at every second beam grid, tied by RBE2s (tests/data/make_fe_files.write_vega_shell,
written to a temporary folder and imported with ``structure.surface_grids``), so the skin moves
as rigid sections; ``+ fairing ovalling`` adds to the skin of the first pitch mode an n = 2
ovalling over the fairing (x < 7.9 m, amplitude 10 % of the mode's largest surface displacement,
``sin(pi x / 7.9)`` along it): a field that rigid sections cannot carry. Every row is compared
with the same baseline (rigid sections of the stick's modes, this run); ``rigid_sections
(imported)`` is the imported model's own (7 printed digits of the punch).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from surrogate_chain import identify_surrogate_gaf  # noqa: E402

sys.path.insert(0, str(ROOT / "tests" / "data"))
from make_fe_files import write_vega_shell  # noqa: E402

from cfd_adapters.contract import FlightCondition  # noqa: E402
from scripts.mesh.mode_mapping import Mapping, map_modes  # noqa: E402
from scripts.mesh.surface_mesh import build_surface_mesh  # noqa: E402
from scripts.structure.fe_import import import_fe_modes  # noqa: E402
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes  # noqa: E402

FLIGHT = dict(
    mach=0.855, alpha_deg=1.0, speed_m_s=287.03, density_kg_m3=0.842, reference_length_m=2.526
)
MAPPINGS = {
    "rigid_sections": (Mapping(), "stick"),
    "rbf thin_plate_spline": (Mapping(method="rbf", kernel="thin_plate_spline"), "stick"),
    "rbf wendland_c2": (Mapping(method="rbf", kernel="wendland_c2"), "stick"),
    "rigid_sections (imported)": (Mapping(), "shell"),
    "rbf tps fe_grids": (Mapping(method="rbf", points="fe_grids"), "shell"),
    "rbf wendland fe_grids": (
        Mapping(method="rbf", kernel="wendland_c2", points="fe_grids"),
        "shell",
    ),
    "rbf tps fe_grids + fairing ovalling": (Mapping(method="rbf", points="fe_grids"), "oval"),
}
FAIRING_END_M, OVALLING = 7.9, 0.10


def shell_modes(vehicle: dict, stick):
    """The stick's modes imported from its Nastran files with skin grids, and the same with
    the fairing ovalling on the first pitch mode's skin."""
    with tempfile.TemporaryDirectory() as tmp:
        fe = import_fe_modes(write_vega_shell(Path(tmp)), vehicle["geometry"])
    shell = select_modes(fe, 8, 0.2)
    assert list(shell.mode_id) == list(stick.mode_id), (shell.mode_id, stick.mode_id)
    oval = select_modes(fe, 8, 0.2)
    j = int(np.flatnonzero(np.asarray(oval.plane) == "pitch")[0])
    p = oval.surface_xyz_m
    phi = np.arctan2(p[:, 2], p[:, 1])
    amp = OVALLING * np.abs(oval.surface_shapes[j]).max()
    a = np.where(p[:, 0] < FAIRING_END_M, amp * np.sin(np.pi * p[:, 0] / FAIRING_END_M), 0.0)
    w, v = a * np.cos(2 * phi), -0.5 * a * np.sin(2 * phi)
    oval.surface_shapes = oval.surface_shapes.copy()
    oval.surface_shapes[j] += np.column_stack(
        [np.zeros_like(a), w * np.cos(phi) - v * np.sin(phi), w * np.sin(phi) + v * np.cos(phi)]
    )
    return shell, oval


def d2_jump(mapping, modes, radius, j):
    ang = np.deg2rad(90.0 - 22.5)
    x = np.arange(0.0, float(modes.beam_x_m[-1]) + 1e-9, 1e-3)
    line = np.column_stack(
        [x, radius * np.cos(ang) * np.ones_like(x), radius * np.sin(ang) * np.ones_like(x)]
    )
    psi = map_modes(mapping, modes, line, line[:1]).psi_nodes_m[j, :, 2]
    d2 = np.diff(psi, 2) / 1e-6
    return float(np.abs(np.diff(d2)).max() / np.abs(d2).max())


def main() -> None:
    vehicle = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    modes = select_modes(free_free_modes(build_beam_model(vehicle["structure"])), 8, 0.2)
    shell, oval = shell_modes(vehicle, modes)
    sets = {"stick": modes, "shell": shell, "oval": oval}
    surface = build_surface_mesh(vehicle["geometry"], 0.15, 32, 12)
    cents = surface.panel_geometry().centroid_m
    radius = float(np.hypot(surface.nodes_m[:, 1], surface.nodes_m[:, 2]).max())
    flight = FlightCondition(**FLIGHT)
    first_pitch = int(np.flatnonzero(np.asarray(modes.plane) == "pitch")[0])
    out = {}
    for name, (m, which) in MAPPINGS.items():
        md = sets[which]
        t0 = time.perf_counter()
        mapped = map_modes(m, md, surface.nodes_m, cents)
        t_map = time.perf_counter() - t0
        gaf, _ = identify_surrogate_gaf(
            md, surface, (mapped.psi_nodes_m, mapped.psi_centroids_m), flight
        )
        out[name] = (mapped, gaf, t_map, d2_jump(m, md, radius, first_pitch))
    ref_map, ref_gaf, ref_t, _ = out["rigid_sections"]
    band = (ref_gaf.k > 0) & (ref_gaf.k <= 1.1)
    e_ref = ref_gaf.E[band]
    diag_ref = np.abs(np.diagonal(e_ref, axis1=1, axis2=2)).sum(axis=0)
    peak = np.abs(ref_map.psi_nodes_m).max(axis=(1, 2))
    print(
        f"{'mapping':<36} {'grid pts':>8} {'map time/rigid':>14} {'field':>9} {'d2_jump':>9} "
        f"{'E (Frob.)':>10} {'E_nn max':>9}"
    )
    for name, (mapped, gaf, t_map, jump) in out.items():
        field = float(
            (np.abs(mapped.psi_nodes_m - ref_map.psi_nodes_m).max(axis=(1, 2)) / peak).max()
        )
        e = gaf.E[band]
        frob = float(np.linalg.norm(e - e_ref) / np.linalg.norm(e_ref))
        diag = np.abs(np.diagonal(e, axis1=1, axis2=2)).sum(axis=0)
        dmax = float(np.abs(diag / diag_ref - 1).max())
        print(
            f"{name:<36} {mapped.fe_points_m.shape[0]:>8d} {t_map / ref_t:>14.3g} {field:>9.3g} "
            f"{jump:>9.3g} {frob:>10.3g} {dmax:>9.3g}"
        )
    # the ovalling's own effect: the same skin grids and mapping without it, this run
    base, oval = out["rbf tps fe_grids"], out["rbf tps fe_grids + fairing ovalling"]
    e_b, e_o = base[1].E[band], oval[1].E[band]
    j = first_pitch
    d_field = np.abs(oval[0].psi_nodes_m[j] - base[0].psi_nodes_m[j]).max()
    print(
        f"fairing ovalling against rbf tps fe_grids: field of the first pitch mode "
        f"{d_field / np.abs(base[0].psi_nodes_m[j]).max():.3g} of its peak, E (Frob.) "
        f"{np.linalg.norm(e_o - e_b) / np.linalg.norm(e_b):.3g}, E_jj "
        f"{np.abs(e_o[:, j, j] - e_b[:, j, j]).max() / np.abs(e_b[:, j, j]).max():.3g}"
    )


if __name__ == "__main__":
    main()
