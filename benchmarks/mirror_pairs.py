"""Mirror pairs (a pitch and a yaw mode in one forced run, motion.excitation: mirror_pairs)
against one forced run per mode, in the same process: GAF entry differences over the band
0 < k <= 1.1, the cross-plane entries, the poles' damping, and the cost of the forced runs
printed as a ratio against the per-mode runs measured in the same run.

    .venv/bin/python benchmarks/mirror_pairs.py          # the surrogate, default mesh, 8 modes
    .venv/bin/python benchmarks/mirror_pairs.py --su2    # and the real SU2 coarse case, 2 modes

The SU2 part: the coarse case of benchmarks/excitation.py (1.0 m x 12 surface, far field at
4 body lengths, pulse window 0.03 s, record 0.07 s = 281 steps, 25 inner iterations) on the
mirrored volume mesh (``volume_mesh.mirror: true``), the first pitch-yaw pair; and, for the
cross-plane entries, the per-mode runs on the unsymmetric mesh of the same settings. SU2 is
found as the tests find it (``$SU2_RUN`` or ``../shared/su2/bin``); every forced run starts in
a fresh work folder.
"""

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from coarse_case import FLIGHT, SU2_MOTION, SU2_OPTIONS, case, su2_environment  # noqa: E402
from surrogate_chain import DEFAULT_MOTION, paired_runs  # noqa: E402

from cfd_adapters import make_adapter  # noqa: E402
from cfd_adapters.contract import FlightCondition  # noqa: E402
from scripts.aero.identify_gaf import identify_gaf  # noqa: E402
from scripts.aero.project_forces import (  # noqa: E402
    project_pressure_on_modes,
)
from scripts.cfd.cfd_unsteady import run_unsteady  # noqa: E402
from scripts.cfd.motion import MotionLaw  # noqa: E402
from scripts.common.artefacts import ModalForces  # noqa: E402
from scripts.mesh.mirror import MirrorMap  # noqa: E402
from scripts.stability.case_system import Variant, solve_system, system_for  # noqa: E402


def gaf_of(runs, flight, max_decay):
    return identify_gaf(
        runs, flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, max_decay
    )


def per_mode_runs(adapter, options, modes, surface, psi, flight, motion, steady_cp):
    """The per-mode chain: ([ModalForces], wall seconds of the forced runs)."""
    law = MotionLaw.from_params(motion)
    runs, cost = [], 0.0
    for j, mid in enumerate(modes.mode_id):
        t0 = time.perf_counter()
        ad, mot, sol = run_unsteady(
            surface, flight, psi[0][j], law, steady_cp, adapter, options(f"mode{j}")
        )
        cost += time.perf_counter() - t0
        e = project_pressure_on_modes(surface, sol.cp - steady_cp, mot.q, psi[0][j], psi[1])
        ids = np.asarray(modes.mode_id)
        runs.append(
            ModalForces(mid, ids, mot.time_s, mot.q, e, (ad.name, ad.version), flight.as_dict())
        )
    return runs, cost


def report(name, g_pair, g_ref, modes, flight, cost_pair, cost_ref, n_pair, n_ref):
    band = (g_ref.k > 0) & (g_ref.k <= 1.1)
    ids = [str(m) for m in g_ref.mode_ids]
    plane = np.array([m.rsplit("_", 1)[1] for m in ids])
    same = plane[:, None] == plane[None, :]
    size = np.abs(g_ref.E[band]).max(axis=0)
    rel = np.abs(g_pair.E[band] - g_ref.E[band]).max(axis=0) / size
    largest = size.max()
    print(f"\n== {name}: {n_pair} paired forced runs against {n_ref} per-mode runs")
    print("entry        max|E_pair - E_per_mode| / max|E_per_mode| over the band")
    for n in range(len(ids)):
        for m in range(len(ids)):
            if same[n, m]:
                print(f"  E[{ids[n]}, {ids[m]}]  {rel[n, m]:.2e}")
    cross_ref = np.abs(g_ref.E[band][:, ~same]).max() / largest if (~same).any() else 0.0
    cross_pair = np.abs(g_pair.E[band][:, ~same]).max() / largest if (~same).any() else 0.0
    print(f"in-plane entries: worst {rel[same].max():.2e} of the entry's size")
    print(
        f"cross-plane entries over the largest entry: per-mode {cross_ref:.2e}, paired "
        f"{cross_pair:.2e} (zero by the symmetry)"
    )
    variant = Variant.from_params(
        {"density_kg_m3": flight.density_kg_m3, "speed_m_s": flight.speed_m_s}
    )
    s_pair = np.array([p.s for p in solve_system(system_for(g_pair, modes, variant))])
    s_ref = np.array([p.s for p in solve_system(system_for(g_ref, modes, variant))])
    print("pole        Re s per-mode   Re s paired   relative change")
    for a, b in zip(s_ref, s_pair, strict=True):
        change = abs(b.real - a.real) / abs(a.real)
        print(f"  {a.imag:8.3f}  {a.real:+.6e}  {b.real:+.6e}  {change:.2e}")
    print(
        f"forced runs' wall time: paired {cost_pair:.1f} s, per-mode {cost_ref:.1f} s "
        f"(ratio {cost_pair / cost_ref:.2f})"
    )
    return rel, s_pair, s_ref


def surrogate():
    modes, surface, psi = case(8, (0.15, 32, 12))
    flight = FlightCondition(**FLIGHT)
    adapter = make_adapter("surrogate", {})
    steady = adapter.steady(surface, flight)

    def opts(_):
        return {}

    ref, c_ref = per_mode_runs(
        "surrogate", opts, modes, surface, psi, flight, DEFAULT_MOTION, steady.cp
    )
    pair, c_pair, n = paired_runs(
        "surrogate", opts, modes, surface, psi, flight, DEFAULT_MOTION, steady.cp
    )
    report(
        "surrogate, default mesh 0.15 m x 32, 8 modes",
        gaf_of(pair, flight, 1e-2),
        gaf_of(ref, flight, 1e-2),
        modes,
        flight,
        c_pair,
        c_ref,
        n,
        len(ref),
    )


def su2():
    from cfd_adapters.su2 import SU2Adapter

    su2_environment()
    modes, surface, psi = case(2, (1.0, 12, 4))
    flight = FlightCondition(**FLIGHT)
    mirror = MirrorMap(surface)
    with tempfile.TemporaryDirectory(prefix="lvae-mirror-") as tmp:
        results = {}
        for mesh, extra in (("mirrored", {"mirror": True}), ("unsymmetric", {})):
            options = {**SU2_OPTIONS, "volume_mesh": {**SU2_OPTIONS["volume_mesh"], **extra}}
            base = f"{tmp}/{mesh}"
            t0 = time.perf_counter()
            steady = SU2Adapter(**{**options, "work_dir": f"{base}/steady"}).steady(surface, flight)
            d = np.abs(steady.cp - steady.cp[mirror.panels]).max()
            print(
                f"\nSU2 {mesh} volume mesh: steady solve {time.perf_counter() - t0:.1f} s, "
                f"max |Cp(P) - Cp(M P)| = {d:.2e} (max |Cp| {np.abs(steady.cp).max():.3f})"
            )

            def opts(name, base=base, options=options):
                shutil.copytree(f"{base}/steady", f"{base}/{name}")
                return {**options, "work_dir": f"{base}/{name}"}

            ref, c_ref = per_mode_runs(
                "su2", opts, modes, surface, psi, flight, SU2_MOTION, steady.cp
            )
            results[mesh] = (ref, c_ref)
            if mesh == "mirrored":
                pair, c_pair, n = paired_runs(
                    "su2", opts, modes, surface, psi, flight, SU2_MOTION, steady.cp
                )
                report(
                    "real SU2 8.1, coarse case on the mirrored volume mesh, 2 modes",
                    gaf_of(pair, flight, 0.2),
                    gaf_of(ref, flight, 0.2),
                    modes,
                    flight,
                    c_pair,
                    c_ref,
                    n,
                    len(ref),
                )
        g_sym = gaf_of(results["mirrored"][0], flight, 0.2)
        g_uns = gaf_of(results["unsymmetric"][0], flight, 0.2)
        band = (g_sym.k > 0) & (g_sym.k <= 1.1)
        for name, g in (("mirrored", g_sym), ("unsymmetric", g_uns)):
            E = np.abs(g.E[band])
            cross = max(E[:, 0, 1].max(), E[:, 1, 0].max())
            diagonal = max(E[:, 0, 0].max(), E[:, 1, 1].max())
            print(
                f"per-mode runs on the {name} mesh: cross-plane entry over the diagonal "
                f"{cross / diagonal:.2e}"
            )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--su2", action="store_true", help="also the real SU2 coarse case")
    a = ap.parse_args()
    surrogate()
    if a.su2:
        su2()


if __name__ == "__main__":
    main()
