"""Step: the mesh study's figures (the paper's Fig. 8), one per GAF entry E_nm.

Each figure draws, one curve per mesh of ``mesh_study.meshes``: the generalized-force history
e_n^(m)(t) / q_D of the forced run of mode m projected on mode n (top, Fig. 8a), and Re and
Im of E_nm(i k) against the reduced frequency k = omega L_ref / V (Fig. 8b), with the band limit
k_max. The legend gives each mesh's settings, its panel count and the largest difference of
E_nm over the band against the last mesh of the list,
max_{k <= k_max} |E_nm - E_nm^last| / max_{k <= k_max} |E_nm^last|.

Units as in :mod:`scripts.figures.aero_figures`: forces per unit dynamic pressure (m^3), E in m^3
per unit modal coordinate (modes of unit modal mass), k dimensionless.
"""

import logging
import math

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from scripts.common.artefacts import GAF, ModalForces  # noqa: E402
from scripts.common.figure_file import (  # noqa: E402
    flight_text,
    legend_below,
    line_colours,
    place_axes,
    top_axis,
)
from scripts.common.figure_file import save_png as _save  # noqa: E402
from scripts.figures.aero_figures import gaf_axes, k_max_of  # noqa: E402

log = logging.getLogger(__name__)


def band_difference(gaf: GAF, ref: GAF, n: str, m: str) -> float:
    """max over the band 0 <= k <= k_max of |E_nm - E_nm^ref|, over the largest |E_nm^ref|
    there (both on the same k grid: same record, time step and resolution)."""
    if gaf.omega_rad_s.shape != ref.omega_rad_s.shape or not np.allclose(
        gaf.omega_rad_s, ref.omega_rad_s
    ):
        raise ValueError("mesh study: the GAFs of the meshes are on different frequency grids")
    band = ref.k <= k_max_of(ref) * (1.0 + 1e-12)
    e, e_ref = gaf.entry(n, m)[band], ref.entry(n, m)[band]
    scale = float(np.abs(e_ref).max())
    return float(np.abs(e - e_ref).max()) / scale if scale > 0 else 0.0


def mesh_label(name: str, mesh: dict, n_panels: int | None = None) -> str:
    """A mesh's legend entry: its name, axial spacing, panels around and panel count."""
    text = (
        f"{name}: dx = {mesh['axial_spacing_m']:g} m, {mesh['n_circumferential']} around, "
        f"nose {mesh['nose_cells']}"
    )
    return text + (f" ({n_panels} panels)" if n_panels is not None else "")


def plot_mesh_study(
    path,
    gafs: dict[str, GAF],
    forces: dict[str, ModalForces],
    n: str,
    m: str,
    labels: dict[str, str],
    title: str = "",
) -> Figure:
    """Fig. 8: e_n^(m)(t) / q_D (top), Re E_nm (middle) and Im E_nm (bottom) against k, one
    curve per mesh (``gafs`` and ``forces`` keyed by mesh name, in legend order; ``forces`` the
    run of the driving mode m on each mesh), band limit k_max marked."""
    names = list(gafs)
    last = gafs[names[-1]]
    kmax = k_max_of(last)
    fig = Figure(figsize=(6.4, 8.2))
    ax_t, ax_re, ax_im = fig.subplots(3, 1)
    ax_im.sharex(ax_re)
    t_end = 0.0
    styles = ["-", "--", "-.", ":"]
    for i, (name, c) in enumerate(zip(names, line_colours(len(names)), strict=True)):
        gaf, run = gafs[name], forces[name]
        ls = styles[i % len(styles)]
        diff = "" if name == names[-1] else f"; band diff. {band_difference(gaf, last, n, m):.2%}"
        e = gaf.entry(n, m)
        ax_re.plot(gaf.k, e.real, color=c, ls=ls, lw=1.3, label=labels[name] + diff)
        ax_im.plot(gaf.k, e.imag, color=c, ls=ls, lw=1.3)
        row = [str(j) for j in run.mode_ids].index(n)
        ax_t.plot(run.time_s, run.force_m3[:, row], color=c, ls=ls, lw=1.3)
        mag = np.abs(run.force_m3).max(axis=1)
        if mag.max() > 0:
            t_end = max(t_end, float(run.time_s[np.nonzero(mag > 1e-3 * mag.max())[0][-1]]))
    run = forces[names[-1]]
    ax_t.set_xlim(0.0, min(float(run.time_s[-1]), 1.5 * t_end) or float(run.time_s[-1]))
    ax_t.axhline(0.0, color="0.5", lw=0.6)
    ax_t.set_xlabel("t (s)")
    ax_t.set_ylabel(r"$e_n^{(m)}(t) / q_D$ (m$^3$)")
    ax_t.grid(True, lw=0.4, alpha=0.5)
    L, V = last.reference_length_m, last.speed_m_s
    top_axis(ax_t, V / L, r"$t\,V/L_{ref}$ (-)")
    k = last.k
    gaf_axes(ax_re, ax_im, k, kmax)
    top_axis(ax_re, V / L / (2 * math.pi), "f (Hz)")
    ax_t.set_title(
        title
        or f"Mesh study: force on n = {n} from the motion of m = {m}\n{flight_text(last.flight)}",
        fontsize=8.5,
    )
    below = legend_below(
        fig,
        fontsize=7,
        ncols=1,
        title=f"mesh (band difference: against {names[-1]})",
        title_fontsize=7,
    )
    # between t and Re: t's x label and the f (Hz) top axis; between Re and Im: tick labels
    place_axes(
        fig,
        [ax_t, ax_re, ax_im],
        left=1.0,
        right=0.25,
        bottom=below + 0.5,
        top=0.76,
        hgap=[0.95, 0.3],
    )
    return _save(fig, path)


def main(snakemake) -> None:
    from pathlib import Path

    from cfd_adapters.contract import SurfaceMesh
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    names = list(p.meshes)

    def of_mesh(paths):
        return {name: next(f for f in paths if Path(f).parts[2] == name) for name in names}

    gafs = {k: GAF.from_h5(f) for k, f in of_mesh(snakemake.input.gafs).items()}
    labels = {
        name: mesh_label(name, p.meshes[name]["mesh"], SurfaceMesh.read(f).n_panels)
        for name, f in of_mesh(snakemake.input.surfaces).items()
    }
    for (n, m), path in zip(p.entries, snakemake.output, strict=True):
        runs = {
            name: ModalForces.from_h5(
                next(
                    f
                    for f in snakemake.input.forces
                    if Path(f).parts[2] == name and Path(f).parent.name == f"mode_{m}"
                )
            )
            for name in names
        }
        plot_mesh_study(path, gafs, runs, n, m, labels)
        for name in names[:-1]:
            log.info(
                "E[%s, %s] on mesh %s: largest difference over the band against %s: %.3e",
                n,
                m,
                name,
                names[-1],
                band_difference(gafs[name], gafs[names[-1]], n, m),
            )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
