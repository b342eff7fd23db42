"""Pole shifts of the cases against the reference case (the sensitivity study's tables) and the
figure of one case against the reference (the form of the paper's Figs. 15-18). Light on
imports (numpy, pandas, matplotlib where it draws): the figure's job is one per case."""

import math

import numpy as np
import pandas as pd


def pole_frame(mode_ids, planes, s: np.ndarray, omega_ref: float) -> pd.DataFrame:
    """Poles of one case keyed by their dominant structural mode."""
    s = np.asarray(s)
    return pd.DataFrame(
        {
            "mode": list(mode_ids),
            "plane": list(planes),
            "s_real_rad_s": s.real,
            "s_imag_rad_s": s.imag,
            "frequency_hz": s.imag / (2 * math.pi),
            "zeta": -s.real / np.abs(s),
            "real_over_omega1": s.real / omega_ref,
            "imag_over_omega1": s.imag / omega_ref,
        }
    )


def shift_table(reference: pd.DataFrame, cases: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Per variant and pole: reference and perturbed pole, change of frequency and damping.

    Poles are matched through the structural mode each root started from (the g-method follows
    one root per structural mode), so a mode subset compares only its own poles.
    """
    rows = []
    ref = reference.set_index("mode")
    for name, df in cases.items():
        for _, r in df.iterrows():
            if r["mode"] not in ref.index:
                continue
            q = ref.loc[r["mode"]]
            rows.append(
                {
                    "case": name,
                    "mode": r["mode"],
                    "plane": r["plane"],
                    "s_ref_real_rad_s": q["s_real_rad_s"],
                    "s_ref_imag_rad_s": q["s_imag_rad_s"],
                    "s_real_rad_s": r["s_real_rad_s"],
                    "s_imag_rad_s": r["s_imag_rad_s"],
                    "delta_frequency_hz": r["frequency_hz"] - q["frequency_hz"],
                    "delta_frequency_rel": r["frequency_hz"] / q["frequency_hz"] - 1.0,
                    "zeta_ref": q["zeta"],
                    "zeta": r["zeta"],
                    "delta_zeta": r["zeta"] - q["zeta"],
                    "delta_zeta_rel": r["zeta"] / q["zeta"] - 1.0,
                }
            )
    return pd.DataFrame(rows)


def ranking(shifts: pd.DataFrame) -> pd.DataFrame:
    """For every pole, the variants ordered by how much they move its damping ratio."""
    if shifts.empty:
        return shifts
    df = shifts.assign(abs_delta_zeta=shifts["delta_zeta"].abs())
    df = df.sort_values(["mode", "abs_delta_zeta"], ascending=[True, False])
    df["rank"] = df.groupby("mode").cumcount() + 1
    cols = ["mode", "rank", "case", "delta_zeta", "delta_zeta_rel", "delta_frequency_rel"]
    return df[cols].reset_index(drop=True)


def load_poles(path) -> pd.DataFrame:
    """The pole frame (:func:`pole_frame`) of a case's poles.h5."""
    from scripts.common.h5io import read_h5

    d, _ = read_h5(path)
    return pole_frame(d["mode_id"], d["plane"], d["s_rad_s"], float(d["reference_omega1_rad_s"]))


def plot_comparison(path, reference: pd.DataFrame, case: pd.DataFrame, title: str) -> None:
    """Reference vs perturbed poles, nondimensional (the form of the paper's Figs. 15-18)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from scripts.common.h5io import atomic_path

    fig, ax = plt.subplots(figsize=(6.4, 6.0), constrained_layout=True)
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
    ref = reference.set_index("mode")
    for _, r in case.iterrows():
        if r["mode"] in ref.index:
            q = ref.loc[r["mode"]]
            ax.annotate(
                "",
                (r["real_over_omega1"], r["imag_over_omega1"]),
                (q["real_over_omega1"], q["imag_over_omega1"]),
                arrowprops=dict(arrowstyle="->", color="0.4", lw=0.7),
            )
        pitch = r["plane"] == "pitch"
        ax.annotate(
            r["mode"],
            (r["real_over_omega1"], r["imag_over_omega1"]),
            textcoords="offset points",
            xytext=(0, 8) if pitch else (0, -12),
            ha="center",
            fontsize=7,
            color="tab:blue" if pitch else "tab:orange",
        )
    ax.axvline(0.0, color="0.5", lw=0.8)
    top = float(max(reference["imag_over_omega1"].max(), case["imag_over_omega1"].max()))
    ax.set_ylim(-0.05 * top, 1.08 * top)
    ax.set_xlabel(r"Re$(s)/\omega_1$  [-]   ($\omega_1$: reference first natural frequency)")
    ax.set_ylabel(r"Im$(s)/\omega_1$  [-]   (labels: pitch above, yaw below)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=8, loc="lower left")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
