"""The aero-stage figures (issue 13 item 1) on synthetic artefacts: each plotting function writes
a PNG and labels its axes; the band integral of the maps against closed forms; the split of the
entries into in-plane, out-of-plane and cross maps."""

import math

import numpy as np
import pytest
from figure_layout import assert_laid_out

from scripts.cfd.motion import gaussian_pulse, gaussian_pulse_spectrum
from scripts.common.artefacts import GAF, ModalForces
from scripts.figures.aero_figures import (
    band_integral,
    band_maps,
    k_max_of,
    plot_band_map,
    plot_forces,
    plot_gaf_row,
    plot_pulse,
    pulse_spectrum,
)

IDS = ["m07_pitch", "m08_yaw", "m09_yaw", "m10_pitch"]
PLANES = {m: m.split("_")[1] for m in IDS}
FLIGHT = {
    "mach": 0.855,
    "alpha_deg": 1.0,
    "speed_m_s": 287.03,
    "density_kg_m3": 0.842,
    "reference_length_m": 2.526,
}
L, V = FLIGHT["reference_length_m"], FLIGHT["speed_m_s"]
K_MAX = 1.1


def _gaf(E=None, omega=None) -> GAF:
    """A GAF on the 4 modes, tabulated to 1.25 k_max on a 1 rad/s grid (k_max between samples)."""
    omega_max = K_MAX * V / L
    if omega is None:
        omega = np.arange(0.0, 1.25 * omega_max, 1.0)
    if E is None:
        k = omega * L / V
        E = np.zeros((omega.size, 4, 4), complex)
        for n in range(4):
            for m in range(4):
                E[:, n, m] = (1.0 + n + 4 * m) * (1.0 + 0.3j * k) * (0.1 if n != m else 1.0)
    return GAF(
        np.array(IDS),
        omega,
        E,
        L,
        V,
        FLIGHT,
        ("synthetic", "0"),
        omega_max,
        pulse_floor=np.full(4, 0.9),
        decay=np.zeros(4),
    )


def _run(driving: str) -> ModalForces:
    t = 2.5e-4 * np.arange(801)
    q = gaussian_pulse(t, 0.325, 0.05, 0.1)
    f = np.stack([np.gradient(q, t) * 1e-3 * (i + 1) for i in range(4)], axis=1)
    return ModalForces(driving, np.array(IDS), t, q, f, ("synthetic", "0"), FLIGHT)


def _png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    assert not list(path.parent.glob(".*partial*")), "temporary file left behind"


def test_pulse_figure_labels_band_and_floor(tmp_path):
    gaf = _gaf()
    runs = [_run(m) for m in IDS]
    q0 = abs(gaussian_pulse_spectrum(0.0, 0.325, 0.05, 0.1))
    fig = plot_pulse(
        tmp_path / "pulse.png",
        runs,
        gaf,
        1e-3,
        1.0,
        lambda w: np.abs(gaussian_pulse_spectrum(w, 0.325, 0.05, 0.1)) / q0,
    )
    _png(tmp_path / "pulse.png")
    assert_laid_out(fig)
    ax_t, ax_k = fig.axes[:2]
    assert ax_t.get_xlabel() == "t (s)" and ax_t.get_ylabel().startswith("q (-)")
    assert "omega L_{ref} / V" in ax_k.get_xlabel() and "(-)" in ax_k.get_xlabel()
    assert ax_k.get_ylabel() == "|Q(k)| / max |Q| (-)"
    assert ax_k.get_yscale() == "log"
    labels = ax_k.get_legend_handles_labels()[1]
    assert any("band limit" in s and f"{K_MAX:.3g}" in s for s in labels)
    assert any("pulse floor" in s for s in labels) and any("required floor" in s for s in labels)
    # four runs with the same pulse: one curve, not four
    assert len(ax_t.get_lines()) == 1
    # the band limit is drawn at k_max
    vlines = [ln for ln in ax_k.get_lines() if np.ptp(ln.get_xdata()) == 0]
    assert any(math.isclose(ln.get_xdata()[0], K_MAX, rel_tol=1e-12) for ln in vlines)


def test_pulse_spectrum_matches_closed_form():
    """The sampled, zero-padded spectrum of the Gaussian pulse is its continuous transform."""
    t = 2.5e-4 * np.arange(801)
    q = gaussian_pulse(t, 0.325, 0.05, 0.1)
    omega, mag = pulse_spectrum(t, q, 1.0)
    exact = np.abs(gaussian_pulse_spectrum(omega, 0.325, 0.05, 0.1))
    band = omega <= 125.0
    np.testing.assert_allclose(mag[band], exact[band] / exact[0], rtol=1e-9)
    assert omega[1] <= 1.0  # the resolution asked for


def test_forces_figure(tmp_path):
    fig = plot_forces(tmp_path / "forces_m08_yaw.png", _run("m08_yaw"), PLANES)
    _png(tmp_path / "forces_m08_yaw.png")
    assert_laid_out(fig)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "t (s)"
    assert ax.get_ylabel() == r"$e_n^{(m)}(t) / q_D$ (m$^3$)"
    assert "m08_yaw" in ax.get_title() and "out-of-plane" in ax.get_title()
    lines = [ln for ln in ax.get_lines() if ln.get_label().startswith("n = ")]
    assert len(lines) == 4  # one curve per projection mode
    style = {ln.get_label().split("n = ")[1]: ln.get_linestyle() for ln in lines}
    assert style["m09_yaw"] == "-" and style["m07_pitch"] == "--"  # other plane dashed
    assert fig.legends and len(fig.legends[0].get_texts()) == 4
    # the time axis ends after the response (1.5 x its last time above 1e-3 of the peak)
    assert 0.04 < ax.get_xlim()[1] < 0.1


def test_gaf_row_figure(tmp_path):
    gaf = _gaf()
    fig = plot_gaf_row(tmp_path / "row.png", gaf, "m07_pitch", PLANES)
    _png(tmp_path / "row.png")
    assert_laid_out(fig)
    ax_re, ax_im = fig.axes[:2]
    assert ax_re.get_ylabel() == "Re $E_{nm}$ (m$^3$)"
    assert ax_im.get_ylabel() == "Im $E_{nm}$ (m$^3$)"
    assert "omega L_{ref} / V" in ax_im.get_xlabel()
    assert any("band limit" in t.get_text() for t in ax_re.texts)
    curves = [ln for ln in ax_re.get_lines() if ln.get_label().startswith("m = ")]
    assert len(curves) == 4
    # the plotted data are the row's entries against k
    np.testing.assert_allclose(curves[1].get_xdata(), gaf.k)
    np.testing.assert_allclose(curves[1].get_ydata(), gaf.E[:, 0, 1].real)
    im_curves = [ln for ln in ax_im.get_lines() if np.ptp(ln.get_xdata()) > 0]
    np.testing.assert_allclose(im_curves[3].get_ydata(), gaf.E[:, 0, 3].imag)


def test_band_integral_closed_forms():
    """Trapezoidal rule on the GAF's k grid, closed at k_max by linear interpolation:
    E constant -> |E| k_max; |E| = a k -> a k_max^2 / 2 (both exact for the rule), with k_max
    falling between two samples of the grid."""
    omega = np.arange(0.0, 1.25 * K_MAX * V / L, 1.0)
    k = omega * L / V
    c = (3.0 - 4.0j) * np.ones((1, 4, 4))
    gaf = _gaf(np.broadcast_to(c, (omega.size, 4, 4)).copy(), omega)
    kmax = k_max_of(gaf)
    assert math.isclose(kmax, K_MAX, rel_tol=1e-12)
    assert not np.isclose(k, kmax).any()  # k_max between samples: the interpolated end matters
    np.testing.assert_allclose(band_integral(gaf), 5.0 * K_MAX, rtol=1e-12)
    a = 2.0 * np.exp(1j * np.arange(16).reshape(4, 4))
    gaf = _gaf(a[None] * k[:, None, None], omega)
    np.testing.assert_allclose(band_integral(gaf), 2.0 * K_MAX**2 / 2.0, rtol=1e-12)


def test_band_integral_needs_the_band():
    omega = np.arange(0.0, 100.0, 1.0)  # stops below omega_max = 125 rad/s
    gaf = _gaf(np.ones((omega.size, 4, 4), complex), omega)
    with pytest.raises(ValueError, match="k_max"):
        band_integral(gaf)


def test_plane_split_of_the_maps(tmp_path):
    """A pitch-pitch entry goes to the in-plane map, yaw-yaw to the out-of-plane one, pitch-yaw
    and yaw-pitch to the cross map; each shows the integral the map's image holds."""
    omega = np.arange(0.0, 1.25 * K_MAX * V / L, 1.0)
    E = np.zeros((omega.size, 4, 4), complex)
    E[:, 3, 0] = 7.0  # n = m10_pitch, m = m07_pitch: in-plane
    E[:, 1, 2] = 5.0j  # n = m08_yaw, m = m09_yaw: out-of-plane
    E[:, 0, 1] = 0.5  # n = m07_pitch, m = m08_yaw: cross
    E[:, 2, 3] = -0.25  # n = m09_yaw, m = m10_pitch: cross
    gaf = _gaf(E, omega)
    maps = band_maps(gaf, PLANES)
    (rows, cols, block) = maps["in_plane"][0]
    assert rows == cols == ["m07_pitch", "m10_pitch"]
    np.testing.assert_allclose(block, [[0.0, 0.0], [7.0 * K_MAX, 0.0]], atol=1e-12)
    (rows, cols, block) = maps["out_of_plane"][0]
    assert rows == cols == ["m08_yaw", "m09_yaw"]
    np.testing.assert_allclose(block, [[0.0, 5.0 * K_MAX], [0.0, 0.0]], atol=1e-12)
    (r1, c1, b1), (r2, c2, b2) = maps["cross"]
    assert r1 == c2 == ["m07_pitch", "m10_pitch"] and c1 == r2 == ["m08_yaw", "m09_yaw"]
    np.testing.assert_allclose(b1, [[0.5 * K_MAX, 0.0], [0.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(b2, [[0.0, 0.0], [0.0, 0.25 * K_MAX]], atol=1e-12)
    for which, n_panels in (("in_plane", 1), ("out_of_plane", 1), ("cross", 2)):
        path = tmp_path / f"gaf_band_{which}.png"
        fig = plot_band_map(path, gaf, PLANES, which)
        _png(path)
        assert_laid_out(fig)
        axes = [ax for ax in fig.axes if ax.images]
        assert len(axes) == n_panels
        for ax, (rows, cols, block) in zip(axes, maps[which], strict=True):
            assert ax.get_xlabel() == "driving mode m (motion)"
            assert ax.get_ylabel() == "projection mode n (force)"
            assert [t.get_text() for t in ax.get_yticklabels()] == rows
            assert [t.get_text() for t in ax.get_xticklabels()] == cols
            np.testing.assert_allclose(np.asarray(ax.images[0].get_array()), block)
        cbar = [ax for ax in fig.axes if not ax.images]
        assert cbar and "(m$^3$)" in cbar[0].get_ylabel()
    # the cross map's title gives its largest entry against the largest same-plane one
    assert f"{100 * 0.5 / 7.0:.2g} %" in fig._suptitle.get_text()


@pytest.fixture(scope="module")
def coarse(vehicle, modes):
    """A coarse surface mesh (0.5 m x 16 around: 1/8 of the default panels, which the figure
    draws twice per mode) and the modes on it by rigid sections: (surface, (nodes, centroids))."""
    from scripts.mesh.rigid_sections import expand_rigid_sections
    from scripts.mesh.surface_mesh import build_surface_mesh

    surface = build_surface_mesh(vehicle["geometry"], 0.5, 16, 6)
    nodes = expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.nodes_m)
    cents = expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.panel_geometry().centroid_m)
    return surface, (nodes, cents)


def test_modes_on_surface_figure(tmp_path, modes, coarse):
    """The form of Fig. 5: one panel per selected mode, seen normal to its bending plane, titled
    with its id, frequency and plane, the largest displacement scaled to the given share of the
    vehicle's length."""
    from scripts.common.artefacts import ModesOnSurface
    from scripts.figures.modes_on_surface_figure import plot_modes_on_surface

    surface, psi = coarse
    mos = ModesOnSurface(np.asarray(modes.mode_id), psi[0], psi[1])
    path = tmp_path / "modes_on_surface.png"
    fig = plot_modes_on_surface(path, surface, mos, modes, 0.05)
    _png(path)
    assert_laid_out(fig)
    panels = [ax for ax in fig.axes if ax.get_title()]  # not the colour bar
    assert len(panels) == len(modes.mode_id) == 8
    length = float(np.ptp(surface.nodes_m[:, 0]))
    for i, (ax, m, f, p) in enumerate(
        zip(panels, modes.mode_id, modes.frequency_hz, modes.plane, strict=True)
    ):
        assert ax.get_title().startswith(f"{m}: f = {f:.3g} Hz, {p}")
        assert ax.get_ylabel() == ("y (m)" if p == "yaw" else "z (m)")
        # one outline and one filled collection per block of cells, the outlines first
        nb = len(surface.blocks)
        assert len(ax.collections) == 2 * nb
        und = [q for c in ax.collections[:nb] for q in c.get_paths()]
        dfm = [q for c in ax.collections[nb:] for q in c.get_paths()]
        assert len(dfm) == len(und) == surface.n_panels
        # the largest displacement of the drawn (projected) nodes is 5 % of the length
        lateral = 1 if p == "yaw" else 2
        d = np.concatenate([a.vertices - b.vertices for a, b in zip(dfm, und, strict=True)])
        psi_in_plane = np.abs(psi[0][i][:, [0, lateral]]).max()
        peak = np.linalg.norm(psi[0][i], axis=1).max()
        assert np.abs(d).max() == pytest.approx(0.05 * length * psi_in_plane / peak, rel=1e-9)
    assert panels[-1].get_xlabel() == "x (m)"
    assert "(-)" in [ax for ax in fig.axes if not ax.get_title()][0].get_ylabel()
    assert "5%" in fig._suptitle.get_text()


def test_modes_on_surface_figure_shows_the_fe_grid_points(tmp_path, modes, coarse):
    """With the grid points of the mapping in the file, each panel draws them moved by the same
    scale factor times their own displacement; the title names the mapping."""
    from scripts.common.artefacts import ModesOnSurface
    from scripts.figures.modes_on_surface_figure import plot_modes_on_surface

    surface, psi = coarse
    x = modes.beam_x_m
    grid = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    mos = ModesOnSurface(
        np.asarray(modes.mode_id), psi[0], psi[1], grid, modes.shapes[..., :3], "rbf test"
    )
    path = tmp_path / "m.png"
    fig = plot_modes_on_surface(path, surface, mos, modes, 0.05)
    _png(path)
    assert_laid_out(fig)
    panels = [ax for ax in fig.axes if ax.get_title()]
    length = float(np.ptp(surface.nodes_m[:, 0]))
    for i, (ax, p) in enumerate(zip(panels, modes.plane, strict=True)):
        (line,) = ax.lines
        lateral = 1 if p == "yaw" else 2
        s = 0.05 * length / np.linalg.norm(psi[0][i], axis=1).max()
        np.testing.assert_allclose(line.get_xdata(), x + s * modes.shapes[i, :, 0])
        np.testing.assert_allclose(line.get_ydata(), s * modes.shapes[i, :, lateral])
    assert "FE grid points" in panels[0].get_legend().get_texts()[0].get_text()
    assert "(rbf test)" in fig._suptitle.get_text()
