"""GAF interpolation across a campaign grid (Mach or incidence sweeps) and its leave-one-out
error, on grids whose parameter dependence is known in closed form."""

from dataclasses import replace

import numpy as np
import pytest

from scripts.sensitivity.sweep import gaf_interpolant, gafs_on_common_k, sweep_poles


def _grid(gaf, values, law):
    return [replace(gaf, E=gaf.E * law(v)) for v in values]


def test_cubic_interpolation_is_exact_for_a_quadratic_dependence(identified, modes):
    gaf, _ = identified
    grid = np.array([0.80, 0.83, 0.855, 0.875, 0.90])
    law = lambda p: 1.0 + 8.0 * (p - 0.85) ** 2  # noqa: E731
    gafs = _grid(gaf, grid, law)
    k, E = gafs_on_common_k(gafs)
    mid = gaf_interpolant(grid, E, "cubic")(0.865)
    assert np.allclose(mid, E[2] / law(0.855) * law(0.865), rtol=1e-10, atol=1e-14)
    speeds = np.full(grid.size, gaf.speed_m_s)
    variant = {"density_kg_m3": 0.842}
    fine = np.linspace(0.80, 0.90, 5)
    poles, loo = sweep_poles(
        gafs, grid, speeds, fine, np.full(5, gaf.speed_m_s), variant, modes, "cubic"
    )
    assert loo["error_over_shift"].max() < 1e-8
    _, loo_lin = sweep_poles(
        gafs, grid, speeds, fine, np.full(5, gaf.speed_m_s), variant, modes, "linear"
    )
    # linear interpolation of a quadratic misses by 8 h1 h2 at the left-out point: visible
    assert loo_lin["error_over_shift"].max() > 1e-4
    assert set(poles["value"]) == set(fine) and len(poles) == 5 * len(modes.mode_id)
    # a larger aerodynamic operator moves every pole further from the axis
    z = poles[poles["mode"] == modes.mode_id[0]]["zeta"].to_numpy()
    assert z[0] > z[2] < z[4]


def test_reduced_frequency_resampling_and_range_checks(identified):
    gaf, _ = identified
    fast = replace(gaf, omega_rad_s=gaf.omega_rad_s * 1.1, speed_m_s=gaf.speed_m_s * 1.1)
    k, E = gafs_on_common_k([gaf, fast])
    assert np.allclose(E[0], E[1], rtol=1e-9, atol=1e-15)  # the same operator in k
    with pytest.raises(ValueError, match="outside the grid"):
        gaf_interpolant(np.array([0.0, 1.0, 2.0]), E[[0, 0, 0]], "cubic")(3.0)


def test_margin_over_the_sweep_follows_the_operator(identified, modes):
    """Divergence q_D scales as 1 / (size of E(0)): with E(p) = E law(p), q_div(p) law(p) is
    constant along the sweep."""
    from scripts.sensitivity.sweep import margin_over_sweep

    gaf, _ = identified
    grid = np.array([0.80, 0.85, 0.90, 0.95])
    law = lambda p: 1.0 + 20.0 * (p - 0.80)  # noqa: E731
    gafs = _grid(gaf, grid, law)
    fine = np.array([0.80, 0.86, 0.95])
    m = margin_over_sweep(
        gafs,
        grid,
        fine,
        np.full(3, gaf.speed_m_s),
        {"density_kg_m3": 0.842},
        modes,
        "cubic",
        {"through": "density", "q_ratio_max": 2.0, "n_points": 5},
    )
    qd = m["q_divergence_over_q_flight"].to_numpy() * law(fine)
    assert np.all(np.isfinite(qd)) and np.allclose(qd, qd[0], rtol=1e-6)
    assert not m["flutter_found"].any()  # the surrogate is stable up to twice q_flight


def test_linearity_comparison_measures_a_known_change(identified):
    from scripts.aero.linearity import compare_gafs

    gaf, _ = identified
    same = compare_gafs(gaf, gaf)
    assert len(same) == 32 and same["relative_difference"].max() == 0.0
    bent = replace(gaf, E=gaf.E * (1 + 0.03 * (gaf.omega_rad_s / 100.0) ** 2)[:, None, None])
    diff = compare_gafs(gaf, bent)
    band = gaf.omega_rad_s <= gaf.band_omega_max_rad_s
    w = gaf.omega_rad_s[band]
    # at most 3 % (omega_max / 100)^2 of the entry's largest value
    assert diff["relative_difference"].max() <= 0.03 * (w[-1] / 100.0) ** 2 + 1e-12
    assert diff["relative_difference"].min() > 0.0


def _two_speed_grid(gaf):
    """Three grid GAFs of different operators and speeds (the Mach sweep's speeds change)."""
    grid = np.array([0.80, 0.855, 0.90])
    laws = [1.0, 1.3, 0.8]
    speeds = gaf.speed_m_s * grid / 0.855
    gafs = [
        replace(gaf, E=gaf.E * (c + 0.1j * np.sin(gaf.omega_rad_s / 40.0))[:, None, None])
        for c in laws
    ]
    gafs = [
        replace(g, omega_rad_s=g.omega_rad_s * V / gaf.speed_m_s, speed_m_s=V)
        for g, V in zip(gafs, speeds, strict=True)
    ]
    return grid, gafs, speeds


def test_grid_gaf_is_the_tabulated_gaf_of_the_interpolated_table(identified):
    """GridGAF with the interpolation's weights, read at a speed, is TabulatedGAF of the
    interpolated table on that speed's omega grid (E and dE/domega), to round-off."""
    from scripts.sensitivity.sweep import gaf_interpolant, grid_weights
    from scripts.stability.flutter import GridGAF, TabulatedGAF

    gaf, _ = identified
    grid, gafs, _ = _two_speed_grid(gaf)
    k, E_grid = gafs_on_common_k(gafs)
    L = gaf.reference_length_m
    gg = GridGAF(k, E_grid, L)
    for kind in ("cubic", "linear"):
        for value, V in ((0.83, 270.0), (0.9, 310.0)):
            W = grid_weights(grid, [value], kind)
            tab = TabulatedGAF(k * V / L, gaf_interpolant(grid, E_grid, kind)(value))
            w = np.array([0.0, 3.3, 57.0, 0.97 * tab.omega_max])
            E, dE = gg.systems(np.repeat(W, w.size, 0), np.full(w.size, V)).at(np.arange(4), w)
            scale = np.abs(tab(w)).max()
            assert np.abs(E - tab(w)).max() <= 1e-12 * scale
            assert np.abs(dE - tab.d_domega(w)).max() <= 1e-12 * np.abs(tab.d_domega(w)).max()
            # the roots in chunks of one (a large batch's memory bound): the same numbers
            one = GridGAF(k, E_grid, L)
            one.GATHER_BYTES = 1
            E1, dE1 = one.systems(np.repeat(W, w.size, 0), np.full(w.size, V)).at(np.arange(4), w)
            assert np.array_equal(E1, E) and np.array_equal(dE1, dE)


def test_batched_sweep_equals_one_system_at_a_time(identified, modes):
    """The sweep's poles, leave-one-out, Monte Carlo and margin in batches (one g-method for
    every value) against the previous path: a GAF object and a case system per value, one
    g-method (or margin sweep) per system."""
    from dataclasses import replace as dc_replace

    from scripts.common.artefacts import GAF
    from scripts.flutter.flutter_margin import margin_sweep
    from scripts.sensitivity.sweep import margin_over_sweep, monte_carlo_over_grid
    from scripts.stability.case_system import Variant, solve_system, system_for

    gaf, _ = identified
    grid, gafs, speeds = _two_speed_grid(gaf)
    k, E_grid = gafs_on_common_k(gafs)
    L = gaf.reference_length_m
    variant = {"density_kg_m3": 0.842}

    def one_system(value, V, rho=0.842, fac=None):
        E = gaf_interpolant(grid, E_grid, "cubic")(value)
        g = GAF(gaf.mode_ids, k * V / L, E, L, V, gaf.flight, gaf.adapter, 0.0)
        sys_ = system_for(g, modes, Variant.from_params({"density_kg_m3": rho, "speed_m_s": V}))
        if fac is not None:
            w = sys_.omega_rad_s * fac
            sys_ = dc_replace(sys_, omega_rad_s=w, K=np.diag(w**2 * np.diag(sys_.M)))
        return sys_

    fine = np.array([0.80, 0.82, 0.87, 0.90])
    fine_speeds = np.interp(fine, grid, speeds)
    poles, loo = sweep_poles(gafs, grid, speeds, fine, fine_speeds, variant, modes, "cubic")
    for value, V in zip(fine, fine_speeds, strict=True):
        ref = np.array([p.s for p in solve_system(one_system(value, V))])
        got = poles[poles["value"] == value]
        s = got["s_real_rad_s"].to_numpy() + 1j * got["s_imag_rad_s"].to_numpy()
        assert np.abs(s - ref).max() <= 1e-10 * np.abs(ref).max()
    assert len(loo) == len(modes.mode_id)  # one interior point
    values, mc = monte_carlo_over_grid(
        gafs, grid, speeds, variant, modes, "cubic", 0.85, 0.03, 12, 7, 0.05, 0.02
    )
    rng = np.random.default_rng(7)
    rng.standard_normal(12)
    rho = 0.842 * (1 + 0.05 * rng.standard_normal(12))
    fac = 1 + 0.02 * rng.standard_normal((12, len(modes.mode_id)))
    for i, v in enumerate(values):
        sys_ = one_system(v, float(np.interp(v, grid, speeds)), rho[i], fac[i])
        ref = np.array([p.s for p in solve_system(sys_)])
        assert np.abs(mc[i] - ref).max() <= 1e-10 * np.abs(ref).max()
    for through in ("density", "speed"):
        spec = {"through": through, "q_ratio_max": 2.5, "n_points": 6}
        m = margin_over_sweep(gafs, grid, fine, fine_speeds, variant, modes, "cubic", spec)
        for j, (value, V) in enumerate(zip(fine, fine_speeds, strict=True)):
            one = margin_sweep(one_system(value, V), through, 2.5, 6)
            ref = one.summary().iloc[0]
            assert m["q_divergence_over_q_flight"][j] == pytest.approx(
                ref["q_divergence_over_q_flight"], rel=1e-10
            )
            assert m["flutter_found"][j] == ref["flutter_found"]


def test_margin_sweep_equals_the_tracked_sweep_on_the_tabulated_gaf(identified, modes):
    """margin_sweep (the batched margin_sweeps for one system, GAF read in k) against the
    tracked sweep of one g-method per point on the case's TabulatedGAF (through density) or on
    the GAF rescaled to each speed (through speed): the same branches, poles to round-off."""
    import math

    from scripts.flutter.flutter_margin import margin_sweep, tracked_sweep
    from scripts.stability.case_system import Variant, rescale_gaf_speed, system_for
    from scripts.stability.flutter import TabulatedGAF, g_method

    gaf, _ = identified
    v = Variant.from_params({"density_kg_m3": 0.842, "speed_m_s": gaf.speed_m_s})
    sys_ = system_for(gaf, modes, v)
    q0, V0 = sys_.q_dyn_pa, gaf.speed_m_s
    for through in ("density", "speed"):

        def solve(x, start, through=through):
            tab = sys_.tabulated
            if through == "speed":
                g = rescale_gaf_speed(sys_.gaf, V0 * math.sqrt(x))
                tab = TabulatedGAF(g.omega_rad_s, g.E)
            return g_method(sys_.M, sys_.K, x * q0, tab, C=sys_.C, start=start)

        x = np.linspace(0.0, 3.0, 7)[(1 if through == "speed" else 0) :]
        ref = tracked_sweep(x, solve, list(sys_.mode_ids))
        m = margin_sweep(sys_, through, 3.0, 7)
        # at low speed the band k_max V / L shrinks below the top roots: lost in both
        assert np.array_equal(np.isnan(m.sweep.s), np.isnan(ref.s))
        assert np.isnan(ref.s).any() == (through == "speed")
        assert np.nanmax(np.abs(m.sweep.s - ref.s)) <= 1e-10 * np.nanmax(np.abs(ref.s))
