"""p-k and k (V-g) flutter methods on a tabulated GAF, for comparison with the g-method.

p-k (Hassig; the PK form of the Nastran user guide): for each structural mode iterate on the
reduced frequency, with the GAF split elementwise into real and imaginary parts at the current
frequency omega,

    [p^2 M + p (C - q_D E_I(omega) / omega) + (K - q_D E_R(omega))] u = 0,

and omega <- Im(p) of the root that continues the mode, until it stops moving. The damping off
the axis is approximate; at zero damping p-k, k and g coincide.

k (V-g): harmonic motion with an artificial structural damping g, at a fixed density rho and a
reduced frequency k = omega L / V,

    [-omega^2 M + (1 + i g) K - (rho / 2) V^2 E(i k)] u = 0
    <=>  K^-1 [M + (rho / 2) (L / k)^2 E(i k)] u = lambda u,  lambda = (1 + i g) / omega^2,

so omega = 1 / sqrt(Re lambda), g = Im lambda / Re lambda, V = omega L / k. Flutter where g of a
branch crosses zero (from negative to positive while V increases).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from scripts.stability.flutter import (
    Pole,
    TabulatedGAF,
    mac_matrix,
    match_roots,
    normalise_eigenvector,
    quadratic_eigen,
    structural_modes,
)


def pk_method(
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: float,
    gaf: TabulatedGAF,
    tol: float = 1e-10,
    max_iter: int = 100,
    C: np.ndarray | None = None,
    start: list[Pole] | None = None,
) -> list[Pole]:
    """p-k roots, one per structural mode, started at the natural frequencies (or at the
    poles ``start`` of a neighbouring sweep point: continuation).

    Parameters
    ----------
    M, K : (n, n) mass and stiffness; C optional viscous damping.
    q_dyn_pa : dynamic pressure.
    gaf : tabulated E(i omega) (the frequency argument is dimensional omega, as for g_method).
    tol : relative convergence of omega.

    Returns
    -------
    list of Pole (``converged`` False when the root left the band or did not settle).
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    if np.any(np.linalg.eigvalsh(M) <= 0):
        raise ValueError("mass matrix is not positive definite: check the modal masses")
    omega_s, vec_s = structural_modes(M, K)
    poles = []
    for j, w0 in enumerate(omega_s):
        omega = float(w0)
        s_prev = np.array([1j * omega])
        u_prev = vec_s[:, j].astype(complex)[:, None]
        if start is not None and start[j].s.imag > 0:
            omega = float(start[j].s.imag)
            s_prev = np.array([start[j].s])
            u_prev = np.asarray(start[j].eigenvector, dtype=complex)[:, None]
        converged = False
        n_iter = 0
        s = 1j * omega
        for n_iter in range(1, max_iter + 1):  # noqa: B007
            if not 0 < omega <= gaf.omega_max:
                break
            E = gaf(omega)
            lam, U = quadratic_eigen(
                M.astype(complex), C - q_dyn_pa * E.imag / omega, K - q_dyn_pa * E.real
            )
            up = np.flatnonzero(np.isfinite(lam) & (lam.imag > 0))
            if up.size == 0:
                break
            i = up[match_roots(s_prev, u_prev, lam[up], U[:, up], max(omega_s[-1], 1e-12))[0]]
            s, u = lam[i], U[:, i]
            s_prev, u_prev = np.array([s]), u[:, None]
            if abs(s.imag - omega) <= tol * max(omega, 1e-12):
                converged = True
                omega = s.imag
                break
            omega = float(s.imag)
        poles.append(Pole(complex(s), normalise_eigenvector(u_prev[:, 0]), j, n_iter, converged))
    return poles


@dataclass
class VgResult:
    """k-method branches on a reduced-frequency grid (descending k = increasing speed)."""

    k: np.ndarray  # (n_k,)
    speed: np.ndarray  # (n_k, n) V = omega L / k
    omega: np.ndarray  # (n_k, n)
    g: np.ndarray  # (n_k, n) required structural damping
    vectors: np.ndarray  # (n_k, n, n) eigenvector columns per branch


def k_method(
    M: np.ndarray,
    K: np.ndarray,
    density: float,
    reference_length: float,
    E_of_k,
    k_grid: np.ndarray,
) -> VgResult:
    """V-g branches of the k-method, tracked over k by eigenvector correlation.

    ``E_of_k(k)`` returns E(i k) (n, n); ``k_grid`` is swept from its largest value down.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    Kinv = np.linalg.inv(K)
    ks = np.sort(np.asarray(k_grid, dtype=float))[::-1]
    ks = ks[ks > 0]
    n = M.shape[0]
    out_l, out_u = [], []
    lam_prev = U_prev = None
    for k in ks:
        A = Kinv @ (M + 0.5 * density * (reference_length / k) ** 2 * E_of_k(k))
        lam, U = sla.eig(A)
        if lam_prev is not None:
            perm = match_roots(lam_prev, U_prev, lam, U, float(np.max(np.abs(lam_prev))))
            lam, U = lam[perm], U[:, perm]
        else:
            order = np.argsort(-lam.real)  # lowest frequency first
            lam, U = lam[order], U[:, order]
        out_l.append(lam)
        out_u.append(U)
        lam_prev, U_prev = lam, U
    lam = np.array(out_l)
    omega = 1.0 / np.sqrt(np.where(lam.real > 0, lam.real, np.nan))
    g = lam.imag / lam.real
    speed = omega * reference_length / ks[:, None]
    vec = np.array(out_u).reshape(ks.size, n, n)
    return VgResult(ks, speed, omega, g, vec)


def k_method_flutter(
    M, K, density, reference_length, E_of_k, k_grid
) -> tuple[float, float, float, int] | None:
    """First zero crossing of g (negative to positive with speed): (V, omega, k, branch).

    The crossing is refined by Brent's method on k; None when no branch crosses.
    """
    from scipy.optimize import brentq

    res = k_method(M, K, density, reference_length, E_of_k, k_grid)
    Kinv = np.linalg.inv(np.asarray(K, dtype=float))
    best = None
    for b in range(res.g.shape[1]):
        g = res.g[:, b]
        for j in np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0)):
            u_ref = res.vectors[j][:, b][:, None]

            def branch(k, u_ref=u_ref):
                A = Kinv @ (M + 0.5 * density * (reference_length / k) ** 2 * E_of_k(k))
                lam, U = sla.eig(A)
                i = int(np.argmax(mac_matrix(u_ref, U)[0]))
                return lam[i]

            kf = brentq(lambda k, f=branch: f(k).imag, res.k[j + 1], res.k[j], xtol=1e-13)
            lam = branch(kf)
            w = 1.0 / np.sqrt(lam.real)
            V = w * reference_length / kf
            if best is None or V < best[0]:
                best = (float(V), float(w), float(kf), int(b))
            break
    return best
