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
"""

import logging
import math

import numpy as np

from scripts.artefacts import GAF, ModalForces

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
    ids = list(runs[0].mode_ids)
    order = {r.driving_mode: r for r in runs}
    columns = ids if driving_modes is None else list(driving_modes)
    missing = [i for i in columns if i not in order]
    if missing:
        raise ValueError(f"GAF: no forced-motion run for modes {missing}; every mode drives one")
    strange = [i for i in columns if i not in ids]
    if strange:
        raise ValueError(f"GAF: driving modes {strange} are not projection modes {ids}")
    omega_max = k_max * speed_m_s / reference_length_m
    t = runs[0].time_s
    dt = float(t[1] - t[0])
    if math.pi / dt < store_factor * omega_max:
        raise ValueError(
            f"cfd time step {dt:g} s: Nyquist {math.pi / dt:.1f} rad/s is below the band "
            f"{store_factor * omega_max:.1f} rad/s; reduce motion.time_step_s"
        )
    n_fft = max(
        t.size, int(2 ** math.ceil(math.log2(2 * math.pi / (frequency_resolution_rad_s * dt))))
    )
    n = len(columns)
    cols, floors, decays = [], np.zeros(n), np.zeros(n)
    noise_cols, trunc_cols = [], []
    omega = None
    for j, mid in enumerate(columns):
        r = order[mid]
        if list(r.mode_ids) != ids or r.time_s.size != t.size:
            raise ValueError(f"GAF: run of mode {mid} has other projection modes or time grid")
        omega, ratio, qabs = fft_ratio(r.time_s, r.q, r.force_m3, n_fft)
        band = omega <= omega_max
        floors[j] = qabs[band].min() / qabs.max()
        peak = np.abs(r.force_m3).max()
        decays[j] = np.abs(r.force_m3[-1]).max() / peak if peak > 0 else 0.0
        if floors[j] < min_pulse_floor:
            raise ValueError(
                f"GAF: pulse spectrum of mode {mid} falls to {floors[j]:.2e} of its peak inside "
                f"the band (floor {min_pulse_floor:g}); lower motion.kappa or motion.window_s"
            )
        if decays[j] > max_decay:
            raise ValueError(
                f"GAF: response of mode {mid} has not decayed at the end of the record "
                f"({decays[j]:.2e} of its peak > {max_decay:g}); lengthen motion.record_s"
            )
        cols.append(ratio)
        d_noise, d_trunc = identification_uncertainty(
            r.q, r.force_m3, n_fft, tail_fraction, noise_coverage
        )
        noise_cols.append(d_noise)
        trunc_cols.append(d_trunc)
    keep = omega <= store_factor * omega_max
    E = np.stack(cols, axis=2)[keep]  # (n_omega, n, n_columns): E[:, n, m] from the run of m
    unc = {
        "noise": np.stack(noise_cols, axis=2)[keep],
        "truncation": np.stack(trunc_cols, axis=2)[keep],
    }
    band = omega[keep] <= omega_max
    scale = np.abs(E[band]).max()
    log.info(
        "GAF: %d modes, %d frequencies up to %.1f rad/s (band %.1f rad/s), pulse floor %.3f, "
        "decay %.1e; uncertainty over the band (largest dE / largest |E|): noise %.1e, "
        "truncation %.1e",
        n,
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
    from scripts.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    runs = [ModalForces.from_h5(f) for f in snakemake.input.forces]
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
