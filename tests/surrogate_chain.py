"""The GAF identification chain of the workflow on the surrogate, as the tests run it."""

import time

import numpy as np

from cfd_adapters.surrogate import SurrogateAdapter
from scripts.aero.identify_gaf import identify_gaf, separate_inputs
from scripts.aero.project_forces import (
    mirror_pair_forces,
    project_pressure_on_modes,
    project_simultaneous,
)
from scripts.cfd.cfd_unsteady import run_mirror_pair, run_simultaneous, run_unsteady
from scripts.cfd.motion import Excitation, MotionLaw
from scripts.common.artefacts import ModalForces, ModesOnSurface, UnsteadyCp
from scripts.mesh.mirror import mirror_pairs

DEFAULT_MOTION = dict(
    law="gaussian", amplitude=0.325, window_s=0.05, kappa=0.1, time_step_s=2.5e-4, record_s=0.2
)


def identify_surrogate_gaf(modes, surface, psi, flight, motion=DEFAULT_MOTION, options=None):
    """(GAF, adapter): steady run, one forced run per mode, Eq. 10 projection, FFT ratio;
    ``options``: the surrogate's (cfd.options.surrogate, e.g. its theory)."""
    runs, adapter = surrogate_runs(modes, surface, psi, flight, motion, options)
    gaf = identify_gaf(runs, flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, 1e-2)
    return gaf, adapter


def surrogate_runs(modes, surface, psi, flight, motion=DEFAULT_MOTION, options=None, driving=None):
    """(runs, adapter): the generalized forces of one forced run per mode (ModalForces), each
    record stored as the workflow stores it (motion.store_every, default auto); ``driving``:
    the ids of the modes to drive (default every mode)."""
    options = dict(options or {})
    adapter = SurrogateAdapter(**options)
    law = MotionLaw.from_params(motion)
    keep = slice(None, None, law.store_stride(True, law.time_grid().size - 1))
    steady = adapter.steady(surface, flight)
    runs = []
    for j, mid in enumerate(modes.mode_id):
        if driving is not None and mid not in driving:
            continue
        _, mot, sol = run_unsteady(surface, flight, psi[0][j], law, steady.cp, "surrogate", options)
        q = mot.q[keep]
        e = project_pressure_on_modes(surface, sol.cp[keep] - steady.cp, q, psi[0][j], psi[1])
        runs.append(
            ModalForces(
                mid,
                np.asarray(modes.mode_id),
                mot.time_s[keep],
                q,
                e,
                (adapter.name, adapter.version),
                flight.as_dict(),
            )
        )
    return runs, adapter


def simultaneous_run(modes, surface, psi, flight, motion=DEFAULT_MOTION, spacing_s=None):
    """(run, adapter): the generalized forces of one forced run of all modes (ModalForces with
    ``window_steps``), mode m's pulse shifted by m spacings (motion.excitation: simultaneous)."""
    adapter = SurrogateAdapter()
    law = MotionLaw.from_params(motion)
    exc = Excitation.from_params(
        {**motion, "excitation": "simultaneous", "pulse_spacing_s": spacing_s}
    )
    steady = adapter.steady(surface, flight)
    _, mot, sol = run_simultaneous(surface, flight, psi[0], law, exc, steady.cp, "surrogate", {})
    e = project_simultaneous(surface, sol.cp - steady.cp, mot.q, psi[0], psi[1])
    ids = [str(m) for m in modes.mode_id]
    run = ModalForces(
        ",".join(ids),
        np.asarray(modes.mode_id),
        mot.time_s,
        mot.q,
        e,
        (adapter.name, adapter.version),
        flight.as_dict(),
        exc.window_steps(law),
    )
    return run, adapter


def identify_simultaneous_gaf(modes, surface, psi, flight, motion=DEFAULT_MOTION, spacing_s=None):
    """(GAF, adapter) from one run of all modes, its inputs separated (separate_inputs)."""
    run, adapter = simultaneous_run(modes, surface, psi, flight, motion, spacing_s)
    gaf = identify_gaf(
        separate_inputs(run), flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, 1e-2
    )
    return gaf, adapter


def paired_runs(adapter, options, modes, surface, psi, flight, motion, steady_cp):
    """The mirror-pair chain (motion.excitation: mirror_pairs) on any adapter: one forced run
    per pitch-yaw pair, each mode's forces from its pair's run. ``options(name)`` gives the
    adapter options of the run ``name``. Returns ([ModalForces] in the order of
    ``modes.mode_id``, wall seconds of the forced runs, number of forced runs)."""
    law = MotionLaw.from_params(motion)
    ids = [str(m) for m in modes.mode_id]
    on_surface = ModesOnSurface(np.asarray(ids), psi[0], psi[1])
    pairs, alone = mirror_pairs(ids)
    assert not alone, alone
    out, cost = {}, 0.0
    for k, pair in enumerate(pairs):
        fields = psi[0][[ids.index(m) for m in pair]]
        t0 = time.perf_counter()
        ad, mot, sol = run_mirror_pair(
            surface, flight, fields, list(pair), law, steady_cp, adapter, options(f"pair{k}")
        )
        cost += time.perf_counter() - t0
        run = UnsteadyCp(
            ",".join(pair),
            mot.time_s,
            mot.q,
            sol.cp - steady_cp,
            flight.as_dict(),
            (ad.name, ad.version),
            kind="dcp",
            mirror_pair=True,
        )
        for m in pair:
            out[m] = mirror_pair_forces(surface, run, m, on_surface)
    return [out[m] for m in ids], cost, len(pairs)


def mirror_pair_runs(modes, surface, psi, flight, motion=DEFAULT_MOTION):
    """(runs, n_forced_runs): :func:`paired_runs` on the surrogate."""
    steady = SurrogateAdapter().steady(surface, flight)
    runs, _, n = paired_runs(
        "surrogate", lambda name: {}, modes, surface, psi, flight, motion, steady.cp
    )
    return runs, n
