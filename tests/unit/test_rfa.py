"""Rational function approximation: recovery of known lag poles, state space against the
closed-form rational GAF, and the agreement with the g-method on the default case."""

import numpy as np
import pytest

from cfd_adapters.surrogate import SurrogateAdapter
from scripts.flutter.rfa import compare_with_g, fit_aaa, fit_roger, state_space
from scripts.stability.case_system import Variant, case_system, modal_matrices, solve_system
from scripts.stability.flutter import TabulatedGAF, g_method

LAG_A = np.array([0.165, 0.335])
LAG_B = np.array([0.0455, 0.3])


def _lagged_surrogate(modes, surface, flight, psi):
    """E(s) = A2 s^2 + (A0 + A1 s)(1 - sum a_i p / (p + b_i)), p = s L / V: the surrogate with
    the closed-form lag of METHOD.md on its non-apparent-mass terms (poles -b_i V / L)."""
    A0, A1, A2 = SurrogateAdapter().frequency_response_coefficients(surface, flight, psi[0])
    L, V = flight.reference_length_m, flight.speed_m_s

    def E(s):
        s = np.asarray(s, dtype=complex)[..., None, None]
        p = s * L / V
        lag = 1 - sum(a * p / (p + b) for a, b in zip(LAG_A, LAG_B, strict=True))
        return A2 * s**2 + (A0 + A1 * s) * lag

    omega = np.arange(0.0, 1.1 * V / L + 1.0, 1.0)
    return E, omega, omega * L / V


@pytest.fixture(scope="module")
def lagged(modes, surface, flight, psi):
    return _lagged_surrogate(modes, surface, flight, psi)


@pytest.mark.parametrize("family", ["roger", "aaa"])
def test_fit_recovers_the_known_lag_poles(lagged, flight, family):
    E, omega, k = lagged
    Ek = E(1j * omega)
    L, V = flight.reference_length_m, flight.speed_m_s
    if family == "roger":
        fit = fit_roger(k, Ek, L, V, n_lags=2)
    else:
        fit = fit_aaa(k, Ek, L, V, rtol=1e-12)
    assert fit.lags.size == 2
    assert np.allclose(fit.lags, LAG_B, rtol=1e-5), fit.lags
    assert np.allclose(fit.lag_poles_rad_s(), -LAG_B * V / L, rtol=1e-5)
    assert fit.error_global.max() < 1e-8
    # the fit off the axis: the rational form is exact, so it continues into the plane
    s = np.array([-5 + 30j, -20 + 80j])
    assert np.allclose(fit(s * L / V), E(s), rtol=1e-6, atol=1e-9 * np.abs(Ek).max())


def test_state_space_poles_are_roots_of_the_closed_form(lagged, modes, flight):
    E, omega, k = lagged
    M, K = modal_matrices(modes.modal_mass, modes.omega_rad_s)
    q = flight.dynamic_pressure_pa
    fit = fit_roger(k, E(1j * omega), flight.reference_length_m, flight.speed_m_s, n_lags=2)
    lam, _ = state_space(fit, M, K, q).poles()
    osc = lam[lam.imag > 1.0]
    assert osc.size == M.shape[0]
    for s in osc:  # det F(s) = 0: the smallest singular value vanishes against the largest
        sv = np.linalg.svd(s**2 * M + K - q * E(s), compute_uv=False)
        assert sv[-1] < 1e-7 * sv[0], (s, sv[-1] / sv[0])
    # the aerodynamic lag states sit near -b_i V / L
    real = np.sort(lam[np.abs(lam.imag) < 1e-9].real)
    assert real.size == 2 * M.shape[0]
    beta = LAG_B * flight.speed_m_s / flight.reference_length_m
    for b in beta:
        assert np.min(np.abs(real + b)) < 0.5 * b


def test_rfa_and_g_method_agree_on_the_default_case(identified, modes, flight):
    gaf, _ = identified
    var = Variant.from_params(
        {"density_kg_m3": flight.density_kg_m3, "speed_m_s": flight.speed_m_s}
    )
    sys_ = case_system(
        gaf, list(modes.mode_id), list(modes.plane), modes.modal_mass, modes.omega_rad_s, var
    )
    poles = solve_system(sys_)
    fit = fit_roger(gaf.k, sys_.gaf.E, gaf.reference_length_m, gaf.speed_m_s, n_lags=2)
    ss = state_space(fit, sys_.M, sys_.K, sys_.q_dyn_pa, C=sys_.C)
    cmp_ = compare_with_g(ss, poles, sys_.mode_ids)
    assert len(cmp_) == len(poles)
    shift = np.abs(
        cmp_["g_real_rad_s"]
        + 1j * cmp_["g_imag_rad_s"]
        - 1j * sys_.omega_rad_s[[p.start_mode for p in poles]]
    )
    gap = np.abs(cmp_["diff_real_rad_s"] + 1j * cmp_["diff_imag_rad_s"])
    assert (gap / shift).max() < 0.05, gap / shift
    assert cmp_["mac"].min() > 0.99


def test_g_method_on_lagged_gaf_matches_state_space_to_first_order(lagged, modes, flight):
    """On the axis the g-method is exact; off it the damping is first order in Re(s)."""
    E, omega, k = lagged
    M, K = modal_matrices(modes.modal_mass, modes.omega_rad_s)
    q = flight.dynamic_pressure_pa
    poles = g_method(M, K, q, TabulatedGAF(omega, E(1j * omega)))
    fit = fit_roger(k, E(1j * omega), flight.reference_length_m, flight.speed_m_s, n_lags=2)
    cmp_ = compare_with_g(state_space(fit, M, K, q), poles, list(modes.mode_id))
    rel_re = np.abs(cmp_["diff_real_rad_s"]) / np.abs(cmp_["g_real_rad_s"])
    rel_im = np.abs(cmp_["diff_imag_rad_s"]) / cmp_["g_imag_rad_s"]
    assert rel_re.max() < 0.1 and rel_im.max() < 1e-3


def test_bad_input_is_refused():
    k = np.linspace(0, 1, 11)
    E = np.ones((11, 2, 2), complex)
    bad = E.copy()
    bad[2, 1, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        fit_roger(k, bad, 1.0, 1.0)
    with pytest.raises(ValueError, match="increasing"):
        fit_roger(k[::-1], E, 1.0, 1.0)
    with pytest.raises(ValueError, match="shape"):
        fit_roger(k[:5], E, 1.0, 1.0)
    fit = fit_roger(k, E * 1j * k[:, None, None] ** 2, 1.0, 1.0, lags=[0.2])
    with pytest.raises(ValueError, match="singular"):
        state_space(
            fit.__class__(
                fit.family,
                fit.lags,
                np.stack([np.zeros((2, 2))] * 2 + [np.eye(2)] + [np.zeros((2, 2))]),
                1.0,
                1.0,
                k,
                fit.error_entry,
                fit.error_global,
            ),
            np.eye(2),
            np.eye(2),
            1.0,
        )
