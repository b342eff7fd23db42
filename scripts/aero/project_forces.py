"""Step: steady-state subtraction and generalized aerodynamic forces by projection of the
pressure on every mode (Eq. 10), one job per forced run.

    dCp_m(t) = Cp_m(t) - Cp_steady   (the linear part)

    e_n^(m)(t) = -q_D sum_k dCp_k^(m)(t) n_k^(m)(t) . Psi_n(xi_k) A_k^(m)(t)

with the normals and areas of the surface deformed by the known motion x = x0 + Psi_m q_m(t).
A mirror pair's run (``motion.excitation: mirror_pairs``) gives each of its two modes' forces:
the even part of dCp for the pitch mode, the odd part for the yaw mode (scripts.mesh.mirror),
each projected with its own mode's deformed normals and areas, as a per-mode run of that mode.
The area vector of a panel is a quadratic polynomial of q (quads: half the cross product of the
diagonals; triangles: of two edges), a(q) = a0 + a1 q + a2 q^2, recovered exactly from q = 0, +1,
-1; so the whole history is three matrix products, no loop over time steps. Stored per unit
dynamic pressure (e_n / q_D).

With ``gaf.steady_pressure_term: true`` the steady pressure acting on the deforming panels is
added, -sum_k Cp_steady,k (a_k(q) - a_k(0)) . Psi_n(xi_k): the first-order geometric term of the
linearised generalised force, which the paper's Eq. 10 leaves out (its Cp is the perturbation
only) and the F . Psi definition of the Euler reference GAFs (docs/surrogate.md) includes.
Default false (the paper's).
"""

import logging

import numpy as np

from cfd_adapters.contract import SurfaceMesh, panel_area_vectors
from scripts.common.artefacts import ModalForces, ModesOnSurface, SteadyCp, UnsteadyCp
from scripts.mesh.mirror import PARITY, MirrorMap

log = logging.getLogger(__name__)


def subtract_steady(run: UnsteadyCp, steady: SteadyCp) -> UnsteadyCp:
    """Remove the steady reference solution from an unsteady Cp history."""
    if run.cp.shape[1] != steady.cp.shape[0]:
        raise ValueError(
            f"cp.h5 of mode {run.mode_id} has {run.cp.shape[1]} panels, steady.h5 has "
            f"{steady.cp.shape[0]}: both must come from the same surface mesh; rerun the CFD"
        )
    dcp = run.cp - steady.cp[None, :]
    return UnsteadyCp(
        run.mode_id,
        run.time_s,
        run.q,
        dcp,
        run.flight,
        run.adapter,
        run.inner_residual,
        "dcp",
        run.window_steps,
        run.mirror_pair,
        run.store_every,
    )


def area_vector_polynomial(surface: SurfaceMesh, field_m: np.ndarray):
    """(a0, a1, a2), each (n_panels, 3): area vectors of x0 + field q are a0 + a1 q + a2 q^2."""
    x0 = surface.nodes_m
    a0 = panel_area_vectors(x0, surface.blocks)
    ap = panel_area_vectors(x0 + field_m, surface.blocks)
    am = panel_area_vectors(x0 - field_m, surface.blocks)
    return a0, 0.5 * (ap - am), 0.5 * (ap + am) - a0


def project_pressure_on_modes(
    surface: SurfaceMesh,
    dcp: np.ndarray,
    q: np.ndarray,
    driving_field_m: np.ndarray,
    psi_centroids_m: np.ndarray,
    cp_steady: np.ndarray | None = None,
) -> np.ndarray:
    """e_n(t) / q_D for every projection mode n (Eq. 10 with deformed normals and areas).

    Parameters
    ----------
    dcp : (n_steps, n_panels) pressure coefficient with the steady part removed.
    q : (n_steps,) modal coordinate of the driving mode.
    driving_field_m : (n_nodes, 3) surface-node shape of the driving mode.
    psi_centroids_m : (n_modes, n_panels, 3) every projection mode at the panel centroids.
    cp_steady : (n_panels,) steady Cp, to add the steady pressure on the deforming panels,
        -sum_k Cp_steady,k (a_k(q) - a_k(0)) . Psi_n (gaf.steady_pressure_term); None: not.

    Returns
    -------
    (n_steps, n_modes) generalized force per unit dynamic pressure, m^3.
    """
    a0, a1, a2 = area_vector_polynomial(surface, driving_field_m)
    g = [np.einsum("pk,npk->pn", a, psi_centroids_m) for a in (a0, a1, a2)]
    e = -(dcp @ g[0] + q[:, None] * (dcp @ g[1]) + (q**2)[:, None] * (dcp @ g[2]))
    if cp_steady is not None:
        e -= q[:, None] * (cp_steady @ g[1])[None, :] + (q**2)[:, None] * (cp_steady @ g[2])
    return e


def project_simultaneous(
    surface: SurfaceMesh,
    dcp: np.ndarray,
    q: np.ndarray,
    driving_fields_m: np.ndarray,
    psi_centroids_m: np.ndarray,
    cp_steady: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 10 for a run of several inputs at once, x = x0 + sum_m Psi_m q_m(t).

    The area vector of a panel is a quadratic form of the vector q: a0 + sum_m a1_m q_m +
    sum_m a2_mm q_m^2 + sum_{m<l} a2_ml q_m q_l, with a1_m and a2_mm from x0 +- Psi_m (as
    :func:`area_vector_polynomial`) and the cross terms from x0 + Psi_m + Psi_l. Exact for any
    inputs (with time-shifted pulses the cross products q_m q_l are negligible, not neglected).

    Parameters
    ----------
    dcp : (n_steps, n_panels); q : (n_steps, n_inputs); driving_fields_m : (n_inputs, n_nodes,
    3); psi_centroids_m : (n_modes, n_panels, 3); cp_steady : as
    :func:`project_pressure_on_modes` (every term of the area vectors but the rest state's).

    Returns
    -------
    (n_steps, n_modes) generalized force per unit dynamic pressure, m^3.
    """
    x0 = surface.nodes_m
    n_in = driving_fields_m.shape[0]
    polys = [area_vector_polynomial(surface, f) for f in driving_fields_m]
    a0 = polys[0][0]
    terms = [a0] + [p[1] for p in polys] + [p[2] for p in polys]
    coef = (
        [np.ones(q.shape[0])] + [q[:, m] for m in range(n_in)] + [q[:, m] ** 2 for m in range(n_in)]
    )
    for m in range(n_in):
        for k in range(m + 1, n_in):
            both = panel_area_vectors(
                x0 + driving_fields_m[m] + driving_fields_m[k], surface.blocks
            )
            cross = both - a0 - polys[m][1] - polys[k][1] - polys[m][2] - polys[k][2]
            terms.append(cross)
            coef.append(q[:, m] * q[:, k])
    g = np.einsum("jpk,npk->pjn", np.stack(terms), psi_centroids_m)  # (n_panels, n_terms, n)
    proj = (dcp @ g.reshape(g.shape[0], -1)).reshape(dcp.shape[0], len(terms), -1)
    coef = np.stack(coef, axis=1)
    e = -np.einsum("tj,tjn->tn", coef, proj)
    if cp_steady is not None:
        e -= coef[:, 1:] @ (cp_steady @ g.reshape(g.shape[0], -1)).reshape(len(terms), -1)[1:]
    return e


def mirror_pair_forces(
    surface: SurfaceMesh,
    run: UnsteadyCp,
    mode_id: str,
    modes: ModesOnSurface,
    cp_steady: np.ndarray | None = None,
) -> ModalForces:
    """The forces of ``mode_id`` from the run of its mirror pair (``run``: dCp), as the
    per-mode run of that mode would give them: its parity's part of dCp (even for pitch, odd
    for yaw) projected with its own deformed normals and areas (and, with ``cp_steady``, the
    steady pressure on the panels its own motion deforms)."""
    pair = run.driving_modes
    if mode_id not in pair:
        raise ValueError(f"mode {mode_id} is not in the mirror pair {run.mode_id}")
    k = pair.index(mode_id)
    part = MirrorMap(surface).part(run.cp, PARITY[mode_id.rsplit("_", 1)[-1]])
    q = run.q[:, k]
    m = modes.index(mode_id)
    f = project_pressure_on_modes(
        surface, part, q, modes.psi_nodes_m[m], modes.psi_centroids_m, cp_steady
    )
    return ModalForces(mode_id, modes.mode_ids, run.time_s, q, f, run.adapter, run.flight)


def write_forces(
    run: UnsteadyCp,
    mode_id: str | None,
    surface: SurfaceMesh,
    modes: ModesOnSurface,
    out: str,
    cp_steady: np.ndarray | None = None,
) -> None:
    """Project a forced run (its steady part removed) on every mode and write the forces of
    ``mode_id`` (the driving mode of a per-mode run, one mode of a mirror pair's run; None: the
    one run of all modes) to ``out``; with ``cp_steady`` (gaf.steady_pressure_term) the steady
    pressure on the deforming panels is added."""
    params = {"steady_pressure_term": cp_steady is not None}
    if run.mirror_pair:
        forces = mirror_pair_forces(surface, run, mode_id, modes, cp_steady)
        log.info(
            "mode %s from the mirror pair %s: max |e_n / q_D| = %s m^3",
            forces.driving_mode,
            run.mode_id,
            np.abs(forces.force_m3).max(axis=0),
        )
        forces.to_h5(out, params={"mirror_pair": run.mode_id, **params})
        return
    if run.window_steps is None:
        fields = modes.psi_nodes_m[modes.index(run.mode_id)]
        f = project_pressure_on_modes(
            surface, run.cp, run.q, fields, modes.psi_centroids_m, cp_steady
        )
    else:  # all modes in one run
        fields = modes.psi_nodes_m[[modes.index(m) for m in run.driving_modes]]
        f = project_simultaneous(surface, run.cp, run.q, fields, modes.psi_centroids_m, cp_steady)
    log.info("mode %s: max |e_n / q_D| = %s m^3", run.mode_id, np.abs(f).max(axis=0))
    ModalForces(
        run.mode_id,
        modes.mode_ids,
        run.time_s,
        run.q,
        f,
        run.adapter,
        run.flight,
        run.window_steps,
    ).to_h5(out, params=params)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    surface = SurfaceMesh.read(snakemake.input.surface)
    modes = ModesOnSurface.from_h5(snakemake.input.modes)
    steady = SteadyCp.from_h5(snakemake.input.steady)
    p = snakemake.params
    cp_steady = steady.cp if p.get("steady_pressure_term", False) else None
    if "run_of_output" in p.keys():  # cfd.batch: point, the forced runs of the point
        cps, outputs = list(snakemake.input.cp), list(snakemake.output)
        targets = list(zip(p.run_of_output, p.mode_ids, outputs, strict=True))
    else:
        cps, targets = [snakemake.input.cp], [(0, p.mode_id, snakemake.output[0])]
    for i, cp in enumerate(cps):
        run = subtract_steady(UnsteadyCp.from_h5(cp), steady)
        # a run that does not start from the steady state shows here: dCp at t = 0 should vanish
        log.info(
            "mode %s: max |dCp| %.3e, |dCp(t=0)| %.3e",
            run.mode_id,
            np.abs(run.cp).max(),
            np.abs(run.cp[0]).max(),
        )
        for _, mode_id, out in (t for t in targets if t[0] == i):
            write_forces(run, mode_id, surface, modes, out, cp_steady)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
