"""The PNG files of the figure steps: one resolution, written atomically (scripts.common.h5io)."""

from matplotlib.figure import Figure

from scripts.common.h5io import atomic_path

DPI = 150


def save_png(fig: Figure, path) -> Figure:
    """Write ``fig`` to ``path`` as PNG (nothing at ``path`` until it is complete)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, format="png")
    return fig
