"""Simultaneous excitation (motion.excitation: simultaneous): all modes moved in one forced run,
mode m's pulse shifted by m pulse spacings, the record cut into the modes' windows.

Checked against the surrogate's exact frequency response and against the per-mode chain, and the
building blocks against closed forms: the contract's superposition, the exact quadratic form of
the deformed area vectors, the separation's refusals."""

import numpy as np
import pytest
from surrogate_chain import (
    DEFAULT_MOTION,
    identify_simultaneous_gaf,
    simultaneous_run,
)

from cfd_adapters.contract import PrescribedMotion, panel_area_vectors
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.aero.identify_gaf import free_decay_tail, separate_inputs
from scripts.aero.project_forces import project_pressure_on_modes, project_simultaneous
from scripts.cfd.motion import Excitation, MotionLaw
from scripts.stability.case_system import Variant, solve_system, system_for

SPACING_S = 0.05  # the pulse window T: the surrogate's response has no memory beyond it


@pytest.fixture(scope="module")
def simultaneous(modes, surface, psi, flight):
    return identify_simultaneous_gaf(modes, surface, psi, flight, spacing_s=SPACING_S)


def _band_sizes(gaf, adapter, surface, flight, psi):
    band = (gaf.k > 0) & (gaf.k <= 1.1)
    exact = adapter.frequency_response(surface, flight, psi[0], 1j * gaf.omega_rad_s[band])
    size = np.abs(exact).max(axis=0)
    return band, exact, size, size > 1e-6 * size.max()


def test_simultaneous_gaf_matches_the_exact_response(simultaneous, surface, flight, psi):
    """One run of 8 modes, 0.05 s apart: the identified GAF is within the per-mode chain's
    accuracy of the surrogate's exact E(i omega) (test_surrogate: 1 %), entry by entry over the
    band, and the entries the theory leaves at zero stay below 1e-6 of the largest."""
    gaf, adapter = simultaneous
    band, exact, size, above = _band_sizes(gaf, adapter, surface, flight, psi)
    assert above.sum() >= 32  # the two 4 x 4 plane blocks
    rel = np.abs(gaf.E[band] - exact).max(axis=0) / size
    assert rel[above].max() < 0.01, rel
    assert np.abs(gaf.E[band]).max(axis=0)[~above].max() < 1e-6 * size.max()
    assert gaf.pulse_floor.min() > 0.9 and gaf.decay.max() < 1e-8


def test_simultaneous_gaf_matches_the_per_mode_gaf(simultaneous, identified, surface, flight, psi):
    """The theory is linear: the windows of the one run are the per-mode records, so the two
    GAFs agree to 1e-6 of every entry above the floor (measured about 6e-10, set by the next
    pulse's start q(0)/C = 1.4e-11 inside a window) and so do the poles' damping."""
    gaf, adapter = simultaneous
    per_mode, _ = identified
    assert np.array_equal(gaf.omega_rad_s, per_mode.omega_rad_s)
    band, _, size, above = _band_sizes(gaf, adapter, surface, flight, psi)
    rel = np.abs(gaf.E[band] - per_mode.E[band]).max(axis=0) / size
    assert rel[above].max() < 1e-6, rel.max()
    for unc in ("noise", "truncation"):
        assert gaf.E_uncertainty[unc].shape == per_mode.E_uncertainty[unc].shape
        # the window's last tenth still holds the pulse's own tail (q / C = 1e-7 at 20 ms from
        # its centre), so the measured uncertainty is not zero as in the 0.2 s records
        assert np.abs(gaf.E_uncertainty[unc][band]).max() < 1e-4 * size.max()


def test_simultaneous_poles_damping_matches_per_mode(simultaneous, identified, modes, flight):
    variant = Variant.from_params(
        {"density_kg_m3": flight.density_kg_m3, "speed_m_s": flight.speed_m_s}
    )
    poles = [solve_system(system_for(g, modes, variant)) for g in (simultaneous[0], identified[0])]
    s1 = np.array([p.s for p in poles[0]])
    s0 = np.array([p.s for p in poles[1]])
    assert len(s1) == len(s0) == 8
    assert np.abs(s1.real - s0.real).max() < 1e-6 * np.abs(s0.real).min()


def test_superposed_motion_is_the_sum_of_single_inputs(surface, flight, psi):
    """The contract's several-input motion: the surrogate's Cp' is the sum of each input's."""
    ad = SurrogateAdapter()
    steady = ad.steady(surface, flight)
    t = 2.5e-4 * np.arange(200)
    rng = np.random.default_rng(1)
    q = rng.standard_normal((t.size, 2)).cumsum(axis=0) * 1e-2
    both = ad.unsteady(surface, flight, PrescribedMotion(psi[0][[0, 5]], t, q), steady).cp
    one = [
        ad.unsteady(surface, flight, PrescribedMotion(psi[0][j], t, q[:, i]), steady).cp
        for i, j in enumerate((0, 5))
    ]
    ref = one[0] + one[1] - steady.cp[None, :]
    assert np.abs(both - ref).max() <= 1e-12 * np.abs(ref - steady.cp).max()
    mot = PrescribedMotion(psi[0][[0, 5]], t, q)
    assert np.allclose(mot.displacement(7), q[7, 0] * psi[0][0] + q[7, 1] * psi[0][5])
    with pytest.raises(ValueError, match=r"motion.q has shape \(200,\) for 2 fields"):
        PrescribedMotion(psi[0][[0, 5]], t, q[:, 0])


def test_projection_of_several_inputs_is_exact(surface, psi):
    """Eq. 10 with the area vectors of x0 + Psi_a q_a + Psi_b q_b computed directly at every step
    (an independent route, a loop over a few steps) against the quadratic form."""
    rng = np.random.default_rng(2)
    n_t = 5
    q = rng.standard_normal((n_t, 2)) * 0.3
    f = psi[0][[1, 6]] * 50.0  # large motion: the quadratic and cross terms matter
    dcp = rng.standard_normal((n_t, surface.n_panels))
    got = project_simultaneous(surface, dcp, q, f, psi[1])
    ref = np.empty_like(got)
    for k in range(n_t):
        a = panel_area_vectors(surface.nodes_m + q[k, 0] * f[0] + q[k, 1] * f[1], surface.blocks)
        ref[k] = -np.einsum("p,pk,npk->n", dcp[k], a, psi[1])
    assert np.abs(got - ref).max() <= 1e-10 * np.abs(ref).max()
    # one input: the per-mode projection
    one = project_simultaneous(surface, dcp, q[:, :1], f[:1], psi[1])
    assert np.allclose(one, project_pressure_on_modes(surface, dcp, q[:, 0], f[0], psi[1]))


def test_windows_are_the_per_mode_records(modes, surface, psi, flight):
    law = MotionLaw.from_params(DEFAULT_MOTION)
    exc = Excitation.from_params({**DEFAULT_MOTION, "excitation": "simultaneous"})
    assert exc.spacing_s == DEFAULT_MOTION["record_s"]  # null spacing: the record
    q = exc.q(law, 3)
    w = exc.window_steps(law)
    assert q.shape == (3 * w + 1, 3)
    for m in range(3):
        assert np.array_equal(q[m * w : (m + 1) * w + 1, m], law.q(law.time_grid()))
    run, _ = simultaneous_run(modes, surface, psi, flight, spacing_s=SPACING_S)
    parts = separate_inputs(run)
    assert [p.driving_mode for p in parts] == [str(m) for m in modes.mode_id]
    assert all(p.time_s[0] == 0 and p.time_s.size == 201 for p in parts)
    run.q[10, 1] = 1e-2  # another input moving in the first window
    with pytest.raises(ValueError, match="cannot be separated"):
        separate_inputs(run)


@pytest.mark.parametrize(
    "extra,match",
    [
        ({"excitation": "together"}, "use one of per_mode"),
        ({"excitation": "simultaneous", "pulse_spacing_s": 0.04}, "shorter than the pulse"),
        ({"excitation": "simultaneous", "pulse_spacing_s": 0.0501}, "whole number"),
        (  # a user's law that never rests: every window holds the other inputs
            {"excitation": "simultaneous", "law": "numpy:ones_like", "pulse_spacing_s": 0.1},
            "the inputs overlap",
        ),
    ],
)
def test_bad_excitation_is_refused(extra, match):
    with pytest.raises(ValueError, match=match):
        Excitation.from_params({**DEFAULT_MOTION, **extra})


def test_free_decay_tail_continues_damped_exponentials():
    """Two outputs sharing two damped modes (a decaying oscillation and a real decay): continued
    from 160 samples over 440 to the closed form's precision, and to the noise's order with
    noise; an input still rising (a growing term) is not continued."""
    t = 2.5e-4 * np.arange(600)
    osc, dec = np.exp(-30 * t) * np.cos(2 * np.pi * 60 * t), np.exp(-80 * t)
    osc_q = np.exp(-30 * t) * np.sin(2 * np.pi * 60 * t)
    y = np.stack([osc + 0.3 * dec, -0.5 * osc_q + 0.1 * dec], axis=1)
    assert np.abs(free_decay_tail(y[:160], 440) - y[160:]).max() < 1e-10
    noisy = y + 1e-4 * np.random.default_rng(0).standard_normal(y.shape)
    assert np.abs(free_decay_tail(noisy[:160], 440) - y[160:]).max() < 1e-3
    grow = np.exp(40 * t)[:, None]
    assert np.abs(free_decay_tail(grow[:160], 10)).max() < 1e-6 * grow[159, 0]
