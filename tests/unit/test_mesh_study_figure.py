"""The mesh study's pieces: a GAF of some driving modes only has, column for column, the
numbers of the full GAF; the band difference of the figure's legend; the figure itself."""

import numpy as np
import pytest
from figure_layout import assert_laid_out

from scripts.aero.identify_gaf import identify_gaf
from scripts.cfd.motion import gaussian_pulse
from scripts.common.artefacts import GAF, ModalForces

IDS = np.array(["m07_pitch", "m08_yaw", "m09_pitch"])
FLIGHT = dict(mach=0.855, alpha_deg=1.0, speed_m_s=287.03, reference_length_m=2.526)


def _runs():
    """One forced run per mode: e_n^(m) = q_m filtered by a decaying second-order response of
    gain, frequency and damping depending on (n, m) (closed form, no CFD)."""
    t = np.arange(801) * 2.5e-4
    q = gaussian_pulse(t, 0.325, 0.05, 0.1)
    rng = np.random.default_rng(3)
    runs = []
    for j, m in enumerate(IDS):
        force = np.empty((t.size, IDS.size))
        for i in range(IDS.size):
            w, z, g = 60.0 + 10 * i + 5 * j, 0.6, rng.uniform(0.5, 2.0) * 1e-3
            h = g * w * np.exp(-z * w * t) * np.sin(w * np.sqrt(1 - z**2) * t) * 2.5e-4
            force[:, i] = np.convolve(q, h)[: t.size]
        runs.append(ModalForces(m, IDS, t, q, force, ("test", "0"), FLIGHT))
    return runs


def _identify(runs, driving_modes=None):
    return identify_gaf(runs, 2.526, 287.03, 1.1, 1.0, 1e-3, 1e-2, driving_modes=driving_modes)


def test_a_gaf_of_some_driving_modes_has_the_full_gafs_columns_bit_for_bit(tmp_path):
    runs = _runs()
    full = _identify(runs)
    part = _identify([runs[2], runs[0]], driving_modes=["m09_pitch", "m07_pitch"])
    assert part.E.shape == (full.E.shape[0], 3, 2) and list(part.driving_mode_ids) == [
        "m09_pitch",
        "m07_pitch",
    ]
    for n in IDS:
        for m in ("m09_pitch", "m07_pitch"):
            np.testing.assert_array_equal(part.entry(n, m), full.entry(n, m))
    np.testing.assert_array_equal(part.omega_rad_s, full.omega_rad_s)
    part.to_h5(tmp_path / "gaf.h5", params={})
    back = GAF.from_h5(tmp_path / "gaf.h5")
    np.testing.assert_array_equal(back.entry("m08_yaw", "m07_pitch"), full.E[:, 1, 0])
    with pytest.raises(KeyError, match="m08_yaw is not a driving mode"):
        back.entry("m07_pitch", "m08_yaw")
    full.to_h5(tmp_path / "full.h5", params={})
    assert GAF.from_h5(tmp_path / "full.h5").driving_mode_ids is None
    with pytest.raises(ValueError, match=r"no forced-motion run for modes \['m08_yaw'\]"):
        _identify(runs[:1], driving_modes=["m08_yaw"])


def test_band_difference_is_the_relative_change_over_the_band():
    from scripts.mesh_study.mesh_study_figure import band_difference

    gaf = _identify(_runs())
    other = _identify(_runs())
    other.E = other.E.copy()
    band = gaf.k <= 1.1
    other.E[:, 0, 0] = gaf.E[:, 0, 0] * 1.03
    # beyond the band a change is not counted
    other.E[~band, 1, 0] = gaf.E[~band, 1, 0] * 10.0
    assert band_difference(other, gaf, "m07_pitch", "m07_pitch") == pytest.approx(0.03, rel=1e-12)
    assert band_difference(other, gaf, "m08_yaw", "m07_pitch") == 0.0


def test_the_mesh_study_figure_has_one_curve_per_mesh_and_the_band_limit(tmp_path):
    from scripts.mesh_study.mesh_study_figure import mesh_label, plot_mesh_study

    runs = _runs()
    a = _identify(runs)
    b = _identify(runs)
    b.E = b.E * 1.05
    mesh = {"axial_spacing_m": 0.5, "n_circumferential": 16, "nose_cells": 6}
    labels = {"A": mesh_label("A", mesh, 976), "B": mesh_label("B", mesh)}
    fig = plot_mesh_study(
        tmp_path / "f.png",
        {"A": a, "B": b},
        {"A": runs[0], "B": runs[0]},
        "m07_pitch",
        "m07_pitch",
        labels,
    )
    assert (tmp_path / "f.png").stat().st_size > 0
    assert_laid_out(fig)
    ax_t, ax_re, ax_im = fig.axes[:3]
    assert ax_im.get_xlabel() == r"$k = \omega L_{ref} / V$ (-)"
    assert (
        "m$^3$" in ax_re.get_ylabel() and "Im" in ax_im.get_ylabel() and "(s)" in ax_t.get_xlabel()
    )
    assert len(ax_re.get_lines()) == 2 + 2  # two meshes, band limit and zero line
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts[0].startswith("A: dx = 0.5 m, 16 around, nose 6 (976 panels); band diff. 4.76%")
