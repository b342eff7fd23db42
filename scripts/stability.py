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

from scripts.case_system import solve_system
from scripts.flutter import Pole
from scripts.h5io import atomic_path, write_h5

log = logging.getLogger(__name__)


def pole_table(
    poles: list[Pole], mode_ids, planes, omega_rad_s, omega_ref_rad_s: float | None = None
) -> pd.DataFrame:
    """One row per aeroelastic pole, nondimensional by the first natural frequency (of the
    reference structure when ``omega_ref_rad_s`` is given, so variants compare)."""
    w1 = float(np.min(omega_rad_s)) if omega_ref_rad_s is None else float(omega_ref_rad_s)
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


def plot_poles(
    path, table: pd.DataFrame, omega_rad_s, planes, title: str, omega_ref_rad_s=None
) -> None:
    """Pole map in the form of the paper's Fig. 14: structural and aeroelastic poles,
    nondimensional by the first natural frequency, labelled by their dominant mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w1 = float(np.min(omega_rad_s)) if omega_ref_rad_s is None else float(omega_ref_rad_s)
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


# --- issue 4: solver choice and the eigenvector figure (Table 2 form) -----------------------
METHOD_NAMES = {
    "g": "g-method (iterative)",
    "g-sweep": "g-method (sweep, Chen 2000)",
    "pk": "p-k (Nastran PK)",
}


def solve_by_method(sys_, flutter: dict) -> list[Pole]:
    """Poles of a case system by ``flutter["method"]``: "g" (iterative, the paper's), "g-sweep"
    (Chen's damping-perturbation sweep; oscillatory roots only here) or "pk" (Nastran PK)."""
    method = flutter.get("method", "g")
    if method == "g":
        return solve_system(sys_, flutter["tolerance"])
    if method == "g-sweep":
        from scripts.flutter import g_sweep

        poles = g_sweep(
            sys_.M,
            sys_.K,
            sys_.q_dyn_pa,
            sys_.tabulated,
            int(flutter.get("sweep_points", 800)),
            C=sys_.C,
            real_roots=False,
        )
    elif method == "pk":
        from scripts.pk import pk_method

        poles = pk_method(
            sys_.M, sys_.K, sys_.q_dyn_pa, sys_.tabulated, flutter["tolerance"], C=sys_.C
        )
    else:
        raise ValueError(f"flutter.method = {method!r}: use 'g', 'g-sweep' or 'pk'")
    bad = [sys_.mode_ids[q.start_mode] for q in poles if not q.converged]
    if bad or not poles:
        raise RuntimeError(f"{method}: no converged root for modes {bad}; raise gaf.k_max")
    return poles


def plot_eigenvectors(path, table: pd.DataFrame, poles: list[Pole], title: str) -> None:
    """The eigenvector table as a figure: |u| (colour, max = 1) and phase in degrees relative
    to the largest component (text), one column per pole, one row per structural mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mag = table[[c for c in table.columns if c.endswith("_magnitude")]].to_numpy()
    ph = table[[c for c in table.columns if c.endswith("_phase_deg")]].to_numpy()
    ph = np.where(np.abs(ph) < 0.5, 0.0, ph)  # no "-0" for the reference components
    n_m, n_p = mag.shape
    fig, ax = plt.subplots(figsize=(1.0 + 0.9 * n_p, 1.2 + 0.45 * n_m), constrained_layout=True)
    im = ax.imshow(mag, cmap="Blues", vmin=0.0, vmax=1.0, aspect="auto")
    for i in range(n_m):
        for j in range(n_p):
            ax.text(
                j,
                i,
                f"{mag[i, j]:.2f}\n{ph[i, j]:.0f}°",
                ha="center",
                va="center",
                fontsize=6,
                color="w" if mag[i, j] > 0.6 else "k",
            )
    ax.set_xticks(range(n_p))
    ax.set_xticklabels(
        [f"{j + 1}\n{q.s.imag / (2 * math.pi):.2f} Hz" for j, q in enumerate(poles)], fontsize=7
    )
    ax.set_yticks(range(n_m))
    ax.set_yticklabels(list(table["mode"]), fontsize=7)
    ax.set_xlabel("aeroelastic pole (frequency Im(s) / 2 pi)")
    ax.set_ylabel("structural mode")
    fig.colorbar(im, ax=ax, label="|u| / max |u|  [-]  (text: |u|, phase [deg] rel. to max)")
    ax.set_title(title, fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)


def main(snakemake) -> None:
    from scripts.case_system import load_case
    from scripts.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    sys_, gaf, modes, variant = load_case(snakemake.input.gaf, snakemake.input.modes, p.variant)
    poles = solve_by_method(sys_, p.flutter)
    w_ref = float(np.min(modes.omega_rad_s))
    table = pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s, w_ref)
    # the paper keeps the poles whose frequency lies in the band where the GAF is trusted
    band = sys_.gaf.band_omega_max_rad_s
    table["within_gaf_band"] = table["s_imag_rad_s"] <= band
    outside = list(table.loc[~table["within_gaf_band"], "dominant_mode"])
    if outside:
        log.warning(
            "poles of %s lie above the band of interest (%.1f rad/s, gaf.k_max): the GAF is "
            "tabulated there but its pulse floor and decay were not checked; raise gaf.k_max to "
            "trust them",
            outside,
            band,
        )
    log.info("case %s, q_D = %.1f Pa:\n%s", p.case, sys_.q_dyn_pa, table.to_string(index=False))
    vec = eigenvector_table(poles, sys_.mode_ids)
    out = snakemake.output
    with atomic_path(out.eigenvectors) as tmp:
        vec.to_csv(tmp, index=False, float_format="%.6g")
    write_h5(
        out.h5,
        {
            "mode_id": (np.asarray(sys_.mode_ids), "1"),
            "plane": (np.asarray(sys_.planes), "1"),
            "s_rad_s": (np.array([q.s for q in poles]), "rad/s"),
            "eigenvectors": (np.stack([q.eigenvector for q in poles], axis=1), "1 (max = 1)"),
            "structural_omega_rad_s": (sys_.omega_rad_s, "rad/s"),
            "reference_omega1_rad_s": (w_ref, "rad/s"),
        },
        step="stability",
        params={"case": p.case, "variant": p.variant, "flutter": p.flutter},
        adapter=gaf.adapter,
        attrs={"q_dyn_pa": sys_.q_dyn_pa, "method": METHOD_NAMES[p.flutter.get("method", "g")]},
    )
    extra = []
    if variant.frequency_scale != 1.0:
        extra.append(f"f_n x {variant.frequency_scale:g}")
    if variant.modes != "all":
        extra.append(f"modes: {variant.modes}")
    if variant.structural_damping_ratio:
        extra.append(f"zeta_s = {variant.structural_damping_ratio:g}")
    title = (
        f"{p.case}: M = {gaf.flight['mach']:g}, alpha = {gaf.flight['alpha_deg']:g} deg, "
        f"V = {variant.speed_m_s:g} m/s, rho = {variant.density_kg_m3:g} kg/m3"
        + (f" ({', '.join(extra)})" if extra else "")
        + f" ({p.flutter.get('method', 'g')}-method)"
    )
    plot_poles(out.png, table, sys_.omega_rad_s, sys_.planes, title, w_ref)
    if hasattr(out, "eigenvectors_png"):
        plot_eigenvectors(out.eigenvectors_png, vec, poles, f"{p.case}: aeroelastic eigenvectors")
    with atomic_path(out.poles) as tmp:
        table.to_csv(tmp, index=False, float_format="%.8g")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
