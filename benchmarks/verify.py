"""Verification figures quoted in notes and docs, measured against closed forms (the tests
assert the same quantities within their tolerances). Run: .venv/bin/python benchmarks/verify.py
"""

import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from surrogate_chain import identify_surrogate_gaf  # noqa: E402

from cfd_adapters.contract import FlightCondition  # noqa: E402
from scripts.flutter.typical_section import METHODS, flutter_point  # noqa: E402
from scripts.mesh.rigid_sections import expand_rigid_sections  # noqa: E402
from scripts.mesh.surface_mesh import build_surface_mesh  # noqa: E402
from scripts.stability.case_system import Variant, case_system, modal_matrices, solve_system  # noqa: E402
from scripts.stability.flutter import TabulatedGAF, exact_quadratic_poles, g_method  # noqa: E402
from scripts.stability.sensitivity import analytic_derivatives, finite_difference_derivatives  # noqa: E402
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes  # noqa: E402


def main():
    print("Hodges & Pierce typical section, exact Theodorsen GAF tabulated on 0 <= k <= 3:")
    for m in METHODS:
        v, w = flutter_point(m)
        print(
            f"  {m:10s} V_F = {v:.6f} ({v / 2.18391 - 1:+.2e})  "
            f"omega_F = {w:.6f} ({w / 0.64898 - 1:+.2e})"
        )

    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    m = cfg["mesh"]
    surf = build_surface_mesh(
        veh["geometry"], m["axial_spacing_m"], m["n_circumferential"], m["nose_cells"]
    )
    modes = select_modes(free_free_modes(build_beam_model(veh["structure"])), n_modes=8)
    psi = (
        expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.nodes_m),
        expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.panel_geometry().centroid_m),
    )
    fl = FlightCondition(0.855, 1.0, 287.03, 0.842, 2.526)
    gaf, ad = identify_surrogate_gaf(modes, surf, psi, fl)
    band = (gaf.k > 0) & (gaf.k <= 1.1)
    Ex = ad.frequency_response(surf, fl, psi[0], 1j * gaf.omega_rad_s[band])
    size = np.abs(Ex).max(axis=0)
    above = size > 1e-6 * size.max()
    rel = np.abs(gaf.E[band] - Ex).max(axis=0) / size
    print(f"\nVega-like default case, mesh {surf.n_panels} panels, 8 modes:")
    print(
        f"  identified GAF vs exact E(i omega), 0 < k <= 1.1: max relative error "
        f"{rel[above].max():.2e}, median {np.median(rel[above]):.2e} ({above.sum()} entries)"
    )
    A0, A1, A2 = ad.frequency_response_coefficients(surf, fl, psi[0])
    M, K = modal_matrices(modes.modal_mass, modes.omega_rad_s)
    q = fl.dynamic_pressure_pa
    ex = {p.start_mode: p.s for p in exact_quadratic_poles(M, K, q, A0, A1, A2)}
    w = np.arange(0, 1.25 * 1.1 * fl.speed_m_s / fl.reference_length_m, 1.0)
    E = A0[None] + 1j * w[:, None, None] * A1[None] - w[:, None, None] ** 2 * A2[None]
    pg = sorted(g_method(M, K, q, TabulatedGAF(w, E)), key=lambda p: p.start_mode)
    v = Variant.from_params({"density_kg_m3": 0.842, "speed_m_s": 287.03})
    sys_ = case_system(
        gaf, list(modes.mode_id), list(modes.plane), modes.modal_mass, modes.omega_rad_s, v
    )
    pp = solve_system(sys_)
    print("  pole errors over the aerodynamic shift |s_exact - i omega_n|:")
    for a, b in zip(pg, pp, strict=True):
        j = a.start_mode
        sh = abs(ex[j] - 1j * modes.omega_rad_s[j])
        print(
            f"    {modes.mode_id[j]:10s} s_exact = {ex[j].real:+.5f}{ex[j].imag:+.4f}j "
            f"shift {sh:.4f} rad/s; g-method on exact E {abs(a.s - ex[j]) / sh:.1e}; "
            f"identified GAF + g-method {abs(b.s - ex[j]) / sh:.1e}"
        )
    an = analytic_derivatives(sys_, pp, 0.842, 287.03)
    fd = finite_difference_derivatives(sys_, 0.842, 287.03)
    worst = 0.0
    for name in an.columns[1:]:
        a = an[name].to_numpy(dtype=complex)
        f = fd[name].to_numpy(dtype=complex)
        big = np.abs(f) > 1e-6 * np.abs(f).max()
        worst = max(worst, float((np.abs(a - f)[big] / np.abs(f)[big]).max()))
    print(
        f"  analytic pole derivatives vs central differences: max relative difference "
        f"{worst:.1e} (density, speed, 8 natural frequencies)"
    )


if __name__ == "__main__":
    main()
