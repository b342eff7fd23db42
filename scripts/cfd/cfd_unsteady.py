"""Step: one unsteady CFD run per mode, the surface moved as x = x0 + Psi_m q_m(t); or, with
``motion.excitation: simultaneous``, one run of all modes, x = x0 + sum_m Psi_m q_m(t), each mode's
pulse in its own time window (scripts.cfd.motion.Excitation); or, with ``mirror_pairs``, one run
per pitch-yaw pair, x = x0 + (Psi_p + Psi_y) q(t), after checking that the mesh, both modes and
the steady flow are mirror-symmetric about the x-z plane (scripts.mesh.mirror)."""

import logging

import numpy as np

from cfd_adapters import (
    FlightCondition,
    PrescribedMotion,
    SteadySolution,
    SurfaceMesh,
    make_adapter,
)
from scripts.cfd.motion import Excitation, MotionLaw
from scripts.common.artefacts import ModesOnSurface, SteadyCp, UnsteadyCp
from scripts.mesh.mirror import MirrorMap

log = logging.getLogger(__name__)


def _drive(surface, flight, motion: PrescribedMotion, steady_cp, adapter_name: str, options: dict):
    """One forced run of the adapter: (adapter, motion, solution), or a one-line error where it
    did not converge or returned a bad Cp history (nothing is written then)."""
    adapter = make_adapter(adapter_name, options)
    sol = adapter.unsteady(surface, flight, motion, SteadySolution(cp=steady_cp))
    if not sol.converged:
        raise RuntimeError(
            f"unsteady {adapter_name} run: inner iterations did not converge; no cp.h5 written"
        )
    if sol.cp.shape != (motion.time_s.size, surface.n_panels) or not np.all(np.isfinite(sol.cp)):
        raise RuntimeError(f"unsteady {adapter_name} run returned a bad Cp history (NaN or shape)")
    return adapter, motion, sol


def run_unsteady(
    surface: SurfaceMesh,
    flight: FlightCondition,
    field_m: np.ndarray,
    law: MotionLaw,
    steady_cp: np.ndarray,
    adapter_name: str,
    options: dict,
):
    """Drive the adapter with the prescribed motion of one surface field."""
    t = law.time_grid()
    motion = PrescribedMotion(field_m=field_m, time_s=t, q=law.q(t))
    return _drive(surface, flight, motion, steady_cp, adapter_name, options)


def run_simultaneous(
    surface: SurfaceMesh,
    flight: FlightCondition,
    fields_m: np.ndarray,
    law: MotionLaw,
    excitation: Excitation,
    steady_cp: np.ndarray,
    adapter_name: str,
    options: dict,
):
    """Drive the adapter once with every field (n_inputs, n_nodes, 3), input m's pulse shifted
    by m pulse spacings."""
    n_in = fields_m.shape[0]
    t = excitation.time_grid(law, n_in)
    motion = PrescribedMotion(field_m=fields_m, time_s=t, q=excitation.q(law, n_in))
    return _drive(surface, flight, motion, steady_cp, adapter_name, options)


def run_mirror_pair(
    surface: SurfaceMesh,
    flight: FlightCondition,
    fields_m: np.ndarray,
    pair: list[str],
    law: MotionLaw,
    steady_cp: np.ndarray,
    adapter_name: str,
    options: dict,
):
    """Drive the adapter once with a pitch and a yaw mode (fields (2, n_nodes, 3)) moving with
    the same q(t), after the symmetry checks of :class:`scripts.mesh.mirror.MirrorMap` (a
    one-line error before any CFD when the mesh, a mode or the steady flow is not symmetric)."""
    mirror = MirrorMap(surface)
    for field, mode_id in zip(fields_m, pair, strict=True):
        mirror.check_field(field, mode_id, mode_id.rsplit("_", 1)[-1])
    mirror.check_flow(steady_cp)
    t = law.time_grid()
    q = law.q(t)
    motion = PrescribedMotion(field_m=fields_m, time_s=t, q=np.stack([q, q], axis=1))
    return _drive(surface, flight, motion, steady_cp, adapter_name, options)


def forced_run(
    ids: list[str],
    surface: SurfaceMesh,
    flight: FlightCondition,
    modes: ModesOnSurface,
    steady_cp: np.ndarray,
    motion_params: dict,
    excitation: dict | None,
    adapter_name: str,
    options: dict,
) -> UnsteadyCp:
    """The forced run of the modes ``ids``: one mode (``excitation`` None), a pitch-yaw pair
    moving together (``mirror_pairs``) or all modes, each pulse in its window (``simultaneous``).
    """
    law = MotionLaw.from_params(motion_params)
    fields = modes.psi_nodes_m[[modes.index(m) for m in ids]]
    kind = {}
    if excitation is None:
        adapter, motion, sol = run_unsteady(
            surface, flight, fields[0], law, steady_cp, adapter_name, options
        )
        peak = np.abs(fields[0]).max() * np.abs(motion.q).max()
        log.info(
            "mode %s: %d steps of %.3g s, peak surface displacement %.3g m",
            ids[0],
            motion.time_s.size,
            motion.dt_s,
            peak,
        )
    else:
        if excitation["excitation"] == "mirror_pairs":
            adapter, motion, sol = run_mirror_pair(
                surface, flight, fields, ids, law, steady_cp, adapter_name, options
            )
            how, kind = "mirror pair", {"mirror_pair": True}
        else:
            exc = Excitation.from_params({**motion_params, **excitation})
            adapter, motion, sol = run_simultaneous(
                surface, flight, fields, law, exc, steady_cp, adapter_name, options
            )
            how = f"one pulse every {exc.window_steps(law)} steps"
            kind = {"window_steps": exc.window_steps(law)}
        log.info(
            "modes %s in one run (%s): %d steps of %.3g s",
            ",".join(ids),
            how,
            motion.time_s.size,
            motion.dt_s,
        )
    return UnsteadyCp(
        ",".join(ids),
        sol.time_s,
        motion.q,
        sol.cp,
        flight.as_dict(),
        (adapter.name, adapter.version),
        sol.inner_residual,
        **kind,
    )


def run_and_write(snakemake, runs: list[tuple[list[str], dict | None]], outputs: list[str]):
    """The forced runs of one CFD point, each (mode ids, excitation or None) written to its
    output as it ends (a job that fails has all its outputs removed by Snakemake)."""
    p = snakemake.params
    flight = FlightCondition(**p.flight)
    surface = SurfaceMesh.read(snakemake.input.surface)
    modes = ModesOnSurface.from_h5(snakemake.input.modes)
    steady = SteadyCp.from_h5(snakemake.input.steady)
    for (ids, excitation), out in zip(runs, outputs, strict=True):
        run = forced_run(
            ids,
            surface,
            flight,
            modes,
            steady.cp,
            p.motion,
            excitation,
            p.adapter,
            p.adapter_options,
        )
        stored = {"motion": p.motion, "flight": p.flight}
        if excitation is not None:
            stored = {"motion": p.motion, "excitation": excitation, "flight": p.flight}
        run.to_h5(out, params=stored)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake, capture_console=True)
    p = snakemake.params
    if "runs" in p.keys():  # cfd.batch: point, every forced run of the point in this job
        runs = [(list(r), p.excitation if len(r) > 1 else None) for r in p.runs]
        run_and_write(snakemake, runs, list(snakemake.output))
    elif "mode_ids" in p.keys():
        run_and_write(snakemake, [(list(p.mode_ids), p.excitation)], [snakemake.output[0]])
    else:
        run_and_write(snakemake, [([p.mode_id], None)], [snakemake.output[0]])


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
