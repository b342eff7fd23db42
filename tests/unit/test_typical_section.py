"""Hodges & Pierce typical section, exact Theodorsen aerodynamics: every flutter method against
the closed-form reference V_F = 2.18391, omega_F / omega_theta = 0.64898 (METHOD.md)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from scripts.flutter.flutter_margin import margin_sweep
from scripts.flutter.typical_section import (
    FLUTTER_FREQUENCY,
    FLUTTER_SPEED,
    METHODS,
    TypicalSection,
    flutter_point,
    theodorsen,
    theodorsen_p,
)
from scripts.stability.case_system import rescale_gaf_speed
from scripts.stability.flutter import TabulatedGAF, g_method, g_sweep


def test_theodorsen_function_closed_forms():
    # tabulated values (Bisplinghoff, Ashley & Halfman): C(0.5) = 0.5979 - 0.1507 i
    c = theodorsen(np.array([0.0, 0.5]))
    assert c[0] == 1.0
    assert c[1] == pytest.approx(0.5979 - 0.1507j, abs=2e-4)
    k = np.linspace(0.05, 2.0, 7)
    assert np.allclose(theodorsen_p(1j * k), theodorsen(k), rtol=1e-10)


def test_exact_p_method_reference():
    s = TypicalSection().exact_poles(FLUTTER_SPEED)
    assert abs(s[1].real) < 1e-5 and s[1].imag == pytest.approx(FLUTTER_FREQUENCY, rel=1e-5)


@pytest.mark.parametrize("method", METHODS)
def test_flutter_by_every_method(method):
    V, w = flutter_point(method)
    assert V == pytest.approx(FLUTTER_SPEED, rel=5e-3), (method, V)
    assert w == pytest.approx(FLUTTER_FREQUENCY, rel=5e-3), (method, w)


def _tab(ts, V):
    g = rescale_gaf_speed(ts.gaf(), V)
    return TabulatedGAF(g.omega_rad_s, g.E)


def test_g_sweep_finds_every_root_and_matches_iterative():
    ts = TypicalSection()
    V = 2.0
    tab = _tab(ts, V)
    it = g_method(ts.M, ts.K, ts.q_dyn(V), tab)
    sw = g_sweep(ts.M, ts.K, ts.q_dyn(V), tab, n_omega=800)
    osc = [p for p in sw if p.kind == "oscillatory"]
    assert len(osc) == 2
    for a, b in zip(sorted(it, key=lambda p: p.s.imag), osc, strict=True):
        assert abs(a.s - b.s) < 1e-8
    # the real roots of the omega = 0 problem are reported as such (damped here: no divergence)
    real = [p for p in sw if p.kind != "oscillatory"]
    assert real and all(p.s.imag == 0 and p.kind == "real" and p.s.real < 0 for p in real)


def test_g_method_damping_off_axis_against_exact_p_method():
    """Below flutter the g-method's first-order damping is close to the exact continuation."""
    ts = TypicalSection()
    V = 2.0
    g = sorted(g_method(ts.M, ts.K, ts.q_dyn(V), _tab(ts, V)), key=lambda p: p.s.imag)
    ex = ts.exact_poles(V)
    pitch = g[1].s
    assert pitch.imag == pytest.approx(ex[1].imag, rel=2e-3)
    assert pitch.real == pytest.approx(ex[1].real, rel=2e-2)
    assert g[0].s.imag == pytest.approx(ex[0].imag, rel=2e-3)


def test_divergence_past_flutter_is_a_real_root():
    ts = TypicalSection()
    V_D = math.sqrt(ts.mu * ts.r2 / (2 * (ts.a + 0.5)))  # closed form, 2.8284
    sw = g_sweep(ts.M, ts.K, ts.q_dyn(1.05 * V_D), _tab(ts, 1.05 * V_D), n_omega=200)
    assert any(p.kind == "divergence" and p.s.real > 0 for p in sw)
    sw = g_sweep(ts.M, ts.K, ts.q_dyn(0.95 * V_D), _tab(ts, 0.95 * V_D), n_omega=200)
    assert not any(p.kind == "divergence" for p in sw)


def _section_system(ts, V):
    gaf = rescale_gaf_speed(ts.gaf(), V)
    return SimpleNamespace(
        M=ts.M,
        K=ts.K,
        C=np.zeros((2, 2)),
        q_dyn_pa=ts.q_dyn(V),
        gaf=gaf,
        tabulated=TabulatedGAF(gaf.omega_rad_s, gaf.E),
        mode_ids=list(ts.mode_ids),
    )


def test_margin_through_speed_gives_flutter_and_divergence():
    ts = TypicalSection()
    m = margin_sweep(_section_system(ts, 1.0), "speed", q_ratio_max=9.0, n_points=41)
    row = m.summary().iloc[0]
    assert row["flutter_found"] and row["flutter_mode"] == "pitch"
    assert row["flutter_speed_m_s"] == pytest.approx(FLUTTER_SPEED, rel=5e-3)
    assert row["q_flutter_over_q_flight"] == pytest.approx(FLUTTER_SPEED**2, rel=1e-2)
    assert row["flutter_omega_rad_s"] == pytest.approx(FLUTTER_FREQUENCY, rel=5e-3)
    V_D2 = ts.mu * ts.r2 / (2 * (ts.a + 0.5))
    assert row["q_divergence_over_q_flight"] == pytest.approx(V_D2, rel=1e-9)
    # continuous loci: the branches keep their labels and start at the structural poles
    assert m.sweep.labels == ["plunge", "pitch"]
    assert np.all(np.isfinite(m.sweep.s))


def test_margin_through_density_at_the_flutter_speed_is_one():
    ts = TypicalSection()
    m = margin_sweep(_section_system(ts, FLUTTER_SPEED), "density", q_ratio_max=2.0, n_points=21)
    row = m.summary().iloc[0]
    assert row["q_flutter_over_q_flight"] == pytest.approx(1.0, abs=1e-4)
