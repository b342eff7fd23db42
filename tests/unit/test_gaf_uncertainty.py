"""The GAF's measured uncertainty and its propagation to the damping of every pole.

The identification's estimate (noise amplified by the pulse floor, truncation of an undecayed
response, a drift) against the exact error of synthetic records; the first-order damping bound
against closed-form roots and against the g-method solved again on a perturbed GAF; the flags
of the stability step (poles.csv, log, figure) on the surrogate reference case, on noisy
surrogate records, and on a GAF whose aerodynamic damping has the wrong sign.
"""

import logging
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from scripts.aero.identify_gaf import identify_gaf
from scripts.aero.linearity import compare_gafs, linearity_uncertainty
from scripts.cfd.motion import MotionLaw
from scripts.common.artefacts import GAF, ModalForces
from scripts.stability.case_system import CaseSystem, Variant, solve_system, system_for
from scripts.stability.flutter import TabulatedGAF, g_method
from scripts.stability.sensitivity import gaf_perturbation_bound
from scripts.stability.stability import damping_uncertainty, flag_poles, pole_table

MOTION = dict(
    law="gaussian", amplitude=0.325, window_s=0.05, kappa=0.1, time_step_s=2.5e-4, record_s=0.2
)
REFERENCE = {"density_kg_m3": 0.842, "speed_m_s": 287.03}


# ------------------------------------------------------------------ estimate of the uncertainty
def _identify_one(t, q, f):
    """GAF of one record, band 0..100 rad/s (k_max 1 at V 100 m/s, L 1 m); the floor and decay
    limits wide open: the uncertainty is what is tested, not the refusal."""
    run = ModalForces("m1", np.array(["m1"]), t, q, f[:, None], ("test", "1"), {})
    return identify_gaf([run], 1.0, 100.0, 1.0, 1.0, 1e-6, 1.0)


def _dft(f, t, omega):
    return np.exp(-1j * np.outer(omega, t)) @ f


def test_estimate_bounds_the_error_of_noise_late_response_and_drift():
    law = MotionLaw.from_params(MOTION)
    t = law.time_grid()
    q = law.q(t)
    a = 2.0e-3  # exact E = a (force proportional to q)
    peak = a * q.max()
    exact = _identify_one(t, q, a * q)
    assert np.abs(exact.E[:, 0, 0] - a).max() < 1e-15
    assert all(np.all(v == 0.0) for v in exact.E_uncertainty.values())
    band = exact.omega_rad_s <= exact.band_omega_max_rad_s

    # white noise of 1e-3 of the peak: below the noise term everywhere, and of its order
    rng = np.random.default_rng(3)
    g = _identify_one(t, q, a * q + 1e-3 * peak * rng.standard_normal(t.size))
    err = np.abs(g.E[band, 0, 0] - a)
    noise = g.E_uncertainty["noise"][band, 0, 0]
    assert (err / noise).max() < 1.0
    # |FFT(noise)| / (3 sigma sqrt(N)) is Rayleigh with median sqrt(ln 2) / 3 = 0.28
    assert 0.15 < np.median(err / noise) < 0.45

    # a late response decaying with tau = 30 ms, 3e-4 of the peak at the end (passes the decay
    # check of 1e-2): the error against the transform of the infinite record
    tau, w0 = 0.03, 40.0
    t_long = law.time_step_s * np.arange(16001)
    late = (
        0.05
        * peak
        * np.where(
            t_long > 0.05, np.exp(-(t_long - 0.05) / tau) * np.cos(w0 * (t_long - 0.05)), 0.0
        )
    )
    f_long = a * law.q(t_long) + late
    g = _identify_one(t, q, f_long[: t.size])
    assert g.decay[0] < 1e-3
    w = g.omega_rad_s[band]
    e_inf = _dft(f_long, t_long, w) / _dft(law.q(t_long), t_long, w)
    err = np.abs(g.E[band, 0, 0] - e_inf)
    trunc = g.E_uncertainty["truncation"][band, 0, 0]
    assert err.max() > 1e-8 * a  # the record does miss something
    assert (err / trunc).max() < 1.0
    # conservative by the tail-to-record scaling, but within a factor of 20 at its worst point
    assert (err / trunc).max() > 0.05

    # a drift (a level the steady subtraction left, 1e-3 of the peak) through the whole record:
    # the truncation term is its exact error at omega = 0 and bounds it elsewhere
    c = 1e-3 * peak
    g = _identify_one(t, q, a * q + c)
    err = np.abs(g.E[band, 0, 0] - a)
    total = g.E_uncertainty["truncation"][band, 0, 0] + g.E_uncertainty["noise"][band, 0, 0]
    assert np.all(err <= total * (1 + 1e-9))
    assert err[0] == pytest.approx(g.E_uncertainty["truncation"][0, 0, 0], rel=1e-9)


# ------------------------------------------------------------ propagation: closed-form checks
def _system(omega, E, M, K, q, dE=None) -> CaseSystem:
    n = M.shape[0]
    ids = [f"q{i + 1}" for i in range(n)]
    g = GAF(np.array(ids), omega, E, 1.0, 1.0, {}, ("test", "1"), float(omega[-1]), None, None, dE)
    w = np.sqrt(np.diag(K) / np.diag(M))
    return CaseSystem(ids, ["pitch"] * n, M, np.zeros_like(M), K, w, q, g, TabulatedGAF(omega, E))


def test_damping_bound_single_dof_against_the_closed_form_root():
    """m s^2 + k - q_D (a + b s) = 0 has closed-form roots, and the g-method is exact for an E
    linear in s. A complex change delta of a, |delta| = d: |delta Re s| <= q_D d / |2 m s - q_D b|,
    reached for the worst phase."""
    m, w0, q, a, b = 1.0, 20.0, 1.0e4, -2.0e-3, -2.0e-4
    omega = np.arange(0.0, 60.0, 0.5)
    E = (a + 1j * omega * b)[:, None, None].astype(complex)
    d = 1.0e-4
    sys_ = _system(omega, E, np.eye(1) * m, np.eye(1) * m * w0**2, q)
    pole = solve_system(sys_, 1e-13)[0]
    s0 = np.roots([m, -q * b, m * w0**2 - q * a])
    s0 = s0[s0.imag > 0][0]
    assert pole.s == pytest.approx(s0, rel=1e-12)
    bound = gaf_perturbation_bound(sys_, [pole], np.full(E.shape, d))[0, 0]
    assert bound == pytest.approx(q * d / abs(2 * m * s0 - q * b), rel=1e-9)
    roots = {}
    for phi in np.linspace(0.0, 2 * np.pi, 73):
        r = np.roots([m, -q * b, m * w0**2 - q * (a + d * np.exp(1j * phi))])
        roots[phi] = r[np.argmin(np.abs(r - s0))]
    ratios = np.array([abs(s1.real - s0.real) for s1 in roots.values()]) / bound
    assert ratios.max() <= 1.0 + 1e-5
    assert ratios.max() > 0.999
    # the g-method solved again on the perturbed table gives the closed-form root
    phi = list(roots)[int(np.argmax(ratios))]
    E1 = E + d * np.exp(1j * phi)
    again = solve_system(_system(omega, E1, np.eye(1) * m, np.eye(1) * m * w0**2, q), 1e-13)
    assert again[0].s == pytest.approx(roots[phi], rel=1e-10)
    assert abs(again[0].s.real - s0.real) == pytest.approx(bound, rel=1e-3)


def test_damping_bound_three_dof_against_the_g_method_solved_again():
    """Coupled 3-DOF system, E = A0 + i omega A1 - omega^2 A2 with full matrices: a known change
    delta E (|delta E_ij| = d_ij, constant in omega) changes Re s by no more than the bound; for
    the worst phases (aligned with the left and right eigenvectors) it reaches it."""
    rng = np.random.default_rng(11)
    n = 3
    M = np.diag([1.0, 1.3, 0.8])
    w = np.array([18.0, 41.0, 66.0])
    K = M @ np.diag(w**2)
    A0, A1, A2 = (rng.normal(size=(n, n)) * s for s in (1e-3, 2e-5, 1e-7))
    A1 -= np.diag([3e-5, 2e-5, 2e-5])  # aerodynamic damping on the diagonal
    omega = np.arange(0.0, 100.0, 0.5)
    E = A0[None] + 1j * omega[:, None, None] * A1[None] - omega[:, None, None] ** 2 * A2[None]
    q = 4.0e4
    D = np.abs(rng.normal(size=(n, n))) * 2e-7  # |delta E_ij| per entry, m^3
    sys_ = _system(omega, E, M, K, q)
    base = solve_system(sys_, 1e-13)
    bound = gaf_perturbation_bound(sys_, base, np.broadcast_to(D, E.shape))[:, 0]
    assert np.all(bound > 0)
    # small against the damping: the first-order regime the bound is for
    assert np.all(bound < 0.05 * np.abs([p.s.real for p in base]))

    def change(dE):
        new = g_method(M, K, q, TabulatedGAF(omega, E + dE[None]), tol=1e-13)
        new = sorted(new, key=lambda p: p.start_mode)
        return np.array([a.s.real - b.s.real for a, b in zip(new, base, strict=True)])

    for _ in range(12):  # random phases, random magnitudes within the bound
        dE = D * rng.uniform(0, 1, (n, n)) * np.exp(2j * np.pi * rng.uniform(size=(n, n)))
        assert np.all(np.abs(change(dE)) <= bound * (1 + 1e-2))
    for j, p in enumerate(base):  # worst phases for pole j
        # the g-method's E near the axis: E(i omega) + sigma dE/ds, dE/ds = A1 + 2 i omega A2
        sigma, w_p = p.s.real, p.s.imag
        E_g = A0 + 1j * w_p * A1 - w_p**2 * A2 + sigma * (A1 + 2j * w_p * A2)
        u_, _, vh = np.linalg.svd(p.s**2 * M + K - q * E_g)
        u, v = vh[-1].conj(), u_[:, -1]
        align = np.conj(np.outer(v.conj(), u))
        align /= np.abs(align)
        worst = max(abs(change(D * align * np.exp(1j * th))[j]) for th in np.linspace(0, 6.2, 32))
        assert worst <= bound[j] * (1 + 1e-2)
        assert worst > 0.97 * bound[j]


# ---------------------------------------------------------------- flags of the stability step
def test_surrogate_reference_poles_are_stable_and_their_sign_is_known(identified, modes):
    """The default reference case on the surrogate (8 modes, default mesh and pulse): no memory
    in the flow, so the record's tail is exactly zero and so is the identification's uncertainty.
    Every pole is stable with its sign known; nothing is flagged."""
    gaf, _ = identified
    assert all(np.all(v == 0.0) for v in gaf.E_uncertainty.values())
    sys_ = system_for(gaf, modes, Variant.from_params(REFERENCE))
    poles = solve_system(sys_)
    t = flag_poles(
        pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s),
        damping_uncertainty(sys_, poles),
    )
    assert not t["unstable"].any() and t["damping_sign_known"].all()
    assert (t["damping_uncertainty_rad_s"] == 0).all()
    assert t["damping_uncertainty_linearity_rad_s"].isna().all()
    # the first pole (first pitch bending, 3.95 Hz): Re(s) = -0.0158 rad/s
    assert t["s_real_rad_s"].iloc[0] == pytest.approx(-0.0158, abs=5e-4)


def test_surrogate_linearity_check_as_uncertainty(identified, modes, surface, psi, flight):
    """The linearity check of the reference point (every forced run again at twice the
    amplitude): the surrogate's GAF changes by roundoff, so does the damping bound."""
    from surrogate_chain import DEFAULT_MOTION, identify_surrogate_gaf

    gaf, _ = identified
    twice, _ = identify_surrogate_gaf(
        modes,
        surface,
        psi,
        flight,
        {**DEFAULT_MOTION, "amplitude": 2 * DEFAULT_MOTION["amplitude"]},
    )
    table = compare_gafs(gaf, twice)
    dE = linearity_uncertainty(table, list(gaf.mode_ids))
    assert dE.max() < 1e-10 * np.abs(gaf.E).max()  # the surrogate is linear to roundoff
    g = replace(
        gaf, E_uncertainty={**gaf.E_uncertainty, "linearity": np.broadcast_to(dE, gaf.E.shape)}
    )
    sys_ = system_for(g, modes, Variant.from_params(REFERENCE))
    poles = solve_system(sys_)
    t = flag_poles(
        pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s),
        damping_uncertainty(sys_, poles),
    )
    assert t["damping_sign_known"].all() and not t["unstable"].any()
    lin = t["damping_uncertainty_linearity_rad_s"].to_numpy()
    assert np.all(lin > 0) and np.all(lin < 1e-8 * np.abs(t["s_real_rad_s"]))


def _noisy_gaf(runs, level, seed):
    """The GAF of the surrogate records with white noise of ``level`` times each record's peak
    added to the generalized forces (what an unconverged CFD leaves)."""
    rng = np.random.default_rng(seed)
    noisy = [
        replace(
            r,
            force_m3=r.force_m3
            + level * np.abs(r.force_m3).max() * rng.standard_normal(r.force_m3.shape),
        )
        for r in runs
    ]
    return identify_gaf(noisy, 2.526, 287.03, 1.1, 1.0, 1e-3, 1e-2)


def _flagged(gaf, modes, **variant):
    sys_ = system_for(gaf, modes, Variant.from_params({**REFERENCE, **variant}))
    poles = solve_system(sys_)
    table = pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s)
    return flag_poles(table, damping_uncertainty(sys_, poles))


@pytest.fixture(scope="module")
def runs(modes, surface, psi, flight):
    from surrogate_chain import surrogate_runs

    return surrogate_runs(modes, surface, psi, flight)[0]


def test_noisy_records_bound_the_change_and_leave_the_first_pair_open(runs, identified, modes):
    """Noise of 1e-5 and 1e-3 of the peak on every record: the poles of the noisy GAF move from
    the exact ones by less than the bound computed from the noisy records alone; at 1e-3 the
    bound exceeds |Re(s)| of the first bending pair (aerodynamic zeta 6e-4): its sign is open."""
    clean = _flagged(identified[0], modes)
    for level, open_modes in [(1e-5, []), (1e-3, ["m07_pitch", "m08_yaw"])]:
        t = _flagged(_noisy_gaf(runs, level, 0), modes)
        moved = np.abs(t["s_real_rad_s"] - clean["s_real_rad_s"])
        assert np.all(moved <= t["damping_uncertainty_rad_s"]), (level, moved)
        assert np.all(t["damping_uncertainty_noise_rad_s"] > 0)
        assert np.all(t["damping_uncertainty_truncation_rad_s"] > 0)
        unknown = list(t.loc[~t["damping_sign_known"], "dominant_mode"])
        assert all(m in unknown for m in open_modes), (level, unknown)
        if level == 1e-5:
            assert unknown == []
            assert np.all(t["damping_uncertainty_rad_s"] < 0.05 * np.abs(t["s_real_rad_s"]))
        else:
            first = t.iloc[:2]
            assert np.all(first["damping_uncertainty_rad_s"] > np.abs(first["s_real_rad_s"]))


def test_negative_structural_damping_is_flagged_unstable(identified, modes):
    """C = -2 zeta omega m with zeta = 1e-3 moves every pole right by zeta omega, more than its
    aerodynamic damping (zeta 6e-4 for the first bending pair, less for the others): every pole
    is unstable, and flagged so."""
    gaf, _ = identified
    sys_ = system_for(gaf, modes, Variant.from_params(REFERENCE))
    base = solve_system(sys_)
    neg = replace(sys_, C=-np.diag(2e-3 * sys_.omega_rad_s * np.diag(sys_.M)))
    poles = solve_system(neg)
    t = flag_poles(
        pole_table(poles, neg.mode_ids, neg.planes, neg.omega_rad_s),
        damping_uncertainty(neg, poles),
    )
    for p, b in zip(poles, base, strict=True):
        w = sys_.omega_rad_s[p.start_mode]
        assert p.s.real - b.s.real == pytest.approx(1e-3 * w, rel=0.02)
    assert t["unstable"].all() and t["damping_sign_known"].all()


@pytest.fixture
def restore_logging():
    root = logging.getLogger()
    saved = (list(root.handlers), root.level)
    yield
    for h in list(root.handlers):
        if h not in saved[0]:
            root.removeHandler(h)
            h.close()
    for h in saved[0]:
        if h not in root.handlers:
            root.addHandler(h)
    root.setLevel(saved[1])


def _run_stability_step(folder, gaf, modes, linearity: pd.DataFrame | None = None):
    """scripts/stability/stability.py's main on files, as Snakemake calls it."""
    from scripts.stability import stability

    folder.mkdir()
    gaf.to_h5(folder / "gaf.h5", params={})
    modes.to_h5(folder / "modes.h5")
    lin = []
    if linearity is not None:
        linearity.to_csv(folder / "linearity.csv", index=False)
        lin = [str(folder / "linearity.csv")]
    out = {
        k: str(folder / f)
        for k, f in [
            ("poles", "poles.csv"),
            ("eigenvectors", "eigenvectors.csv"),
            ("png", "poles.png"),
            ("h5", "poles.h5"),
            ("eigenvectors_png", "eigenvectors.png"),
        ]
    }
    sm = SimpleNamespace(
        input=SimpleNamespace(
            gaf=str(folder / "gaf.h5"), modes=str(folder / "modes.h5"), linearity=lin
        ),
        output=SimpleNamespace(**out),
        params=SimpleNamespace(
            case=folder.name,
            variant=dict(REFERENCE),
            flutter={"method": "g", "tolerance": 1e-10, "sweep_points": 800},
            judgement={"use_linearity": linearity is not None},
        ),
        log=[str(folder / "step.log")],
    )
    stability.main(sm)
    for h in logging.getLogger().handlers:
        h.flush()
    return pd.read_csv(out["poles"]), (folder / "step.log").read_text(), folder


def test_step_flags_a_gaf_with_the_sign_of_im_e_flipped(
    tmp_path, identified, modes, restore_logging
):
    """E -> conj(E): the aerodynamic damping changes sign, every pole is unstable by its
    (exact, zero) uncertainty: poles.csv says so, the log has one WARNING line per pole, the
    figure is drawn; the same GAF unflipped gives no warning at all."""
    gaf, _ = identified
    ok, log_ok, _ = _run_stability_step(tmp_path / "reference", gaf, modes)
    assert not ok["unstable"].any() and ok["damping_sign_known"].all()
    assert " WARNING " not in log_ok
    flipped = replace(gaf, E=np.conj(gaf.E))
    t, text, folder = _run_stability_step(tmp_path / "flipped", flipped, modes)
    assert {"unstable", "damping_uncertainty_rad_s", "damping_sign_known"} <= set(t.columns)
    assert t["unstable"].all() and t["damping_sign_known"].all()
    assert np.allclose(t["s_real_rad_s"], -ok["s_real_rad_s"], rtol=0.05)
    warnings = [line for line in text.splitlines() if " WARNING " in line and "UNSTABLE" in line]
    assert len(warnings) == len(t)
    for mode, line in zip(t["dominant_mode"], warnings, strict=True):
        assert f"({mode}," in line and "its sign is known" in line
    assert (folder / "poles.png").stat().st_size > 10_000


def test_step_with_the_linearity_input_flags_open_signs(tmp_path, runs, modes, restore_logging):
    """A noisy GAF (1e-3 of the peak) and a linearity table: the linearity column is filled, the
    first bending pair's damping sign is not known, and the log says so for exactly those."""
    gaf = _noisy_gaf(runs, 1e-3, 0)
    ids = list(gaf.mode_ids)
    lin = pd.DataFrame(
        [
            {
                "projection_mode": m,
                "driving_mode": m,
                "max_abs_E_m3": 1e-3,
                "relative_difference": 1e-4,
            }
            for m in ids
        ]
    )
    t, text, folder = _run_stability_step(tmp_path / "noisy", gaf, modes, lin)
    assert np.all(t["damping_uncertainty_linearity_rad_s"] > 0)
    total = t[[f"damping_uncertainty_{s}_rad_s" for s in ("noise", "truncation", "linearity")]]
    assert np.allclose(t["damping_uncertainty_rad_s"], total.sum(axis=1), rtol=1e-12)
    unknown = list(t.loc[~t["damping_sign_known"], "dominant_mode"])
    assert {"m07_pitch", "m08_yaw"} <= set(unknown)
    lines = [line for line in text.splitlines() if "DAMPING SIGN NOT KNOWN" in line]
    assert len(lines) == len(unknown)
    assert all(" WARNING " in line for line in lines)
    assert not t["unstable"].any()
    from scripts.common.h5io import read_h5

    d, a = read_h5(folder / "poles.h5")
    assert np.allclose(d["damping_uncertainty_rad_s"], t["damping_uncertainty_rad_s"])
    assert '"use_linearity": true' in a["params_json"]
