"""Flutter eigenanalysis of [s^2 M + K - q_D E(s)] u = 0 (Eq. 14) on a tabulated GAF.

g-method (Chen, AIAA J 38(9), 2000), iterative form as in the paper: about the imaginary axis
E(sigma + i omega) ~ E(i omega) + sigma E'(i omega), E' = dE/ds = -i dE/domega, so for a trial
frequency omega the damping solves the quadratic eigenproblem

    [sigma^2 M + sigma (2 i omega M - q_D E') + (K - omega^2 M - q_D E)] u = 0,

and omega is updated to Im(s) = omega + Im(sigma) until Im(sigma) vanishes. dE/domega comes from
a cubic spline of the tabulated E, extended to omega < 0 by E(-i omega) = conj(E(i omega)).

The damping-perturbation sweep (``g_sweep``, Chen's original form) solves the same quadratic
eigenproblem on a grid of omega (a loop of small eigen-solves), follows every eigenvalue branch
by eigenvector correlation and takes a root wherever Im(sigma) of a branch changes sign, refined
by Brent's method. At omega = 0 the real eigenvalues sigma are the aperiodic roots: divergence
(sigma > 0) and lag or aerodynamically damped real roots (sigma < 0), reported with their
``kind``. Resolution: a root is found when Im(sigma) of its branch changes sign between two
adjacent samples; two roots of one branch closer than one step would be missed, so the step is
``omega_max / n_omega`` (default 800 samples: dk = k_max / 800, 0.0014 on the default band).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla


class NotAKnotSpline:
    """Cubic spline with not-a-knot ends through (x, y) along axis 0, y real or complex of any
    trailing shape: scipy's ``CubicSpline(x, y, axis=0)`` for 4 or more points, the same
    tridiagonal system for the knot slopes solved by the same LAPACK call (``solve_banded``),
    evaluated by numpy (so the stability steps do not import scipy.interpolate, 0.2 s of every
    job's start-up, and scipy.optimize with it). Outside [x0, xn] the end cubics extend."""

    def __init__(self, x: np.ndarray, y: np.ndarray):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y)
        n = x.size
        if n < 4 or y.shape[0] != n or np.any(np.diff(x) <= 0):
            raise ValueError(f"spline: {n} points, y {y.shape}: give >= 4 increasing x, y (n, ...)")
        dx = np.diff(x)
        dxr = dx.reshape((n - 1,) + (1,) * (y.ndim - 1))
        slope = np.diff(y, axis=0) / dxr
        A = np.zeros((3, n))
        b = np.empty(y.shape, dtype=slope.dtype)
        A[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
        A[0, 2:] = dx[:-1]
        A[-1, :-2] = dx[1:]
        b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
        A[1, 0] = dx[1]
        A[0, 1] = d = x[2] - x[0]
        b[0] = ((dxr[0] + 2 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
        A[1, -1] = dx[-2]
        A[-1, -2] = d = x[-1] - x[-3]
        b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
        s = sla.solve_banded(
            (1, 1), A, b.reshape(n, -1), overwrite_ab=True, overwrite_b=True, check_finite=False
        ).reshape(b.shape)
        # Hermite cubic per interval, (n - 1, 4, ...): c0 t^3 + c1 t^2 + s0 t + y0, t = x - x_i
        t = (s[:-1] + s[1:] - 2 * slope) / dxr
        self.x = x
        self._inner = x[1:-1]
        self.c = np.stack([t / dxr, (slope - s[:-1]) / dxr - t, s[:-1], y[:-1]], axis=1)

    def interval(self, xq: np.ndarray):
        """(i, t): the interval of each of xq (the end ones extended) and xq - x_i."""
        i = np.searchsorted(self._inner, xq, side="right")
        return i, xq - self.x[i]

    def __call__(self, xq, nu: int = 0) -> np.ndarray:
        """The spline (nu = 0) or its first derivative (nu = 1) at xq (any shape)."""
        xq = np.asarray(xq, dtype=float)
        i, t = self.interval(xq)
        t = t.reshape(xq.shape + (1,) * (self.c.ndim - 2))
        c = self.c[i]  # one gather of the intervals' coefficients
        k = (slice(None),) * xq.ndim
        c0, c1, c2 = c[k + (0,)], c[k + (1,)], c[k + (2,)]
        if nu == 0:
            return ((c0 * t + c1) * t + c2) * t + c[k + (3,)]
        if nu == 1:
            return (3 * c0 * t + 2 * c1) * t + c2
        raise ValueError(f"spline: derivative order {nu}: give 0 or 1")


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
        w, e = _both_sides(omega, E)
        self.omega_max = float(omega[-1])
        if w.size >= 4:
            self._spline = NotAKnotSpline(w, e)
        else:  # two or three samples: scipy's own special cases (a line, a parabola)
            from scipy.interpolate import CubicSpline

            self._spline = CubicSpline(w, e, axis=0)

    def __call__(self, omega: float) -> np.ndarray:
        return self._spline(omega)

    def d_domega(self, omega: float) -> np.ndarray:
        return self._spline(omega, 1)

    def at(self, roots: np.ndarray, omega: np.ndarray):
        """(E, dE/domega) at omega (one per root of a g-method; every root on this GAF)."""
        return self(omega), self.d_domega(omega)


def _both_sides(x: np.ndarray, y: np.ndarray):
    """Samples at x >= 0 extended to -x by y(-x) = conj(y(x)), y(0) real (a real system)."""
    if x[0] == 0.0:
        xx = np.concatenate([-x[:0:-1], x])
        yy = np.concatenate([np.conj(y[:0:-1]), y])
        yy[x.size - 1] = y[0].real
    else:
        xx = np.concatenate([-x[::-1], x])
        yy = np.concatenate([np.conj(y[::-1]), y])
    return xx, yy


class GridGAF:
    """The GAFs of a grid of CFD points on one reduced-frequency grid (``E`` (G, n_k, n, n),
    ``k`` = omega L / V), and any linear combination of them read at any speed:

        E(i omega) = sum_g W_g E_g(i k),  k = omega L / V,

    each E_g the spline of :class:`TabulatedGAF` in k. A sweep's interpolation across its grid
    (a cubic spline or a line in the grid parameter) is linear in the tables, so are the
    not-a-knot spline in k and its derivative, and a spline is the same on a scaled abscissa:
    with W the interpolation's weights this is, to round-off, the TabulatedGAF of the
    interpolated table at that speed (``rescale_gaf_speed`` for another speed), for many
    systems at once (:meth:`systems`)."""

    def __init__(self, k: np.ndarray, E: np.ndarray, reference_length_m: float):
        k = np.asarray(k, dtype=float)
        E = np.asarray(E, dtype=complex)
        if E.ndim != 4 or E.shape[1] != k.size or E.shape[2] != E.shape[3] or k.size < 3:
            raise ValueError(f"grid GAF: E {E.shape} on {k.size} k: give (G, n_k, n, n), n_k >= 3")
        kk, e = _both_sides(k, np.moveaxis(E, 0, 1))  # (2 n_k - 1, G, n, n)
        self._spline = NotAKnotSpline(kk, e)
        self.k_max = float(k[-1])
        self.L = float(reference_length_m)
        self.G = E.shape[0]

    #: bytes of the intervals' coefficients gathered at once (roots in chunks of that size)
    GATHER_BYTES = 2**26

    def evaluate(self, W: np.ndarray, V: np.ndarray, omega: np.ndarray):
        """(E, dE/domega), each (R, n, n), of combination W[r] (G,) at speed V[r], omega[r]."""
        i, t = self._spline.interval(omega * self.L / V)
        n = self._spline.c.shape[-1]
        E = np.empty((i.size, n, n), dtype=complex)
        dE = np.empty_like(E)
        step = max(1, self.GATHER_BYTES // self._spline.c[0].nbytes)
        for a in range(0, i.size, step):
            r = slice(a, a + step)
            cw = np.einsum("rcgij,rg->rcij", self._spline.c[i[r]], W[r])  # (R, 4, n, n)
            tt = t[r, None, None]
            c0, c1, c2, c3 = cw[:, 0], cw[:, 1], cw[:, 2], cw[:, 3]
            E[r] = ((c0 * tt + c1) * tt + c2) * tt + c3
            dE[r] = ((3 * c0 * tt + 2 * c1) * tt + c2) * (self.L / V[r])[:, None, None]
        return E, dE

    def systems(self, W: np.ndarray, V: np.ndarray) -> SystemGAFs:
        """The GAFs of b systems: combination W (b, G) at speed V (b,)."""
        W = np.atleast_2d(np.asarray(W, dtype=float))
        V = np.broadcast_to(np.asarray(V, dtype=float), (W.shape[0],))
        if W.shape[1] != self.G:
            raise ValueError(f"grid GAF: weights {W.shape} for {self.G} grid points")
        return SystemGAFs(self, W, V.copy())


@dataclass
class SystemGAFs:
    """Per-system GAFs of a batched g-method (:func:`g_method_many`): system b reads
    ``grid`` with weights W[b] at speed V[b]; ``per_root(n)`` the view of its n roots each."""

    grid: GridGAF
    W: np.ndarray
    V: np.ndarray

    @property
    def omega_max(self) -> np.ndarray:
        return self.grid.k_max * self.V / self.grid.L

    def __len__(self) -> int:
        return self.V.size

    def per_root(self, n: int) -> SystemGAFs:
        return SystemGAFs(self.grid, np.repeat(self.W, n, axis=0), np.repeat(self.V, n))

    def at(self, roots: np.ndarray, omega: np.ndarray):
        """(E, dE/domega) of each root (rows of the per-root view) at its omega."""
        return self.grid.evaluate(self.W[roots], self.V[roots], omega)


def _mac(u: np.ndarray, v: np.ndarray) -> float:
    return float(abs(np.vdot(u, v)) ** 2 / (np.vdot(u, u).real * np.vdot(v, v).real))


def _closest_roots(sig, vec, sigma_prev, u_prev, omega) -> np.ndarray:
    """Per problem of a stack, the index of the root nearest the previous one:
    |sigma - sigma_prev| / omega + 1 - MAC with the previous eigenvector, over the finite roots
    (the g-method's branch following). ``sig`` (b, 2n), ``vec`` (b, n, 2n), ``sigma_prev`` (b,),
    ``u_prev`` (b, n), ``omega`` (b,)."""
    ok = np.isfinite(sig)
    with np.errstate(invalid="ignore"):
        mac = np.abs(np.einsum("bki,bk->bi", vec.conj(), u_prev)) ** 2 / (
            np.sum(np.abs(vec) ** 2, axis=1) * np.sum(np.abs(u_prev) ** 2, axis=1)[:, None]
        )
        score = np.abs(sig - sigma_prev[:, None]) / np.maximum(omega, 1e-12)[:, None] + (1.0 - mac)
    return np.argmin(np.where(ok, score, np.inf), axis=1)


def _follow_root(M2, M1, M0, sig0, u0, omega, max_steps: int = 8, rtol: float = 1e-13):
    """Newton's method on the eigenpair (sigma, u) of a stack of (sigma^2 M2 + sigma M1_b +
    M0_b) u = 0, from (sig0, u0) with u normalised by u0^H u = u0^H u0: one (n + 1)-square
    solve per step for all b problems, against an eigen-solve of the 2n-square companion
    matrix. Returns (sigma (b,), u (b, n), ok (b,)): ok where the step fell below ``rtol``
    of omega within ``max_steps`` and u stayed on the branch (MAC with u0 >= 0.99); the
    caller picks the others from the full eigen-solve."""
    b, n = u0.shape
    sig = np.asarray(sig0, dtype=complex).copy()
    u = np.asarray(u0, dtype=complex).copy()
    c = u.conj()
    norm = np.sum(np.abs(u) ** 2, axis=1)
    J = np.zeros((b, n + 1, n + 1), dtype=complex)
    J[:, n, :n] = c
    rhs = np.empty((b, n + 1), dtype=complex)
    step = np.full(b, np.inf)
    with np.errstate(all="ignore"):
        for _ in range(max_steps):
            sc = sig[:, None, None]
            J[:, :n, :n] = (sc * M2 + M1) * sc + M0
            J[:, :n, n] = np.einsum("bij,bj->bi", 2 * sc * M2 + M1, u)
            rhs[:, :n] = -np.einsum("bij,bj->bi", J[:, :n, :n], u)
            rhs[:, n] = norm - np.einsum("bi,bi->b", c, u)
            try:
                d = np.linalg.solve(J, rhs[..., None])[..., 0]
            except np.linalg.LinAlgError:
                return sig, u, np.zeros(b, dtype=bool)
            u += d[:, :n]
            sig += d[:, n]
            step = np.abs(d[:, n])
            if np.all(step <= rtol * np.maximum(omega, 1.0)):
                break
        mac = np.abs(np.einsum("bi,bi->b", c, u)) ** 2 / (norm * np.sum(np.abs(u) ** 2, axis=1))
        ok = np.isfinite(sig) & (step <= rtol * np.maximum(omega, 1.0)) & (mac >= 0.99)
    return sig, u, ok


def mac_matrix(U: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Modal assurance criterion of every column of U against every column of V (complex)."""
    U = np.asarray(U, dtype=complex)
    V = np.asarray(V, dtype=complex)
    num = np.abs(U.conj().T @ V) ** 2
    den = np.outer(np.sum(np.abs(U) ** 2, axis=0), np.sum(np.abs(V) ** 2, axis=0))
    return num / np.where(den > 0, den, 1.0)


def match_roots(
    s_prev: np.ndarray,
    U_prev: np.ndarray,
    s_new: np.ndarray,
    U_new: np.ndarray,
    scale: float,
) -> np.ndarray:
    """Assignment of new roots to previous ones: ``perm[i]`` is the new root of branch i.

    Cost 1 - MAC + |s_new - s_prev| / scale, minimised by ``linear_sum_assignment`` so every
    branch gets its own root (continuous, labelled root loci across any sweep).
    """
    from scipy.optimize import linear_sum_assignment

    s_prev = np.asarray(s_prev)
    s_new = np.asarray(s_new)
    cost = 1.0 - mac_matrix(U_prev, U_new) + np.abs(s_prev[:, None] - s_new[None, :]) / scale
    cost = np.where(np.isfinite(cost), cost, 1e6)
    rows, cols = linear_sum_assignment(cost)
    perm = np.full(s_prev.size, -1, dtype=int)
    perm[rows] = cols
    return perm


def quadratic_eigen(M2: np.ndarray, M1: np.ndarray, M0: np.ndarray):
    """Eigenpairs of (lambda^2 M2 + lambda M1 + M0) u = 0 by companion linearisation."""
    n = M0.shape[0]
    A = np.zeros((2 * n, 2 * n), dtype=complex)
    B = np.zeros((2 * n, 2 * n), dtype=complex)
    A[:n, n:] = B[:n, :n] = np.eye(n)
    A[n:, :n], A[n:, n:], B[n:, n:] = -M0, -M1, M2
    if not (np.isfinite(A).all() and np.isfinite(B).all()):
        raise ValueError("quadratic eigenproblem: a matrix holds NaN or inf")
    lam, vec = sla.eig(A, B, check_finite=False)
    return lam, vec[:n]


def quadratic_eigen_stack(M2: np.ndarray, M1: np.ndarray, M0: np.ndarray):
    """Eigenpairs of a stack of (lambda^2 M2 + lambda M1_b + M0_b) u = 0, M2 (n, n) invertible
    and shared, M1 and M0 (b, n, n): the companion matrices [[0, I], [-M2^-1 M0, -M2^-1 M1]]
    solved in one batched call (LAPACK's geev per matrix, no Python loop). Returns (lam (b, 2n),
    u (b, n, 2n))."""
    b, n, _ = M0.shape
    A = np.zeros((b, 2 * n, 2 * n), dtype=complex)
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -np.linalg.solve(M2, M0)
    A[:, n:, n:] = -np.linalg.solve(M2, M1)
    if not np.isfinite(A).all():
        raise ValueError("quadratic eigenproblem: a matrix holds NaN or inf")
    lam, vec = np.linalg.eig(A)
    return lam, vec[:, :n]


@dataclass
class Pole:
    s: complex
    eigenvector: np.ndarray  # normalised: largest component 1 (phase 0)
    start_mode: int
    iterations: int
    converged: bool
    kind: str = "oscillatory"  # "oscillatory", "divergence" (real s > 0), "real" (real s <= 0)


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
    gaf: TabulatedGAF | SystemGAFs,
    tol: float = 1e-10,
    max_iter: int = 60,
    C: np.ndarray | None = None,
    start: list[Pole] | None = None,
) -> list[Pole]:
    """Iterative g-method, one root per structural mode, started at s = i omega_j.

    ``gaf``: the tabulated GAF, or one system's :class:`SystemGAFs` in its per-root view
    (``per_root(n)``: a sweep's interpolated GAF at its speed).

    ``C`` is an optional structural (viscous) damping matrix: F(s) = s^2 M + s C + K - q_D E(s).
    ``start``: poles of a neighbouring point of a sweep (one per structural mode, in order);
    each root then starts from that pole and its eigenvector (continuation, so a strongly
    damped root does not jump to a neighbouring branch).

    The root followed is the eigenvalue sigma closest to the previous one, with the eigenvector
    correlation (MAC) to the previous eigenvector deciding between near-degenerate roots (the
    pitch/yaw pairs of a symmetric vehicle). That choice among all 2n eigenvalues is made at the
    first iteration; after it omega moves by Im(sigma) only, and each root is updated by
    Newton's method on its eigenpair from the previous one (``_follow_root``: an (n + 1)-square
    solve per step instead of the 2n-square companion eigen-solve: in the default Mach sweep's
    1,657 g-method solves, 1,657 eigen-solves instead of 4,889 and none fell back, the g-method
    6.7 -> 4.3 s under cProfile); a root that Newton cannot follow on its branch is picked by
    the eigen-solve again. The poles are the same to round-off (3.7e-14 rad/s over the default
    campaign's cases).
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    if np.any(np.linalg.eigvalsh(M) <= 0):
        raise ValueError("mass matrix is not positive definite: check the modal masses")
    omega_s, vec_s = structural_modes(M, K)
    n = omega_s.size
    # every root iterates at once: one batched eigen-solve per iteration for the roots not yet
    # converged (each root's iteration is independent of the others')
    omega = np.asarray(omega_s, dtype=float).copy()
    u_prev = vec_s.T.astype(complex)  # row j: root j's eigenvector
    sigma_prev = np.zeros(n, dtype=complex)
    started = np.zeros(n, dtype=bool)  # roots continued from a neighbouring point's pole
    if start is not None:
        for j in range(n):
            if start[j].s.imag > 0:
                omega[j] = float(start[j].s.imag)
                u_prev[j] = np.asarray(start[j].eigenvector, dtype=complex)
                sigma_prev[j] = complex(start[j].s.real, 0.0)
                started[j] = True
    return _g_iterate(
        M,
        K,
        C,
        np.asarray(q_dyn_pa, dtype=float),
        gaf,
        omega,
        u_prev,
        sigma_prev,
        started,
        vec_s.T,
        tol,
        max_iter,
    )


def g_method_many(
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: np.ndarray,
    gaf: TabulatedGAF | SystemGAFs,
    tol: float = 1e-10,
    max_iter: int = 60,
    C: np.ndarray | None = None,
    start: list[Pole] | list[list[Pole] | None] | None = None,
) -> list[list[Pole]]:
    """:func:`g_method` for many systems at once: stiffness matrices K (b, n, n) and dynamic
    pressures (b,), M and C shared, on one GAF (a Monte Carlo over natural frequencies and
    density) or one GAF per system (:class:`SystemGAFs`: a sweep's interpolated GAFs at their
    speeds). All b n roots iterate together, one batched Newton step (or eigen-solve) per
    iteration; each root's iteration is that of :func:`g_method` alone, so the poles are its
    poles (to round-off: a batch's Newton loop runs until its last root has converged).

    ``start``: poles of a nearby system (the nominal one of a Monte Carlo), or one such list
    (or None) per system (a sweep's previous point), matched to each system's roots by their
    structural mode (``start_mode``, whatever the frequency order of a system): each root
    starts from that pole as in :func:`g_method`'s continuation."""
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    q = np.asarray(q_dyn_pa, dtype=float)
    b, n, _ = K.shape
    if q.shape != (b,):
        raise ValueError(f"g_method_many: {q.shape} dynamic pressures for {b} systems")
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    if np.any(np.linalg.eigvalsh(M) <= 0):
        raise ValueError("mass matrix is not positive definite: check the modal masses")
    omegas, vecs = zip(*(structural_modes(M, k) for k in K), strict=True)
    omega = np.concatenate(omegas)
    v = np.concatenate([vv.T for vv in vecs])  # row b n + j: system b's root j
    u = v.astype(complex)
    sigma = np.zeros(b * n, dtype=complex)
    started = np.zeros(b * n, dtype=bool)
    if start is not None:
        # the start pole of each root: the one of its structural mode in its system's list
        per_system = len(start) == b and all(p is None or isinstance(p, list) for p in start)
        lists = start if per_system else [start] * b
        s0 = np.full((b, n), np.nan + 0j)
        u0 = np.zeros((b, n, n), dtype=complex)
        for i, poles in enumerate(lists):
            for p in poles or []:
                s0[i, p.start_mode] = p.s
                u0[i, p.start_mode] = p.eigenvector
        sys_of = np.repeat(np.arange(b), n)
        sm = np.argmax(np.abs(v), axis=1)
        s0r, u0r = s0[sys_of, sm], u0[sys_of, sm]
        started = np.isfinite(s0r) & (s0r.imag > 0)
        omega[started] = s0r[started].imag
        u[started] = u0r[started]
        sigma[started] = s0r[started].real
    if isinstance(gaf, SystemGAFs):
        if len(gaf) != b:
            raise ValueError(f"g_method_many: {len(gaf)} GAFs for {b} systems")
        gaf = gaf.per_root(n)
    poles = _g_iterate(
        M,
        np.repeat(K, n, axis=0),
        C,
        np.repeat(q, n),
        gaf,
        omega,
        u,
        sigma,
        started,
        v,
        tol,
        max_iter,
    )
    return [poles[i * n : (i + 1) * n] for i in range(b)]


def _g_iterate(M, K, C, q, gaf, omega, u_prev, sigma_prev, started, vec_s, tol, max_iter):
    """The g-method's iteration of every root at once: root r from (omega_r, sigma_r, u_r) on
    its system's K (one (n, n) for all, or row r of (R, n, n)) and dynamic pressure (a scalar or
    row r of (R,)), E and dE/domega from ``gaf.at(roots, omega)`` up to ``gaf.omega_max`` (one
    GAF for all, or row r of a per-root view); ``vec_s`` row r is the root's structural mode
    (its ``start_mode``)."""
    R = omega.size
    per_root_K = np.ndim(K) == 3
    per_root_q = np.ndim(q) == 1
    converged = np.zeros(R, dtype=bool)
    active = np.ones(R, dtype=bool)
    n_iter = np.zeros(R, dtype=int)
    for it in range(1, max_iter + 1):
        out = active & ((omega > gaf.omega_max) | (omega <= 0))
        n_iter[out] = it
        active &= ~out
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        w = omega[idx]
        E, dE = gaf.at(idx, w)
        dE = -1j * dE
        wc = w[:, None, None]
        qi = q[idx][:, None, None] if per_root_q else q
        M1 = 2j * wc * M + C - qi * dE
        M0 = (K[idx] if per_root_K else K) - wc**2 * M + 1j * wc * C - qi * E
        # the first iteration picks each root among all 2n (and a root Newton cannot follow is
        # picked again the same way); after it, omega moves by Im(sigma) only and Newton's
        # method follows the root from its previous (sigma, u). A root continued from a
        # neighbouring point's pole (``start``) is followed by Newton from that pole at once,
        # picked by the eigen-solve only where Newton does not stay on its branch
        if it == 1 and not started[idx].any():
            sig_i, u_i, ok = sigma_prev[idx], u_prev[idx], np.zeros(idx.size, dtype=bool)
        else:
            sig_i, u_i, ok = _follow_root(M, M1, M0, sigma_prev[idx], u_prev[idx], w)
            if it == 1:
                ok &= started[idx]
        if not ok.all():
            bad = np.flatnonzero(~ok)
            sig, vec = quadratic_eigen_stack(M, M1[bad], M0[bad])
            i = _closest_roots(sig, vec, sigma_prev[idx[bad]], u_prev[idx[bad]], w[bad])
            rows = np.arange(bad.size)
            sig_i[bad] = sig[rows, i]
            u_i[bad] = vec[rows, :, i]
        sigma_prev[idx] = sig_i.real  # the real part carries to the next omega
        u_prev[idx] = u_i
        omega[idx] = w + sig_i.imag
        n_iter[idx] = it
        done = np.abs(sig_i.imag) <= tol * np.maximum(w, 1.0)
        converged[idx[done]] = True
        active[idx[done]] = False
    return [
        Pole(
            complex(sigma_prev[r].real, omega[r]),
            normalise_eigenvector(u_prev[r]),
            int(np.argmax(np.abs(vec_s[r]))),
            int(n_iter[r]),
            bool(converged[r]),
        )
        for r in range(R)
    ]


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


def _dominant_structural_mode(u: np.ndarray, vec_s: np.ndarray, M: np.ndarray) -> int:
    """Index of the structural mode with the largest modal participation in u."""
    return int(np.argmax(np.abs(vec_s.T @ M @ u)))


def _sigma_problem(M, C, K, q_dyn_pa, gaf, omega):
    E = gaf(omega)
    dE = -1j * gaf.d_domega(omega)
    return quadratic_eigen(
        M.astype(complex),
        2j * omega * M + C - q_dyn_pa * dE,
        K - omega**2 * M + 1j * omega * C - q_dyn_pa * E,
    )


def _sigma_branches(M, C, K, q_dyn_pa, gaf, omegas, scale):
    """The sweep's branches: sigma (n_omega, 2n) and eigenvectors of the damping-perturbation
    problem at every omega, each root followed from one omega to the next by its prediction."""
    sig_prev, U_prev = _sigma_problem(M, C, K, q_dyn_pa, gaf, omegas[0])
    branches_s = [sig_prev]
    branches_u = [U_prev]
    for w_last, w in zip(omegas[:-1], omegas[1:], strict=True):
        sig, U = _sigma_problem(M, C, K, q_dyn_pa, gaf, w)
        # a root s = sigma + i omega stays put while omega moves: predict sigma - i d omega
        perm = match_roots(sig_prev - 1j * (w - w_last), U_prev, sig, U, scale)
        sig, U = sig[perm], U[:, perm]
        branches_s.append(sig)
        branches_u.append(U)
        sig_prev, U_prev = sig, U
    return np.array(branches_s), branches_u


def _refined_crossing(M, C, K, q_dyn_pa, gaf, w_lo, w_hi, s_ref, u_ref, scale, vec_s) -> Pole:
    """The root whose Im sigma changes sign between ``w_lo`` and ``w_hi``, refined by Brent's
    method on the branch that matches (``s_ref``, ``u_ref``): s = Re sigma + i omega."""
    from scipy.optimize import brentq

    count = [0]

    def pick(w):
        count[0] += 1
        sig, U = _sigma_problem(M, C, K, q_dyn_pa, gaf, w)
        i = match_roots(np.array([s_ref]), u_ref[:, None], sig, U, scale)[0]
        return sig[i], U[:, i]

    w_root = brentq(lambda w: pick(w)[0].imag, w_lo, w_hi, xtol=1e-13 * scale, rtol=1e-13)
    sig, u = pick(w_root)
    return Pole(
        complex(sig.real, w_root + sig.imag),
        normalise_eigenvector(u),
        _dominant_structural_mode(u, vec_s, M),
        count[0],
        True,
    )


def g_sweep(
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: float,
    gaf: TabulatedGAF,
    n_omega: int = 800,
    C: np.ndarray | None = None,
    omega_max: float | None = None,
    real_roots: bool = True,
) -> list[Pole]:
    """g-method by the damping-perturbation sweep over omega (Chen 2000).

    Parameters
    ----------
    M, K : (n, n) mass and stiffness.
    q_dyn_pa : dynamic pressure q_D.
    gaf : tabulated E(i omega) with its spline derivative.
    n_omega : samples of the sweep over (0, omega_max]; the resolution is omega_max / n_omega.
    C : optional viscous damping.
    omega_max : top of the sweep (default the top of the tabulated band).
    real_roots : also report the real (aperiodic) roots from the omega = 0 problem.

    Returns
    -------
    list of Pole
        Oscillatory roots (Im s > 0) sorted by frequency, then the real roots (``kind``
        "divergence" for s > 0, "real" otherwise). Every oscillatory root satisfies the
        g-method equations to Brent's tolerance; ``iterations`` is the number of evaluations
        of the refinement.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    if np.any(np.linalg.eigvalsh(M) <= 0):
        raise ValueError("mass matrix is not positive definite: check the modal masses")
    omega_s, vec_s = structural_modes(M, K)
    w_top = gaf.omega_max if omega_max is None else min(float(omega_max), gaf.omega_max)
    omegas = np.linspace(0.0, w_top, int(n_omega) + 1)[1:]
    scale = max(float(np.max(omega_s)), w_top)
    S, branches_u = _sigma_branches(M, C, K, q_dyn_pa, gaf, omegas, scale)
    poles: list[Pole] = []
    for b in range(S.shape[1]):
        im = S[:, b].imag
        for j in np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0):
            # a true crossing: Im sigma moves by about -d omega per step near a root
            if abs(im[j] - im[j + 1]) > 3 * (omegas[j + 1] - omegas[j]) + 1e-12 * scale:
                continue
            poles.append(
                _refined_crossing(
                    M,
                    C,
                    K,
                    q_dyn_pa,
                    gaf,
                    omegas[j],
                    omegas[j + 1],
                    S[j, b],
                    branches_u[j][:, b],
                    scale,
                    vec_s,
                )
            )
    poles.sort(key=lambda p: p.s.imag)
    if real_roots:
        poles.extend(real_roots_at_zero(M, K, q_dyn_pa, gaf, C))
    return poles


def real_roots_at_zero(
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: float,
    gaf: TabulatedGAF,
    C: np.ndarray | None = None,
    rtol: float = 1e-8,
) -> list[Pole]:
    """Real (aperiodic) roots of the g-method at omega = 0.

    [sigma^2 M + sigma (C - q_D E'(0)) + K - q_D E(0)] u = 0 with real matrices; the real
    eigenvalues are divergence roots (sigma > 0) or real damped roots (sigma <= 0: lag roots of
    the aerodynamics and over-damped motions).
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    omega_s, vec_s = structural_modes(M, K)
    E0 = gaf(0.0).real
    dE0 = (-1j * gaf.d_domega(0.0)).real
    sig, U = quadratic_eigen(M.astype(complex), C - q_dyn_pa * dE0, K - q_dyn_pa * E0)
    out = []
    for i in np.flatnonzero(np.isfinite(sig)):
        if abs(sig[i].imag) <= rtol * max(abs(sig[i]), float(np.max(omega_s)) * 1e-6):
            u = U[:, i]
            kind = "divergence" if sig[i].real > 0 else "real"
            out.append(
                Pole(
                    complex(sig[i].real, 0.0),
                    normalise_eigenvector(u),
                    _dominant_structural_mode(u, vec_s, M),
                    0,
                    True,
                    kind,
                )
            )
    return sorted(out, key=lambda p: -p.s.real)
