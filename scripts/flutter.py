"""Flutter eigenanalysis of [s^2 M + K - q_D E(s)] u = 0 (Eq. 14) on a tabulated GAF.

g-method (Chen, AIAA J 38(9), 2000), iterative form as in the paper: about the imaginary axis
E(sigma + i omega) ~ E(i omega) + sigma E'(i omega), E' = dE/ds = -i dE/domega, so for a trial
frequency omega the damping solves the quadratic eigenproblem

    [sigma^2 M + sigma (2 i omega M - q_D E') + (K - omega^2 M - q_D E)] u = 0,

and omega is updated to Im(s) = omega + Im(sigma) until Im(sigma) vanishes. dE/domega comes from
a cubic spline of the tabulated E, extended to omega < 0 by E(-i omega) = conj(E(i omega)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.interpolate import CubicSpline


class TabulatedGAF:
    """Smooth interpolant of E(i omega) and dE/domega from samples at omega >= 0."""

    def __init__(self, omega_rad_s: np.ndarray, E: np.ndarray):
        omega = np.asarray(omega_rad_s, dtype=float)
        E = np.asarray(E, dtype=complex)
        if E.ndim != 3 or E.shape[0] != omega.size or E.shape[1] != E.shape[2]:
            raise ValueError(
                f"GAF E has shape {E.shape} for {omega.size} frequencies: give (n_omega, n, n)"
            )
        if not np.all(np.isfinite(E)):
            raise ValueError("GAF E contains NaN or inf: rerun the identification")
        if np.any(np.diff(omega) <= 0):
            raise ValueError("GAF omega grid is not strictly increasing: sort it")
        if omega[0] == 0.0:
            w = np.concatenate([-omega[:0:-1], omega])
            e = np.concatenate([np.conj(E[:0:-1]), E])
            e[omega.size - 1] = E[0].real  # E(0) is real for a real system
        else:
            w = np.concatenate([-omega[::-1], omega])
            e = np.concatenate([np.conj(E[::-1]), E])
        self.omega_max = float(omega[-1])
        self._spline = CubicSpline(w, e, axis=0)

    def __call__(self, omega: float) -> np.ndarray:
        return self._spline(omega)

    def d_domega(self, omega: float) -> np.ndarray:
        return self._spline(omega, 1)


def _mac(u: np.ndarray, v: np.ndarray) -> float:
    return float(abs(np.vdot(u, v)) ** 2 / (np.vdot(u, u).real * np.vdot(v, v).real))


def quadratic_eigen(M2: np.ndarray, M1: np.ndarray, M0: np.ndarray):
    """Eigenpairs of (lambda^2 M2 + lambda M1 + M0) u = 0 by companion linearisation."""
    n = M0.shape[0]
    Z, eye = np.zeros((n, n), dtype=complex), np.eye(n, dtype=complex)
    A = np.block([[Z, eye], [-M0, -M1]])
    B = np.block([[eye, Z], [Z, M2]])
    lam, vec = sla.eig(A, B)
    return lam, vec[:n]


@dataclass
class Pole:
    s: complex
    eigenvector: np.ndarray  # normalised: largest component 1 (phase 0)
    start_mode: int
    iterations: int
    converged: bool


def structural_modes(M: np.ndarray, K: np.ndarray):
    """Natural circular frequencies and mode vectors of (K - omega^2 M) u = 0.

    In modal coordinates (M, K diagonal) the vectors are the unit vectors, also for degenerate
    pairs, so every root keeps the identity (plane) of its structural mode.
    """
    if np.allclose(M, np.diag(np.diag(M))) and np.allclose(K, np.diag(np.diag(K))):
        lam = np.diag(K) / np.diag(M)
        order = np.argsort(lam, kind="stable")
        return np.sqrt(lam[order]), np.eye(M.shape[0])[:, order]
    lam, vec = sla.eigh(K, M)
    return np.sqrt(lam), vec


def normalise_eigenvector(u: np.ndarray) -> np.ndarray:
    """Scale so the largest-magnitude component is 1 with phase 0 (the paper's Table 2)."""
    j = int(np.argmax(np.abs(u)))
    return u / u[j]


def g_method(
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: float,
    gaf: TabulatedGAF,
    tol: float = 1e-10,
    max_iter: int = 60,
    C: np.ndarray | None = None,
) -> list[Pole]:
    """Iterative g-method, one root per structural mode, started at s = i omega_j.

    ``C`` is an optional structural (viscous) damping matrix: F(s) = s^2 M + s C + K - q_D E(s).

    The root followed is the eigenvalue sigma closest to the previous one, with the eigenvector
    correlation (MAC) to the previous eigenvector deciding between near-degenerate roots (the
    pitch/yaw pairs of a symmetric vehicle).
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    if np.any(np.linalg.eigvalsh(M) <= 0):
        raise ValueError("mass matrix is not positive definite: check the modal masses")
    omega_s, vec_s = structural_modes(M, K)
    poles: list[Pole] = []
    for j, omega_j in enumerate(omega_s):
        omega = float(omega_j)
        u_prev = vec_s[:, j].astype(complex)
        sigma_prev = 0.0 + 0.0j
        converged = False
        n_iter = 0
        for n_iter in range(1, max_iter + 1):  # noqa: B007 (count kept after the loop)
            if omega > gaf.omega_max or omega <= 0:
                break
            E = gaf(omega)
            dE = -1j * gaf.d_domega(omega)
            sig, vec = quadratic_eigen(
                M.astype(complex),
                2j * omega * M + C - q_dyn_pa * dE,
                K - omega**2 * M + 1j * omega * C - q_dyn_pa * E,
            )
            ok = np.isfinite(sig)
            score = np.full(sig.shape, np.inf)
            for i in np.flatnonzero(ok):
                score[i] = abs(sig[i] - sigma_prev) / max(omega, 1e-12) + (
                    1.0 - _mac(vec[:, i], u_prev)
                )
            i = int(np.argmin(score))
            sigma_prev = sig[i] - 1j * sig[i].imag  # the real part carries to the next omega
            u_prev = vec[:, i]
            omega_new = omega + sig[i].imag
            if abs(sig[i].imag) <= tol * max(omega, 1.0):
                omega = omega_new
                converged = True
                break
            omega = omega_new
        s = complex(sigma_prev.real, omega)
        poles.append(
            Pole(
                s,
                normalise_eigenvector(u_prev),
                int(np.argmax(np.abs(vec_s[:, j]))),
                n_iter,
                converged,
            )
        )
    return poles


def exact_quadratic_poles(
    M: np.ndarray, K: np.ndarray, q_dyn_pa: float, A0: np.ndarray, A1: np.ndarray, A2: np.ndarray
) -> list[Pole]:
    """Poles of [s^2 (M - q_D A2) - s q_D A1 + K - q_D A0] u = 0 (E exactly quadratic in s).

    One pole per structural mode: the oscillatory roots (Im s > 0) assigned to the structural
    modes by eigenvector correlation.
    """
    from scipy.optimize import linear_sum_assignment

    lam, vec = quadratic_eigen(M - q_dyn_pa * A2, -q_dyn_pa * A1, K - q_dyn_pa * A0)
    up = np.flatnonzero(lam.imag > 0)
    omega_s, vec_s = structural_modes(M, K)
    cost = np.array(
        [
            [
                1.0 - _mac(vec[:, i], vec_s[:, j]) + abs(lam[i].imag - omega_s[j]) / omega_s[-1]
                for i in up
            ]
            for j in range(omega_s.size)
        ]
    )
    rows, cols = linear_sum_assignment(cost)
    return [
        Pole(
            complex(lam[up[c]]),
            normalise_eigenvector(vec[:, up[c]]),
            int(np.argmax(np.abs(vec_s[:, r]))),
            0,
            True,
        )
        for r, c in zip(rows, cols, strict=True)
    ]
