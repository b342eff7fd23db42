"""The figure steps' shared pieces: PNG files at one resolution, written atomically
(scripts.common.h5io), line colours, the flight-condition caption, a scaled top axis, and the
figures' layout by margins in inches.

Layout: every figure places its axes by fixed margins and gaps in inches (:func:`place_axes`),
chosen per figure kind for its labels, titles and tick labels, plus the measured height of a
figure legend below the axes (:func:`legend_below`). Matplotlib's constrained layout engine did
the same at every savefig from the extents of every text of the figure, in an extra drawing
pass: 43 % of a GAF row figure's time under cProfile, and 6 to 8 s of the default campaign's 61
to 62 s of CPU (user time of a cold run, the engine dropped by a scratch import hook, two runs
each). tests/figure_layout.py checks each figure kind (tests/unit/test_figure_layout.py and the
figures' own tests): every text on the canvas, none over another axes or another text.
"""

from collections.abc import Sequence

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from scripts.common.h5io import atomic_path

DPI = 150

#: zlib level of the PNG files: 3 against Pillow's default 6 encodes a figure in 18 ms against
#: 32 ms (a GAF row of the default campaign, 870 x 735 pixels, best of 15) for a file 7 % larger
#: (77.0 kB against 71.7 kB); the pixels are the same.
PNG_COMPRESS_LEVEL = 3


def save_png(fig: Figure, path) -> Figure:
    """Write ``fig`` to ``path`` as PNG (nothing at ``path`` until it is complete)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, format="png", pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    return fig


#: space between a figure legend below the axes and the axes' x tick labels and x label (inches)
LEGEND_GAP_IN = 0.08


def _gaps(gap, n: int) -> np.ndarray:
    g = np.broadcast_to(np.asarray(gap, dtype=float), (max(n - 1, 0),))
    return np.concatenate([[0.0], g])


def place_axes(
    fig: Figure,
    axes,
    *,
    left: float,
    right: float,
    bottom: float,
    top: float,
    hgap: float | Sequence[float] = 0.0,
    wgap: float | Sequence[float] = 0.0,
) -> tuple[float, float, float, float]:
    """Position a grid of axes (one axes, a list of rows top to bottom, or a 2-D array) by the
    figure's margins and the gaps between rows (``hgap``) and columns (``wgap``), in inches;
    every cell the same size. Returns the grid's box (left, bottom, right, top) in figure
    fractions, for a colorbar beside it."""
    grid = np.empty((1, 1), dtype=object)
    if isinstance(axes, matplotlib.axes.Axes):
        grid[0, 0] = axes
    else:
        grid = np.asarray(axes, dtype=object)
        grid = grid.reshape(grid.shape[0], -1)
    nr, nc = grid.shape
    w, h = fig.get_size_inches()
    hg, wg = _gaps(hgap, nr), _gaps(wgap, nc)
    ah = (h - top - bottom - hg.sum()) / nr
    aw = (w - left - right - wg.sum()) / nc
    if ah <= 0 or aw <= 0:
        raise ValueError(f"figure {w:.3g} x {h:.3g} in: no room for {nr} x {nc} axes")
    for i in range(nr):
        y_top = h - top - i * ah - hg[: i + 1].sum()
        for j in range(nc):
            x = left + j * aw + wg[: j + 1].sum()
            grid[i, j].set_position([x / w, (y_top - ah) / h, aw / w, ah / h])
    return left / w, bottom / h, 1.0 - right / w, 1.0 - top / h


def legend_below(fig: Figure, **kwargs) -> float:
    """A figure legend centred at the bottom edge (``kwargs`` as ``Figure.legend``); returns its
    height plus :data:`LEGEND_GAP_IN` in inches, for the bottom margin (the legend's own texts
    laid out once to measure it)."""
    leg = fig.legend(loc="lower center", bbox_to_anchor=(0.5, 0.0), **kwargs)
    return leg.get_window_extent(_agg_renderer(fig)).height / fig.dpi + LEGEND_GAP_IN


def _agg_renderer(fig: Figure):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    return canvas.get_renderer()


def widest_in(fig: Figure, texts, fontsize: float) -> float:
    """The width in inches of the widest of ``texts`` (plain text) at ``fontsize`` points: a
    margin for tick labels that are names (mode ids), measured, not guessed."""
    from matplotlib.font_manager import FontProperties

    r = _agg_renderer(fig)
    prop = FontProperties(size=fontsize)
    widths = [r.get_text_width_height_descent(str(t), prop, ismath=False)[0] for t in texts]
    return max(widths, default=0.0) / fig.dpi


def colorbar_beside(
    fig: Figure, mappable, box, *, pad: float, width: float = 0.17, shrink=1.0, **kw
):
    """A colorbar right of the grid ``box`` (from :func:`place_axes`), ``pad`` and ``width`` in
    inches, ``shrink`` of the box's height, centred."""
    w, h = fig.get_size_inches()
    x0, y0, x1, y1 = box
    hgt = (y1 - y0) * shrink
    cax = fig.add_axes([x1 + pad / w, y0 + 0.5 * (y1 - y0 - hgt), width / w, hgt])
    return fig.colorbar(mappable, cax=cax, **kw)


def line_colours(n: int):
    """n distinct line colours (tab10, or tab20 beyond ten)."""
    cmap = matplotlib.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def flight_text(flight: dict) -> str:
    """The flight condition as a figure caption: Mach, angle of attack, speed."""
    return (
        f"M = {flight['mach']:g}, alpha = {flight['alpha_deg']:g} deg, "
        f"V = {flight['speed_m_s']:g} m/s"
    )


def top_axis(ax, scale: float, label: str) -> None:
    """A secondary x axis at the top: value x scale."""
    sec = ax.secondary_xaxis("top", functions=(lambda x: x * scale, lambda x: x / scale))
    sec.set_xlabel(label, fontsize=8)
    sec.tick_params(labelsize=7)
    # the y axis' multiplier (e.g. 1e-5) ends left of the frame, off the top axis' first label
    ax.yaxis.get_offset_text().set(x=-0.02, horizontalalignment="right")
