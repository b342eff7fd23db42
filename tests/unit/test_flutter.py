"""Flutter solvers against closed forms: the exact quadratic eigenproblem of the surrogate."""

import numpy as np
import pytest

from scripts.stability.case_system import Variant, modal_matrices, solve_system, system_for
from scripts.stability.flutter import (
    NotAKnotSpline,
    TabulatedGAF,
    exact_quadratic_poles,
    g_method,
    quadratic_eigen,
)
from scripts.stability.stability import eigenvector_table, pole_table


def _exact(modes, surface, flight, psi, adapter):
    A0, A1, A2 = adapter.frequency_response_coefficients(surface, flight, psi[0])
    M, K = modal_matrices(modes.modal_mass, modes.omega_rad_s)
    return M, K, (A0, A1, A2)


def _errors_over_shift(poles, exact, omega):
    ex = {p.start_mode: p.s for p in exact}
    err = []
    for p in poles:
        shift = abs(ex[p.start_mode] - 1j * omega[p.start_mode])
        err.append(abs(p.s - ex[p.start_mode]) / shift)
    return np.array(err)


def test_spline_reproduces_cubics_and_scipy():
    """The g-method's spline: a cubic exactly (value and slope, inside and beyond the ends, on an
    uneven grid), and scipy's CubicSpline (not-a-knot) on random complex data to round-off."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(-2.0, 3.0, 9))
    c = rng.normal(size=(4, 2, 3)) + 1j * rng.normal(size=(4, 2, 3))
    xq = np.linspace(-2.5, 3.5, 41)
    X = xq[:, None, None]
    f = NotAKnotSpline(
        x,
        c[0]
        + c[1] * x[:, None, None]
        + c[2] * x[:, None, None] ** 2
        + c[3] * x[:, None, None] ** 3,
    )
    assert np.allclose(f(xq), c[0] + c[1] * X + c[2] * X**2 + c[3] * X**3, rtol=0, atol=1e-11)
    assert np.allclose(f(xq, 1), c[1] + 2 * c[2] * X + 3 * c[3] * X**2, rtol=0, atol=1e-11)
    for n, shape in ((4, ()), (5, (3,)), (40, (2, 2))):
        x = np.sort(rng.uniform(-3.0, 3.0, n))
        y = rng.normal(size=(n, *shape)) + 1j * rng.normal(size=(n, *shape))
        ref, own = CubicSpline(x, y, axis=0), NotAKnotSpline(x, y)
        for q in (np.concatenate([rng.uniform(-4, 4, 30), x]), 0.25, x[-1]):
            for nu in (0, 1):
                assert np.shape(own(q, nu)) == np.shape(ref(q, nu))
                assert np.max(np.abs(own(q, nu) - ref(q, nu))) < 1e-13 * np.max(np.abs(ref(q, nu)))


def test_newton_follows_a_root_of_the_quadratic_eigenproblem():
    """The g-method's root update after its first iteration: from a start near an eigenpair of
    (sigma^2 M2 + sigma M1 + M0) u = 0, Newton's method lands on that eigenpair (the companion
    matrix's, to 1e-12); what it accepts from a start on another root's eigenvector is that
    vector's branch, never a jump."""
    from scripts.stability.flutter import _follow_root, quadratic_eigen_stack

    rng = np.random.default_rng(7)
    n, b = 5, 6
    M2 = np.diag(rng.uniform(1.0, 2.0, n))
    M1 = 0.05 * (rng.normal(size=(b, n, n)) + 1j * rng.normal(size=(b, n, n)))
    M0 = np.diag(-rng.uniform(1.0, 4.0, n))[None] + 0.05 * rng.normal(size=(b, n, n))
    lam, vec = quadratic_eigen_stack(M2, M1, M0)
    j = np.argmax(lam.real, axis=1)  # one root of each problem
    rows = np.arange(b)
    s0 = lam[rows, j] + 1e-3 * (1 + 1j)
    u0 = vec[rows, :, j] + 1e-3 * rng.normal(size=(b, n))
    sig, u, ok = _follow_root(M2, M1, M0, s0, u0, np.ones(b))
    assert ok.all()
    assert np.max(np.abs(sig - lam[rows, j])) < 1e-12
    for k in range(b):
        r = (sig[k] ** 2 * M2 + sig[k] * M1[k] + M0[k]) @ u[k]
        assert np.linalg.norm(r) < 1e-12 * np.linalg.norm(u[k])
    # half the problems started at this root's sigma with another root's eigenvector: what it
    # accepts is an eigenpair on the start vector's branch (MAC >= 0.99), never a jump; the
    # rest (here all of that half) is refused, for the full eigen-solve to pick
    other = np.argmin(lam.real, axis=1)
    u0 = np.where(rows[:, None] < b // 2, vec[rows, :, j], vec[rows, :, other])
    sig, u, ok = _follow_root(M2, M1, M0, lam[rows, j], u0, np.ones(b))
    assert ok[: b // 2].all() and not ok[b // 2 :].all()
    for k in np.flatnonzero(ok):
        assert np.min(np.abs(lam[k] - sig[k])) < 1e-10
        mac = abs(np.vdot(u0[k], u[k])) ** 2 / (
            np.vdot(u0[k], u0[k]).real * np.vdot(u[k], u[k]).real
        )
        assert mac >= 0.99


def test_tabulated_gaf_of_two_frequencies_is_a_parabola_in_omega():
    """Two samples at omega = 0 and w1 mirror to three: the spline is the parabola through them
    (E(0) real, E(i w1)), value and slope, as scipy's CubicSpline gives it."""
    E0, E1 = 2.0, 3.0 + 0.5j
    tab = TabulatedGAF(np.array([0.0, 10.0]), np.array([[[E0]], [[E1]]]))
    # through (-10, conj E1), (0, E0), (10, E1): E0 + i Im(E1) w / 10 + (Re E1 - E0) (w / 10)^2
    for w in (0.0, 4.0, 10.0):
        expect = E0 + 1j * E1.imag * w / 10 + (E1.real - E0) * (w / 10) ** 2
        assert tab(w)[0, 0] == pytest.approx(expect, abs=1e-12)
    assert tab.d_domega(4.0)[0, 0] == pytest.approx(1j * E1.imag / 10 + 2 * (E1.real - E0) * 0.04)


def test_quadratic_eigen_solves_the_polynomial():
    rng = np.random.default_rng(1)
    M2, M1, M0 = (rng.normal(size=(4, 4)) for _ in range(3))
    lam, u = quadratic_eigen(M2 + 4 * np.eye(4), M1, M0)
    for i in range(lam.size):
        r = (lam[i] ** 2 * (M2 + 4 * np.eye(4)) + lam[i] * M1 + M0) @ u[:, i]
        assert np.linalg.norm(r) < 1e-9 * np.linalg.norm(u[:, i])


def test_g_method_on_exact_gaf_matches_quadratic_eigenproblem(modes, surface, flight, psi):
    """Issue 2: error < 0.1 % of the aerodynamic shift for every pole."""
    from cfd_adapters.surrogate import SurrogateAdapter

    adapter = SurrogateAdapter()
    M, K, (A0, A1, A2) = _exact(modes, surface, flight, psi, adapter)
    q = flight.dynamic_pressure_pa
    omega = np.arange(0.0, 1.25 * 1.1 * flight.speed_m_s / flight.reference_length_m, 1.0)
    E = A0[None] + 1j * omega[:, None, None] * A1[None] - omega[:, None, None] ** 2 * A2[None]
    poles = g_method(M, K, q, TabulatedGAF(omega, E))
    exact = exact_quadratic_poles(M, K, q, A0, A1, A2)
    assert all(p.converged for p in poles) and len(poles) == 8
    err = _errors_over_shift(poles, exact, modes.omega_rad_s)
    assert err.max() < 1e-3, err
    # the roots are damped by the flow and keep the plane of their structural mode
    assert all(p.s.real < 0 for p in exact)
    for p in poles:
        assert np.argmax(np.abs(p.eigenvector)) == p.start_mode


def test_a_continued_root_starts_by_newton_and_lands_on_the_same_pole(
    modes, surface, flight, psi, monkeypatch
):
    """g-method with ``start`` (a sweep's continuation): the poles at 1.1 q_D started from those
    at q_D are the poles at 1.1 q_D solved without a start (to 1e-12 rad/s), the eigenvectors
    the same, and no companion eigen-solve is made for them (Newton from the start pole)."""
    import scripts.stability.flutter as fl
    from cfd_adapters.surrogate import SurrogateAdapter

    M, K, (A0, A1, A2) = _exact(modes, surface, flight, psi, SurrogateAdapter())
    q = flight.dynamic_pressure_pa
    omega = np.arange(0.0, 1.25 * 1.1 * flight.speed_m_s / flight.reference_length_m, 1.0)
    E = A0[None] + 1j * omega[:, None, None] * A1[None] - omega[:, None, None] ** 2 * A2[None]
    tab = TabulatedGAF(omega, E)
    alone = g_method(M, K, 1.1 * q, tab)
    solves = []
    real_solve = fl.quadratic_eigen_stack
    monkeypatch.setattr(fl, "quadratic_eigen_stack", lambda *a: solves.append(1) or real_solve(*a))
    continued = g_method(M, K, 1.1 * q, tab, start=g_method(M, K, q, tab))
    assert len(solves) == 1  # the start's own solve only
    for a, b in zip(alone, continued, strict=True):
        assert b.converged and a.start_mode == b.start_mode
        assert abs(a.s - b.s) < 1e-12
        np.testing.assert_allclose(b.eigenvector, a.eigenvector, atol=1e-9)


def test_many_systems_at_once_are_each_system_alone(modes, surface, flight, psi, monkeypatch):
    """g_method_many (a Monte Carlo's samples in one batch): for 40 systems of the default
    modes with natural frequencies scattered by 2 % (the near-degenerate pitch/yaw pairs swap
    their frequency order in some) and density by 5 %, every pole is g_method's on that system
    alone (1e-12 rad/s), in mode order; started from the nominal poles (matched by mode), the
    same poles with one companion eigen-solve per root fewer."""
    import scripts.stability.flutter as fl
    from cfd_adapters.surrogate import SurrogateAdapter
    from scripts.stability.flutter import g_method_many

    M, K, (A0, A1, A2) = _exact(modes, surface, flight, psi, SurrogateAdapter())
    q = flight.dynamic_pressure_pa
    omega = np.arange(0.0, 1.25 * 1.1 * flight.speed_m_s / flight.reference_length_m, 1.0)
    E = A0[None] + 1j * omega[:, None, None] * A1[None] - omega[:, None, None] ** 2 * A2[None]
    tab = TabulatedGAF(omega, E)
    rng = np.random.default_rng(3)
    b, n = 40, M.shape[0]
    fac = 1 + 0.02 * rng.standard_normal((b, n))
    Ks = np.zeros((b, n, n))
    Ks[:, np.arange(n), np.arange(n)] = np.diag(K) * fac**2
    qs = q * (1 + 0.05 * rng.standard_normal(b))
    w0 = np.sqrt(np.diag(K) / np.diag(M))
    swapped = [np.any(np.diff(np.argsort(w0 * f)) < 0) for f in fac]
    assert any(swapped)  # some samples reorder the modes' frequencies
    alone = [
        sorted(g_method(M, k, qq, tab), key=lambda p: p.start_mode)
        for k, qq in zip(Ks, qs, strict=True)
    ]
    solves = []
    real_solve = fl.quadratic_eigen_stack
    monkeypatch.setattr(
        fl, "quadratic_eigen_stack", lambda *a: solves.append(a[1].shape[0]) or real_solve(*a)
    )
    nominal = g_method(M, K, q, tab)
    for start in (None, nominal):
        solves.clear()
        many = g_method_many(M, Ks, qs, tab, start=start)
        for one, batch in zip(alone, many, strict=True):
            batch = sorted(batch, key=lambda p: p.start_mode)
            for a, c in zip(one, batch, strict=True):
                assert c.converged and a.start_mode == c.start_mode
                assert abs(a.s - c.s) < 1e-12
        # every root picked by an eigen-solve without a start (320 matrices); with one, only
        # those that leave their branch (none here)
        assert sum(solves) >= b * n if start is None else sum(solves) < b * n // 4


def test_pipeline_poles_match_exact(identified, modes, surface, flight, psi):
    """Issue 2: identified GAF then g-method vs exact: error < 2 % of the shift."""
    gaf, adapter = identified
    M, K, (A0, A1, A2) = _exact(modes, surface, flight, psi, adapter)
    variant = Variant.from_params(
        {"density_kg_m3": flight.density_kg_m3, "speed_m_s": flight.speed_m_s}
    )
    sys_ = system_for(gaf, modes, variant)
    poles, q = solve_system(sys_), sys_.q_dyn_pa
    exact = exact_quadratic_poles(M, K, q, A0, A1, A2)
    err = _errors_over_shift(poles, exact, modes.omega_rad_s)
    assert err.max() < 0.02, err
    table = pole_table(poles, list(modes.mode_id), list(modes.plane), modes.omega_rad_s)
    assert list(table["dominant_mode"]) == list(modes.mode_id)
    assert np.allclose(
        table["zeta"],
        -table["s_real_rad_s"] / np.hypot(table["s_real_rad_s"], table["s_imag_rad_s"]),
    )
    assert table["frequency_over_f1"].iloc[0] == pytest.approx(
        table["s_imag_rad_s"].iloc[0] / modes.omega_rad_s.min()
    )
    vec = eigenvector_table(poles, list(modes.mode_id))
    mags = vec[[c for c in vec.columns if c.endswith("magnitude")]].to_numpy()
    assert np.allclose(mags.max(axis=0), 1.0)


def test_bad_gaf_is_refused():
    w = np.linspace(0, 10, 11)
    E = np.ones((11, 2, 2), complex)
    E[3, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        TabulatedGAF(w, E)
    with pytest.raises(ValueError, match="increasing"):
        TabulatedGAF(w[::-1], np.ones((11, 2, 2)))
    with pytest.raises(ValueError, match="shape"):
        TabulatedGAF(w, np.ones((11, 2, 3)))
    with pytest.raises(ValueError, match="mass matrix"):
        g_method(np.diag([1.0, -1.0]), np.eye(2), 1.0, TabulatedGAF(w, np.ones((11, 2, 2))))
