"""Step: poles over a Mach or incidence sweep, from the GAFs of a campaign grid interpolated
between the grid points, with the interpolation error estimated by leaving points out.

Each grid GAF is read in reduced frequency k = omega L / V on a common k grid (the speed changes
with the Mach number at fixed temperature), then every entry E_nm(i k) is interpolated across the
grid parameter (cubic spline, or linear), so poles come out as continuous curves. Leave-one-out:
every interior grid point is predicted from the others and its poles compared with those of its
own GAF.

Every value of the sweep is a system on weights of the grid GAFs, a speed and a density
(:class:`SweepSystems`; ``scripts.stability.flutter.GridGAF``): the poles at every value, the
leave-one-out, the Monte Carlo and the margin's sweeps are each one batched g-method over their
systems.
"""

import logging
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline, interp1d

from scripts.common.artefacts import GAF
from scripts.common.h5io import atomic_path
from scripts.stability.case_system import CaseSystem, Variant, in_mode_order, system_for
from scripts.stability.flutter import GridGAF, Pole, TabulatedGAF, g_method_many

log = logging.getLogger(__name__)


def gafs_on_common_k(gafs: list[GAF], n_k: int = 400):
    """(k grid, E (n_grid, n_k, n, n)) of every grid GAF resampled in reduced frequency."""
    L = gafs[0].reference_length_m
    k_max = min(g.omega_rad_s[-1] * L / g.speed_m_s for g in gafs)
    k = np.linspace(0.0, k_max, n_k)
    out = []
    for g in gafs:
        if list(g.mode_ids) != list(gafs[0].mode_ids):
            raise ValueError("sweep: the grid GAFs have different modes; rerun them together")
        out.append(TabulatedGAF(g.omega_rad_s, g.E)(k * g.speed_m_s / L))
    return k, np.stack(out)


def gaf_interpolant(grid: np.ndarray, E_grid: np.ndarray, kind: str):
    """E(i k) as a function of the parameter value, from the grid (entrywise, complex; cubic
    spline where ``kind`` is cubic and the grid has 4 points or more, else linear), built once
    for every value of a sweep."""
    lo, hi = grid.min() - 1e-12, grid.max() + 1e-12
    if kind == "cubic" and grid.size >= 4:
        f = CubicSpline(grid, E_grid, axis=0)
    else:
        f = interp1d(grid, E_grid, axis=0)

    def at(value: float) -> np.ndarray:
        if not lo <= value <= hi:
            raise ValueError(f"sweep value {value} outside the grid [{grid.min()}, {grid.max()}]")
        return f(value)

    return at


def grid_weights(grid: np.ndarray, values, kind: str) -> np.ndarray:
    """(b, G): the weights of the grid points in the GAF interpolated at each value
    (:func:`gaf_interpolant` of the identity: the interpolation is linear in the tables)."""
    at = gaf_interpolant(grid, np.eye(grid.size), kind)
    return np.array([at(float(v)) for v in np.atleast_1d(values)])


@dataclass
class SweepSystems:
    """The sweep's systems: the structure of the variant (M, C, K, its modes) from the first
    grid point's case system, the grid's GAFs on their common k grid (its modes) as a
    :class:`scripts.stability.flutter.GridGAF`; every value of a sweep is weights on the grid,
    a speed and a density."""

    base: CaseSystem
    grid_gaf: GridGAF
    density_kg_m3: float

    @classmethod
    def of(cls, gafs, modes, variant_params: dict) -> "SweepSystems":
        k, E_grid = gafs_on_common_k(gafs)
        v = Variant.from_params({**variant_params, "speed_m_s": gafs[0].speed_m_s})
        base = system_for(gafs[0], modes, v)
        ids = [str(m) for m in gafs[0].mode_ids]
        idx = [ids.index(m) for m in base.mode_ids]
        E = E_grid[:, :, idx][:, :, :, idx]
        return cls(base, GridGAF(k, E, gafs[0].reference_length_m), v.density_kg_m3)

    def solve(self, W, speeds, density=None, K=None, tol=1e-10) -> list[list[Pole]]:
        """g-method poles (mode order) of b systems: grid weights W (b, G), speeds (b,),
        densities (b,) (default the variant's), stiffness K (b, n, n) (default the case's)."""
        W = np.atleast_2d(W)
        V = np.asarray(speeds, dtype=float)
        rho = self.density_kg_m3 if density is None else np.asarray(density, dtype=float)
        q = 0.5 * rho * V**2 * np.ones(V.size)
        K = np.broadcast_to(self.base.K, (V.size,) + self.base.K.shape) if K is None else K
        b = self.base
        many = g_method_many(b.M, K, q, self.grid_gaf.systems(W, V), tol=tol, C=b.C)
        return [in_mode_order(b, poles) for poles in many]


def sweep_poles(gafs, grid, speeds, fine, fine_speeds, variant_params, modes, kind, tol=1e-10):
    systems = SweepSystems.of(gafs, modes, variant_params)
    base = systems.base
    rows = []
    for value, poles in zip(
        fine, systems.solve(grid_weights(grid, fine, kind), fine_speeds, tol=tol), strict=True
    ):
        for p in poles:
            rows.append(
                {
                    "value": value,
                    "mode": base.mode_ids[p.start_mode],
                    "plane": base.planes[p.start_mode],
                    "s_real_rad_s": p.s.real,
                    "s_imag_rad_s": p.s.imag,
                    "zeta": -p.s.real / abs(p.s),
                }
            )
    loo = []
    inner = list(range(1, grid.size - 1))
    if inner:
        # each interior point from the others (its own weight 0) and from its own GAF
        W_int = np.zeros((len(inner), grid.size))
        for r, i in enumerate(inner):
            keep = np.arange(grid.size) != i
            W_int[r, keep] = grid_weights(grid[keep], [grid[i]], kind)[0]
        W_dir = np.eye(grid.size)[inner]
        solved = systems.solve(np.vstack([W_int, W_dir]), np.tile(speeds[inner], 2), tol=tol)
        for r, i in enumerate(inner):
            for a, b in zip(solved[r], solved[len(inner) + r], strict=True):
                shift = abs(b.s - 1j * base.omega_rad_s[b.start_mode])
                loo.append(
                    {
                        "value": grid[i],
                        "mode": base.mode_ids[b.start_mode],
                        "s_direct_real": b.s.real,
                        "s_direct_imag": b.s.imag,
                        "s_interpolated_real": a.s.real,
                        "s_interpolated_imag": a.s.imag,
                        "error_over_shift": abs(a.s - b.s) / shift,
                        "zeta_error": abs(-a.s.real / abs(a.s) + b.s.real / abs(b.s)),
                    }
                )
    return pd.DataFrame(rows), pd.DataFrame(loo)


def monte_carlo_over_grid(
    gafs,
    grid,
    speeds,
    variant_params,
    modes,
    kind,
    center,
    std,
    samples,
    seed,
    density_rel_std=0.0,
    frequency_rel_std=0.0,
    tol=1e-10,
):
    """Poles (samples, n) with the swept parameter normal about ``center`` (clipped to the
    grid), the GAF interpolated between grid points; density and natural frequencies may vary
    too (independent normals). Every sample in one batched g-method."""
    rng = np.random.default_rng(seed)
    systems = SweepSystems.of(gafs, modes, variant_params)
    values = np.clip(center + std * rng.standard_normal(samples), grid.min(), grid.max())
    rho = variant_params["density_kg_m3"] * (1 + density_rel_std * rng.standard_normal(samples))
    fac = 1 + frequency_rel_std * rng.standard_normal((samples, len(modes.mode_id)))
    base = systems.base
    w = base.omega_rad_s * fac[:, : base.omega_rad_s.size]
    K = np.zeros((samples,) + base.K.shape)
    K[:, np.arange(w.shape[1]), np.arange(w.shape[1])] = w**2 * np.diag(base.M)
    speed = interp1d(grid, speeds)(values)
    poles = systems.solve(grid_weights(grid, values, kind), speed, rho, K, tol)
    return values, np.array([[p.s for p in ps] for ps in poles])


def margin_over_sweep(
    gafs, grid, fine, fine_speeds, variant_params, modes, kind, margin, tol=1e-10
):
    """Flutter margin (q_flutter / q_flight, divergence) at every sweep value, on the
    interpolated GAF: a continuous curve over the envelope, every value's sweep in one
    batched g-method per point of the margin's sweep."""
    from scripts.flutter.flutter_margin import margin_sweeps

    systems = SweepSystems.of(gafs, modes, variant_params)
    b = systems.base
    V = np.asarray(fine_speeds, dtype=float)
    margins = margin_sweeps(
        b.M,
        b.C,
        np.broadcast_to(b.K, (V.size,) + b.K.shape),
        0.5 * systems.density_kg_m3 * V**2,
        systems.grid_gaf.systems(grid_weights(grid, fine, kind), V),
        list(b.mode_ids),
        margin["through"],
        float(margin["q_ratio_max"]),
        int(margin["n_points"]),
        tol,
    )
    rows = [
        {"value": value, **m.summary().iloc[0].to_dict()}
        for value, m in zip(fine, margins, strict=True)
    ]
    return pd.DataFrame(rows)


def plot_sweep(
    path, poles: pd.DataFrame, grid, parameter: str, title: str, margin: pd.DataFrame | None = None
) -> None:
    from matplotlib.figure import Figure

    from scripts.common.figure_file import place_axes, save_png

    n = 1 if margin is None else 2
    fig = Figure(figsize=(6.4, 4.0 * n))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    place_axes(fig, axes, left=0.95, right=0.32, bottom=0.52, top=0.42, hgap=0.15)
    ax = axes[0, 0]
    for mode, d in poles.groupby("mode", sort=False):
        ls = "-" if d["plane"].iloc[0] == "pitch" else "--"
        ax.plot(d["value"], d["zeta"], ls, lw=1.2, label=mode)
    for g in grid:
        ax.axvline(g, color="0.8", lw=0.6, zorder=0)
    unit = {"mach": "Mach number  [-]", "alpha_deg": "angle of attack  [deg]"}[parameter]
    ax.set_ylabel(r"damping ratio $\zeta = -$Re$(s)/|s|$  [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, ncol=2)
    if margin is not None:
        ax2 = axes[1, 0]
        top = float(margin["q_ratio_max"].max())
        fl = margin["q_flutter_over_q_flight"].to_numpy(dtype=float)
        dv = margin["q_divergence_over_q_flight"].to_numpy(dtype=float)
        ax2.plot(
            margin["value"],
            np.where(np.isfinite(fl), fl, np.nan),
            "-o",
            ms=2,
            label="flutter: first zero-damping crossing (searched up to the dotted line)",
        )
        ax2.plot(
            margin["value"],
            np.where(np.isfinite(dv), dv, np.nan),
            "--",
            label="divergence: det(K - q_D E(0)) = 0 (closed form)",
        )
        ax2.axhline(top, color="0.6", lw=0.8, ls=":")
        ax2.axhline(1.0, color="k", lw=0.8)
        ax2.set_yscale("log")
        finite = dv[np.isfinite(dv)]
        ax2.set_ylim(0.5, 2.0 * max(top, finite.max() if finite.size else top))
        ax2.set_ylabel(r"$q_D / q_{flight}$  [-]   (flight: 1)")
        ax2.grid(True, lw=0.4, alpha=0.5)
        ax2.legend(fontsize=7)
        for g in grid:
            ax2.axvline(g, color="0.8", lw=0.6, zorder=0)
    axes[-1, 0].set_xlabel(unit + "   (grey lines: CFD grid points)")
    save_png(fig, path)


UNCERTAINTY_COLUMNS = [
    "mode",
    "parameter",
    "center",
    "std",
    "samples",
    "zeta_q05",
    "zeta_q50",
    "zeta_q95",
    "probability_unstable",
]


def damping_uncertainty_table(gafs, grid, speeds, variant, modes, sweep: dict, center, tol):
    """Quantiles of each pole's damping ratio and its probability of instability when the
    swept parameter is uncertain (``sweep.uncertainty``: normal, std about ``center``, with
    optional relative scatter of density and frequencies), by Monte Carlo over the sweep's GAF
    interpolation; no rows without an uncertainty."""
    u = sweep.get("uncertainty") or {}
    rows = []
    if u.get("std", 0.0) > 0:
        values, mc = monte_carlo_over_grid(
            gafs,
            grid,
            speeds,
            variant,
            modes,
            sweep["interpolation"],
            center,
            float(u["std"]),
            int(u.get("samples", 500)),
            int(u.get("seed", 2026)),
            float(u.get("density_rel_std", 0.0)),
            float(u.get("frequency_rel_std", 0.0)),
            tol,
        )
        zeta = -mc.real / np.abs(mc)
        for j, mid in enumerate(modes.mode_id):
            rows.append(
                {
                    "mode": mid,
                    "parameter": sweep["parameter"],
                    "center": center,
                    "std": float(u["std"]),
                    "samples": mc.shape[0],
                    "zeta_q05": np.quantile(zeta[:, j], 0.05),
                    "zeta_q50": np.quantile(zeta[:, j], 0.5),
                    "zeta_q95": np.quantile(zeta[:, j], 0.95),
                    "probability_unstable": float(np.mean(mc[:, j].real > 0)),
                }
            )
    return pd.DataFrame(rows, columns=UNCERTAINTY_COLUMNS)


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging
    from scripts.structure.modal_data import FEModes

    setup_logging(snakemake)
    p = snakemake.params
    gafs = [GAF.from_h5(f) for f in snakemake.input.gafs]
    modes = FEModes.from_h5(snakemake.input.modes)
    grid = np.asarray(p.grid, dtype=float)
    speeds = np.array([g.speed_m_s for g in gafs])
    fine = np.linspace(grid.min(), grid.max(), int(p.sweep["n_fine"]))
    fine_speeds = np.interp(fine, grid, speeds)
    kind, tol = p.sweep["interpolation"], float(p.tolerance)
    poles, loo = sweep_poles(gafs, grid, speeds, fine, fine_speeds, p.variant, modes, kind, tol)
    log.info("leave-one-out interpolation error:\n%s", loo.to_string())
    uncertainty = damping_uncertainty_table(
        gafs, grid, speeds, p.variant, modes, p.sweep, float(p.reference_value), tol
    )
    out = snakemake.output
    with atomic_path(out.uncertainty) as tmp:
        uncertainty.to_csv(tmp, index=False, float_format="%.8g")
    with atomic_path(out.poles) as tmp:
        poles.to_csv(tmp, index=False, float_format="%.8g")
    with atomic_path(out.loo) as tmp:
        loo.to_csv(tmp, index=False, float_format="%.6g")
    margin = margin_over_sweep(gafs, grid, fine, fine_speeds, p.variant, modes, kind, p.margin, tol)
    with atomic_path(out.margin) as tmp:
        margin.to_csv(tmp, index=False, float_format="%.8g")
    worst = loo["error_over_shift"].max() if len(loo) else math.nan
    plot_sweep(
        out.png,
        poles,
        grid,
        p.sweep["parameter"],
        f"sweep {p.sweep['name']}: {kind} interpolation of the GAF in k;\n"
        f"leave-one-out error <= {worst:.1e} of the aerodynamic shift",
        margin,
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
