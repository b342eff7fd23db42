"""Step: the selected modes on the aerodynamic surface (the paper's Fig. 5), rule
modes_on_surface_figure, apart from the aero stage's figures (scripts/figures/aero_figures.py) so
that its code hash holds only what it runs: the mapping's figure, made before any CFD. (No
``from __future__`` import: Snakemake puts its preamble above a script's first line.)
"""

import textwrap

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from scripts.common.figure_file import colorbar_beside, place_axes  # noqa: E402
from scripts.common.figure_file import save_png as _save  # noqa: E402


def plot_modes_on_surface(
    path, surface, modes_on_surface, modes, scale_fraction: float = 0.05, title: str = ""
) -> Figure:
    """The form of the paper's Fig. 5: every selected mode expanded on the aerodynamic surface,
    x0 + s Psi_m, seen normal to its bending plane (x-z for pitch and plane-less modes, x-y for
    yaw), with s such that the largest displacement is ``scale_fraction`` of the vehicle's
    length; panels coloured by |Psi_m| / max |Psi_m| at their centroids, the undeformed
    outline in grey, and the FE grid points the mapping used (when the file has them) moved by
    the same s times their own displacement, as black crosses.

    ``surface``: :class:`cfd_adapters.contract.SurfaceMesh`; ``modes_on_surface``:
    :class:`scripts.common.artefacts.ModesOnSurface`; ``modes``:
    :class:`scripts.structure.modal_data.Modes`
    (frequency and plane of each mode)."""
    from matplotlib.collections import PolyCollection

    ids = [str(m) for m in modes_on_surface.mode_ids]
    freq = {str(m): float(f) for m, f in zip(modes.mode_id, modes.frequency_hz, strict=True)}
    plane = {str(m): str(p) for m, p in zip(modes.mode_id, modes.plane, strict=True)}
    x0 = surface.nodes_m
    length = float(np.ptp(x0[:, 0]))
    fig = Figure(figsize=(8.0, 1.0 + 1.45 * len(ids)))
    axes = np.atleast_1d(fig.subplots(len(ids), 1, sharex=True, squeeze=False)[:, 0])
    suptitle = title or (
        f"{_wrapped(modes_on_surface.mapping)}\n"
        f"displacement scaled to {scale_fraction:.0%} of the length {length:.3g} m; "
        "grey: undeformed"
    )
    # the suptitle's lines (9 pt) and a title per mode; each axes keeps the equal aspect
    # inside its cell
    box = place_axes(
        fig,
        axes,
        left=0.6,
        right=1.3,
        bottom=0.45,
        top=0.45 + 0.17 * (suptitle.count("\n") + 1),
        hgap=0.3,
    )
    cmap = matplotlib.colormaps["viridis"]
    fe_points = modes_on_surface.fe_points_m
    if fe_points is not None and modes_on_surface.fe_displacement_m is None:
        fe_points = None
    for ax, i, m in zip(axes, range(len(ids)), ids, strict=True):
        lateral = 1 if plane.get(m) == "yaw" else 2
        psi = modes_on_surface.psi_nodes_m[i]
        mag_c = np.linalg.norm(modes_on_surface.psi_centroids_m[i], axis=1)
        peak = float(np.linalg.norm(psi, axis=1).max())
        s = scale_fraction * length / peak if peak > 0 else 0.0
        # one collection per block of cells (all triangles, or all quadrilaterals): an
        # (n, k, 2) array takes matplotlib's fast path (one template path for the block), where a
        # list of polygons built each path alone (1.2 s of the 8 modes' figure)
        polys, polys0, colours, start = [], [], [], 0
        for _, cells in surface.blocks:
            polys.append((x0 + s * psi)[cells][:, :, [0, lateral]])
            polys0.append(x0[cells][:, :, [0, lateral]])
            colours.append(mag_c[start : start + len(cells)] / (mag_c.max() or 1.0))
            start += len(cells)
        for p0 in polys0:
            ax.add_collection(
                PolyCollection(p0, facecolors="none", edgecolors="0.75", linewidths=0.3),
                autolim=False,
            )
        for p, c in zip(polys, colours, strict=True):
            ax.add_collection(
                PolyCollection(p, facecolors=cmap(c), edgecolors="none", linewidths=0, alpha=0.9),
                autolim=False,
            )
        # the data limits from the vertices at once (autolim measures every polygon's path:
        # 0.3 s of the 8 modes' figure)
        xy = np.concatenate([q.reshape(-1, 2) for q in polys + polys0])
        ax.update_datalim([xy.min(axis=0), xy.max(axis=0)])
        if fe_points is not None:
            g = fe_points + s * modes_on_surface.fe_displacement_m[i]
            ax.plot(
                g[:, 0],
                g[:, lateral],
                "x",
                color="k",
                markersize=2.5,
                markeredgewidth=0.6,
                label=f"FE grid points used by the mapping ({len(g)}), displaced",
            )
            if i == 0:
                ax.legend(loc="upper right", fontsize=6.5, frameon=False)
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.set_ylabel(f"{'yz'[lateral - 1]} (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(
            f"{m}: f = {freq.get(m, float('nan')):.3g} Hz, {plane.get(m) or 'no plane'} "
            f"(displacement x {s:.3g})",
            fontsize=8,
        )
    axes[-1].set_xlabel("x (m)", fontsize=8)
    sm = matplotlib.cm.ScalarMappable(norm=matplotlib.colors.Normalize(0.0, 1.0), cmap=cmap)
    colorbar_beside(
        fig,
        sm,
        box,
        pad=0.2,
        width=0.25,
        shrink=0.5,
        label=r"$|\Psi_m| / \max |\Psi_m|$ (-) at the panel centroids",
    )
    fig.suptitle(suptitle, fontsize=9)
    return _save(fig, path)


def _wrapped(mapping: str) -> str:
    """The title's first line(s): the mapping (rigid cross-sections for files without one),
    wrapped to the figure's width."""
    text = f"Modes on the aerodynamic surface ({mapping or 'rigid cross-sections'}),"
    return "\n".join(textwrap.wrap(text, 95))


def main(snakemake) -> None:
    """The mode render's step (rule modes_on_surface_figure)."""
    from cfd_adapters.contract import SurfaceMesh
    from scripts.common.artefacts import ModesOnSurface
    from scripts.common.logs import setup_logging
    from scripts.structure.modal_data import Modes

    setup_logging(snakemake)
    plot_modes_on_surface(
        snakemake.output[0],
        SurfaceMesh.read(snakemake.input.surface),
        ModesOnSurface.from_h5(snakemake.input.modes_on_surface),
        Modes.from_h5(snakemake.input.modes),
        snakemake.params.scale_fraction,
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
