"""Pole sensitivities: analytic (left/right eigenvectors) against central finite differences,
the reduced-frequency speed reuse against a new surrogate run, uncertainty propagation."""

import numpy as np
import pandas as pd
import pytest

from cfd_adapters.contract import FlightCondition
from scripts.sensitivity.shifts import ranking, shift_table
from scripts.stability.case_system import Variant, case_system, solve_system
from scripts.stability.comparison import pole_columns
from scripts.stability.sensitivity import (
    analytic_derivatives,
    finite_difference_derivatives,
    first_order_std,
    monte_carlo,
)


def _system(gaf, fe, **kw):
    v = Variant.from_params({"density_kg_m3": 0.842, "speed_m_s": 287.03, **kw})
    return case_system(gaf, list(fe.mode_id), list(fe.plane), fe.modal_mass, fe.omega_rad_s, v)


def test_analytic_derivatives_match_finite_differences(identified, modes):
    """Issue 5: within 1 % on the default case, for density, speed and every natural frequency,
    for the whole complex derivative and for its real (damping) part."""
    gaf, _ = identified
    sys_ = _system(gaf, modes)
    poles = solve_system(sys_, 1e-12)
    an = analytic_derivatives(sys_, poles, 0.842, 287.03)
    fd = finite_difference_derivatives(sys_, 0.842, 287.03)
    for name in an.columns[1:]:
        a = an[name].to_numpy(dtype=complex)
        f = fd[name].to_numpy(dtype=complex)
        scale = np.abs(f).max()
        assert scale > 0
        big = np.abs(f) > 1e-6 * scale
        assert np.all(np.abs(a - f)[big] / np.abs(f)[big] < 0.01), name
        re = np.abs(f.real) > 1e-3 * np.abs(f.real).max()
        assert np.all(np.abs(a.real - f.real)[re] / np.abs(f.real)[re] < 0.01), name
    # closed-form checks of the structure: ds_j/domega_j ~ i, other planes' frequencies ~ 0
    for j, mid in enumerate(sys_.mode_ids):
        d = complex(an.loc[j, f"omega_{mid}"])
        assert d.imag == pytest.approx(1.0, abs=0.05)
        other = [m for m, p in zip(sys_.mode_ids, sys_.planes, strict=True) if p != sys_.planes[j]]
        assert max(abs(complex(an.loc[j, f"omega_{m}"])) for m in other) < 1e-9


def test_density_raises_aerodynamic_damping(identified, modes):
    gaf, _ = identified
    lo = solve_system(_system(gaf, modes, density_kg_m3=0.842 * 0.85))
    hi = solve_system(_system(gaf, modes, density_kg_m3=0.842 * 1.15))
    assert all(h.s.real < l_.s.real < 0 for h, l_ in zip(hi, lo, strict=True))


def test_speed_in_reduced_frequency_equals_a_new_surrogate_run(
    identified, modes, surface, psi, flight
):
    """Issue 5: the GAF of V0 read in reduced frequency at V1 (same Mach and incidence, inviscid)
    gives the poles of a new surrogate run at V1."""
    from surrogate_chain import identify_surrogate_gaf

    gaf0, _ = identified
    v1 = 1.1 * flight.speed_m_s
    f1 = FlightCondition(**{**flight.as_dict(), "speed_m_s": v1})
    gaf1, _ = identify_surrogate_gaf(modes, surface, psi, f1)
    rescaled = solve_system(_system(gaf0, modes, speed_m_s=v1, rescale_speed=True))
    direct = solve_system(_system(gaf1, modes, speed_m_s=v1))
    for a, b in zip(rescaled, direct, strict=True):
        shift = abs(b.s - 1j * modes.omega_rad_s[b.start_mode])
        assert abs(a.s - b.s) < 0.01 * shift
    with pytest.raises(ValueError, match="rescale_speed"):
        _system(gaf0, modes, speed_m_s=v1)


def test_mode_subset_and_frequency_scale(identified, modes):
    gaf, _ = identified
    full = solve_system(_system(gaf, modes))
    pitch = solve_system(_system(gaf, modes, modes="pitch"))
    sys_p = _system(gaf, modes, modes="pitch")
    assert sys_p.planes == ["pitch"] * 4
    # the planes do not couple in this theory: the in-plane poles are those of the full system
    full_by_mode = {str(modes.mode_id[p.start_mode]): p.s for p in full}
    for p in pitch:
        assert p.s == pytest.approx(full_by_mode[sys_p.mode_ids[p.start_mode]], rel=1e-9)
    scaled = _system(gaf, modes, frequency_scale=1.05)
    assert np.allclose(scaled.omega_rad_s, 1.05 * modes.omega_rad_s)
    with pytest.raises(ValueError, match="unknown ids"):
        _system(gaf, modes, modes="m99_pitch")
    with pytest.raises(ValueError, match="frequency_scale"):
        Variant.from_params({"density_kg_m3": 1.0, "speed_m_s": 1.0, "frequency_scale": -1})


def test_structural_damping_adds_its_share(identified, modes):
    """A viscous modal damping ratio zeta_s adds about -zeta_s omega to Re(s)."""
    gaf, _ = identified
    base = solve_system(_system(gaf, modes))
    damped = solve_system(_system(gaf, modes, structural_damping_ratio=0.01))
    for a, b in zip(base, damped, strict=True):
        w = modes.omega_rad_s[a.start_mode]
        assert b.s.real - a.s.real == pytest.approx(-0.01 * w, rel=0.02)


def test_monte_carlo_agrees_with_first_order(identified, modes):
    gaf, _ = identified
    sys_ = _system(gaf, modes)
    poles = solve_system(sys_)
    an = analytic_derivatives(sys_, poles, 0.842, 287.03)
    sd = first_order_std(an, sys_, 0.842, 0.05, 0.02)
    mc = monte_carlo(sys_, 0.842, 287.03, 0.05, 0.02, 400, 7)
    # 400 samples estimate a standard deviation within about 7 % (2 sigma)
    assert np.allclose(mc.real.std(axis=0, ddof=1), sd[:, 0], rtol=0.15)
    assert np.allclose(mc.imag.std(axis=0, ddof=1), sd[:, 1], rtol=0.15)
    # the sample mean lies within 4 standard errors of the nominal pole (the model is nearly linear)
    s0 = np.array([p.s for p in poles])
    assert np.all(np.abs(mc.mean(axis=0).real - s0.real) < 4 * sd[:, 0] / np.sqrt(400))
    assert np.all(np.abs(mc.mean(axis=0).imag - s0.imag) < 4 * sd[:, 1] / np.sqrt(400))


def test_shift_table_and_ranking():
    ref = pole_columns(["a", "b"], ["pitch", "yaw"], np.array([-1 + 10j, -2 + 20j]), 10.0)
    c1 = pole_columns(["a", "b"], ["pitch", "yaw"], np.array([-1.5 + 10j, -2 + 21j]), 10.0)
    c2 = pole_columns(["a"], ["pitch"], np.array([-1.1 + 10j]), 10.0)
    sh = shift_table(ref, {"c1": c1, "c2": c2})
    assert len(sh) == 3
    r = sh[(sh.case == "c1") & (sh["mode"] == "b")].iloc[0]
    assert r.delta_frequency_hz == pytest.approx(1 / (2 * np.pi))
    zeta = lambda s: -s.real / abs(s)  # noqa: E731
    a = sh[(sh.case == "c1") & (sh["mode"] == "a")].iloc[0]
    assert a.delta_zeta == pytest.approx(zeta(-1.5 + 10j) - zeta(-1 + 10j))
    rk = ranking(sh)
    first = rk[(rk["mode"] == "a") & (rk["rank"] == 1)].iloc[0]
    assert first.case == "c1"
    assert isinstance(rk, pd.DataFrame)
