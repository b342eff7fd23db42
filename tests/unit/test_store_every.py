"""motion.store_every: the stored record keeps one CFD step in n (scripts/cfd/motion.py); checked
against the Gaussian pulse's closed-form spectrum and against the full-rate record's GAF."""

import math

import h5py
import numpy as np
import pytest

from cfd_adapters.su2 import SU2Adapter
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.aero.identify_gaf import identify_gaf
from scripts.cfd.cfd_unsteady import forced_run, worst_per_stored_step
from scripts.cfd.motion import (
    MAX_ALIASED_INPUT,
    Excitation,
    MotionLaw,
    aliased_input,
    gaussian_pulse_spectrum,
)
from scripts.common.artefacts import ModesOnSurface, UnsteadyCp
from tests.conftest import DEFAULT_MOTION
from tests.surrogate_chain import surrogate_runs


def test_aliased_input_is_the_pulse_spectrum_above_the_stored_nyquist():
    """For the Gaussian pulse |Q| falls monotonically, so the largest |Q| above pi / (n dt) is
    the closed form's value there: exp(-(omega kappa T)^2 / 4) of the peak."""
    law = MotionLaw.from_params(DEFAULT_MOTION)
    q = law.q(law.time_grid())
    for n in (8, 16, 32):
        w = math.pi / (n * law.time_step_s)
        exact = abs(gaussian_pulse_spectrum(w, 1.0, law.window_s, law.kappa)) / abs(
            gaussian_pulse_spectrum(0.0, 1.0, law.window_s, law.kappa)
        )
        assert aliased_input(q, law.time_step_s, n) == pytest.approx(exact, rel=0.05)
    # n = 4: above 3,142 rad/s the pulse is at round-off (the closed form says 3e-76)
    assert aliased_input(q, law.time_step_s, 4) < 1e-12


def test_auto_keeps_one_step_in_four_of_the_default_record_and_every_step_of_su2():
    law = MotionLaw.from_params(DEFAULT_MOTION)
    steps = law.time_grid().size - 1  # 800
    assert law.store_every is None  # auto
    assert SurrogateAdapter.exact_history() and not SU2Adapter.exact_history()
    assert law.store_stride(True, steps) == 4  # 8 would fold 2e-7 of the peak
    assert aliased_input(law.q(law.time_grid()), law.time_step_s, 8) > MAX_ALIASED_INPUT
    assert law.store_stride(False, steps) == 1
    # the stride divides the steps: 802 steps take 2, an odd count 1
    assert law.store_stride(True, 802) == 2 and law.store_stride(True, 801) == 1
    # a wider pulse has less high-frequency content: a longer stride
    wide = MotionLaw.from_params({**DEFAULT_MOTION, "window_s": 0.1})
    assert wide.store_stride(True, steps) == 8


def test_a_given_stride_is_kept_or_refused_in_one_line():
    ok = MotionLaw.from_params({**DEFAULT_MOTION, "store_every": 2})
    assert ok.store_stride(False, 800) == 2  # asked for: kept on an iterative code too
    with pytest.raises(ValueError, match=r"motion.store_every = 8: the input's spectrum above "):
        MotionLaw.from_params({**DEFAULT_MOTION, "store_every": 8}).store_stride(True, 800)
    with pytest.raises(ValueError, match=r"store_every = 3: does not divide the record's 800"):
        MotionLaw.from_params({**DEFAULT_MOTION, "store_every": 3}).store_stride(True, 800)
    for bad in (0, -4, 2.5, True, "sometimes"):
        with pytest.raises(ValueError, match=r"motion.store_every = .*: give auto or a whole"):
            MotionLaw.from_params({**DEFAULT_MOTION, "store_every": bad})


def test_the_stored_record_identifies_the_full_rate_gaf(modes, surface, psi, flight):
    """The same forced runs stored one step in 4 (auto) and every step: the GAFs agree to 1e-10
    of the largest entry (measured 8e-12), on the same frequency grid, with the same pulse
    floor and uncertainty; both as close to the exact frequency response."""
    full_motion = {**DEFAULT_MOTION, "store_every": 1}
    gafs = []
    for motion in (DEFAULT_MOTION, full_motion):
        runs, adapter = surrogate_runs(modes, surface, psi, flight, motion)
        gafs.append(
            identify_gaf(runs, flight.reference_length_m, flight.speed_m_s, 1.1, 1.0, 1e-3, 1e-2)
        )
        gafs[-1].steps = runs[0].time_s.size
    stored, full = gafs
    assert (stored.steps, full.steps) == (201, 801)
    np.testing.assert_array_equal(stored.omega_rad_s, full.omega_rad_s)
    scale = np.abs(full.E).max()
    assert np.abs(stored.E - full.E).max() < 1e-10 * scale
    np.testing.assert_allclose(stored.pulse_floor, full.pulse_floor, rtol=1e-10)
    for k in ("noise", "truncation"):
        np.testing.assert_allclose(
            stored.E_uncertainty[k], full.E_uncertainty[k], atol=1e-10 * scale
        )
    band = (full.k > 0) & (full.k <= 1.1)
    exact = adapter.frequency_response(surface, flight, psi[0], 1j * full.omega_rad_s[band])
    err = [np.abs(g.E[band] - exact).max() / scale for g in gafs]
    assert err[0] == pytest.approx(err[1], rel=1e-6)


def test_an_undecayed_record_moves_by_less_than_its_own_uncertainty(modes, surface, psi, flight):
    """compressible_potential: its convected wake has not decayed at the record's end (1e-5 to
    1e-4 of the peak), and the DFT's end-point term of a truncated record grows with the stored
    step: one step in 4 moves the GAF by about 2e-6 of its largest entry, uniformly over the
    band, within the identification's own bound (truncation + noise) at every entry and
    frequency, so the poles' damping bounds cover it."""
    driving = [str(modes.mode_id[0]), str(modes.mode_id[2])]  # the first two pitch modes
    options = {"theory": "compressible_potential"}
    gafs = []
    for motion in (DEFAULT_MOTION, {**DEFAULT_MOTION, "store_every": 1}):
        runs, _ = surrogate_runs(modes, surface, psi, flight, motion, options, driving)
        gafs.append(
            identify_gaf(
                runs,
                flight.reference_length_m,
                flight.speed_m_s,
                1.1,
                1.0,
                1e-3,
                1e-2,
                driving_modes=driving,
            )
        )
    stored, full = gafs
    dE = np.abs(stored.E - full.E)
    scale = np.abs(full.E).max()
    assert 1e-7 * scale < dE.max() < 1e-5 * scale  # measured 2.0e-6
    bound = full.E_uncertainty["truncation"] + full.E_uncertainty["noise"]
    assert np.all(dE <= bound)


def test_forced_run_stores_the_stride_and_the_worst_residual(modes, surface, psi, flight):
    ids = [str(m) for m in modes.mode_id]
    on_surface = ModesOnSurface(np.asarray(ids), psi[0], psi[1])
    steady = SurrogateAdapter().steady(surface, flight)
    run = forced_run(
        ids[:1], surface, flight, on_surface, steady.cp, DEFAULT_MOTION, None, "surrogate", {}
    )
    assert run.store_every == 4 and run.cp.shape == (201, surface.n_panels)
    np.testing.assert_allclose(np.diff(run.time_s), 1e-3, rtol=1e-9)
    # a run of all modes: the windows in stored samples
    exc = {"excitation": "simultaneous", "pulse_spacing_s": None}
    all_run = forced_run(
        ids[:2], surface, flight, on_surface, steady.cp, DEFAULT_MOTION, exc, "surrogate", {}
    )
    law = MotionLaw.from_params(DEFAULT_MOTION)
    assert all_run.window_steps == Excitation.from_params(DEFAULT_MOTION).window_steps(law) // 4
    assert all_run.cp.shape[0] == 2 * all_run.window_steps + 1
    # the inner residual of the steps not stored is kept as the worst since the last stored one
    res = np.array([1e-9, 1e-9, 5e-6, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 2e-9])
    np.testing.assert_array_equal(worst_per_stored_step(res, 4), [1e-9, 5e-6, 2e-9])
    assert worst_per_stored_step(res, 1) is res


def test_the_stride_goes_into_cp_h5(tmp_path):
    t = 1e-3 * np.arange(5)
    run = UnsteadyCp("m07_pitch", t, t, np.zeros((5, 3)), {}, ("surrogate", "1"), store_every=4)
    run.to_h5(tmp_path / "cp.h5", params={})
    with h5py.File(tmp_path / "cp.h5") as f:
        assert f.attrs["store_every"] == 4
    assert UnsteadyCp.from_h5(tmp_path / "cp.h5").store_every == 4
