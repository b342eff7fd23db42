"""Step: flutter eigenanalysis of one case (g-method on the identified GAF, Eq. 14).

Writes the poles (one row per aeroelastic pole), the aeroelastic eigenvectors in the form of the
paper's Table 2, the pole map in the form of its Fig. 14, an HDF5 file with everything and, for a
case other than the reference, its poles against the reference's (the form of Figs. 15-18).
The paper's "damping ratio" is the ratio of the real to the imaginary part of the pole; it is
reported as ``real_imag_ratio`` beside zeta = -Re(s)/|s|.

Every pole is judged against the GAF's measured uncertainty (gaf.h5 ``E_uncertainty``: noise
amplified by the pulse floor, truncation of an undecayed response, and with
``stability.use_linearity`` the amplitude check): the first-order bound on |delta Re(s)|
(:func:`scripts.stability.sensitivity.gaf_perturbation_bound`) decides whether the sign of the
damping is known. Unstable poles and poles whose damping sign is not known get a WARNING line in the
log, a column in poles.csv, and a mark in poles.png.
"""

import logging
import math

import numpy as np
import pandas as pd

from scripts.common.h5io import atomic_path, write_h5
from scripts.stability.case_system import solve_system
from scripts.stability.flutter import Pole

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


UNCERTAINTY_SOURCES = ("noise", "truncation", "linearity")
REMEDIES = {
    "noise": "noise: converge the CFD's inner iterations further, or raise the pulse spectrum "
    "in the band (lower motion.kappa)",
    "truncation": "truncation: lengthen motion.record_s (or remove a drift of the record)",
    "linearity": "linearity: lower motion.amplitude",
}


def damping_uncertainty(sys_, poles: list[Pole]) -> pd.DataFrame:
    """Per pole, the first-order bound on |delta Re(s)| (rad/s) from each component of the GAF's
    uncertainty (NaN where the GAF does not carry it) and their sum (the bound is linear in
    |delta E|). The sum is NaN when the GAF carries no uncertainty at all."""
    from scripts.stability.sensitivity import gaf_perturbation_bound

    unc = sys_.gaf.E_uncertainty or {}
    cols = {}
    for source in UNCERTAINTY_SOURCES:
        if source in unc:
            b = gaf_perturbation_bound(sys_, poles, unc[source])[:, 0]
        else:
            b = np.full(len(poles), np.nan)
        cols[f"damping_uncertainty_{source}_rad_s"] = b
    df = pd.DataFrame(cols)
    total = df.sum(axis=1, min_count=1).to_numpy()
    df.insert(0, "damping_uncertainty_rad_s", total)
    return df


def flag_poles(table: pd.DataFrame, uncertainty: pd.DataFrame) -> pd.DataFrame:
    """The pole table with ``unstable`` (Re(s) > 0), ``damping_uncertainty_rad_s`` (bound on
    |delta Re(s)| from the GAF's uncertainty), ``damping_sign_known`` (|Re(s)| above it) and the
    bound's share from each source."""
    out = table.copy()
    re = out["s_real_rad_s"].to_numpy()
    bound = uncertainty["damping_uncertainty_rad_s"].to_numpy()
    out["unstable"] = re > 0
    out["damping_uncertainty_rad_s"] = bound
    out["damping_sign_known"] = np.abs(re) > np.where(np.isfinite(bound), bound, np.inf)
    for c in uncertainty.columns[1:]:
        out[c] = uncertainty[c].to_numpy()
    return out


def warn_poles(table: pd.DataFrame, case: str) -> int:
    """One WARNING line per unstable pole and per pole whose damping sign the GAF's uncertainty
    leaves open (one line for a pole that is both). Returns the number of lines."""
    n = 0
    for _, r in table.iterrows():
        if not (r["unstable"] or not r["damping_sign_known"]):
            continue
        parts = ", ".join(
            f"{src} {r[f'damping_uncertainty_{src}_rad_s']:.3g}"
            for src in UNCERTAINTY_SOURCES
            if np.isfinite(r[f"damping_uncertainty_{src}_rad_s"])
        )
        what = "UNSTABLE" if r["unstable"] else "stable"
        sign = (
            "its sign is known from the GAF's uncertainty"
            if r["damping_sign_known"]
            else "DAMPING SIGN NOT KNOWN from the GAF's uncertainty"
        )
        hint = ""
        if not r["damping_sign_known"]:
            sources = sorted(
                (s for s in UNCERTAINTY_SOURCES if r[f"damping_uncertainty_{s}_rad_s"] > 0),
                key=lambda s: -r[f"damping_uncertainty_{s}_rad_s"],
            )
            hint = "".join(f"; {REMEDIES[s]}" for s in sources)
        log.warning(
            "case %s, pole %d (%s, %.4g Hz): %s, Re(s) = %+.4g rad/s, zeta = %.3g; %s: "
            "|delta Re(s)| <= %.3g rad/s (%s)%s",
            case,
            int(r["pole"]),
            r["dominant_mode"],
            r["frequency_hz"],
            what,
            r["s_real_rad_s"],
            r["zeta"],
            sign,
            r["damping_uncertainty_rad_s"],
            parts or "the GAF carries no uncertainty",
            hint,
        )
        n += 1
    return n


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


#: markers of the aeroelastic poles per plane, and where their labels go
_PLANE_STYLE = {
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


def _pole_flags(table: pd.DataFrame, w1: float):
    """Re(s)/w1, Im(s)/w1, the unstable and damping-sign-known flags of :func:`flag_poles`, and
    the damping bound / w1 (with a table without those columns: all stable, known, no bound)."""
    n = len(table)
    unstable = table["unstable"].to_numpy(bool) if "unstable" in table else np.zeros(n, bool)
    known = (
        table["damping_sign_known"].to_numpy(bool)
        if "damping_sign_known" in table
        else np.ones(n, bool)
    )
    err = (
        np.nan_to_num(table["damping_uncertainty_rad_s"].to_numpy(float)) / w1
        if "damping_uncertainty_rad_s" in table
        else np.zeros(n)
    )
    x = table["real_over_omega1"].to_numpy()
    y = table["frequency_over_f1"].to_numpy()
    return x, y, unstable, known, err


def _draw_uncertainty(ax, x, y, unstable, known, err) -> None:
    """Re(s) +- the damping bound as error bars (purple where the sign is not known) and the
    unstable poles as red stars."""
    for sel, colour, label in [
        (known & (err > 0), "0.45", r"Re$(s)$ $\pm$ GAF uncertainty (first order)"),
        (~known, "tab:purple", "damping sign not known (within the GAF uncertainty)"),
    ]:
        if sel.any():
            ax.errorbar(
                x[sel],
                y[sel],
                xerr=err[sel],
                fmt="none",
                ecolor=colour,
                elinewidth=1.6 if colour != "0.45" else 0.9,
                capsize=4,
                label=label,
                zorder=2,
            )
    if unstable.any():
        ax.scatter(
            x[unstable],
            y[unstable],
            marker="*",
            c="tab:red",
            s=150,
            label=r"UNSTABLE: Re$(s) > 0$",
            zorder=5,
        )


def _draw_aeroelastic(ax, table: pd.DataFrame, unstable) -> None:
    """The aeroelastic poles per plane, each labelled by its dominant mode (red if unstable)."""
    for plane, st in _PLANE_STYLE.items():
        t = table[(table["plane"] == plane).to_numpy() & ~unstable]
        ax.scatter(
            t["real_over_omega1"],
            t["frequency_over_f1"],
            marker=st["marker"],
            edgecolors=st["edgecolors"],
            facecolors=st["facecolors"],
            s=st["s"],
            label=st["label"] if len(t) else None,  # no legend entry for an empty set
            zorder=4,
        )
        for _, r in table[(table["plane"] == plane).to_numpy()].iterrows():
            ax.annotate(
                r["dominant_mode"],
                (r["real_over_omega1"], r["frequency_over_f1"]),
                textcoords="offset points",
                xytext=(st["dx"], 0),
                ha=st["ha"],
                va="center",
                fontsize=7,
                color="tab:red" if r.get("unstable", False) else st["edgecolors"],
            )


def _pole_map_frame(ax, x, err, w1: float, top: float, title: str) -> None:
    """Axes of the pole map: limits that keep unstable poles and error bars inside, labels."""
    ax.axvline(0.0, color="0.5", lw=0.8)
    xmin = min(float(np.min(x)) * 1.6, -1e-4)
    xmax = -0.35 * xmin
    lo, hi = float(np.min(x - err)), float(np.max(x + err))
    pad = 0.1 * (max(hi, xmax) - min(lo, xmin))
    ax.set_xlim(xmin if lo >= xmin else lo - pad, xmax if hi <= xmax else hi + pad)
    ax.set_xlabel(
        r"Re$(s)/\omega_1$  [-]   ($\omega_1$ = "
        + f"{w1:.4g}"
        + r" rad/s, first natural circular frequency)"
    )
    ax.set_ylabel(r"Im$(s)/\omega_1$  [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_ylim(-0.05 * top, 1.08 * top)


def plot_poles(
    path, table: pd.DataFrame, omega_rad_s, planes, title: str, omega_ref_rad_s=None
) -> None:
    """Pole map in the form of the paper's Fig. 14: structural and aeroelastic poles,
    nondimensional by the first natural frequency, labelled by their dominant mode.

    With the columns of :func:`flag_poles`: unstable poles as red stars, Re(s) +- the damping
    bound from the GAF's uncertainty as an error bar (purple where it straddles zero)."""
    from matplotlib.figure import Figure

    from scripts.common.figure_file import legend_below, place_axes, save_png

    w1 = float(np.min(omega_rad_s)) if omega_ref_rad_s is None else float(omega_ref_rad_s)
    fig = Figure(figsize=(6.4, 6.8))
    ax = fig.subplots()
    ax.scatter(
        np.zeros(len(omega_rad_s)),
        np.asarray(omega_rad_s) / w1,
        marker="x",
        c="k",
        s=55,
        label="structural poles (in vacuo)",
        zorder=3,
    )
    x, y, unstable, known, err = _pole_flags(table, w1)
    _draw_uncertainty(ax, x, y, unstable, known, err)
    _draw_aeroelastic(ax, table, unstable)
    _pole_map_frame(ax, x, err, w1, float(np.max(np.asarray(omega_rad_s)) / w1), title)
    # below the axes: error bars and unstable poles are never hidden behind it
    below = legend_below(fig, fontsize=7.5, ncols=2, framealpha=0.95)
    place_axes(fig, ax, left=0.62, right=0.32, bottom=below + 0.5, top=0.3)
    save_png(fig, path)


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
        from scripts.stability.flutter import g_sweep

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
        from scripts.stability.pk import pk_method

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
    from matplotlib.figure import Figure

    from scripts.common.figure_file import colorbar_beside, place_axes, save_png, widest_in

    mag = table[[c for c in table.columns if c.endswith("_magnitude")]].to_numpy()
    ph = table[[c for c in table.columns if c.endswith("_phase_deg")]].to_numpy()
    ph = np.where(np.abs(ph) < 0.5, 0.0, ph)  # no "-0" for the reference components
    n_m, n_p = mag.shape
    # 0.78 in a pole (2.2 in at least: the title), 0.45 in a mode (1.5 in at least: the
    # colorbar's label), and the margins
    fig = Figure()
    # mode names (measured) and the y label left, two-line pole labels and the x label below,
    # the colorbar's label right
    left = widest_in(fig, table["mode"], 7) + 0.42
    fig.set_size_inches(left + 1.2 + max(0.78 * n_p, 2.2), 1.11 + max(0.45 * n_m, 1.5))
    ax = fig.subplots()
    box = place_axes(fig, ax, left=left, right=1.2, bottom=0.66, top=0.45)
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
    colorbar_beside(fig, im, box, pad=0.12, width=0.2, label="|u| / max |u|  [-]")
    # over the whole figure (the colorbar's top label stays clear of a few poles' title)
    fig.suptitle(f"{title}\n(text: |u| / max |u|, phase [deg] relative to the largest)", fontsize=8)
    save_png(fig, path)


def linearity_input(inputs, use_linearity: bool):
    """The path of the linearity table among a step's inputs, or None; the switch and the input
    must agree (the rule makes the table an input exactly when the switch is on)."""
    x = getattr(inputs, "linearity", None)
    paths = [x] if isinstance(x, str) else list(x or [])
    if bool(use_linearity) != bool(paths):
        raise ValueError(
            f"stability.use_linearity = {use_linearity} but the linearity inputs are {paths}: "
            "the rule must list results/aero/<point>/linearity.csv exactly when it is on"
        )
    return str(paths[0]) if paths else None


def judged_pole_table(sys_, poles: list[Pole], w_ref: float, case: str) -> pd.DataFrame:
    """The pole table of a case, judged: poles above the GAF's band marked (the paper keeps
    those inside it), each pole's damping bound from the GAF's uncertainty, unstable poles and
    poles whose damping sign is not known flagged and warned about in the log."""
    table = pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s, w_ref)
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
    table = flag_poles(table, damping_uncertainty(sys_, poles))
    log.info("case %s, q_D = %.1f Pa:\n%s", case, sys_.q_dyn_pa, table.to_string(index=False))
    if not np.isfinite(table["damping_uncertainty_rad_s"]).all():
        log.warning(
            "the GAF of case %s carries no uncertainty (made by an older identify_gaf?): no "
            "pole's damping sign is known; rerun the GAF",
            case,
        )
    warn_poles(table, case)
    log.info(
        "case %s: %d unstable pole(s), %d pole(s) with the damping sign not known (GAF "
        "uncertainty from %s)",
        case,
        int(table["unstable"].sum()),
        int((~table["damping_sign_known"]).sum()),
        ", ".join(sorted((sys_.gaf.E_uncertainty or {}).keys())) or "nothing",
    )
    return table


def write_poles_h5(path, sys_, poles: list[Pole], table, w_ref: float, p, adapter) -> None:
    """poles.h5 of a case: the poles, their damping bounds and eigenvectors, the structural
    frequencies, with the step's params and the GAF's adapter."""
    write_h5(
        path,
        {
            "mode_id": (np.asarray(sys_.mode_ids), "1"),
            "plane": (np.asarray(sys_.planes), "1"),
            "s_rad_s": (np.array([q.s for q in poles]), "rad/s"),
            "damping_uncertainty_rad_s": (
                table["damping_uncertainty_rad_s"].to_numpy(float),
                "rad/s (first-order bound on |delta Re(s)| from the GAF's uncertainty)",
            ),
            "eigenvectors": (np.stack([q.eigenvector for q in poles], axis=1), "1 (max = 1)"),
            "structural_omega_rad_s": (sys_.omega_rad_s, "rad/s"),
            "reference_omega1_rad_s": (w_ref, "rad/s"),
        },
        step="stability",
        params={
            "case": p.case,
            "variant": p.variant,
            "flutter": p.flutter,
            "judgement": p.judgement,
        },
        adapter=adapter,
        attrs={"q_dyn_pa": sys_.q_dyn_pa, "method": METHOD_NAMES[p.flutter.get("method", "g")]},
    )


def case_title(case: str, flight: dict, variant, method: str) -> str:
    """The pole map's title: the case, its flight condition and what the variant changes."""
    extra = []
    if variant.frequency_scale != 1.0:
        extra.append(f"f_n x {variant.frequency_scale:g}")
    if variant.modes != "all":
        extra.append(f"modes: {variant.modes}")
    if variant.structural_damping_ratio:
        extra.append(f"zeta_s = {variant.structural_damping_ratio:g}")
    return (
        f"{case}: M = {flight['mach']:g}, alpha = {flight['alpha_deg']:g} deg, "
        f"V = {variant.speed_m_s:g} m/s, rho = {variant.density_kg_m3:g} kg/m3"
        + (f" ({', '.join(extra)})" if extra else "")
        + f" ({method}-method)"
    )


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging
    from scripts.stability.case_system import load_case

    setup_logging(snakemake)
    p = snakemake.params
    linearity = linearity_input(snakemake.input, p.judgement["use_linearity"])
    sys_, gaf, modes, variant = load_case(
        snakemake.input.gaf, snakemake.input.modes, p.variant, linearity
    )
    poles = solve_by_method(sys_, p.flutter)
    w_ref = float(np.min(modes.omega_rad_s))
    table = judged_pole_table(sys_, poles, w_ref, p.case)
    vec = eigenvector_table(poles, sys_.mode_ids)
    out = snakemake.output
    with atomic_path(out.eigenvectors) as tmp:
        vec.to_csv(tmp, index=False, float_format="%.6g")
    write_poles_h5(out.h5, sys_, poles, table, w_ref, p, gaf.adapter)
    title = case_title(p.case, gaf.flight, variant, p.flutter.get("method", "g"))
    plot_poles(out.png, table, sys_.omega_rad_s, sys_.planes, title, w_ref)
    if hasattr(out, "eigenvectors_png"):
        plot_eigenvectors(out.eigenvectors_png, vec, poles, f"{p.case}: aeroelastic eigenvectors")
    if hasattr(out, "comparison"):  # a case other than the reference: against its poles
        from scripts.stability.comparison import load_poles, plot_comparison, pole_columns

        case = pole_columns(sys_.mode_ids, sys_.planes, np.array([q.s for q in poles]), w_ref)
        plot_comparison(
            out.comparison, load_poles(snakemake.input.reference), case, p.comparison_title
        )
    with atomic_path(out.poles) as tmp:
        table.to_csv(tmp, index=False, float_format="%.8g")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
