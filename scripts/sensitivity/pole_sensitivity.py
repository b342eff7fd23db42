"""Step: analytic first-order pole sensitivities of the reference case (checked against central
finite differences), and uncertainty of the stability scenario: first order and Monte Carlo
through the g-method, damping quantiles and the probability of instability."""

import logging

import numpy as np
import pandas as pd

from scripts.common.h5io import atomic_path
from scripts.stability.case_system import solve_system
from scripts.stability.sensitivity import (
    analytic_derivatives,
    finite_difference_derivatives,
    first_order_std,
    monte_carlo,
)

log = logging.getLogger(__name__)


def derivative_table(analytic: pd.DataFrame, fd: pd.DataFrame) -> pd.DataFrame:
    """Long table: pole, parameter, analytic and finite-difference ds/dp, relative difference."""
    rows = []
    # a derivative that vanishes (another plane's frequency) is compared with the largest
    # derivative of the same parameter, not with its own roundoff
    scale = {n: float(np.abs(fd[n].to_numpy(dtype=complex)).max()) for n in analytic.columns[1:]}
    for (_, a), (_, f) in zip(analytic.iterrows(), fd.iterrows(), strict=True):
        for name in analytic.columns[1:]:
            da, df_ = complex(a[name]), complex(f[name])
            rows.append(
                {
                    "mode": a["mode"],
                    "parameter": name,
                    "ds_dp_real": da.real,
                    "ds_dp_imag": da.imag,
                    "fd_real": df_.real,
                    "fd_imag": df_.imag,
                    "relative_difference": abs(da - df_)
                    / max(abs(df_), 1e-6 * scale[name], 1e-300),
                }
            )
    return pd.DataFrame(rows)


def plot_uncertainty(path, mc: np.ndarray, sys_, omega_ref: float, title: str) -> None:
    from matplotlib.figure import Figure

    from scripts.common.figure_file import place_axes, save_png

    fig = Figure(figsize=(6.4, 6.0))
    ax = fig.subplots()
    place_axes(fig, ax, left=0.62, right=0.32, bottom=0.52, top=0.3)
    for j, mid in enumerate(sys_.mode_ids):
        ax.scatter(mc[:, j].real / omega_ref, mc[:, j].imag / omega_ref, s=2, alpha=0.3)
        ax.annotate(
            mid,
            (np.median(mc[:, j].real) / omega_ref, np.median(mc[:, j].imag) / omega_ref),
            textcoords="offset points",
            xytext=(6, 0),
            fontsize=7,
        )
    ax.axvline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"Re$(s)/\omega_1$  [-]   ($\omega_1$: reference first natural frequency)")
    ax.set_ylabel(r"Im$(s)/\omega_1$  [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    save_png(fig, path)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging
    from scripts.stability.case_system import load_case

    setup_logging(snakemake)
    p = snakemake.params
    u = p.uncertainty
    sys_, gaf, modes, variant = load_case(snakemake.input.gaf, snakemake.input.modes, p.variant)
    tol = float(p.flutter["tolerance"])
    poles = solve_system(sys_, tol)
    rho, v = variant.density_kg_m3, variant.speed_m_s
    an = analytic_derivatives(sys_, poles, rho, v)
    fd = finite_difference_derivatives(sys_, rho, v, tol=min(tol, 1e-12))
    table = derivative_table(an, fd)
    log.info("pole derivatives (analytic vs central differences):\n%s", table.to_string())
    with atomic_path(snakemake.output.derivatives) as tmp:
        table.to_csv(tmp, index=False, float_format="%.8g")

    mc = monte_carlo(
        sys_,
        rho,
        v,
        u["density_rel_std"],
        u["frequency_rel_std"],
        int(u["samples"]),
        int(u["seed"]),
        tol,
        nominal=poles,
    )
    sd = first_order_std(an, sys_, rho, u["density_rel_std"], u["frequency_rel_std"])
    zeta = -mc.real / np.abs(mc)
    rows = []
    for j, pole in enumerate(poles):
        rows.append(
            {
                "mode": sys_.mode_ids[pole.start_mode],
                "s_real_rad_s": pole.s.real,
                "s_imag_rad_s": pole.s.imag,
                "zeta": -pole.s.real / abs(pole.s),
                "std_real_first_order": sd[j, 0],
                "std_real_monte_carlo": mc[:, j].real.std(ddof=1),
                "std_imag_first_order": sd[j, 1],
                "std_imag_monte_carlo": mc[:, j].imag.std(ddof=1),
                "zeta_q05": np.quantile(zeta[:, j], 0.05),
                "zeta_q50": np.quantile(zeta[:, j], 0.5),
                "zeta_q95": np.quantile(zeta[:, j], 0.95),
                "probability_unstable": float(np.mean(mc[:, j].real > 0)),
            }
        )
    unc = pd.DataFrame(rows)
    log.info("uncertainty (%d samples):\n%s", mc.shape[0], unc.to_string())
    with atomic_path(snakemake.output.uncertainty) as tmp:
        unc.to_csv(tmp, index=False, float_format="%.8g")
    w1 = float(np.min(modes.omega_rad_s))
    plot_uncertainty(
        snakemake.output.png,
        mc,
        sys_,
        w1,
        f"{p.case}: {mc.shape[0]} samples, density sd {u['density_rel_std']:.0%}, "
        f"natural frequencies sd {u['frequency_rel_std']:.1%} (g-method)",
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
