"""Sensitivity of the aeroelastic poles: variant-against-reference shifts, analytic first-order
derivatives (left and right eigenvectors), and uncertainty propagation.

Pole derivative (METHOD.md): ds/dp = -v^H (dF/dp) u / v^H (dF/ds) u for F(s) = s^2 M + s C + K
- q_D E(s), with dF/ds = 2 s M + C - q_D E'(s), dF/d rho = -(V^2/2) E(s), dF/d omega_i =
2 omega_i m_i e_i e_i^T, and, with the GAF read in reduced frequency at fixed Mach and incidence
(E(s; V) = E(s V0 / V; V0)), dF/dV = -rho V E(s) + q_D (s / V) E'(s). Near the axis E(s) is the
g-method's first-order continuation E(i omega) + sigma E'(i omega); the derivatives here are
those of the g-method's own roots (see :func:`analytic_derivatives`).
"""

from dataclasses import replace

import numpy as np
import pandas as pd
import scipy.linalg as sla

from scripts.stability.case_system import CaseSystem, solve_system, solve_variants
from scripts.stability.flutter import Pole

PARAMETERS = ("density_kg_m3", "speed_m_s")


# --------------------------------------------------------------------- analytic derivatives
def _g_model(sys_: CaseSystem, s: complex):
    """The g-method's continuation near the axis and its derivatives in omega.

    E_g(sigma, omega) = E(i omega) + sigma E'(i omega), E' = -i dE/domega. Returns E_g, E',
    dE/domega and dE'/domega (the last by a central difference of the spline derivative).
    """
    w = s.imag
    tab = sys_.tabulated
    dE_dw = tab.d_domega(w)
    de = -1j * dE_dw
    h = 1e-4 * max(abs(w), 1.0)
    dde_dw = -1j * (tab.d_domega(w + h) - tab.d_domega(w - h)) / (2 * h)
    return tab(w) + s.real * de, de, dE_dw, dde_dw


def _null_vectors(F: np.ndarray):
    """Right and left null vectors of a (numerically) singular matrix, by SVD."""
    u_, _, vh = sla.svd(F)
    return vh[-1].conj(), u_[:, -1]


def _linearisation(sys_: CaseSystem, p: Pole):
    """The g-method's equations linearised at a pole: (E_g, E', dE/domega, dE'/domega, u, v, A).

    u, v are the right and left null vectors of G(sigma, omega) = s^2 M + s C + K - q_D E_g and
    A the real 2 x 2 matrix taking (d sigma, d omega) to (Re, Im) of v^H dG u.
    """
    s = p.s
    q = sys_.q_dyn_pa
    E, dE, dE_dw, ddE_dw = _g_model(sys_, s)
    F = s**2 * sys_.M + s * sys_.C + sys_.K - q * E
    u, v = _null_vectors(F)
    dyn = 2 * s * sys_.M + sys_.C
    g_sigma = dyn - q * dE
    g_omega = 1j * dyn - q * (dE_dw + s.real * ddE_dw)
    a = v.conj() @ g_sigma @ u
    b = v.conj() @ g_omega @ u
    A = np.array([[a.real, b.real], [a.imag, b.imag]])
    return E, dE, dE_dw, ddE_dw, u, v, A


def analytic_derivatives(
    sys_: CaseSystem, poles: list[Pole], density_kg_m3: float, speed_m_s: float
) -> pd.DataFrame:
    """ds/dp of every g-method pole for p = density, speed and each natural frequency omega_i.

    The pole solves G(sigma, omega; p) u = 0 with G = s^2 M + s C + K - q_D E_g(sigma, omega).
    With v, u the left and right null vectors, v^H (G_sigma d sigma + G_omega d omega + G_p dp) u
    = 0 is one complex equation for the two real unknowns (d sigma, d omega). Were E_g analytic
    in s, this would reduce to ds/dp = -v^H G_p u / v^H (dF/ds) u; the g-method's continuation
    adds sigma dE'/domega to G_omega, which matters for the small damping derivatives.
    """
    rows = []
    m_diag = np.diag(sys_.M)
    q = sys_.q_dyn_pa
    for p in poles:
        s = p.s
        E, dE, dE_dw, ddE_dw, u, v, A = _linearisation(sys_, p)
        w = s.imag
        derivs = {
            "density_kg_m3": -(speed_m_s**2 / 2) * E,
            # E_g(sigma, omega; V) = E_g read at omega V0 / V, with the sigma E' term scaled too
            "speed_m_s": -density_kg_m3 * speed_m_s * E
            + (q / speed_m_s) * (w * dE_dw + s.real * dE + s.real * w * ddE_dw),
        }
        for i, mid in enumerate(sys_.mode_ids):
            d = np.zeros_like(sys_.M)
            d[i, i] = 2 * sys_.omega_rad_s[i] * m_diag[i]
            derivs[f"omega_{mid}"] = d
        row = {"mode": sys_.mode_ids[p.start_mode]}
        for name, dG in derivs.items():
            c = v.conj() @ dG @ u
            d_sigma, d_omega = np.linalg.solve(A, -np.array([c.real, c.imag]))
            row[name] = complex(d_sigma, d_omega)
        rows.append(row)
    return pd.DataFrame(rows)


def gaf_perturbation_bound(sys_: CaseSystem, poles: list[Pole], dE_abs: np.ndarray) -> np.ndarray:
    """First-order bounds (n_poles, 2) on |delta Re s| and |delta Im s| of every pole when each
    GAF entry may change by |delta E_ij(i omega)| <= dE_abs[:, i, j] (on the GAF's omega grid,
    read at the pole's frequency, linearly between grid points), phases unknown.

    With v, u the left and right null vectors, the change solves v^H (G_sigma d sigma + G_omega
    d omega) u = q_D v^H delta E u (:func:`analytic_derivatives`), and |q_D v^H delta E u| <=
    rho = q_D sum_ij |v_i| dE_ij |u_j|; over that disc the largest |d sigma| is rho times the
    norm of the first row of A^-1. Were E analytic in s (G_omega = i G_sigma), this is
    |delta Re s| <= q_D sum_ij |v_i| dE_ij |u_j| / |v^H (dF/ds) u|, reached for the worst phases.
    The change of dE/domega (the g-method's sigma E' term) is not bounded: it is of second order
    for a delta E that varies slowly in omega.
    """
    dE_abs = np.asarray(dE_abs, dtype=float)
    omega = sys_.gaf.omega_rad_s
    if dE_abs.shape != (omega.size, *sys_.M.shape):
        raise ValueError(
            f"GAF uncertainty has shape {dE_abs.shape}; expected {(omega.size, *sys_.M.shape)}"
        )
    out = np.zeros((len(poles), 2))
    for k, p in enumerate(poles):
        *_, u, v, A = _linearisation(sys_, p)
        w = float(np.clip(p.s.imag, omega[0], omega[-1]))
        j = int(np.clip(np.searchsorted(omega, w), 1, omega.size - 1))
        t = (w - omega[j - 1]) / (omega[j] - omega[j - 1])
        D = (1.0 - t) * dE_abs[j - 1] + t * dE_abs[j]
        rho = sys_.q_dyn_pa * float(np.abs(v) @ D @ np.abs(u))
        Ainv = np.linalg.inv(A)
        out[k] = rho * np.linalg.norm(Ainv, axis=1)
    return out


def _perturbed(sys_: CaseSystem, name: str, value: float, density: float, speed: float):
    """The case system with one parameter changed (the GAF read in reduced frequency for V)."""
    from scripts.stability.flutter import TabulatedGAF

    if name == "density_kg_m3":
        return replace(sys_, q_dyn_pa=0.5 * value * speed**2)
    if name == "speed_m_s":
        f = value / speed
        tab = TabulatedGAF(sys_.gaf.omega_rad_s * f, sys_.gaf.E)
        return replace(sys_, q_dyn_pa=0.5 * density * value**2, tabulated=tab)
    i = sys_.mode_ids.index(name.removeprefix("omega_"))
    w = sys_.omega_rad_s.copy()
    w[i] = value
    K = np.diag(w**2 * np.diag(sys_.M))
    return replace(sys_, K=K, omega_rad_s=w)


def finite_difference_derivatives(
    sys_: CaseSystem,
    density_kg_m3: float,
    speed_m_s: float,
    rel_step: float = 1e-4,
    tol: float = 1e-12,
) -> pd.DataFrame:
    """Central finite differences of the g-method poles (the check of the analytic ones)."""
    names = list(PARAMETERS) + [f"omega_{m}" for m in sys_.mode_ids]
    base = {"density_kg_m3": density_kg_m3, "speed_m_s": speed_m_s}
    base.update({f"omega_{m}": w for m, w in zip(sys_.mode_ids, sys_.omega_rad_s, strict=True)})
    cols = {}
    for name in names:
        h = rel_step * base[name]
        plus = solve_system(_perturbed(sys_, name, base[name] + h, density_kg_m3, speed_m_s), tol)
        minus = solve_system(_perturbed(sys_, name, base[name] - h, density_kg_m3, speed_m_s), tol)
        cols[name] = [(a.s - b.s) / (2 * h) for a, b in zip(plus, minus, strict=True)]
    df = pd.DataFrame(cols)
    df.insert(0, "mode", [sys_.mode_ids[p.start_mode] for p in plus])
    return df


# ------------------------------------------------------------------------------ uncertainty
def monte_carlo(
    sys_: CaseSystem,
    density_kg_m3: float,
    speed_m_s: float,
    density_rel_std: float,
    frequency_rel_std: float,
    samples: int,
    seed: int,
    tol: float = 1e-10,
    nominal: list[Pole] | None = None,
) -> np.ndarray:
    """Poles (samples, n) for normal density and independent normal natural frequencies;
    ``nominal``: the case's own poles at that density and speed, where the caller has them
    (the samples' roots start from them)."""
    rng = np.random.default_rng(seed)
    rho = density_kg_m3 * (1 + density_rel_std * rng.standard_normal(samples))
    fac = 1 + frequency_rel_std * rng.standard_normal((samples, len(sys_.mode_ids)))
    if np.any(rho <= 0) or np.any(fac <= 0):
        raise ValueError(
            "uncertainty: a sample has a non-positive density or frequency; "
            "reduce the relative standard deviations"
        )
    # every sample's system at once (one batched g-method): K = diag(omega^2 m) of its
    # frequencies, q_D of its density; the GAF, M and C are the case's
    n = len(sys_.mode_ids)
    w = sys_.omega_rad_s[None, :] * fac
    K = np.zeros((samples, n, n))
    K[:, np.arange(n), np.arange(n)] = w**2 * np.diag(sys_.M)
    # each root continued from the case's own pole of its mode (Newton from it, the eigen-solve
    # where Newton leaves the branch)
    if nominal is None:
        nominal = solve_system(replace(sys_, q_dyn_pa=0.5 * density_kg_m3 * speed_m_s**2), tol)
    poles = solve_variants(sys_, K, 0.5 * rho * speed_m_s**2, tol, start=nominal)
    return np.array([[p.s for p in sample] for sample in poles], dtype=complex)


def first_order_std(
    derivs: pd.DataFrame,
    sys_: CaseSystem,
    density_kg_m3: float,
    density_rel_std: float,
    frequency_rel_std: float,
) -> np.ndarray:
    """Standard deviations of (Re s, Im s) per pole from the analytic derivatives."""
    out = np.zeros((len(derivs), 2))
    for j, (_, r) in enumerate(derivs.iterrows()):
        terms = [r["density_kg_m3"] * density_kg_m3 * density_rel_std]
        terms += [
            r[f"omega_{m}"] * w * frequency_rel_std
            for m, w in zip(sys_.mode_ids, sys_.omega_rad_s, strict=True)
        ]
        t = np.array(terms)
        out[j] = [np.sqrt(np.sum(t.real**2)), np.sqrt(np.sum(t.imag**2))]
    return out
