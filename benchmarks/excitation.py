"""Simultaneous excitation (all modes in one forced run) against one forced run per mode, in the
same process: GAF entry differences over the band 0 < k <= 1.1, the poles' damping, and the
cost, printed as ratios against the per-mode runs measured in the same run.

    .venv/bin/python benchmarks/excitation.py             # the surrogate, default mesh, 8 modes
    .venv/bin/python benchmarks/excitation.py --su2       # and the real SU2 coarse case, 2 modes

The surrogate part uses the default campaign's mesh, modes and motion; the simultaneous run at
the per-mode record as pulse spacing (0.2 s, the default) and at the pulse window (0.05 s).
The SU2 part is the coarse case of tests/workflow/test_su2_workflow.py (about 9,500 tetrahedra,
2 modes, pulse window 0.03 s, record 0.07 s = 281 steps, 25 inner iterations); SU2 is found as
the tests find it (``$SU2_RUN`` or ``../shared/su2/bin``), and each run starts in a fresh work
folder so that no cached run is reused. Costs are the adapter's wall time (the forced runs);
on a shared machine they carry its load, and the ratio is the figure to read.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from coarse_case import FLIGHT, SU2_MOTION, SU2_OPTIONS, case, su2_environment  # noqa: E402
from surrogate_chain import DEFAULT_MOTION  # noqa: E402

from cfd_adapters import make_adapter  # noqa: E402
from cfd_adapters.contract import FlightCondition  # noqa: E402
from scripts.aero.identify_gaf import identify_gaf, separate_inputs  # noqa: E402
from scripts.aero.project_forces import project_pressure_on_modes, project_simultaneous  # noqa: E402
from scripts.cfd.cfd_unsteady import run_simultaneous, run_unsteady  # noqa: E402
from scripts.cfd.motion import Excitation, MotionLaw  # noqa: E402
from scripts.common.artefacts import ModalForces  # noqa: E402
from scripts.stability.case_system import Variant, solve_system, system_for  # noqa: E402


def _gaf(runs, flight, max_decay):
    return identify_gaf(
        runs, flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, max_decay
    )


def per_mode(adapter_name, options, modes, surface, psi, flight, motion, steady_cp, max_decay):
    """(GAF, wall seconds of the forced runs, seconds of all)."""
    law = MotionLaw.from_params(motion)
    runs, t_cfd = [], 0.0
    t0 = time.perf_counter()
    for j, mid in enumerate(modes.mode_id):
        t1 = time.perf_counter()
        ad, mot, sol = run_unsteady(
            surface, flight, psi[0][j], law, steady_cp, adapter_name, options
        )
        t_cfd += time.perf_counter() - t1
        e = project_pressure_on_modes(surface, sol.cp - steady_cp, mot.q, psi[0][j], psi[1])
        runs.append(
            ModalForces(
                mid,
                np.asarray(modes.mode_id),
                mot.time_s,
                mot.q,
                e,
                (ad.name, ad.version),
                flight.as_dict(),
            )
        )
    gaf = _gaf(runs, flight, max_decay)
    return gaf, t_cfd, time.perf_counter() - t0


def simultaneous(
    adapter_name, options, modes, surface, psi, flight, motion, steady_cp, spacing, max_decay
):
    """(GAF, wall seconds of the forced run, seconds of all, number of steps)."""
    law = MotionLaw.from_params(motion)
    exc = Excitation.from_params(
        {**motion, "excitation": "simultaneous", "pulse_spacing_s": spacing}
    )
    t0 = time.perf_counter()
    ad, mot, sol = run_simultaneous(
        surface, flight, psi[0], law, exc, steady_cp, adapter_name, options
    )
    t_cfd = time.perf_counter() - t0
    e = project_simultaneous(surface, sol.cp - steady_cp, mot.q, psi[0], psi[1])
    ids = ",".join(str(m) for m in modes.mode_id)
    run = ModalForces(
        ids,
        np.asarray(modes.mode_id),
        mot.time_s,
        mot.q,
        e,
        (ad.name, ad.version),
        flight.as_dict(),
        exc.window_steps(law),
    )
    gaf = _gaf(separate_inputs(run), flight, max_decay)
    return gaf, t_cfd, time.perf_counter() - t0, mot.time_s.size


def compare(g_sim, g_ref, modes, flight, floor=1e-6):
    """Per entry: max over the band of |E_sim - E_ref| / max |E_ref|; and the poles."""
    band = (g_ref.k > 0) & (g_ref.k <= 1.1)
    size = np.abs(g_ref.E[band]).max(axis=0)
    above = size > floor * size.max()
    rel = np.abs(g_sim.E[band] - g_ref.E[band]).max(axis=0) / np.where(above, size, np.inf)
    variant = Variant.from_params(
        {"density_kg_m3": flight.density_kg_m3, "speed_m_s": flight.speed_m_s}
    )
    s_sim = np.array([p.s for p in solve_system(system_for(g_sim, modes, variant))])
    s_ref = np.array([p.s for p in solve_system(system_for(g_ref, modes, variant))])
    return rel, above, size, s_sim, s_ref


def print_entries(rel, above, size, ids, a="E_sim", b="E_per_mode"):
    n = len(ids)
    print(f"  per entry: max over 0 < k <= 1.1 of |{a} - {b}| / max |{b}|")
    print("  " + " " * 22 + "".join(f"{c:>11}" for c in ids))
    for i in range(n):
        cells = "".join(
            f"{rel[i, j]:11.2e}" if above[i, j] else f"{'(zero)':>11}" for j in range(n)
        )
        print(f"  {ids[i]:>20}  {cells}")
    print(f"  largest |{b}| over the band: {size.max():.4g} m^3")


def print_poles(s_sim, s_ref, ids, a="per_mode", b="simult."):
    print(
        f"  poles (g-method):    {'Re s ' + a:>20} {'Re s ' + b:>14}   rel. diff Re s   Im s diff"
    )
    for i, mid in enumerate(ids):
        d = abs(s_sim[i].real - s_ref[i].real) / abs(s_ref[i].real)
        print(
            f"  {mid:>20}  {s_ref[i].real:14.6e} {s_sim[i].real:14.6e} {d:14.2e} "
            f"{abs(s_sim[i].imag - s_ref[i].imag):12.2e}"
        )


def surrogate():
    modes, surface, psi = case(8, (0.15, 32, 12))
    flight = FlightCondition(**FLIGHT)
    ad = make_adapter("surrogate", {})
    steady = ad.steady(surface, flight).cp
    ids = [str(m) for m in modes.mode_id]
    g_ref, c_ref, t_ref = per_mode(
        "surrogate", {}, modes, surface, psi, flight, DEFAULT_MOTION, steady, 1e-2
    )
    band = (g_ref.k > 0) & (g_ref.k <= 1.1)
    exact = ad.frequency_response(surface, flight, psi[0], 1j * g_ref.omega_rad_s[band])
    ex_size = np.abs(exact).max(axis=0)
    ex_above = ex_size > 1e-6 * ex_size.max()
    n_ref = len(ids) * MotionLaw.from_params(DEFAULT_MOTION).time_grid().size
    print("== surrogate (slender_body), default mesh, 8 modes, record 0.2 s, dt 2.5e-4 s ==")
    err_ref = (np.abs(g_ref.E[band] - exact).max(0) / ex_size)[ex_above].max()
    print(f"per_mode: {len(ids)} runs, {n_ref} steps in all; GAF vs exact E: {err_ref:.2e}")
    for spacing in (None, 0.05):
        g, c, t, n = simultaneous(
            "surrogate", {}, modes, surface, psi, flight, DEFAULT_MOTION, steady, spacing, 1e-2
        )
        rel, above, size, s_sim, s_ref = compare(g, g_ref, modes, flight)
        err = (np.abs(g.E[band] - exact).max(0) / ex_size)[ex_above].max()
        label = f"{spacing:g} s" if spacing else "0.2 s (= record_s, the default)"
        print(
            f"\n-- simultaneous, pulse spacing {label}: 1 run, {n} steps ({n / n_ref:.3f} of "
            f"per_mode's) --"
        )
        print(
            f"  largest entry difference (entries above 1e-6 of the largest): "
            f"{rel[above].max():.2e}; GAF vs exact E: {err:.2e}"
        )
        print_poles(s_sim, s_ref, ids)
        dz = np.abs(s_sim.real - s_ref.real) / np.abs(s_ref.real)
        print(f"  largest relative difference of Re s: {dz.max():.2e}")
        print(
            f"  cost: forced runs {c:.2f} s vs per_mode {c_ref:.2f} s (ratio {c / c_ref:.3f}); "
            f"runs + projection + GAF {t:.2f} s vs {t_ref:.2f} s (ratio {t / t_ref:.3f})"
        )


def su2_runs(spacings, reference_record_s, save=None, reuse=None):
    """The SU2 forced runs: per-mode at the case's record, per-mode at a longer record (the
    reference the truncation of both is judged against) and one simultaneous run per spacing.
    Returns {name: (ModalForces list or one run, wall seconds)}; ``save``: an .npz of them;
    ``reuse``: the runs of such a file are kept and only the others run."""
    from cfd_adapters.su2 import SU2Adapter

    su2_environment()
    modes, surface, psi = case(2, (1.0, 12, 4))
    flight = FlightCondition(**FLIGHT)
    out = load_su2_runs(reuse)[0] if reuse else {}
    with tempfile.TemporaryDirectory(prefix="lvae-excitation-") as tmp:
        t0 = time.perf_counter()
        steady = SU2Adapter(**{**SU2_OPTIONS, "work_dir": f"{tmp}/steady"}).steady(surface, flight)
        out.setdefault("steady", (None, time.perf_counter() - t0))

        def opts(name):  # a fresh work folder per forced run, the steady restart copied in
            import shutil

            shutil.copytree(f"{tmp}/steady", f"{tmp}/{name}")
            return {**SU2_OPTIONS, "work_dir": f"{tmp}/{name}"}

        for name, record in (("per_mode", None), ("reference", reference_record_s)):
            if name not in out and (record is None or record > 0):
                motion = SU2_MOTION if record is None else {**SU2_MOTION, "record_s": record}
                law = MotionLaw.from_params(motion)
                runs, cost = [], 0.0
                for j, mid in enumerate(modes.mode_id):
                    t1 = time.perf_counter()
                    ad, mot, sol = run_unsteady(
                        surface, flight, psi[0][j], law, steady.cp, "su2", opts(f"{name}{j}")
                    )
                    cost += time.perf_counter() - t1
                    e = project_pressure_on_modes(
                        surface, sol.cp - steady.cp, mot.q, psi[0][j], psi[1]
                    )
                    runs.append(
                        ModalForces(
                            mid,
                            np.asarray(modes.mode_id),
                            mot.time_s,
                            mot.q,
                            e,
                            (ad.name, ad.version),
                            flight.as_dict(),
                        )
                    )
                out[name] = (runs, cost)
        law = MotionLaw.from_params(SU2_MOTION)
        for spacing in spacings:
            if f"simultaneous {spacing:g}" in out:
                continue
            exc = Excitation.from_params(
                {**SU2_MOTION, "excitation": "simultaneous", "pulse_spacing_s": spacing}
            )
            t1 = time.perf_counter()
            ad, mot, sol = run_simultaneous(
                surface, flight, psi[0], law, exc, steady.cp, "su2", opts(f"sim{spacing}")
            )
            cost = time.perf_counter() - t1
            e = project_simultaneous(surface, sol.cp - steady.cp, mot.q, psi[0], psi[1])
            run = ModalForces(
                ",".join(str(m) for m in modes.mode_id),
                np.asarray(modes.mode_id),
                mot.time_s,
                mot.q,
                e,
                (ad.name, ad.version),
                flight.as_dict(),
                exc.window_steps(law),
            )
            out[f"simultaneous {spacing:g}"] = ([run], cost)
    if save:
        arrays = {}
        for name, (runs, cost) in out.items():
            arrays[f"{name}|cost"] = cost
            for k, r in enumerate(runs or []):
                for field in ("time_s", "q", "force_m3"):
                    arrays[f"{name}|{k}|{field}"] = getattr(r, field)
                arrays[f"{name}|{k}|window"] = -1 if r.window_steps is None else r.window_steps
        np.savez(save, **arrays)
    return out, modes, flight


def load_su2_runs(path):
    """The runs saved by :func:`su2_runs` (``--save``), to analyse again without SU2."""
    modes, _, _ = case(2, (1.0, 12, 4))
    flight = FlightCondition(**FLIGHT)
    ids = np.asarray(modes.mode_id)
    out = {}
    with np.load(path) as z:
        names = sorted({k.split("|")[0] for k in z.files})
        for name in names:
            runs = []
            k = 0
            while f"{name}|{k}|q" in z.files:
                w = int(z[f"{name}|{k}|window"])
                runs.append(
                    ModalForces(
                        ",".join(map(str, ids)) if w >= 0 else str(ids[k]),
                        ids,
                        z[f"{name}|{k}|time_s"],
                        z[f"{name}|{k}|q"],
                        z[f"{name}|{k}|force_m3"],
                        ("su2", "saved"),
                        flight.as_dict(),
                        None if w < 0 else w,
                    )
                )
                k += 1
            out[name] = (runs or None, float(z[f"{name}|cost"]))
    return out, modes, flight


def su2_report(out, modes, flight):
    ids = [str(m) for m in modes.mode_id]
    print("\n== SU2 8.1 coarse case (about 9,500 tetrahedra), 2 modes, record 0.07 s ==")
    print(f"steady solve {out['steady'][1]:.1f} s (shared by all runs; not in the ratios)")
    runs, c_ref = out["per_mode"]
    g_ref = _gaf(runs, flight, 0.1)
    n_ref = sum(r.time_s.size for r in runs)
    print(
        f"per_mode: {len(runs)} runs, {n_ref} steps in all, forced runs {c_ref:.1f} s; decay at "
        f"the end of the records {g_ref.decay.max():.2e}"
    )
    g_long = None
    if "reference" in out:
        long_runs, c_long = out["reference"]
        g_long = _gaf(long_runs, flight, 0.1)
        rec = long_runs[0].time_s[-1]
        print(
            f"reference: per_mode with record {rec:.3g} s ({c_long:.1f} s), decay "
            f"{g_long.decay.max():.2e}"
        )
        rel, above, size, s_a, s_b = compare(g_ref, g_long, modes, flight)
        print(f"\n-- per_mode (record 0.07 s) against the reference (record {rec:.3g} s) --")
        print_entries(rel, above, size, ids, "E_per_mode", "E_reference")
        print_poles(s_a, s_b, ids, "reference", "per_mode")
    for name, (runs, cost) in out.items():
        if not name.startswith("simultaneous"):
            continue
        n = runs[0].time_s.size
        for tail in ("none", "free_decay"):
            g = _gaf(separate_inputs(runs[0], tail=tail), flight, 0.1)
            print(
                f"\n-- {name} s, tail {tail}: 1 run, {n} steps ({n / n_ref:.3f} of per_mode's) --"
            )
            rel, above, size, s_sim, s_ref = compare(g, g_ref, modes, flight)
            print_entries(rel, above, size, ids)
            print_poles(s_sim, s_ref, ids)
            if g_long is not None:
                rel, above, size, s_sim, s_long = compare(g, g_long, modes, flight)
                print("  against the reference:")
                print_entries(rel, above, size, ids, "E_sim", "E_reference")
                print_poles(s_sim, s_long, ids, "reference", "simult.")
            print(f"  decay at the end of the windows {g.decay.max():.2e}")
        print(
            f"  cost: forced run {cost:.1f} s vs per_mode {c_ref:.1f} s: ratio {cost / c_ref:.3f}"
        )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--su2", action="store_true", help="also the real SU2 coarse case")
    ap.add_argument("--no-surrogate", action="store_true", help="skip the surrogate part")
    ap.add_argument(
        "--su2-spacing",
        type=float,
        nargs="*",
        default=[0.07, 0.05],
        help="pulse spacings of the SU2 simultaneous runs (s; default: the record 0.07, and 0.05)",
    )
    ap.add_argument(
        "--su2-reference-record",
        type=float,
        default=0.14,
        help="record of the per-mode reference runs (s; 0: none)",
    )
    ap.add_argument("--save", type=Path, help="save the SU2 runs' forces (.npz)")
    ap.add_argument("--load", type=Path, help="report SU2 runs saved with --save, no SU2 run")
    ap.add_argument(
        "--reuse", type=Path, help="keep the SU2 runs of this --save file, run the rest"
    )
    a = ap.parse_args()
    if not a.no_surrogate:
        surrogate()
    if a.load:
        su2_report(*load_su2_runs(a.load))
    elif a.su2:
        su2_report(*su2_runs(a.su2_spacing, a.su2_reference_record, a.save, a.reuse))


if __name__ == "__main__":
    main()
