"""A case's poles against the reference case's, nondimensional (the form of the paper's Figs.
15-18): the pole columns of a case's poles.h5 and the figure, drawn by the case's stability job
(scripts/stability/stability.py) with numpy, h5py and matplotlib; the sensitivity study's tables
(scripts/sensitivity/shifts.py) read the same columns."""

from __future__ import annotations

import math

import numpy as np


def pole_columns(mode_ids, planes, s: np.ndarray, omega_ref: float) -> dict[str, np.ndarray]:
    """Poles of one case keyed by their dominant structural mode, column by column."""
    s = np.asarray(s)
    return {
        "mode": np.asarray([str(m) for m in mode_ids]),
        "plane": np.asarray([str(p) for p in planes]),
        "s_real_rad_s": s.real,
        "s_imag_rad_s": s.imag,
        "frequency_hz": s.imag / (2 * math.pi),
        "zeta": -s.real / np.abs(s),
        "real_over_omega1": s.real / omega_ref,
        "imag_over_omega1": s.imag / omega_ref,
    }


def load_poles(path) -> dict[str, np.ndarray]:
    """The pole columns (:func:`pole_columns`) of a case's poles.h5."""
    from scripts.common.h5io import read_h5

    d, _ = read_h5(path)
    return pole_columns(d["mode_id"], d["plane"], d["s_rad_s"], float(d["reference_omega1_rad_s"]))


def plot_comparison(path, reference, case, title: str) -> None:
    """Reference vs perturbed poles (:func:`pole_columns`, or their DataFrame), nondimensional
    (the form of the paper's Figs. 15-18)."""
    from matplotlib.figure import Figure

    from scripts.common.figure_file import place_axes, save_png

    fig = Figure(figsize=(6.4, 6.0))
    ax = fig.subplots()
    place_axes(fig, ax, left=0.62, right=0.32, bottom=0.52, top=0.3)
    ax.scatter(
        reference["real_over_omega1"],
        reference["imag_over_omega1"],
        marker="o",
        facecolors="none",
        edgecolors="k",
        s=60,
        label="reference",
    )
    ax.scatter(
        case["real_over_omega1"],
        case["imag_over_omega1"],
        marker="^",
        c="tab:red",
        s=30,
        label="perturbed",
    )
    ref = {m: i for i, m in enumerate(reference["mode"])}
    x_ref, y_ref = (
        np.asarray(reference["real_over_omega1"]),
        np.asarray(reference["imag_over_omega1"]),
    )
    x, y = np.asarray(case["real_over_omega1"]), np.asarray(case["imag_over_omega1"])
    for i, (mode, plane) in enumerate(zip(case["mode"], case["plane"], strict=True)):
        if mode in ref:
            j = ref[mode]
            ax.annotate(
                "",
                (x[i], y[i]),
                (x_ref[j], y_ref[j]),
                arrowprops=dict(arrowstyle="->", color="0.4", lw=0.7),
            )
        pitch = plane == "pitch"
        ax.annotate(
            mode,
            (x[i], y[i]),
            textcoords="offset points",
            xytext=(0, 8) if pitch else (0, -12),
            ha="center",
            fontsize=7,
            color="tab:blue" if pitch else "tab:orange",
        )
    ax.axvline(0.0, color="0.5", lw=0.8)
    top = float(max(np.max(y_ref), np.max(y)))
    ax.set_ylim(-0.05 * top, 1.08 * top)
    ax.set_xlabel(r"Re$(s)/\omega_1$  [-]   ($\omega_1$: reference first natural frequency)")
    ax.set_ylabel(r"Im$(s)/\omega_1$  [-]   (labels: pitch above, yaw below)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=8, loc="lower left")
    save_png(fig, path)
