"""Step: GAF matrix by FFT ratio, q_D E_nm(i omega) = FFT(e_n^(m)) / FFT(q_m) (Eq. 12).

Both signals are zero-padded to the requested frequency resolution; this evaluates their
transforms on a finer grid and is exact once the response has decayed inside the record, which
is checked (else leakage). The pulse spectrum must stay above a floor over the band of interest
0 <= omega <= k_max V / L_ref, else the ratio divides by noise. dt cancels in the ratio.

Measured uncertainty of E, per entry and frequency (stored with the GAF, ``E_uncertainty``):
what is left in the last part of the record (``tail_fraction`` of it, after the pulse and the
response it drives) is what the identification cannot explain, and it enters twice.

- noise, amplified where the pulse spectrum is small (the pulse floor): the tail about its own
  linear trend is taken as white noise of RMS sigma over the whole record, whose transform has
  RMS sigma sqrt(N); dE_noise = c sigma sqrt(N) / |Q(omega)| with the coverage factor c
  (``noise_coverage``, 3: a Rayleigh-distributed |FFT(noise)| exceeds it with probability
  exp(-9) = 1.2e-4).
- truncation, the response not decayed at the end of the record: the transform of the tail,
  scaled from the tail's length to the record's, dE_trunc = |FFT(e on the tail)| / (phi |Q|)
  with phi the tail's share of the record. It bounds the part of a response decaying with a time
  constant up to the record length that the record misses beyond its end, and equals the error
  of a level (a drift, a steady part not removed) present through the whole record.

Both assume the prescribed motion has ended before the tail (the default Gaussian pulse has:
q / C < 1e-100 there), so that everything in the tail is response, noise or drift.

All modes in one run (``motion.excitation: simultaneous``): input m is the pulse shifted by m
windows of w steps (scripts.cfd.motion.Excitation), so the response of the linear system is
e_n(t) = sum_m h_nm * q_m. :func:`separate_inputs` cuts the record into the inputs' windows; in
window m only q_m moves, and what else the window holds is the tail of the responses to the
earlier inputs, which has decayed by the end of their windows (the same ``max_decay`` check, per
window, and the truncation uncertainty, which measures exactly that tail). Each window is then a
record of one input, identified by the same FFT ratio: the GAF artefact is the same.
"""

import logging
import math

import numpy as np

from scripts.cfd.motion import MAX_INPUT_OVERLAP
from scripts.common.artefacts import GAF, ModalForces

log = logging.getLogger(__name__)


def fft_ratio(
    time_s: np.ndarray, q: np.ndarray, force: np.ndarray, n_fft: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """omega grid, rfft(force)/rfft(q) per column, and |rfft(q)| (n_fft >= len(q))."""
    dt = float(time_s[1] - time_s[0])
    qf = np.fft.rfft(q, n_fft)
    ef = np.fft.rfft(force, n_fft, axis=0)
    omega = 2.0 * math.pi * np.fft.rfftfreq(n_fft, dt)
    return omega, ef / qf[:, None], np.abs(qf)


def identification_uncertainty(
    q: np.ndarray,
    force: np.ndarray,
    n_fft: int,
    tail_fraction: float = 0.1,
    noise_coverage: float = 3.0,
) -> tuple[np.ndarray, np.ndarray]:
    """(noise, truncation) bounds on |delta rfft(force)/rfft(q)|, each (n_fft // 2 + 1, n).

    ``force`` is (n_steps, n); the tail is its last ``tail_fraction`` (at least 8 samples).
    """
    n_t = q.size
    if not 0.0 < tail_fraction < 1.0:
        raise ValueError(f"gaf.uncertainty.tail_fraction = {tail_fraction!r}: give (0, 1)")
    n_tail = min(n_t, max(8, int(math.ceil(tail_fraction * n_t))))
    qabs = np.abs(np.fft.rfft(q, n_fft))
    qabs = np.where(qabs > 0, qabs, np.finfo(float).tiny)[:, None]
    tail = np.asarray(force, dtype=float)[-n_tail:]
    x = np.arange(n_tail, dtype=float)
    coef = np.polynomial.polynomial.polyfit(x, tail, 1)  # (2, n): level and slope per entry
    resid = tail - (coef[0][None, :] + x[:, None] * coef[1][None, :])
    sigma = np.sqrt(np.mean(resid**2, axis=0))
    noise = noise_coverage * sigma[None, :] * math.sqrt(n_t) / qabs
    only_tail = np.zeros((n_t, tail.shape[1]))
    only_tail[-n_tail:] = tail
    trunc = np.abs(np.fft.rfft(only_tail, n_fft, axis=0)) * (n_t / n_tail) / qabs
    return noise, trunc


def free_decay_tail(
    y: np.ndarray, n_ahead: int, max_order: int = 12, rtol: float = 1e-6
) -> np.ndarray:
    """Continue a free decay ``y`` (n, n_out) by ``n_ahead`` samples: a sum of damped
    exponentials z_k^t common to all outputs (matrix pencil on the outputs' stacked Hankel
    matrices, the order where the singular values fall below ``rtol`` of the largest, at most
    ``max_order``), amplitudes per output by least squares; growing terms (|z| >= 1) dropped.
    The free response of a linear system after its input has stopped is such a sum (its
    transfer function is rational), so this is the response's memory beyond the data."""
    n, n_out = y.shape
    rows = max(2, n // 3)
    cols = n - rows
    if cols < 2 or not np.any(y):
        return np.zeros((n_ahead, n_out))
    hank = np.concatenate(
        [np.lib.stride_tricks.sliding_window_view(y[:, j], rows + 1).T for j in range(n_out)],
        axis=1,
    )  # (rows + 1, n_out * (cols))
    u, sv, _ = np.linalg.svd(hank[:-1], full_matrices=False)
    order = int(min(max_order, np.sum(sv > rtol * sv[0])))
    if order == 0:
        return np.zeros((n_ahead, n_out))
    up = u[:, :order]
    # the pencil reduced to the signal subspace: z = eig(U^H Y1 pinv(U^H Y0))
    a = up.conj().T @ hank[1:]
    b = up.conj().T @ hank[:-1]
    z = np.linalg.eigvals(a @ np.linalg.pinv(b))
    z = z[np.abs(z) < 1.0]
    if z.size == 0:
        return np.zeros((n_ahead, n_out))
    k = np.arange(n + n_ahead)
    vand = z[None, :] ** k[:, None]
    amp, *_ = np.linalg.lstsq(vand[:n], y.astype(complex), rcond=None)
    return (vand[n:] @ amp).real


def separate_inputs(
    run: ModalForces, max_overlap: float = MAX_INPUT_OVERLAP, tail: str = "none"
) -> list[ModalForces]:
    """The records of each input of a run of several (``window_steps`` set); a per-mode run as
    it is. Window m is steps [m w, (m + 1) w] with its time from 0, the same grid as a per-mode
    record of w + 1 samples. A window in which another input moves (more than ``max_overlap``
    of the window's own peak) cannot be separated: a one-line error.

    ``tail="free_decay"``: before window m + 1 is cut, the response to input m after its pulse
    (where |q_m| < 1e-6 of its peak, to the window's end) is continued as a free decay
    (:func:`free_decay_tail`) through the rest of the record and subtracted from it, so that the
    tail of one input's response does not fall into the next input's column. Window m itself
    stays as a per-mode record of the same length (its tail is cut, as there)."""
    if run.window_steps is None:
        return [run]
    if tail not in ("none", "free_decay"):
        raise ValueError(f"GAF: tail = {tail!r}: use none or free_decay")
    w = int(run.window_steps)
    ids = run.driving_modes
    q = np.asarray(run.q, dtype=float)
    if q.ndim != 2 or q.shape[1] != len(ids) or q.shape[0] < len(ids) * w + 1:
        raise ValueError(
            f"GAF: run of modes {run.driving_mode} has q of shape {q.shape} for {len(ids)} inputs "
            f"in windows of {w} steps; rerun the forced run"
        )
    force = np.array(run.force_m3, dtype=float)
    out = []
    for m, mid in enumerate(ids):
        win = slice(m * w, (m + 1) * w + 1)
        qw = q[win]
        own = np.abs(qw[:, m]).max()
        other = np.abs(np.delete(qw, m, axis=1)).max() if len(ids) > 1 else 0.0
        if not own > 0 or other > max_overlap * own:
            raise ValueError(
                f"GAF: in the window of mode {mid} other inputs move ({other:.1e} of its peak "
                f"{own:.3g} > {max_overlap:g}); the inputs cannot be separated: lengthen "
                "motion.pulse_spacing_s"
            )
        # every window on the run's first w + 1 instants: the grid of a per-mode record
        t = run.time_s[: w + 1] - run.time_s[0]
        out.append(
            ModalForces(mid, run.mode_ids, t, qw[:, m], force[win].copy(), run.adapter, run.flight)
        )
        rest = force.shape[0] - win.stop
        if tail == "free_decay" and rest > 0:
            moving = np.flatnonzero(np.abs(qw[:, m]) >= 1e-6 * own)
            start = m * w + int(moving[-1]) + 1
            force[win.stop :] -= free_decay_tail(force[start : win.stop], rest)
    return out


def forced_runs(paths, tail: str = "none") -> list[ModalForces]:
    """The forced-motion records of every driving mode from forces.h5 files: one per mode, or
    the inputs of one simultaneous run separated (:func:`separate_inputs`, ``tail``)."""
    return [one for p in paths for one in separate_inputs(ModalForces.from_h5(p), tail=tail)]


def _driving_columns(runs: list[ModalForces], driving_modes: list[str] | None):
    """The projection modes, the run of each driving mode, and the GAF's columns."""
    ids = list(runs[0].mode_ids)
    order = {r.driving_mode: r for r in runs}
    columns = ids if driving_modes is None else list(driving_modes)
    missing = [i for i in columns if i not in order]
    if missing:
        raise ValueError(f"GAF: no forced-motion run for modes {missing}; every mode drives one")
    strange = [i for i in columns if i not in ids]
    if strange:
        raise ValueError(f"GAF: driving modes {strange} are not projection modes {ids}")
    return ids, order, columns


def _fft_length(
    t: np.ndarray, omega_max: float, store_factor: float, frequency_resolution_rad_s: float
) -> int:
    """The zero-padded FFT length that gives the frequency resolution, after checking that the
    record's Nyquist frequency covers the stored band."""
    dt = float(t[1] - t[0])
    if math.pi / dt < store_factor * omega_max:
        raise ValueError(
            f"cfd time step {dt:g} s: Nyquist {math.pi / dt:.1f} rad/s is below the band "
            f"{store_factor * omega_max:.1f} rad/s; reduce motion.time_step_s"
        )
    return max(
        t.size, int(2 ** math.ceil(math.log2(2 * math.pi / (frequency_resolution_rad_s * dt))))
    )


def _column(
    r: ModalForces,
    n_fft: int,
    omega_max: float,
    min_pulse_floor: float,
    max_decay: float,
    tail_fraction: float,
    noise_coverage: float,
):
    """One driving mode's column E[:, :, m] by FFT ratio, after the two checks of its run (the
    pulse spectrum's floor in the band, the decay at the record's end), with its uncertainty:
    (omega, column, floor, decay, noise, truncation)."""
    omega, ratio, qabs = fft_ratio(r.time_s, r.q, r.force_m3, n_fft)
    band = omega <= omega_max
    floor = qabs[band].min() / qabs.max()
    peak = np.abs(r.force_m3).max()
    decay = np.abs(r.force_m3[-1]).max() / peak if peak > 0 else 0.0
    if floor < min_pulse_floor:
        raise ValueError(
            f"GAF: pulse spectrum of mode {r.driving_mode} falls to {floor:.2e} of its peak "
            f"inside the band (floor {min_pulse_floor:g}); lower motion.kappa or motion.window_s"
        )
    if decay > max_decay:
        raise ValueError(
            f"GAF: response of mode {r.driving_mode} has not decayed at the end of the record "
            f"({decay:.2e} of its peak > {max_decay:g}); lengthen motion.record_s"
        )
    d_noise, d_trunc = identification_uncertainty(
        r.q, r.force_m3, n_fft, tail_fraction, noise_coverage
    )
    return omega, ratio, floor, decay, d_noise, d_trunc


def identify_gaf(
    runs: list[ModalForces],
    reference_length_m: float,
    speed_m_s: float,
    k_max: float,
    frequency_resolution_rad_s: float,
    min_pulse_floor: float,
    max_decay: float,
    store_factor: float = 1.25,
    tail_fraction: float = 0.1,
    noise_coverage: float = 3.0,
    driving_modes: list[str] | None = None,
) -> GAF:
    """Assemble E(i omega) column by column from one run per driving mode, with its measured
    uncertainty (:func:`identification_uncertainty`).

    ``driving_modes``: the columns to identify when only these modes were driven (a mesh
    study: E is then (n_omega, n, len(driving_modes)) and each column the same numbers as the
    full GAF's from the same run); None: every projection mode drives one column."""
    ids, order, columns = _driving_columns(runs, driving_modes)
    omega_max = k_max * speed_m_s / reference_length_m
    t = runs[0].time_s
    n_fft = _fft_length(t, omega_max, store_factor, frequency_resolution_rad_s)
    found = []
    for mid in columns:
        r = order[mid]
        if list(r.mode_ids) != ids or r.time_s.size != t.size:
            raise ValueError(f"GAF: run of mode {mid} has other projection modes or time grid")
        found.append(
            _column(r, n_fft, omega_max, min_pulse_floor, max_decay, tail_fraction, noise_coverage)
        )
    omega = found[0][0]
    floors = np.array([f[2] for f in found])
    decays = np.array([f[3] for f in found])
    keep = omega <= store_factor * omega_max
    # (n_omega, n, n_columns): E[:, n, m] from the run of m, and its uncertainty
    E, noise, truncation = (np.stack([f[i] for f in found], axis=2)[keep] for i in (1, 4, 5))
    unc = {"noise": noise, "truncation": truncation}
    band = omega[keep] <= omega_max
    scale = np.abs(E[band]).max()
    log.info(
        "GAF: %d modes, %d frequencies up to %.1f rad/s (band %.1f rad/s), pulse floor %.3f, "
        "decay %.1e; uncertainty over the band (largest dE / largest |E|): noise %.1e, "
        "truncation %.1e",
        len(columns),
        keep.sum(),
        omega[keep][-1],
        omega_max,
        floors.min(),
        decays.max(),
        unc["noise"][band].max() / scale if scale > 0 else 0.0,
        unc["truncation"][band].max() / scale if scale > 0 else 0.0,
    )
    return GAF(
        np.asarray(ids),
        omega[keep],
        E,
        reference_length_m,
        speed_m_s,
        runs[0].flight,
        runs[0].adapter,
        omega_max,
        floors,
        decays,
        unc,
        None if driving_modes is None else np.asarray(columns),
    )


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    runs = forced_runs(snakemake.input.forces, p.gaf.get("simultaneous_tail", "none"))
    gaf = identify_gaf(
        runs,
        p.reference_length_m,
        p.speed_m_s,
        p.gaf["k_max"],
        p.gaf["frequency_resolution_rad_s"],
        p.gaf["min_pulse_floor"],
        p.gaf["max_decay"],
        tail_fraction=p.gaf["uncertainty"]["tail_fraction"],
        noise_coverage=p.gaf["uncertainty"]["noise_coverage"],
        driving_modes=getattr(p, "driving_modes", None),
    )
    params = {"gaf": p.gaf, "reference_length_m": p.reference_length_m}
    if gaf.driving_mode_ids is not None:
        params["driving_modes"] = list(p.driving_modes)
    gaf.to_h5(snakemake.output[0], params=params)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
