"""The figure steps' shared pieces: PNG files at one resolution, written atomically
(scripts.common.h5io), line colours, the flight-condition caption and a scaled top axis."""

import matplotlib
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
