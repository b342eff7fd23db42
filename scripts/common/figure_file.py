"""The figure steps' shared pieces: PNG files at one resolution, written atomically
(scripts.common.h5io), line colours, the flight-condition caption and a scaled top axis."""

import matplotlib
from matplotlib.figure import Figure

from scripts.common.h5io import atomic_path

DPI = 150


def save_png(fig: Figure, path) -> Figure:
    """Write ``fig`` to ``path`` as PNG (nothing at ``path`` until it is complete)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, format="png")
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
