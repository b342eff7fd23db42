"""Every figure kind of the workflow laid out by its margins in inches (scripts/common/
figure_file.py, no layout engine), checked by tests/figure_layout.py on the default vehicle's
data (the session's selected modes, the GAF the surrogate chain identifies on the test surface,
its forced runs): every text on the canvas, none over another axes or another text, the legends
below the tick labels. The modes on the surface and the mesh study's figure are checked in
their own tests (tests/unit/test_aero_figures.py, tests/unit/test_mesh_study_figure.py)."""

from dataclasses import replace

import numpy as np
import pytest
from figure_layout import assert_laid_out, layout_problems
from matplotlib.figure import Figure
from surrogate_chain import surrogate_runs

import scripts.common.figure_file as figure_file
from scripts.stability.case_system import Variant, solve_system, system_for

VARIANT = {"density_kg_m3": 0.842, "speed_m_s": 287.03}


@pytest.fixture
def saved(monkeypatch):
    """The figures the steps write, in order (the file still written)."""
    figs = []
    original = figure_file.save_png

    def record(fig, path):
        figs.append(fig)
        return original(fig, path)

    monkeypatch.setattr(figure_file, "save_png", record)
    return figs


def _planes(modes):
    return {str(i): str(p) for i, p in zip(modes.mode_id, modes.plane, strict=True)}


def test_the_checker_finds_what_the_constrained_layout_engine_used_to_prevent():
    """Without margins a y label leaves the canvas; a legend at the bottom edge over the x
    tick labels is found; the same figure with margins passes."""
    fig = Figure(figsize=(3.0, 2.0))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1e-4], label="a line")
    ax.set_ylabel("a long y label (units)")
    ax.set_xlabel("x (-)")
    figure_file.place_axes(fig, ax, left=0.0, right=0.0, bottom=0.0, top=0.0)
    problems = layout_problems(fig)
    assert any("leaves the canvas" in p for p in problems)
    fig = Figure(figsize=(3.0, 2.5))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a line")
    ax.set_xlabel("x (-)")
    fig.legend(loc="lower center", bbox_to_anchor=(0.5, 0.0))
    figure_file.place_axes(fig, ax, left=0.6, right=0.2, bottom=0.25, top=0.2)
    assert any("legend" in p for p in layout_problems(fig))
    fig = Figure(figsize=(3.0, 2.5))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a line")
    ax.set_xlabel("x (-)")
    below = figure_file.legend_below(fig)
    figure_file.place_axes(fig, ax, left=0.6, right=0.2, bottom=below + 0.5, top=0.2)
    assert_laid_out(fig)


def test_aero_figures(tmp_path, identified, modes, surface, psi, flight):
    from scripts.figures.aero_figures import plot_band_map, plot_forces, plot_gaf_row, plot_pulse

    gaf, _ = identified
    planes = _planes(modes)
    ids = [str(m) for m in gaf.mode_ids]
    runs, _ = surrogate_runs(modes, surface, psi, flight, driving=[ids[0], ids[1]])
    figs = [plot_pulse(tmp_path / "pulse.png", runs, gaf, 1e-3, 1.0)]
    figs += [plot_forces(tmp_path / f"f{i}.png", r, planes) for i, r in enumerate(runs)]
    figs += [plot_gaf_row(tmp_path / f"r{m}.png", gaf, m, planes) for m in ids[:2]]
    figs += [
        plot_band_map(tmp_path / f"{w}.png", gaf, planes, w)
        for w in ("in_plane", "out_of_plane", "cross")
    ]
    for fig in figs:
        assert_laid_out(fig)


def _step(sm_input, params, out, main):
    from types import SimpleNamespace

    main(
        SimpleNamespace(
            input=SimpleNamespace(**sm_input),
            output=SimpleNamespace(**out),
            params=SimpleNamespace(**params),
            log=[],
        )
    )


def test_stability_figures(tmp_path, identified, modes, saved):
    """The pole map and the eigenvector table of the stability step, on the identified GAF and
    on the same GAF with the sign of Im E flipped (every pole unstable: the longest legend)."""
    from scripts.stability import stability

    gaf, _ = identified
    for name, g in (("ok", gaf), ("flipped", replace(gaf, E=np.conj(gaf.E)))):
        d = tmp_path / name
        d.mkdir()
        g.to_h5(d / "gaf.h5", params={})
        modes.to_h5(d / "modes.h5")
        out = {k: str(d / f) for k, f in [("poles", "p.csv"), ("eigenvectors", "e.csv")]}
        out |= {k: str(d / f) for k, f in [("png", "p.png"), ("h5", "p.h5")]}
        out["eigenvectors_png"] = str(d / "e.png")
        _step(
            {"gaf": str(d / "gaf.h5"), "modes": str(d / "modes.h5"), "linearity": []},
            {
                "case": name,
                "variant": dict(VARIANT),
                "flutter": {"method": "g", "tolerance": 1e-10, "sweep_points": 800},
                "judgement": {"use_linearity": False},
            },
            out,
            stability.main,
        )
    assert len(saved) == 4
    for fig in saved:
        assert_laid_out(fig)


def test_sensitivity_and_margin_figures(tmp_path, identified, modes, saved):
    """The comparison with the reference, the Monte Carlo cloud, the flutter margin's V-g,
    V-f and root locus, and the sweep's damping and margin curves."""
    import pandas as pd

    from scripts.flutter.flutter_margin import margin_sweep, write_margin_outputs
    from scripts.sensitivity.pole_sensitivity import plot_uncertainty
    from scripts.sensitivity.sweep import plot_sweep
    from scripts.stability.comparison import plot_comparison, pole_columns
    from scripts.stability.sensitivity import monte_carlo

    gaf, _ = identified
    sys_ = system_for(gaf, modes, Variant.from_params(VARIANT))
    poles = solve_system(sys_, 1e-10)
    w1 = float(np.min(modes.omega_rad_s))
    s = np.array([p.s for p in poles])
    ids = [sys_.mode_ids[p.start_mode] for p in poles]
    planes = [sys_.planes[p.start_mode] for p in poles]
    ref = pole_columns(ids, planes, s, w1)
    case = pole_columns(ids, planes, s * (1 + 2e-4) - 3e-3 * abs(s), w1)
    plot_comparison(tmp_path / "c.png", ref, case, "density_+15 against the reference")
    mc = monte_carlo(sys_, VARIANT["density_kg_m3"], VARIANT["speed_m_s"], 0.05, 0.02, 50, 1)
    plot_uncertainty(tmp_path / "u.png", mc, sys_, w1, "reference: 50 samples")
    m = margin_sweep(sys_, "density", 3.0, 11)
    out = {k: str(tmp_path / f"{k}.x") for k in ("margin", "sweep")}
    out |= {k: str(tmp_path / f"{k}.png") for k in ("vg", "vf", "rootlocus")}
    write_margin_outputs(m, w1, out, "reference: flutter margin through density")
    values = np.linspace(0.8, 0.9, 5)
    rows = [
        {"value": v, "mode": i, "plane": pl, "zeta": -p.real / abs(p) * (1 + v)}
        for v in values
        for i, pl, p in zip(ids, planes, s, strict=True)
    ]
    margin = pd.DataFrame(
        {
            "value": values,
            "q_ratio_max": 3.0,
            "q_flutter_over_q_flight": np.nan,
            "q_divergence_over_q_flight": 40.0 + values,
        }
    )
    for mg in (None, margin):
        plot_sweep(tmp_path / "s.png", pd.DataFrame(rows), values, "mach", "Mach sweep", mg)
    assert len(saved) == 7
    for fig in saved:
        assert_laid_out(fig)


@pytest.mark.parametrize("n_modes, first", [(2, 7), (12, 7), (12, 101)])
def test_aero_figures_of_few_and_many_modes(tmp_path, n_modes, first):
    """The legends below the axes grow with the modes (four a row): the bottom margin with
    them; the band maps' size with the blocks, their margins with the mode ids (an FE
    model's mode 101 and up)."""
    from scripts.cfd.motion import gaussian_pulse
    from scripts.common.artefacts import GAF, ModalForces
    from scripts.figures.aero_figures import plot_band_map, plot_forces, plot_gaf_row, plot_pulse

    ids = [f"m{first + i:02d}_{'pitch' if i % 2 == 0 else 'yaw'}" for i in range(n_modes)]
    planes = {m: m.split("_")[1] for m in ids}
    flight = dict(VARIANT, mach=0.855, alpha_deg=1.0, reference_length_m=2.526)
    omega = np.arange(0.0, 160.0, 1.0)
    k = omega * 2.526 / 287.03
    scale = np.arange(1, n_modes + 1)
    E = (1.0 + 0.3j * k)[:, None, None] * (scale[:, None] * scale[None, :] * 1e-3)
    gaf = GAF(np.array(ids), omega, E, 2.526, 287.03, flight, ("synthetic", "0"), 125.0)
    t = 2.5e-4 * np.arange(801)
    q = gaussian_pulse(t, 0.325, 0.05, 0.1)
    f = np.stack([np.gradient(q, t) * 1e-3 * (i + 1) for i in range(n_modes)], axis=1)
    run = ModalForces(ids[0], np.array(ids), t, q, f, ("synthetic", "0"), flight)
    figs = [plot_pulse(tmp_path / "p.png", [run], gaf, 1e-3, 1.0)]
    figs.append(plot_forces(tmp_path / "f.png", run, planes))
    figs.append(plot_gaf_row(tmp_path / "r.png", gaf, ids[-1], planes))
    figs += [
        plot_band_map(tmp_path / f"{w}.png", gaf, planes, w)
        for w in ("in_plane", "out_of_plane", "cross")
    ]
    for fig in figs:
        assert_laid_out(fig)


@pytest.mark.parametrize("n_modes, plane", [(2, "pitch"), (12, "pitch"), (12, "torsion")])
def test_the_eigenvector_figure_of_few_and_many_modes(tmp_path, n_modes, plane, saved):
    from scripts.stability.flutter import Pole
    from scripts.stability.stability import eigenvector_table, plot_eigenvectors

    rng = np.random.default_rng(3)
    poles = [
        Pole(complex(-0.01, 25.0 * (i + 1)), rng.standard_normal(n_modes) + 0j, i, 3, True)
        for i in range(n_modes)
    ]
    ids = [f"m{101 + i}_{plane if i % 2 == 0 else 'yaw'}" for i in range(n_modes)]
    table = eigenvector_table(poles, ids)
    plot_eigenvectors(tmp_path / "e.png", table, poles, "frequency_+5: aeroelastic eigenvectors")
    (fig,) = saved
    assert_laid_out(fig)
