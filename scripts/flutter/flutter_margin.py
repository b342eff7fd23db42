"""Flutter margin: sweeps of the dynamic pressure with continuous, labelled root loci.

A sweep solves the aeroelastic roots at every value of a parameter x (dynamic-pressure ratio,
speed, Mach or a list of variants), starts each root from the same branch at the previous value
(continuation) and re-assigns the roots to the branches by eigenvector correlation (MAC with
``linear_sum_assignment``), so each branch keeps the label of the structural mode it started
from. The first zero-damping crossing of any branch (Re s from < 0 to >= 0) is refined by
Brent's method on x. Divergence (a real root through zero) is the closed form
det(K - q_D E(0)) = 0: the smallest positive real q_D of K u = q_D E(0) u.

The vehicle's margin sweeps q_D / q_flight from 0 to a multiple of the flight value, either
through the density at the flight speed (the GAF as tabulated), or through the speed at the
flight density (the GAF read in reduced frequency, ``rescale_gaf_speed``, valid in inviscid flow
at fixed Mach number and incidence; at low speed the band omega_max = k_max V / L shrinks and
roots that leave it are reported as missing).
"""

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.linalg as sla

from scripts.stability.flutter import (
    GridGAF,
    Pole,
    SystemGAFs,
    g_method,
    g_method_many,
    match_roots,
)

Solver = Callable[[float, "list[Pole] | None"], "list[Pole]"]


@dataclass
class Sweep:
    """Tracked roots of a sweep: ``s[i, b]`` is branch b at ``x[i]`` (NaN where lost)."""

    x: np.ndarray
    s: np.ndarray  # (n_x, n) complex
    vectors: np.ndarray  # (n_x, n, n) eigenvector of branch b in column b
    labels: list[str]
    poles: list[list[Pole]] = field(repr=False, default_factory=list)


def _on_branches(prev: list[Pole] | None, poles: list[Pole]) -> list[Pole]:
    """The poles of a sweep's point in the order of the previous point's branches (MAC)."""
    if prev is None:
        return poles
    s_prev = np.array([p.s for p in prev])
    u_prev = np.stack([p.eigenvector for p in prev], axis=1)
    s_new = np.array([p.s for p in poles])
    u_new = np.stack([p.eigenvector for p in poles], axis=1)
    scale = max(float(np.nanmax(np.abs(s_prev))), 1e-12)
    perm = match_roots(s_prev, u_prev, s_new, u_new, scale)
    return [poles[i] for i in perm]


def _sweep_of(x: np.ndarray, points: list[list[Pole]], labels) -> Sweep:
    S = [np.array([p.s if p.converged else np.nan + 0j for p in poles]) for poles in points]
    U = [np.stack([p.eigenvector for p in poles], axis=1) for poles in points]
    return Sweep(x, np.array(S), np.array(U), list(labels), points)


def tracked_sweep(x: np.ndarray, solve: Solver, labels: list[str]) -> Sweep:
    """Solve at every x (continuation from the previous point) and track the branches by MAC."""
    x = np.asarray(x, dtype=float)
    P = []
    prev: list[Pole] | None = None
    for xi in x:
        poles = _on_branches(prev, solve(float(xi), prev))
        P.append(poles)
        if all(p.converged for p in poles):
            prev = poles
    return _sweep_of(x, P, labels)


@dataclass
class Crossing:
    """First zero-damping crossing of a sweep."""

    x: float
    s: complex
    branch: int
    label: str


def first_crossing(sweep: Sweep, solve: Solver, xtol: float = 1e-10) -> Crossing | None:
    """Smallest x where a branch's real part crosses zero upwards, refined by Brent's method."""
    from scipy.optimize import brentq

    best: Crossing | None = None
    re = sweep.s.real
    for b in range(re.shape[1]):
        r = re[:, b]
        idx = np.flatnonzero((r[:-1] < 0) & (r[1:] >= 0))
        if idx.size == 0:
            continue
        j = int(idx[0])
        start = sweep.poles[j]

        def branch(x, b=b, start=start):
            return _on_branches(start, solve(x, start))[b].s

        x0, x1 = float(sweep.x[j]), float(sweep.x[j + 1])
        xf = brentq(lambda x, f=branch: f(x).real, x0, x1, xtol=xtol * max(abs(x1), 1.0))
        if best is None or xf < best.x:
            best = Crossing(float(xf), complex(branch(xf)), b, sweep.labels[b])
    return best


def divergence_dynamic_pressure(K: np.ndarray, E0: np.ndarray) -> float:
    """Smallest positive real q_D with det(K - q_D E(0)) = 0 (inf when there is none)."""
    mu = sla.eigvals(np.real(E0), np.asarray(K, dtype=float))
    mu = mu[np.isfinite(mu)]
    real = mu[(np.abs(mu.imag) <= 1e-9 * np.maximum(np.abs(mu), 1e-300)) & (mu.real > 0)]
    return float(1.0 / real.real.max()) if real.size else math.inf


# ------------------------------------------------------------------------ vehicle margin
@dataclass
class Margin:
    """Result of a flutter-margin sweep of one case."""

    through: str
    q_flight_pa: float
    speed_flight_m_s: float
    density_flight_kg_m3: float
    sweep: Sweep
    crossing: Crossing | None
    q_divergence_pa: float

    def speed_at(self, x: float) -> float:
        return self.speed_flight_m_s * (math.sqrt(x) if self.through == "speed" else 1.0)

    def density_at(self, x: float) -> float:
        return self.density_flight_kg_m3 * (x if self.through == "density" else 1.0)

    def summary(self) -> pd.DataFrame:
        c = self.crossing
        xd = self.q_divergence_pa / self.q_flight_pa
        row = {
            "through": self.through,
            "q_flight_pa": self.q_flight_pa,
            "speed_flight_m_s": self.speed_flight_m_s,
            "density_flight_kg_m3": self.density_flight_kg_m3,
            "q_ratio_max": float(self.sweep.x[-1]),
            "flutter_found": c is not None,
            "q_flutter_over_q_flight": c.x if c else math.nan,
            "q_flutter_pa": c.x * self.q_flight_pa if c else math.nan,
            "flutter_speed_m_s": self.speed_at(c.x) if c else math.nan,
            "flutter_density_kg_m3": self.density_at(c.x) if c else math.nan,
            "flutter_omega_rad_s": c.s.imag if c else math.nan,
            "flutter_frequency_hz": c.s.imag / (2 * math.pi) if c else math.nan,
            "flutter_mode": c.label if c else "",
            "q_divergence_over_q_flight": xd,
            "divergence_speed_m_s": (
                self.speed_flight_m_s * math.sqrt(xd) if math.isfinite(xd) else math.inf
            ),
        }
        return pd.DataFrame([row])

    def table(self, omega_ref: float) -> pd.DataFrame:
        """Long table of the sweep: one row per point and branch."""
        rows = []
        for i, x in enumerate(self.sweep.x):
            for b, lab in enumerate(self.sweep.labels):
                s = self.sweep.s[i, b]
                rows.append(
                    {
                        "q_over_q_flight": x,
                        "speed_m_s": self.speed_at(x),
                        "density_kg_m3": self.density_at(x),
                        "branch": lab,
                        "s_real_rad_s": s.real,
                        "s_imag_rad_s": s.imag,
                        "frequency_hz": s.imag / (2 * math.pi),
                        "zeta": -s.real / abs(s) if abs(s) > 0 else math.nan,
                        "real_over_omega1": s.real / omega_ref,
                        "imag_over_omega1": s.imag / omega_ref,
                    }
                )
        return pd.DataFrame(rows)


def margin_sweep(
    sys_,
    through: str = "density",
    q_ratio_max: float = 3.0,
    n_points: int = 31,
    tol: float = 1e-10,
) -> Margin:
    """Flutter margin of a case system (``case_system.CaseSystem``) by the iterative g-method.

    Parameters
    ----------
    sys_ : CaseSystem of the case at its flight point.
    through : "density" (flight speed, GAF as tabulated) or "speed" (flight density, GAF read
        in reduced frequency).
    q_ratio_max : top of the sweep in q_D / q_flight.
    n_points : points of the sweep (the crossing is then refined by Brent's method).
    """
    g = sys_.gaf
    V0 = float(g.speed_m_s)
    grid = GridGAF(g.omega_rad_s * g.reference_length_m / V0, g.E[None], g.reference_length_m)
    (m,) = margin_sweeps(
        sys_.M,
        sys_.C,
        sys_.K[None],
        np.array([float(sys_.q_dyn_pa)]),
        grid.systems(np.ones((1, 1)), np.array([V0])),
        list(sys_.mode_ids),
        through,
        q_ratio_max,
        n_points,
        tol,
    )
    return m


def margin_sweeps(
    M: np.ndarray,
    C: np.ndarray,
    K: np.ndarray,
    q_flight_pa: np.ndarray,
    gafs: SystemGAFs,
    mode_ids: list[str],
    through: str = "density",
    q_ratio_max: float = 3.0,
    n_points: int = 31,
    tol: float = 1e-10,
) -> list[Margin]:
    """:func:`margin_sweep` of b systems at once (K (b, n, n), flight dynamic pressures (b,),
    ``gafs`` each system's GAF at its flight speed, M and C shared: a sweep's margin at every
    value): every point of the b sweeps in one batched g-method (``g_method_many``), each root
    continued from its own system's previous point, the branches tracked per system; a
    crossing refined per system."""
    if through not in ("density", "speed"):
        raise ValueError(f"flutter.margin.through = {through!r}: use 'density' or 'speed'")
    if not (q_ratio_max > 0 and n_points >= 3):
        raise ValueError(
            f"flutter.margin: q_ratio_max = {q_ratio_max!r}, n_points = {n_points!r}: give a "
            "positive multiple and at least 3 points"
        )
    q0 = np.asarray(q_flight_pa, dtype=float)
    V0 = np.asarray(gafs.V, dtype=float)
    b = q0.size

    def gafs_at(x: float, rows=slice(None)):
        V = V0[rows] * (math.sqrt(x) if through == "speed" else 1.0)
        return gafs.grid.systems(gafs.W[rows], V)

    x = np.linspace(0.0, q_ratio_max, n_points)
    if through == "speed":
        x = x[1:]
    points: list[list[list[Pole]]] = [[] for _ in range(b)]
    prev: list[list[Pole] | None] = [None] * b
    for xi in x:
        solved = g_method_many(M, K, xi * q0, gafs_at(float(xi)), tol=tol, C=C, start=prev)
        for i, poles in enumerate(solved):
            poles = _on_branches(prev[i], poles)
            points[i].append(poles)
            if all(p.converged for p in poles):
                prev[i] = poles
    margins = []
    for i in range(b):

        def solve(xv, start, i=i):
            gi = gafs_at(xv, slice(i, i + 1)).per_root(len(mode_ids))
            return g_method(M, K[i], xv * q0[i], gi, tol=tol, C=C, start=start)

        sw = _sweep_of(x, points[i], mode_ids)
        E0 = gafs.grid.evaluate(gafs.W[i : i + 1], V0[i : i + 1], np.zeros(1))[0][0]
        margins.append(
            Margin(
                through,
                float(q0[i]),
                float(V0[i]),
                2.0 * float(q0[i]) / float(V0[i]) ** 2,
                sw,
                first_crossing(sw, solve),
                divergence_dynamic_pressure(K[i], E0),
            )
        )
    return margins


# ------------------------------------------------------------------------------ plots
def plot_sweep(
    path,
    sweep: Sweep,
    what: str,
    xlabel: str,
    omega_ref: float,
    omega_label: str,
    title: str,
    crossing: Crossing | None = None,
    x_scale: float = 1.0,
) -> None:
    """V-g (``what`` "g": damping) , V-f ("f": frequency) or root-locus ("locus") plot.

    ``x_scale`` multiplies the sweep parameter for the abscissa; frequencies and real parts are
    divided by ``omega_ref`` (named ``omega_label`` on the axes).
    """
    from matplotlib.figure import Figure

    from scripts.common.figure_file import place_axes, save_png

    fig = Figure(figsize=(6.4, 4.8))
    ax = fig.subplots()
    # a two-line title; y tick labels such as -0.0012
    place_axes(fig, ax, left=1.0, right=0.32, bottom=0.52, top=0.45)
    x = sweep.x * x_scale
    for b, lab in enumerate(sweep.labels):
        s = sweep.s[:, b]
        if what == "g":
            ax.plot(x, s.real / omega_ref, "-o", ms=2.5, lw=1.2, label=lab)
        elif what == "f":
            ax.plot(x, s.imag / omega_ref, "-o", ms=2.5, lw=1.2, label=lab)
        else:
            (line,) = ax.plot(s.real / omega_ref, s.imag / omega_ref, "-", lw=1.2, label=lab)
            ok = np.isfinite(s)
            if ok.any():
                i0 = int(np.flatnonzero(ok)[0])
                ax.plot(s.real[i0] / omega_ref, s.imag[i0] / omega_ref, "x", c=line.get_color())
                i1 = int(np.flatnonzero(ok)[-1])
                ax.plot(s.real[i1] / omega_ref, s.imag[i1] / omega_ref, "o", c=line.get_color())
    if crossing is not None:
        xs = crossing.x * x_scale if what != "locus" else crossing.s.real / omega_ref
        ys = 0.0 if what == "g" else crossing.s.imag / omega_ref
        ax.plot(xs, ys, "r*", ms=12, label=f"flutter ({crossing.label})")
    if what == "g":
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"Re$(s)/{omega_label}$  [-]  (> 0: unstable)")
    elif what == "f":
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"Im$(s)/{omega_label}$  [-]")
    else:
        ax.axvline(0.0, color="0.4", lw=0.8)
        ax.set_xlabel(f"Re$(s)/{omega_label}$  [-]  (x: start of sweep, o: end)")
        ax.set_ylabel(f"Im$(s)/{omega_label}$  [-]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, ncol=2)
    save_png(fig, path)


def write_margin_outputs(margin: Margin, omega_ref: float, out, title: str) -> None:
    """margin.csv (summary), margin_sweep.csv (branches), vg.png, vf.png, rootlocus.png."""
    from scripts.common.h5io import atomic_path

    with atomic_path(out["margin"]) as tmp:
        margin.summary().to_csv(tmp, index=False, float_format="%.8g")
    with atomic_path(out["sweep"]) as tmp:
        margin.table(omega_ref).to_csv(tmp, index=False, float_format="%.8g")
    xlabel = (
        r"$q_D / q_{flight}$  [-]  (through density $\rho$ at the flight speed)"
        if margin.through == "density"
        else r"$q_D / q_{flight}$  [-]  (through speed $V$ at the flight density)"
    )
    lab = r"\omega_1"
    for what, key in (("g", "vg"), ("f", "vf"), ("locus", "rootlocus")):
        plot_sweep(
            out[key],
            margin.sweep,
            what,
            xlabel,
            omega_ref,
            lab,
            title + "\n" + r"($\omega_1$: first natural circular frequency)",
            margin.crossing,
        )


def main(snakemake) -> None:
    import logging

    from scripts.common.logs import setup_logging
    from scripts.stability.case_system import load_case

    setup_logging(snakemake)
    log = logging.getLogger(__name__)
    p = snakemake.params
    sys_, gaf, modes, _ = load_case(snakemake.input.gaf, snakemake.input.modes, p.variant)
    m = p.margin
    margin = margin_sweep(
        sys_, m["through"], float(m["q_ratio_max"]), int(m["n_points"]), float(p.tolerance)
    )
    log.info("case %s margin:\n%s", p.case, margin.summary().T.to_string())
    w_ref = float(np.min(modes.omega_rad_s))
    write_margin_outputs(
        margin,
        w_ref,
        snakemake.output,
        f"{p.case}: flutter margin, q_flight = {margin.q_flight_pa:.4g} Pa (g-method)",
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
