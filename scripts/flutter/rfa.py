"""Rational function approximation (RFA) of a tabulated GAF and its state-space model.

In the reduced Laplace variable p = s L / V (p = i k on the axis),

    E(p) ~ A0 + A1 p + A2 p^2 + sum_j A_(j+3) p / (p + b_j)        (Roger)

with real (n, n) coefficient matrices, fitted per entry by linear least squares on the real and
imaginary parts of the tabulated E(i k), A0 fixed to E(0) when the grid starts at k = 0. The lags
b_j > 0 are given by the user or found automatically inside the k range: by variable projection
(nonlinear least squares on log b_j of the residual of the linear fit, ``family="roger"``), or
by the AAA algorithm (``scipy.interpolate.AAA``, ``family="aaa"``) on a scalar combination of the
entries fed with the conjugate data at -k, keeping its stable, real poles inside the band
(right-half-plane and complex poles are rejected and listed) and then the same least squares.

State space (dimensional s, lag poles -b_j V / L): with x = q, v = dq/dt and the aerodynamic
states x_j = s / (s + beta_j) q (beta_j = b_j V / L),

    dx/dt = v
    (M - q_D (L/V)^2 A2) dv/dt = -(K - q_D A0) x - (C - q_D (L/V) A1) v + q_D sum_j A_(j+3) x_j + f
    dx_j/dt = v - beta_j x_j

i.e. dX/dt = A X + B f, q = C X + D f with f the external generalized force (D = 0).
"""

from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass
class RationalGAF:
    """Roger-form rational approximation of E in p = s L / V."""

    family: str
    lags: np.ndarray  # (n_lag,) b_j > 0 in p units (lag poles p = -b_j)
    A: np.ndarray  # (3 + n_lag, n, n) real: A0, A1, A2, A_lag...
    reference_length_m: float
    speed_m_s: float
    k: np.ndarray  # fitted grid
    error_entry: np.ndarray  # (n, n) max |dE_ij| / max |E_ij|
    error_global: np.ndarray  # (n, n) max |dE_ij| / max |E|
    rejected_poles: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))

    def __call__(self, p: np.ndarray) -> np.ndarray:
        """E(p) of the fit, (..., n, n)."""
        p = np.asarray(p, dtype=complex)
        return np.einsum("...t,tij->...ij", _basis(p, self.lags), self.A)

    def lag_poles_rad_s(self, speed_m_s: float | None = None) -> np.ndarray:
        V = self.speed_m_s if speed_m_s is None else speed_m_s
        return -self.lags * V / self.reference_length_m


def _basis(p: np.ndarray, lags: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=complex)[..., None]
    b = np.asarray(lags, dtype=float)
    return np.concatenate(
        [np.ones_like(p), p, p**2, p / (p + b)] if b.size else [np.ones_like(p), p, p**2],
        axis=-1,
    )


def _linear_fit(k, E, lags, fix_A0):
    """Least-squares coefficients (3 + n_lag, n, n) and the residual (n_k, n, n)."""
    n_k, n, _ = E.shape
    Phi = _basis(1j * k, lags)  # (n_k, t)
    Y = E.reshape(n_k, n * n)
    if fix_A0:
        A0 = E[0].real.reshape(1, n * n)
        Y = Y - Phi[:, :1] * A0
        Phi_f = Phi[:, 1:]
    else:
        Phi_f = Phi
    R = np.concatenate([Phi_f.real, Phi_f.imag])
    rhs = np.concatenate([Y.real, Y.imag])
    coef, *_ = np.linalg.lstsq(R, rhs, rcond=None)
    if fix_A0:
        coef = np.concatenate([A0, coef])
    A = coef.reshape(-1, n, n)
    res = np.einsum("kt,tij->kij", Phi, A) - E
    return A, res


def _errors(E, res):
    scale_e = np.abs(E).max(axis=0)
    err_e = np.abs(res).max(axis=0) / np.where(scale_e > 0, scale_e, 1.0)
    err_g = np.abs(res).max(axis=0) / np.abs(E).max()
    return err_e, err_g


def _check(k, E):
    k = np.asarray(k, dtype=float)
    E = np.asarray(E, dtype=complex)
    if E.ndim != 3 or E.shape[0] != k.size or E.shape[1] != E.shape[2]:
        raise ValueError(f"GAF E has shape {E.shape} for {k.size} reduced frequencies")
    if not np.all(np.isfinite(E)):
        raise ValueError("GAF E contains NaN or inf: cannot fit a rational approximation")
    if np.any(np.diff(k) <= 0):
        raise ValueError("GAF k grid is not strictly increasing: sort it")
    return k, E


def _weights(E):
    """Per-entry normalisation so every significant entry counts alike (tiny ones ignored)."""
    s = np.abs(E).max(axis=0)
    floor = 1e-6 * s.max()
    return np.where(s > floor, 1.0 / np.maximum(s, floor), 0.0)


def fit_roger(
    k: np.ndarray,
    E: np.ndarray,
    reference_length_m: float,
    speed_m_s: float,
    lags=None,
    n_lags: int = 4,
    fix_A0: bool = True,
) -> RationalGAF:
    """Roger fit with given ``lags`` (p units) or ``n_lags`` automatic lags inside the k range.

    Automatic lags: start log-spaced over [k_1, k_max] (k_1 the first positive k), then
    minimise the per-entry normalised residual over log b_j within that range.
    """
    from scipy.optimize import least_squares

    k, E = _check(k, E)
    fix = bool(fix_A0 and k[0] == 0.0)
    if lags is not None and len(lags):
        b = np.sort(np.asarray(lags, dtype=float))
        if np.any(b <= 0):
            raise ValueError(f"flutter.rfa.lags = {list(b)}: give positive lags (p units)")
    elif n_lags == 0:
        b = np.zeros(0)
    else:
        lo = float(k[k > 0][0])
        hi = float(k[-1])
        w = _weights(E)

        def resid(logb):
            _, r = _linear_fit(k, E, np.exp(logb), fix)
            r = r * w
            return np.concatenate([r.real.ravel(), r.imag.ravel()])

        x0 = np.linspace(np.log(lo) + 0.5, np.log(hi) - 0.2, int(n_lags))
        best = None
        for shift in (0.0, -0.7, 0.7):
            x = np.clip(x0 + shift * np.linspace(-1, 1, x0.size), np.log(lo), np.log(hi))
            sol = least_squares(
                resid, x, bounds=(np.log(lo), np.log(hi)), xtol=1e-14, ftol=1e-14, gtol=1e-14
            )
            if best is None or sol.cost < best.cost:
                best = sol
        b = np.sort(np.exp(best.x))
        # lags that collapse onto each other (or a bound) carry nothing more: keep one
        b = b[np.concatenate([[True], np.diff(b) > 1e-6 * b[1:]])]
    A, res = _linear_fit(k, E, b, fix)
    ee, eg = _errors(E, res)
    return RationalGAF("roger", b, A, reference_length_m, speed_m_s, k, ee, eg)


def fit_aaa(
    k: np.ndarray,
    E: np.ndarray,
    reference_length_m: float,
    speed_m_s: float,
    rtol: float = 1e-8,
    max_lags: int = 8,
    fix_A0: bool = True,
    seed: int = 0,
) -> RationalGAF:
    """Lags from the AAA poles of a scalar combination of the entries, then Roger least squares.

    The combination sum_ij w_ij E_ij / max|E_ij| with random signs w_ij holds every pole of
    every significant entry. Kept: stable, nearly real poles (|Im| <= 0.05 |p|; a branch cut such
    as Theodorsen's is approximated by a row of them) with -Re p inside [k_1 / 10, 10 k_max],
    at most ``max_lags`` (the largest |residue / pole|), used as real lags b = -Re p; the others
    are returned in ``rejected_poles``.
    """
    from scipy.interpolate import AAA

    k, E = _check(k, E)
    w = _weights(E) * np.random.default_rng(seed).choice([-1.0, 1.0], size=E.shape[1:])
    f = np.einsum("kij,ij->k", E, w)
    pos = k > 0
    z = np.concatenate([1j * k, -1j * k[pos]])
    fz = np.concatenate([f, np.conj(f[pos])])
    r = AAA(z, fz, rtol=rtol, max_terms=2 * max_lags + 6)
    poles = np.asarray(r.poles())
    resid = np.abs(np.asarray(r.residues()))
    lo, hi = float(k[pos][0]) / 10.0, 10.0 * float(k[-1])
    keep = (
        (poles.real < 0)
        & (np.abs(poles.imag) <= 0.05 * np.abs(poles))
        & (-poles.real >= lo)
        & (-poles.real <= hi)
    )
    idx = np.flatnonzero(keep)
    if idx.size > max_lags:  # the strongest ones (largest |residue / pole|)
        strength = resid[idx] / np.abs(poles[idx])
        drop = idx[np.argsort(strength)[: idx.size - max_lags]]
        keep[drop] = False
    b = np.sort(-poles[keep].real)
    fix = bool(fix_A0 and k[0] == 0.0)
    A, res = _linear_fit(k, E, b, fix)
    ee, eg = _errors(E, res)
    return RationalGAF("aaa", b, A, reference_length_m, speed_m_s, k, ee, eg, poles[~keep])


def fit_rfa(k, E, reference_length_m, speed_m_s, params: dict) -> RationalGAF:
    """Dispatch on ``params`` (the ``flutter.rfa`` config block)."""
    fam = params.get("family", "roger")
    if fam == "roger":
        return fit_roger(
            k,
            E,
            reference_length_m,
            speed_m_s,
            params.get("lags") or None,
            int(params.get("n_lags", 4)),
            bool(params.get("fix_A0", True)),
        )
    if fam == "aaa":
        return fit_aaa(
            k,
            E,
            reference_length_m,
            speed_m_s,
            float(params.get("aaa_rtol", 1e-8)),
            int(params.get("n_lags", 4)) * 2,
            bool(params.get("fix_A0", True)),
        )
    raise ValueError(f"flutter.rfa.family = {fam!r}: use 'roger' or 'aaa'")


# ------------------------------------------------------------------------- state space
@dataclass
class StateSpace:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    n_modes: int

    def poles(self):
        """Eigenvalues and the modal part (first n rows) of the eigenvectors of A."""
        import scipy.linalg as sla

        lam, vec = sla.eig(self.A)
        return lam, vec[: self.n_modes]


def state_space(
    rfa: RationalGAF,
    M: np.ndarray,
    K: np.ndarray,
    q_dyn_pa: float,
    speed_m_s: float | None = None,
    C: np.ndarray | None = None,
) -> StateSpace:
    """LTI model of F(s) = s^2 M + s C + K - q_D E_rfa(s L / V) (see the module docstring)."""
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    n = M.shape[0]
    C = np.zeros_like(M) if C is None else np.asarray(C, dtype=float)
    V = rfa.speed_m_s if speed_m_s is None else float(speed_m_s)
    c = rfa.reference_length_m / V
    Mb = M - q_dyn_pa * c**2 * rfa.A[2]
    if np.linalg.cond(Mb) > 1e12:
        raise ValueError(
            f"M - q_D A2 (L/V)^2 is singular at q_D = {q_dyn_pa:g}: the apparent mass exceeds "
            "the structural mass; check the modal masses"
        )
    Minv = np.linalg.inv(Mb)
    Kb = K - q_dyn_pa * rfa.A[0]
    Cb = C - q_dyn_pa * c * rfa.A[1]
    nl = rfa.lags.size
    N = n * (2 + nl)
    A = np.zeros((N, N))
    eye = np.eye(n)
    A[:n, n : 2 * n] = eye
    A[n : 2 * n, :n] = -Minv @ Kb
    A[n : 2 * n, n : 2 * n] = -Minv @ Cb
    for j in range(nl):
        sl = slice((2 + j) * n, (3 + j) * n)
        A[n : 2 * n, sl] = q_dyn_pa * Minv @ rfa.A[3 + j]
        A[sl, n : 2 * n] = eye
        A[sl, sl] = -rfa.lags[j] / c * eye
    B = np.zeros((N, n))
    B[n : 2 * n] = Minv
    Cm = np.zeros((n, N))
    Cm[:, :n] = eye
    return StateSpace(A, B, Cm, np.zeros((n, n)), n)


def compare_with_g(ss: StateSpace, g_poles, mode_ids) -> pd.DataFrame:
    """Assign the oscillatory state-space poles to the g-method poles and report the gaps.

    Cost |s_ss - s_g| / |s_g| + (1 - MAC) minimised by ``linear_sum_assignment``; the columns
    give both poles and the differences of the real and imaginary parts (rad/s) and |ds| / |s_g|.
    """
    from scipy.optimize import linear_sum_assignment

    from scripts.stability.flutter import mac_matrix

    lam, vec = ss.poles()
    up = np.flatnonzero(lam.imag > 0)
    sg = np.array([p.s for p in g_poles])
    ug = np.stack([p.eigenvector for p in g_poles], axis=1)
    cost = np.abs(lam[up][None, :] - sg[:, None]) / np.abs(sg)[:, None] + (
        1.0 - mac_matrix(ug, vec[:, up])
    )
    rows, cols = linear_sum_assignment(cost)
    out = []
    for r, c in zip(rows, cols, strict=True):
        s_ss = lam[up[c]]
        mac = mac_matrix(ug[:, [r]], vec[:, [up[c]]])[0, 0]
        out.append(
            {
                "structural_mode": mode_ids[g_poles[r].start_mode],
                "g_real_rad_s": sg[r].real,
                "g_imag_rad_s": sg[r].imag,
                "rfa_real_rad_s": s_ss.real,
                "rfa_imag_rad_s": s_ss.imag,
                "diff_real_rad_s": s_ss.real - sg[r].real,
                "diff_imag_rad_s": s_ss.imag - sg[r].imag,
                "rel_diff": abs(s_ss - sg[r]) / abs(sg[r]),
                "mac": mac,
            }
        )
    return pd.DataFrame(out)


def rfa_datasets(rfa: RationalGAF, ss: StateSpace, mode_ids, q_dyn_pa: float) -> dict:
    """HDF5 datasets ({name: (array, units)}) of the fit and the state-space model."""
    lam, _ = ss.poles()
    return {
        "mode_id": (np.asarray(mode_ids), "1"),
        "k": (rfa.k, "1 (omega L / V)"),
        "lags": (rfa.lags, "1 (p = s L / V units; lag poles p = -b)"),
        "lag_poles_rad_s": (rfa.lag_poles_rad_s(), "rad/s"),
        "coefficients": (rfa.A, "GAF units (A0, A1, A2, A_lag... of E(p), p = s L / V)"),
        "fit_error_entry": (rfa.error_entry, "1 (max |dE_ij| / max |E_ij| over k)"),
        "fit_error_global": (rfa.error_global, "1 (max |dE_ij| / max |E| over k)"),
        "rejected_poles": (rfa.rejected_poles, "1 (p units)"),
        "state_space/A": (ss.A, "1/s"),
        "state_space/B": (ss.B, "1/(kg m^2) (input: generalized force, N m)"),
        "state_space/C": (ss.C, "1 (output: modal coordinates)"),
        "state_space/D": (ss.D, "kg^-1 m^-2 s^2"),
        "state_space/poles_rad_s": (lam, "rad/s"),
    }


# ------------------------------------------------------------------------------- step
def run_rfa(sys_, g_s: np.ndarray, g_vectors: np.ndarray, params: dict):
    """Fit, state space and the comparison with given g-method poles for one case system."""
    from scripts.stability.flutter import Pole

    gaf = sys_.gaf
    fit = fit_rfa(gaf.k, gaf.E, gaf.reference_length_m, gaf.speed_m_s, params)
    ss = state_space(fit, sys_.M, sys_.K, sys_.q_dyn_pa, C=sys_.C)
    g_poles = [
        Pole(complex(s), g_vectors[:, i], int(np.argmax(np.abs(g_vectors[:, i]))), 0, True)
        for i, s in enumerate(g_s)
    ]
    return fit, ss, compare_with_g(ss, g_poles, sys_.mode_ids)


def main(snakemake) -> None:
    import logging

    from scripts.common.h5io import atomic_path, read_h5, write_h5
    from scripts.common.logs import setup_logging
    from scripts.stability.case_system import load_case

    setup_logging(snakemake)
    log = logging.getLogger(__name__)
    p = snakemake.params
    sys_, gaf, modes, _ = load_case(snakemake.input.gaf, snakemake.input.modes, p.variant)
    d, _ = read_h5(snakemake.input.poles)
    fit, ss, cmp_ = run_rfa(sys_, d["s_rad_s"], d["eigenvectors"], p.rfa)
    log.info(
        "case %s: %s fit, lags %s, max fit error %.3g (per entry) %.3g (global); "
        "max |s_rfa - s_g| / |s_g| = %.3g",
        p.case,
        fit.family,
        fit.lags,
        fit.error_entry.max(),
        fit.error_global.max(),
        cmp_["rel_diff"].max(),
    )
    write_h5(
        snakemake.output.h5,
        rfa_datasets(fit, ss, sys_.mode_ids, sys_.q_dyn_pa),
        step="rfa",
        params={"case": p.case, "variant": p.variant, "rfa": p.rfa},
        adapter=gaf.adapter,
        attrs={
            "family": fit.family,
            "q_dyn_pa": sys_.q_dyn_pa,
            "speed_m_s": gaf.speed_m_s,
            "reference_length_m": gaf.reference_length_m,
            "max_rel_pole_diff": float(cmp_["rel_diff"].max()),
        },
    )
    with atomic_path(snakemake.output.poles) as tmp:
        cmp_.to_csv(tmp, index=False, float_format="%.8g")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
