"""GAF interpolation across a campaign grid (Mach or incidence sweeps) and its leave-one-out
error, on grids whose parameter dependence is known in closed form."""

from dataclasses import replace

import numpy as np
import pytest

from scripts.sensitivity.sweep import gafs_on_common_k, interpolate_gaf, sweep_poles


def _grid(gaf, values, law):
    return [replace(gaf, E=gaf.E * law(v)) for v in values]


def test_cubic_interpolation_is_exact_for_a_quadratic_dependence(identified, modes):
    gaf, _ = identified
    grid = np.array([0.80, 0.83, 0.855, 0.875, 0.90])
    law = lambda p: 1.0 + 8.0 * (p - 0.85) ** 2  # noqa: E731
    gafs = _grid(gaf, grid, law)
    k, E = gafs_on_common_k(gafs)
    mid = interpolate_gaf(grid, E, 0.865, "cubic")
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
        interpolate_gaf(np.array([0.0, 1.0, 2.0]), E[[0, 0, 0]], 3.0, "cubic")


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
