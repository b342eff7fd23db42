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
    adapter_class,
    make_adapter,
)
from scripts.cfd.motion import Excitation, MotionLaw, aliased_input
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


def worst_per_stored_step(residual: np.ndarray | None, stride: int) -> np.ndarray | None:
    """The inner residual of a record stored one step in ``stride``: at each stored step the
    largest of the steps since the previous stored one (a step left unconverged stays seen)."""
    if residual is None or stride == 1:
        return residual
    r = np.asarray(residual)
    return np.concatenate([r[:1], r[1:].reshape(-1, stride).max(axis=1)])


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
    # the stored record's stride (motion.store_every), settled before any CFD runs
    exact = adapter_class(adapter_name).exact_history(**options)
    if excitation is not None and excitation["excitation"] == "simultaneous":
        exc = Excitation.from_params({**motion_params, **excitation})
        stride = law.store_stride(exact, exc.window_steps(law), exc.q(law, len(ids)))
    else:
        stride = law.store_stride(exact, law.time_grid().size - 1)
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
            adapter, motion, sol = run_simultaneous(
                surface, flight, fields, law, exc, steady_cp, adapter_name, options
            )
            how = f"one pulse every {exc.window_steps(law)} steps"
            kind = {"window_steps": exc.window_steps(law) // stride}
        log.info(
            "modes %s in one run (%s): %d steps of %.3g s",
            ",".join(ids),
            how,
            motion.time_s.size,
            motion.dt_s,
        )
    if stride > 1:
        log.info(
            "stored one step in %d (%d samples of %.3g s; Nyquist %.0f rad/s, the input's "
            "spectrum above it %.1e of its peak)",
            stride,
            motion.time_s[::stride].size,
            stride * motion.dt_s,
            np.pi / (stride * motion.dt_s),
            aliased_input(motion.q, motion.dt_s, stride),
        )
    keep = slice(None, None, stride)
    return UnsteadyCp(
        ",".join(ids),
        sol.time_s[keep],
        motion.q[keep],
        sol.cp[keep],
        flight.as_dict(),
        (adapter.name, adapter.version),
        worst_per_stored_step(sol.inner_residual, stride),
        store_every=stride,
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
