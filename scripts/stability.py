"""Step: flutter eigenanalysis of one case (g-method on the identified GAF, Eq. 14).

Writes the poles (one row per aeroelastic pole), the aeroelastic eigenvectors in the form of the
paper's Table 2, the pole map in the form of its Fig. 14, and an HDF5 file with everything.
The paper's "damping ratio" is the ratio of the real to the imaginary part of the pole; it is
reported as ``real_imag_ratio`` beside zeta = -Re(s)/|s|.
"""

import logging
import math

import numpy as np
import pandas as pd

from scripts.artefacts import GAF
from scripts.flutter import Pole, TabulatedGAF, g_method
from scripts.h5io import atomic_path, write_h5

log = logging.getLogger(__name__)


def modal_matrices(modal_mass: np.ndarray, omega_rad_s: np.ndarray):
    """Diagonal modal mass and stiffness, K = diag(omega^2 m)."""
    m = np.asarray(modal_mass, dtype=float)
    return np.diag(m), np.diag(np.asarray(omega_rad_s, dtype=float) ** 2 * m)


def solve_case(
    gaf: GAF,
    mode_ids,
    modal_mass,
    omega_rad_s,
    density_kg_m3: float,
    speed_m_s: float,
    tol: float = 1e-10,
) -> tuple[list[Pole], float]:
    """Poles of one case; the GAF must have been identified at this speed."""
    if list(gaf.mode_ids) != list(mode_ids):
        raise ValueError(
            f"GAF modes {list(gaf.mode_ids)} differ from the structural modes {list(mode_ids)}; "
            "rerun the GAF for this mode set"
        )
    if not math.isclose(gaf.speed_m_s, speed_m_s, rel_tol=1e-9):
        raise ValueError(
            f"case speed {speed_m_s} m/s differs from the GAF's {gaf.speed_m_s} m/s; give the "
            "case its own CFD point"
        )
    if not (math.isfinite(density_kg_m3) and density_kg_m3 > 0):
        raise ValueError(f"density_kg_m3 = {density_kg_m3!r}: must be > 0")
    q_dyn = 0.5 * density_kg_m3 * speed_m_s**2
    M, K = modal_matrices(modal_mass, omega_rad_s)
    poles = g_method(M, K, q_dyn, TabulatedGAF(gaf.omega_rad_s, gaf.E), tol=tol)
    bad = [mode_ids[p.start_mode] for p in poles if not p.converged]
    if bad:
        raise RuntimeError(
            f"g-method did not converge for the roots of modes {bad} (the root left the tabulated "
            f"band 0..{gaf.omega_rad_s[-1]:.1f} rad/s?); raise gaf.k_max"
        )
    return poles, q_dyn


def pole_table(poles: list[Pole], mode_ids, planes, omega_rad_s) -> pd.DataFrame:
    """One row per aeroelastic pole, nondimensional by the first natural frequency."""
    w1 = float(np.min(omega_rad_s))
    rows = []
    for i, p in enumerate(poles):
        dom = int(np.argmax(np.abs(p.eigenvector)))
        rows.append(
            {
                "pole": i + 1,
                "dominant_mode": mode_ids[dom],
                "plane": planes[dom],
                "structural_mode": mode_ids[p.start_mode],
                "structural_frequency_hz": omega_rad_s[p.start_mode] / (2 * math.pi),
                "s_real_rad_s": p.s.real,
                "s_imag_rad_s": p.s.imag,
                "frequency_hz": p.s.imag / (2 * math.pi),
                "frequency_over_f1": p.s.imag / w1,
                "real_over_omega1": p.s.real / w1,
                "zeta": -p.s.real / abs(p.s),
                "real_imag_ratio": p.s.real / p.s.imag,
                "iterations": p.iterations,
            }
        )
    return pd.DataFrame(rows)


def eigenvector_table(poles: list[Pole], mode_ids) -> pd.DataFrame:
    """Table 2 of the paper: |u| normalised to the largest component and phases in degrees
    relative to it, one column per pole."""
    cols = {}
    for i, p in enumerate(poles):
        cols[f"pole_{i + 1}_magnitude"] = np.abs(p.eigenvector)
        cols[f"pole_{i + 1}_phase_deg"] = np.degrees(np.angle(p.eigenvector))
    df = pd.DataFrame(cols)
    df.insert(0, "mode", list(mode_ids))
    return df


def plot_poles(path, table: pd.DataFrame, omega_rad_s, planes, title: str) -> None:
    """Pole map in the form of the paper's Fig. 14: structural and aeroelastic poles,
    nondimensional by the first natural frequency, labelled by their dominant mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w1 = float(np.min(omega_rad_s))
    fig, ax = plt.subplots(figsize=(6.4, 6.0), constrained_layout=True)
    ax.scatter(
        np.zeros(len(omega_rad_s)),
        np.asarray(omega_rad_s) / w1,
        marker="x",
        c="k",
        s=55,
        label="structural poles (in vacuo)",
        zorder=3,
    )
    style = {
        "pitch": dict(
            marker="o",
            edgecolors="tab:blue",
            facecolors="tab:blue",
            s=30,
            label="aeroelastic, pitch plane (x-z, wind plane)",
            ha="right",
            dx=-6,
        ),
        "yaw": dict(
            marker="s",
            edgecolors="tab:orange",
            facecolors="none",
            s=60,
            label="aeroelastic, yaw plane (x-y)",
            ha="left",
            dx=6,
        ),
    }
    for plane, st in style.items():
        t = table[table["plane"] == plane]
        ax.scatter(
            t["real_over_omega1"],
            t["frequency_over_f1"],
            marker=st["marker"],
            edgecolors=st["edgecolors"],
            facecolors=st["facecolors"],
            s=st["s"],
            label=st["label"],
            zorder=4,
        )
        for _, r in t.iterrows():
            ax.annotate(
                r["dominant_mode"],
                (r["real_over_omega1"], r["frequency_over_f1"]),
                textcoords="offset points",
                xytext=(st["dx"], 0),
                ha=st["ha"],
                va="center",
                fontsize=7,
                color=st["edgecolors"],
            )
    ax.axvline(0.0, color="0.5", lw=0.8)
    xmin = min(table["real_over_omega1"].min() * 1.6, -1e-4)
    ax.set_xlim(xmin, -0.35 * xmin)
    ax.set_xlabel(r"Re$(s)/\omega_1$  [-]   ($\omega_1$: first natural circular frequency)")
    ax.set_ylabel(r"Im$(s)/\omega_1$  [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    top = float(np.max(np.asarray(omega_rad_s)) / w1)
    ax.set_ylim(-0.05 * top, 1.08 * top)
    ax.legend(fontsize=8, loc="lower left", framealpha=0.95)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)


def main(snakemake) -> None:
    from scripts.logs import setup_logging
    from scripts.structure import FEModes

    setup_logging(snakemake)
    p = snakemake.params
    gaf = GAF.from_h5(snakemake.input.gaf)
    modes = FEModes.from_h5(snakemake.input.modes)
    ids, planes = list(modes.mode_id), list(modes.plane)
    poles, q_dyn = solve_case(
        gaf,
        ids,
        modes.modal_mass,
        modes.omega_rad_s,
        p.density_kg_m3,
        p.speed_m_s,
        p.flutter["tolerance"],
    )
    table = pole_table(poles, ids, planes, modes.omega_rad_s)
    log.info("case %s, q_D = %.1f Pa:\n%s", p.case, q_dyn, table.to_string(index=False))
    vec = eigenvector_table(poles, ids)
    out = snakemake.output
    with atomic_path(out.eigenvectors) as tmp:
        vec.to_csv(tmp, index=False, float_format="%.6g")
    write_h5(
        out.h5,
        {
            "mode_id": (np.asarray(ids), "1"),
            "s_rad_s": (np.array([q.s for q in poles]), "rad/s"),
            "eigenvectors": (np.stack([q.eigenvector for q in poles], axis=1), "1 (max = 1)"),
            "structural_omega_rad_s": (modes.omega_rad_s, "rad/s"),
        },
        step="stability",
        params={
            "case": p.case,
            "density_kg_m3": p.density_kg_m3,
            "speed_m_s": p.speed_m_s,
            "flutter": p.flutter,
        },
        adapter=gaf.adapter,
        attrs={"q_dyn_pa": q_dyn, "method": "g-method (iterative)"},
    )
    title = (
        f"{p.case}: M = {gaf.flight['mach']:g}, alpha = {gaf.flight['alpha_deg']:g} deg, "
        f"V = {p.speed_m_s:g} m/s, rho = {p.density_kg_m3:g} kg/m3 (g-method)"
    )
    plot_poles(out.png, table, modes.omega_rad_s, planes, title)
    with atomic_path(out.poles) as tmp:
        table.to_csv(tmp, index=False, float_format="%.8g")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
