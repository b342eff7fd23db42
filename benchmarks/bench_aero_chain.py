"""Speed of the aerodynamic chain on the default mesh, as ratios against baselines measured in
the same run (never as timed assertions): the vectorised Eq. 10 projection against a loop over
time steps that rebuilds the deformed surface every step, and the surrogate's outer-product
time stepping against a per-step evaluation. Run: .venv/bin/python benchmarks/bench_aero_chain.py
"""

import time
import tracemalloc
from pathlib import Path

import numpy as np
import yaml

from cfd_adapters.contract import FlightCondition, panel_area_vectors
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.aero.project_forces import project_pressure_on_modes
from scripts.cfd.motion import MotionLaw
from scripts.mesh.rigid_sections import expand_rigid_sections
from scripts.mesh.surface_mesh import build_surface_mesh
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes

ROOT = Path(__file__).resolve().parents[1]


def best_of(f, n=3):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def peak_mb(f):
    tracemalloc.start()
    f()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def main():
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    veh = yaml.safe_load((ROOT / cfg["vehicle"]).read_text())
    m = cfg["mesh"]
    surf = build_surface_mesh(
        veh["geometry"], m["axial_spacing_m"], m["n_circumferential"], m["nose_cells"]
    )
    modes = select_modes(free_free_modes(build_beam_model(veh["structure"])), n_modes=8)
    psi_n = expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.nodes_m)
    psi_c = expand_rigid_sections(modes.beam_x_m, modes.shapes, surf.panel_geometry().centroid_m)
    flight = FlightCondition(0.855, 1.0, 287.03, 0.842, 2.526)
    law = MotionLaw.from_params(cfg["motion"])
    t = law.time_grid()
    q = law.q(t)
    ad = SurrogateAdapter(**cfg["cfd"]["options"]["surrogate"])
    steady = ad.steady(surf, flight)
    from cfd_adapters.contract import PrescribedMotion

    motion = PrescribedMotion(psi_n[0], t, q)
    t_run, sol = best_of(lambda: ad.unsteady(surf, flight, motion, steady))
    dcp = sol.cp - steady.cp

    qd = np.gradient(q, law.time_step_s, edge_order=2)
    qdd = np.gradient(qd, law.time_step_s, edge_order=2)

    def per_step_surrogate():
        p0, p1, p2 = ad.pressure_operators(surf, flight, psi_n[0])
        out = np.empty_like(sol.cp)
        for i in range(t.size):
            out[i] = steady.cp + q[i] * p0 + qd[i] * p1 + qdd[i] * p2
        return out

    t_loop_run, _ = best_of(per_step_surrogate)

    t_proj, e = best_of(lambda: project_pressure_on_modes(surf, dcp, q, psi_n[0], psi_c))

    def per_step_projection():
        out = np.empty((t.size, psi_c.shape[0]))
        for i in range(t.size):
            a = panel_area_vectors(surf.nodes_m + q[i] * psi_n[0], surf.blocks)
            out[i] = -np.einsum("p,pk,npk->n", dcp[i], a, psi_c)
        return out

    t_loop_proj, e_loop = best_of(per_step_projection, n=1)
    assert np.allclose(e, e_loop, rtol=1e-9, atol=1e-12 * np.abs(e).max())
    mem_vec = peak_mb(lambda: project_pressure_on_modes(surf, dcp, q, psi_n[0], psi_c))
    print(f"mesh {surf.n_panels} panels, {t.size} time steps, {psi_c.shape[0]} modes")
    t_ops, _ = best_of(lambda: ad.pressure_operators(surf, flight, psi_n[0]))
    print(
        f"surrogate run: one matrix product {t_run:.3f} s; per-step loop {t_loop_run:.3f} s; "
        f"speed-up x{t_loop_run / t_run:.1f} (of which mesh analysis {t_ops:.3f} s)"
    )
    print(
        f"Eq. 10 projection: quadratic area vectors {t_proj:.3f} s; per-step rebuild "
        f"{t_loop_proj:.3f} s; speed-up x{t_loop_proj / t_proj:.1f} (same result)"
    )
    print(
        f"projection peak memory {mem_vec:.1f} MiB against the Cp history "
        f"{dcp.nbytes / 2**20:.1f} MiB: ratio {mem_vec / (dcp.nbytes / 2**20):.2f}"
    )


if __name__ == "__main__":
    main()
