"""The Hodges & Pierce typical section with exact Theodorsen aerodynamics (verification case).

Pitch-plunge section (Hodges & Pierce, *Introduction to Structural Dynamics and Aeroelasticity*,
ch. 5): plunge h (down), pitch theta (nose up) about the elastic axis at b a behind mid-chord,
centre of mass at b e, so x_theta = e - a; mass ratio mu = m / (pi rho b^2), radius of gyration
r^2 = I_theta / (m b^2), frequency ratio sigma = omega_h / omega_theta.

Cast in the project's form F(s) = s^2 M + K - q_D E(s) with the coordinates (h / b, theta), the
time scaled by omega_theta (s is s / omega_theta), the speed V = U / (b omega_theta), the
reference length b (L = 1, so k = omega b / U = Im(s) / V and p = s / V), and

    M = [[1, x_theta], [x_theta, r^2]],   K = [[sigma^2, 0], [0, r^2]],   q_D = V^2 / mu

(generalized forces per m b omega_theta^2 and m b^2 omega_theta^2; q_D is (1/2) rho_eq V^2
with rho_eq = 2 / mu). From Theodorsen's lift L (up) and moment about the elastic axis,
with the circulatory factor C:

    E11 = -(p^2 + 2 C p)
    E12 = -(p - a p^2 + 2 C (1 + (1/2 - a) p))
    E21 = a p^2 + 2 (a + 1/2) C p
    E22 = -(1/2 - a) p - (1/8 + a^2) p^2 + 2 (a + 1/2) C (1 + (1/2 - a) p)

On the axis p = i k and C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k)); off the axis the exact
continuation is C(p) = K1(p) / (K0(p) + K1(p)) (the p-method reference). Flutter of the
reference section (a = -1/5, e = -1/10, mu = 20, r^2 = 6/25, sigma = 2/5): V_F = 2.18391,
omega_F / omega_theta = 0.64898 (METHOD.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.special as sp

from scripts.common.artefacts import GAF
from scripts.stability.flutter import quadratic_eigen

FLUTTER_SPEED = 2.18391
FLUTTER_FREQUENCY = 0.64898


def theodorsen(k: np.ndarray) -> np.ndarray:
    """Theodorsen's function C(k) for real k >= 0 (C(0) = 1), vectorised."""
    k = np.atleast_1d(np.asarray(k, dtype=float))
    out = np.ones(k.shape, dtype=complex)
    pos = k > 0
    h1 = sp.hankel2(1, k[pos])
    h0 = sp.hankel2(0, k[pos])
    out[pos] = h1 / (h1 + 1j * h0)
    return out


def theodorsen_p(p: np.ndarray) -> np.ndarray:
    """Analytic continuation C(p) = K1(p) / (K0(p) + K1(p)) for complex p (Re p > -|Im p|)."""
    p = np.asarray(p, dtype=complex)
    k1 = sp.kv(1, p)
    return k1 / (sp.kv(0, p) + k1)


@dataclass(frozen=True)
class TypicalSection:
    """Nondimensional pitch-plunge section (defaults: the Hodges & Pierce reference case)."""

    a: float = -0.2
    e: float = -0.1
    mu: float = 20.0
    r2: float = 6.0 / 25.0
    sigma: float = 0.4

    mode_ids = ("plunge", "pitch")

    @property
    def x_theta(self) -> float:
        return self.e - self.a

    @property
    def M(self) -> np.ndarray:
        return np.array([[1.0, self.x_theta], [self.x_theta, self.r2]])

    @property
    def K(self) -> np.ndarray:
        return np.diag([self.sigma**2, self.r2])

    @property
    def density(self) -> float:
        """Equivalent density of q_D = (1/2) rho V^2: 2 / mu."""
        return 2.0 / self.mu

    def q_dyn(self, V: float) -> float:
        return V**2 / self.mu

    def E_of_p(self, p: np.ndarray, C: np.ndarray) -> np.ndarray:
        """E(p) (..., 2, 2) for reduced Laplace variables p and circulatory factors C."""
        a = self.a
        p = np.asarray(p, dtype=complex)
        C = np.asarray(C, dtype=complex)
        circ = 1.0 + (0.5 - a) * p
        E = np.empty(p.shape + (2, 2), dtype=complex)
        E[..., 0, 0] = -(p**2 + 2 * C * p)
        E[..., 0, 1] = -(p - a * p**2 + 2 * C * circ)
        E[..., 1, 0] = a * p**2 + 2 * (a + 0.5) * C * p
        E[..., 1, 1] = -(0.5 - a) * p - (0.125 + a**2) * p**2 + 2 * (a + 0.5) * C * circ
        return E

    def E_of_k(self, k: np.ndarray) -> np.ndarray:
        """E(i k) with the exact Theodorsen function."""
        k = np.asarray(k, dtype=float)
        return self.E_of_p(1j * k, theodorsen(k).reshape(k.shape))

    def gaf(self, k_max: float = 3.0, n_k: int = 601) -> GAF:
        """Exact E(i k) tabulated on a uniform k grid, as the project's GAF at V = 1, L = 1.

        Read it at another speed with ``case_system.rescale_gaf_speed`` (omega = k V).
        """
        k = np.linspace(0.0, k_max, n_k)
        return GAF(
            np.asarray(self.mode_ids),
            k,
            self.E_of_k(k),
            1.0,
            1.0,
            {"mach": 0.0, "alpha_deg": 0.0, "speed_m_s": 1.0},
            ("theodorsen", "exact"),
            float(k_max),
        )

    def exact_poles(self, V: float, s0: np.ndarray | None = None, tol: float = 1e-13):
        """Exact roots s (per omega_theta) of det[s^2 M + K - q_D E(s / V)] = 0 near s0.

        Newton on the smallest eigenvalue of F(s) (C(p) from the modified Bessel functions),
        started from the structural poles; returns the roots with Im s > 0.
        """
        q = self.q_dyn(V)
        if s0 is None:
            lam, _ = quadratic_eigen(self.M.astype(complex), np.zeros((2, 2)), self.K)
            s0 = np.sort(lam[lam.imag > 0])
        out = []
        for s in np.asarray(s0, dtype=complex):
            for _ in range(100):
                f = self._det(s, V, q)
                h = 1e-7 * max(abs(s), 1.0)
                df = (self._det(s + h, V, q) - self._det(s - h, V, q)) / (2 * h)
                ds = f / df
                s = s - ds
                if abs(ds) < tol * max(abs(s), 1.0):
                    break
            out.append(s)
        return np.array(out)

    def _det(self, s, V, q):
        p = s / V
        F = s**2 * self.M + self.K - q * self.E_of_p(p, theodorsen_p(p))
        return np.linalg.det(F)


# ------------------------------------------------------------------ flutter by every method
METHODS = ("g", "g-sweep", "pk", "k", "rfa-roger", "rfa-aaa")


def flutter_point(
    method: str,
    section: TypicalSection | None = None,
    k_max: float = 3.0,
    n_k: int = 601,
    speeds: np.ndarray | None = None,
) -> tuple[float, float]:
    """Flutter speed V_F = U / (b omega_theta) and frequency omega_F / omega_theta by ``method``.

    The GAF is the exact Theodorsen E(i k) tabulated on ``n_k`` points of [0, k_max]; the speed
    sweep (default 0.8 .. 3.2 in steps of 0.1) brackets the first zero-damping crossing, then
    Brent's method refines it (the k-method sweeps k and reads V from its eigenvalues).
    """
    from scripts.flutter.flutter_margin import first_crossing, tracked_sweep
    from scripts.flutter.rfa import fit_aaa, fit_roger, state_space
    from scripts.stability.case_system import rescale_gaf_speed
    from scripts.stability.flutter import (
        Pole,
        TabulatedGAF,
        g_method,
        g_sweep,
        normalise_eigenvector,
    )
    from scripts.stability.pk import k_method_flutter, pk_method

    ts = section or TypicalSection()
    gaf = ts.gaf(k_max, n_k)
    V = np.arange(0.8, 3.2001, 0.1) if speeds is None else np.asarray(speeds, dtype=float)
    if method == "k":
        tk = TabulatedGAF(gaf.k, gaf.E)
        res = k_method_flutter(ts.M, ts.K, ts.density, 1.0, tk, np.linspace(0.02, k_max, 300))
        if res is None:
            raise RuntimeError("k-method: no flutter crossing in the k range")
        return res[0], res[1]
    if method.startswith("rfa"):
        fit = (fit_roger if method == "rfa-roger" else fit_aaa)(gaf.k, gaf.E, 1.0, 1.0)

        def solve(v, start):
            lam, vec = state_space(fit, ts.M, ts.K, ts.q_dyn(v), v).poles()
            up = np.flatnonzero(lam.imag > 1e-6)
            up = up[np.argsort(lam[up].imag)][-2:]
            return [
                Pole(complex(lam[i]), normalise_eigenvector(vec[:, i]), j, 0, True)
                for j, i in enumerate(up)
            ]
    else:

        def solve(v, start):
            g = rescale_gaf_speed(gaf, v)
            tab = TabulatedGAF(g.omega_rad_s, g.E)
            q = ts.q_dyn(v)
            if method == "g":
                return g_method(ts.M, ts.K, q, tab, start=start)
            if method == "pk":
                return pk_method(ts.M, ts.K, q, tab, start=start)
            if method == "g-sweep":
                osc = g_sweep(ts.M, ts.K, q, tab, n_omega=400, real_roots=False)
                if len(osc) != 2:
                    raise RuntimeError(f"g-sweep found {len(osc)} oscillatory roots at V = {v}")
                return osc
            raise ValueError(f"unknown method {method!r}; use one of {METHODS}")

    sweep = tracked_sweep(V, solve, list(ts.mode_ids))
    cr = first_crossing(sweep, solve)
    if cr is None:
        raise RuntimeError(f"{method}: no flutter crossing for V in [{V[0]}, {V[-1]}]")
    return cr.x, cr.s.imag
