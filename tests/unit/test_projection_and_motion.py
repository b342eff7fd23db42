"""Projection of Eq. 10 and the pulse of Eq. 13 against closed forms."""

import math

import numpy as np
import pytest

from cfd_adapters.contract import panel_centroids
from scripts.aero.identify_gaf import fft_ratio
from scripts.aero.project_forces import (
    area_vector_polynomial,
    project_pressure_on_modes,
    project_simultaneous,
)
from scripts.cfd.motion import MotionLaw, gaussian_pulse, gaussian_pulse_spectrum, kappa_for_ratio


def _rigid_fields(surface):
    x = surface.nodes_m
    f = np.zeros((4, surface.n_nodes, 3))
    f[0, :, 1] = 1.0  # translation y
    f[1, :, 2] = 1.0  # translation z
    theta = np.array([0.0, 1.0, 0.0])  # rotation about y through (12, 0, 0)
    f[2] = np.cross(theta, x - np.array([12.0, 0.0, 0.0]))
    f[3] = np.cross(np.array([1.0, 0.0, 0.0]), x)  # roll
    return f


def test_uniform_pressure_on_closed_body_gives_no_generalized_force(surface):
    """Issue 2: a uniform pressure on the closed body does no work on translation modes, also with
    the normals and areas of the deformed (still closed) surface; on the undeformed body it does
    none on rigid rotations either (r x n integrates to zero on a closed surface)."""
    f = _rigid_fields(surface)
    cents = np.stack([panel_centroids(fi, surface.blocks) for fi in f])
    t = np.linspace(0.0, 1.0, 7)
    q = 0.05 * np.sin(3 * t)
    dcp = np.full((t.size, surface.n_panels), 0.7)
    scale = 0.7 * surface.panel_geometry().area_m2.sum()
    for driving in range(4):
        e = project_pressure_on_modes(surface, dcp, q, f[driving], cents)
        assert np.abs(e[:, :2]).max() < 1e-13 * scale
        e0 = project_pressure_on_modes(surface, dcp, 0 * q, f[driving], cents)
        assert np.abs(e0).max() < 1e-13 * scale * 30.0
    # and a pressure that is not uniform does work (the test can fail)
    dcp2 = dcp * (1 + surface.panel_geometry().centroid_m[:, 2])[None, :]
    assert (
        np.abs(project_pressure_on_modes(surface, dcp2, q, f[0], cents)[:, 1]).max() > 1e-3 * scale
    )


def test_area_vectors_are_exactly_quadratic_in_q(surface, psi):
    from cfd_adapters.contract import panel_area_vectors

    field = psi[0][0] * 50.0  # a large motion, so the quadratic term matters
    a0, a1, a2 = area_vector_polynomial(surface, field)
    for q in (0.3, -1.7, 2.5):
        direct = panel_area_vectors(surface.nodes_m + q * field, surface.blocks)
        assert np.allclose(a0 + q * a1 + q**2 * a2, direct, rtol=0, atol=1e-12)


def test_steady_pressure_on_deforming_panels_against_the_deformed_surface(surface, psi):
    """gaf.steady_pressure_term: the term equals -sum Cp0 (a(q) - a(0)) . Psi computed on the
    surface moved to each q (one mode, and two at once); a uniform Cp0 does no work on a
    translation, since every deformed surface stays closed; Cp0 = 0 adds nothing."""
    from cfd_adapters.contract import panel_area_vectors

    geo = surface.panel_geometry()
    cp0 = 0.3 - 0.8 * np.cos(geo.centroid_m[:, 0]) + 0.2 * geo.centroid_m[:, 2]
    fields = np.stack([psi[0][0], psi[0][1]]) * 40.0  # large: the quadratic part matters
    cents = np.stack([panel_centroids(f, surface.blocks) for f in fields])
    a0 = panel_area_vectors(surface.nodes_m, surface.blocks)

    def direct(x):
        da = panel_area_vectors(x, surface.blocks) - a0
        return -np.einsum("p,pk,npk->n", cp0, da, cents)

    q = np.array([0.0, 0.4, -1.1, 2.0])
    nothing = np.zeros((q.size, cp0.size))  # no unsteady pressure: the steady term alone
    one = project_pressure_on_modes(surface, nothing, q, fields[0], cents, cp0)
    want = np.stack([direct(surface.nodes_m + qi * fields[0]) for qi in q])
    assert np.abs(want).max() > 1e-2  # the term is not nothing on this body
    assert np.allclose(one, want, rtol=0, atol=1e-12 * np.abs(want).max())
    q2 = np.stack([q, q[::-1] * 0.5], axis=1)
    two = project_simultaneous(surface, nothing, q2, fields, cents, cp0)
    want2 = np.stack([direct(surface.nodes_m + a * fields[0] + b * fields[1]) for a, b in q2])
    assert np.allclose(two, want2, rtol=0, atol=1e-12 * np.abs(want2).max())
    # uniform steady pressure, translation modes: zero for any deformation
    f = _rigid_fields(surface)[:2]
    tcents = np.stack([panel_centroids(fi, surface.blocks) for fi in f])
    uni = project_pressure_on_modes(surface, nothing, q, fields[0], tcents, np.full(cp0.size, 0.7))
    assert np.abs(uni).max() < 1e-12 * geo.area_m2.sum()
    assert not project_pressure_on_modes(surface, nothing, q, fields[0], cents, 0 * cp0).any()
    # and it adds to the dCp projection, which without cp_steady is unchanged
    dcp = np.outer(q, cp0)
    both = project_pressure_on_modes(surface, dcp, q, fields[0], cents, cp0)
    alone = project_pressure_on_modes(surface, dcp, q, fields[0], cents)
    assert np.allclose(both - alone, one, rtol=0, atol=1e-12 * np.abs(want).max())


def test_pulse_spectrum_and_kappa_rule():
    C, T, kappa, dt = 0.325, 0.05, 0.1, 2.5e-4
    t = dt * np.arange(2001)
    q = gaussian_pulse(t, C, T, kappa)
    n = 1 << 15
    w = 2 * math.pi * np.fft.rfftfreq(n, dt)
    Q = dt * np.fft.rfft(q, n)
    band = w <= 500.0
    assert np.allclose(
        Q[band], gaussian_pulse_spectrum(w[band], C, T, kappa), rtol=0, atol=1e-10 * abs(Q[0])
    )
    assert q[0] / C == pytest.approx(math.exp(-25.0))
    k = kappa_for_ratio(0.907, 125.0, T)
    assert abs(gaussian_pulse_spectrum(125.0, C, T, k)) / abs(
        gaussian_pulse_spectrum(0.0, C, T, k)
    ) == pytest.approx(0.907)
    law = MotionLaw.from_params(
        dict(amplitude=C, window_s=T, kappa=kappa, time_step_s=dt, record_s=0.2)
    )
    # the floor is read on the FFT grid (spacing 3 rad/s here), so at most 3 rad/s short of 125
    floor = law.band_floor(125.0)
    assert (
        math.exp(-((125 * kappa * T) ** 2) / 4) <= floor <= math.exp(-((122 * kappa * T) ** 2) / 4)
    )


def test_fft_ratio_recovers_a_known_transfer_function():
    """e = a q + b q_dot (central differences): the ratio is a + b i sin(w dt)/dt exactly."""
    dt = 2.5e-4
    t = dt * np.arange(801)
    q = gaussian_pulse(t, 1.0, 0.05, 0.1)
    qd = np.gradient(q, dt, edge_order=2)
    e = np.stack([2.0 * q + 0.01 * qd, -3.0 * q], axis=1)
    w, ratio, _ = fft_ratio(t, q, e, 1 << 14)
    band = w < 150
    expect0 = 2.0 + 0.01j * np.sin(w * dt) / dt
    assert np.allclose(ratio[band, 0], expect0[band], rtol=1e-6)
    assert np.allclose(ratio[band, 1], -3.0, rtol=1e-12)


def test_user_time_law_and_bad_motion():
    law = MotionLaw.from_params(
        dict(
            law="numpy:sinc",
            amplitude=2.0,
            window_s=0.05,
            kappa=0.1,
            time_step_s=1e-3,
            record_s=0.1,
        )
    )
    t = law.time_grid()
    assert np.allclose(law.q(t), 2.0 * np.sinc(t))
    with pytest.raises(ValueError, match="motion.time_step_s"):
        MotionLaw.from_params(
            dict(amplitude=1, window_s=0.05, kappa=0.1, time_step_s=1e-3, record_s=0.2)
        )
    with pytest.raises(ValueError, match="motion.kappa"):
        MotionLaw.from_params(
            dict(amplitude=1, window_s=0.05, kappa=1.5, time_step_s=1e-5, record_s=0.2)
        )
    # kappa 0.5: q(0) = C exp(-1) = 0.37 C, an impulsive start (seen on a real SU2 run)
    with pytest.raises(
        ValueError, match=r"motion.kappa = 0.5: the pulse starts at q\(0\)/C = 0.37"
    ):
        MotionLaw.from_params(
            dict(amplitude=1, window_s=0.05, kappa=0.5, time_step_s=1e-5, record_s=0.2)
        )
    MotionLaw.from_params(  # kappa 0.19: q(0)/C = 9.8e-4, from rest
        dict(amplitude=1, window_s=0.05, kappa=0.19, time_step_s=1e-5, record_s=0.2)
    )
    with pytest.raises(ValueError, match="motion.law"):
        MotionLaw.from_params(
            dict(
                law="nonsense",
                amplitude=1,
                window_s=0.05,
                kappa=0.1,
                time_step_s=1e-4,
                record_s=0.2,
            )
        )


def test_a_user_law_is_known_by_its_source_file(tmp_path, monkeypatch):
    """The forced runs depend on the content of a user's law, not its name only: the hash of
    its module's file changes with the file (and is empty for the Gaussian pulse)."""
    import importlib
    import sys

    from scripts.cfd.motion import MotionLaw

    law_file = tmp_path / "my_law.py"
    law_file.write_text("import numpy as np\n\ndef q(t):\n    return np.sin(t)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    params = dict(law="my_law:q", amplitude=1.0, window_s=0.05, kappa=0.1)
    params.update(time_step_s=2.5e-4, record_s=0.1)
    first = MotionLaw.from_params(params).law_source_hash()
    law_file.write_text("import numpy as np\n\ndef q(t):\n    return np.sin(2 * t)\n")
    sys.modules.pop("my_law", None)
    importlib.invalidate_caches()
    second = MotionLaw.from_params(params).law_source_hash()
    assert len(first) == 64 and first != second
    assert MotionLaw.from_params({**params, "law": "gaussian"}).law_source_hash() == ""
