"""Mesh convergence of the identified GAF and of the poles' damping on the surrogate, against its
exact response (the same chain as the workflow: forced runs, Eq. 10, FFT ratio, g-method).

The damping is the small part of a pole's shift, so its relative error is printed per pole
pair, and, on the default mesh, split into its axial and circumferential parts by refining one
spacing at a time; then, on the default mesh, per pole of every case of config/flight_points.tsv
(its CFD point, density, frequency scale and modes).

Run: .venv/bin/python benchmarks/mesh_convergence.py

    .venv/bin/python benchmarks/mesh_convergence.py --theory compressible_potential [--record-s 0.4]

measures the other theory of the surrogate the same way on three meshes; its E is not a
polynomial in s, so the reference poles are the g-method's on its exact frequency response
(``frequency_response``, the frequency route) tabulated on the identified GAF's own frequencies:
what is left is the time route's and the identification's error, the same spline in both.
"""

import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from surrogate_chain import DEFAULT_MOTION, identify_surrogate_gaf  # noqa: E402

from cfd_adapters.contract import FlightCondition  # noqa: E402
from scripts.mesh.rigid_sections import expand_rigid_sections  # noqa: E402
from scripts.mesh.surface_mesh import build_surface_mesh  # noqa: E402
from scripts.stability.case_system import Variant, modal_matrices, solve_system, system_for  # noqa: E402
from scripts.stability.flutter import exact_quadratic_poles  # noqa: E402
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes  # noqa: E402

MESHES = [(0.3, 16), (0.15, 32), (0.1, 48), (0.075, 64), (0.075, 32), (0.15, 64)]
DEFAULT = (0.15, 32)


def errors(veh, modes, fl, dx, nc, options=None, motion=None):
    """(n_panels, GAF max rel err, pole err / shift, Re(s) rel err per pole, reference poles) of
    the workflow's chain on one mesh. The reference: the exact quadratic eigenproblem for
    ``slender_body`` (E = A0 + A1 s + A2 s^2); for a theory whose E is no polynomial
    (``options["theory"]``), the g-method's poles on its exact frequency response at the
    identified GAF's own frequencies (the same spline as the workflow's)."""
    from dataclasses import replace

    options = dict(options or {})
    M, K = modal_matrices(modes.modal_mass, modes.omega_rad_s)
    surf = build_surface_mesh(veh["geometry"], dx, nc, 12)
    cents = surf.panel_geometry().centroid_m
    psi = (
        expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.nodes_m),
        expand_rigid_sections(modes.beam_x_m, modes.shapes, cents),
    )
    gaf, ad = identify_surrogate_gaf(modes, surf, psi, fl, motion or DEFAULT_MOTION, options)
    Ex = ad.frequency_response(surf, fl, psi[0], 1j * gaf.omega_rad_s)
    band = (gaf.k > 0) & (gaf.k <= 1.1)
    size = np.abs(Ex[band]).max(axis=0)
    above = size > 1e-6 * size.max()
    rel = (np.abs(gaf.E[band] - Ex[band]).max(axis=0) / size)[above].max()
    v = Variant.from_params({"density_kg_m3": 0.842, "speed_m_s": fl.speed_m_s})
    if options.get("theory", "slender_body") == "slender_body":
        A = ad.frequency_response_coefficients(surf, fl, psi[0])
        ref = exact_quadratic_poles(M, K, fl.dynamic_pressure_pa, *A)
    else:
        ref = solve_system(system_for(replace(gaf, E=Ex, E_uncertainty=None), modes, v))
    ex = {p.start_mode: p.s for p in ref}
    poles = sorted(solve_system(system_for(gaf, modes, v)), key=lambda p: p.start_mode)
    shift = max(
        abs(p.s - ex[p.start_mode]) / abs(ex[p.start_mode] - 1j * modes.omega_rad_s[p.start_mode])
        for p in poles
    )
    re = np.array([(p.s.real - ex[p.start_mode].real) / abs(ex[p.start_mode].real) for p in poles])
    return surf.n_panels, rel, shift, re, [ex[p.start_mode] for p in poles]


def print_rows(rows) -> None:
    """The per-mesh table and, per pole, the signed relative error of Re(s) on every mesh."""
    print("axial  circ  panels  GAF max rel err  pole err/shift  worst Re(s) rel err")
    for (dx, nc), (n, rel, shift, re, _) in rows.items():
        print(f"{dx:5.3f}  {nc:4d}  {n:6d}  {rel:15.2e}  {shift:14.2e}  {np.abs(re).max():19.2e}")
    print("\nrelative error of Re(s) per pole (signed: + means the workflow's pole is less damped)")
    ex = rows[DEFAULT][4]
    print("pole  Im s (rad/s)  zeta exact  " + "  ".join(f"{dx:.3f}/{nc:<3d}" for dx, nc in rows))
    for i, s in enumerate(ex):
        cells = "  ".join(f"{rows[m][3][i]:+9.1e}" for m in rows)
        print(f"{i + 1:4d}  {s.imag:12.2f}  {-s.real / abs(s):10.2e}  {cells}")


def main():
    theory, record = "slender_body", None
    if "--theory" in sys.argv:
        theory = sys.argv[sys.argv.index("--theory") + 1]
    if "--record-s" in sys.argv:
        record = float(sys.argv[sys.argv.index("--record-s") + 1])
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    modes = select_modes(free_free_modes(build_beam_model(veh["structure"])), n_modes=8)
    fl = FlightCondition(0.855, 1.0, 287.03, 0.842, 2.526)
    motion = {**DEFAULT_MOTION, "record_s": record or DEFAULT_MOTION["record_s"]}
    if theory == "slender_body":
        rows = {mesh: errors(veh, modes, fl, *mesh, motion=motion) for mesh in MESHES}
        print_rows(rows)
        per_case(veh, modes)
        return
    meshes = [(0.3, 16), DEFAULT, (0.075, 32)]
    rows = {m: errors(veh, modes, fl, *m, {"theory": theory}, motion) for m in meshes}
    print(
        f"theory {theory}, record {motion['record_s']} s: the workflow's chain against its exact "
        "frequency response (zeta exact: of the g-method on it)"
    )
    print_rows(rows)


def per_case(veh, modes):
    """On the default mesh, every case of config/flight_points.tsv: the relative error of each
    pole's Re(s) (the workflow's chain at the case's CFD point against the exact quadratic
    eigenproblem of the case: its density, frequency scale and mode subset)."""
    import pandas as pd

    table = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#")
    surf = build_surface_mesh(veh["geometry"], *DEFAULT, 12)
    cents = surf.panel_geometry().centroid_m
    psi = (
        expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.nodes_m),
        expand_rigid_sections(modes.beam_x_m, modes.shapes, cents),
    )
    gafs = {}
    print("\ndefault mesh, per case: relative error of Re(s) per pole (signed, as above)")
    print(f"{'case':14s}  pole  mode        Im s (rad/s)  zeta exact  Re(s) rel err")
    for row in table.itertuples():
        key = (row.mach, row.alpha_deg, row.speed_m_s)
        fl = FlightCondition(row.mach, row.alpha_deg, row.speed_m_s, 0.842, 2.526)
        if key not in gafs:
            gaf, ad = identify_surrogate_gaf(modes, surf, psi, fl)
            gafs[key] = gaf, ad.frequency_response_coefficients(surf, fl, psi[0])
        gaf, A = gafs[key]
        params = {"density_kg_m3": row.density_kg_m3, "speed_m_s": row.speed_m_s}
        if not pd.isna(row.frequency_scale):
            params["frequency_scale"] = row.frequency_scale
        if isinstance(row.modes, str):
            params["modes"] = row.modes
        sys_ = system_for(gaf, modes, Variant.from_params(params))
        idx = [list(modes.mode_id).index(m) for m in sys_.mode_ids]
        sub = [a[np.ix_(idx, idx)] for a in A]
        exact = {
            p.start_mode: p.s for p in exact_quadratic_poles(sys_.M, sys_.K, sys_.q_dyn_pa, *sub)
        }
        for p in solve_system(sys_):
            e = exact[p.start_mode]
            rel = (p.s.real - e.real) / abs(e.real)
            print(
                f"{row.case:14s}  {p.start_mode + 1:4d}  {sys_.mode_ids[p.start_mode]:10s}  "
                f"{e.imag:12.2f}  {-e.real / abs(e):10.2e}  {rel:+13.1e}"
            )


if __name__ == "__main__":
    main()
