"""Bring your own GAF: analyse an externally computed E(i k) with this workflow's solvers.

Layout (HDF5, plain datasets and file attributes; docs/external_gaf.md):

- ``k`` (n_k,): reduced frequency omega L / V, strictly increasing, >= 0;
- ``E`` complex, or ``E_real`` and ``E_imag`` (n_k, n, n): generalized force per unit dynamic
  pressure and unit modal coordinate;
- ``M`` and ``K`` (n, n), or ``modal_mass`` and ``omega_rad_s`` (n,) (K = diag(omega^2 m));
- optional ``C`` (n, n) viscous damping and ``mode_id`` (n,) labels;
- file attributes ``reference_length_m``, ``speed_m_s``, ``density_kg_m3`` (L, V, rho).

Units only need to be consistent: q_D = rho V^2 / 2 multiplies E in F(s) = s^2 M + s C + K -
q_D E(s). Run ``python -m scripts.flutter.external_gaf file.h5 --out dir`` or the Snakemake target
``external_stability`` with ``flutter.external_gaf: file.h5``.
"""

import argparse
import logging
import math
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from scripts.common.artefacts import GAF
from scripts.common.h5io import atomic_path, open_input, write_h5
from scripts.stability.case_system import CaseSystem
from scripts.stability.flutter import TabulatedGAF, g_sweep, structural_modes

log = logging.getLogger(__name__)
MAX_DK = 0.1
MIN_SAMPLES = 8


def check_external(k, E, M, K, C=None) -> None:
    """One-line ValueErrors for the inputs the solvers cannot use."""
    k = np.asarray(k, dtype=float)
    E = np.asarray(E)
    if k.ndim != 1:
        raise ValueError(f"external GAF: k has shape {k.shape}; give a 1-D grid")
    if E.ndim != 3 or E.shape[0] != k.size or E.shape[1] != E.shape[2]:
        raise ValueError(
            f"external GAF: E has shape {E.shape} for {k.size} reduced frequencies; give "
            "(n_k, n, n)"
        )
    n = E.shape[1]
    for name, X in (("M", M), ("K", K), ("C", C)):
        if X is not None and np.shape(X) != (n, n):
            raise ValueError(
                f"external GAF: {name} has shape {np.shape(X)} but E is {n} x {n}; give "
                "matrices of the same size"
            )
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(E))):
        raise ValueError("external GAF: E or k contains NaN or inf; remove or repair the samples")
    if np.any(np.diff(k) <= 0) or k[0] < 0:
        raise ValueError(
            "external GAF: the k grid is not strictly increasing from k >= 0; sort it and drop "
            "duplicates"
        )
    dk = float(np.max(np.diff(k))) if k.size > 1 else math.inf
    if k.size < MIN_SAMPLES or dk > MAX_DK:
        raise ValueError(
            f"external GAF: k grid too coarse ({k.size} samples, largest step {dk:.3g}); give "
            f"at least {MIN_SAMPLES} samples with steps <= {MAX_DK}"
        )
    M = np.asarray(M, dtype=float)
    ev = np.linalg.eigvalsh(0.5 * (M + M.T))
    if ev.min() <= 1e-12 * max(abs(ev.max()), 1e-300):
        raise ValueError(
            f"external GAF: mass matrix singular or not positive definite (eigenvalues "
            f"{ev.min():.3g} .. {ev.max():.3g}); check the modal masses"
        )


def read_external(path) -> tuple[CaseSystem, float]:
    """Case system of an external GAF file and its density."""
    with open_input(path, "flutter.external_gaf", "an external GAF (docs/external_gaf.md)") as f:
        a = dict(f.attrs)
        missing = [x for x in ("reference_length_m", "speed_m_s", "density_kg_m3") if x not in a]
        if missing:
            raise ValueError(f"{path}: missing file attributes {missing} (docs/external_gaf.md)")
        if "k" not in f:
            raise ValueError(f"{path}: no dataset 'k' (reduced frequency grid)")
        k = f["k"][()]
        if "E" in f:
            E = f["E"][()]
        elif "E_real" in f and "E_imag" in f:
            E = f["E_real"][()] + 1j * f["E_imag"][()]
        else:
            raise ValueError(f"{path}: no dataset 'E' (or 'E_real' and 'E_imag')")
        if "M" in f and "K" in f:
            M, K = f["M"][()], f["K"][()]
        elif "modal_mass" in f and "omega_rad_s" in f:
            m = np.asarray(f["modal_mass"][()], dtype=float)
            w = np.asarray(f["omega_rad_s"][()], dtype=float)
            M, K = np.diag(m), np.diag(w**2 * m)
        else:
            raise ValueError(f"{path}: give datasets M and K, or modal_mass and omega_rad_s")
        C = f["C"][()] if "C" in f else None
        ids = list(f["mode_id"].asstr()[()]) if "mode_id" in f else None
    check_external(k, E, M, K, C)
    n = E.shape[1]
    ids = ids or [f"q{i + 1}" for i in range(n)]
    if len(ids) != n:
        raise ValueError(f"{path}: {len(ids)} mode_id for a {n} x {n} GAF")
    L, V, rho = (float(a[x]) for x in ("reference_length_m", "speed_m_s", "density_kg_m3"))
    omega = np.asarray(k, dtype=float) * V / L
    gaf = GAF(
        np.asarray(ids),
        omega,
        np.asarray(E, dtype=complex),
        L,
        V,
        {
            "mach": float(a.get("mach", math.nan)),
            "alpha_deg": float(a.get("alpha_deg", 0.0)),
            "speed_m_s": V,
        },
        ("external", str(a.get("source", Path(path).name))),
        float(omega[-1]),
    )
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    w_s, _ = structural_modes(M, K)
    sys_ = CaseSystem(
        ids,
        [""] * n,
        M,
        np.zeros_like(M) if C is None else np.asarray(C, float),
        K,
        w_s,
        0.5 * rho * V**2,
        gaf,
        TabulatedGAF(omega, gaf.E),
    )
    return sys_, rho


def write_external(
    path,
    k,
    E,
    reference_length_m,
    speed_m_s,
    density_kg_m3,
    M=None,
    K=None,
    modal_mass=None,
    omega_rad_s=None,
    mode_id=None,
    source="",
) -> None:
    """Write a GAF in the external layout (used by tests and as an example for other codes)."""
    with atomic_path(path) as tmp, h5py.File(tmp, "w", locking=False) as f:
        f["k"] = np.asarray(k, dtype=float)
        f["E"] = np.asarray(E, dtype=complex)
        if M is not None:
            f["M"], f["K"] = np.asarray(M, float), np.asarray(K, float)
        else:
            f["modal_mass"], f["omega_rad_s"] = np.asarray(modal_mass), np.asarray(omega_rad_s)
        if mode_id is not None:
            f["mode_id"] = np.asarray(mode_id, dtype=h5py.string_dtype())
        f.attrs.update(
            reference_length_m=float(reference_length_m),
            speed_m_s=float(speed_m_s),
            density_kg_m3=float(density_kg_m3),
            source=source,
        )


def analyse(path, out: dict, flutter: dict) -> pd.DataFrame:
    """Every output of the stability stage for an external GAF; returns the margin summary."""
    from scripts.flutter.flutter_margin import margin_sweep, write_margin_outputs
    from scripts.flutter.rfa import rfa_datasets, run_rfa
    from scripts.stability.stability import (
        eigenvector_table,
        plot_eigenvectors,
        pole_table,
        solve_by_method,
    )

    sys_, _ = read_external(path)
    poles = solve_by_method(sys_, {**flutter, "method": flutter.get("method", "g")})
    w1 = float(np.min(sys_.omega_rad_s))
    table = pole_table(poles, sys_.mode_ids, sys_.planes, sys_.omega_rad_s, w1)
    vec = eigenvector_table(poles, sys_.mode_ids)
    with atomic_path(out["poles"]) as tmp:
        table.to_csv(tmp, index=False, float_format="%.8g")
    with atomic_path(out["eigenvectors"]) as tmp:
        vec.to_csv(tmp, index=False, float_format="%.6g")
    plot_eigenvectors(out["eigenvectors_png"], vec, poles, f"{Path(path).name}: eigenvectors")
    # the methods side by side (they coincide at zero damping)
    rows = []
    for m in ("g", "g-sweep", "pk"):
        try:
            for p in solve_by_method(sys_, {**flutter, "method": m}):
                rows.append(
                    {
                        "method": m,
                        "structural_mode": sys_.mode_ids[p.start_mode],
                        "s_real_rad_s": p.s.real,
                        "s_imag_rad_s": p.s.imag,
                    }
                )
        except RuntimeError as err:
            log.warning("%s: %s", m, err)
    with atomic_path(out["methods"]) as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.8g")
    fit, ss, cmp_ = run_rfa(
        sys_,
        np.array([p.s for p in poles]),
        np.stack([p.eigenvector for p in poles], 1),
        flutter.get("rfa", {}),
    )
    write_h5(
        out["rfa"],
        rfa_datasets(fit, ss, sys_.mode_ids, sys_.q_dyn_pa),
        step="rfa",
        params={"external_gaf": str(path), "rfa": flutter.get("rfa", {})},
        adapter=sys_.gaf.adapter,
        attrs={"family": fit.family, "q_dyn_pa": sys_.q_dyn_pa},
    )
    with atomic_path(out["rfa_poles"]) as tmp:
        cmp_.to_csv(tmp, index=False, float_format="%.8g")
    mg = flutter.get("margin", {})
    margin = margin_sweep(
        sys_,
        mg.get("through", "density"),
        float(mg.get("q_ratio_max", 3.0)),
        int(mg.get("n_points", 31)),
        float(flutter.get("tolerance", 1e-10)),
    )
    write_margin_outputs(margin, w1, out, f"{Path(path).name}: flutter margin (g-method)")
    # the aperiodic roots (divergence / lag) of the flight point, logged
    for p in g_sweep(sys_.M, sys_.K, sys_.q_dyn_pa, sys_.tabulated, 50, C=sys_.C):
        if p.kind != "oscillatory":
            log.info("real root s = %.6g rad/s (%s)", p.s.real, p.kind)
    return margin.summary()


OUTPUTS = {
    "poles": "poles.csv",
    "eigenvectors": "eigenvectors.csv",
    "eigenvectors_png": "eigenvectors.png",
    "methods": "methods.csv",
    "rfa": "rfa.h5",
    "rfa_poles": "rfa_poles.csv",
    "margin": "margin.csv",
    "sweep": "margin_sweep.csv",
    "vg": "vg.png",
    "vf": "vf.png",
    "rootlocus": "rootlocus.png",
}


def default_flutter_config() -> dict:
    """The ``flutter`` block of the config schema with its defaults."""
    import yaml

    from scripts.common.config_check import fill_defaults

    root = Path(__file__).resolve().parents[2]
    schema = yaml.safe_load((root / "workflow/schemas/config.schema.yaml").read_text())
    cfg: dict = {}
    fill_defaults(schema["properties"]["flutter"], cfg)
    return cfg


def cli(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m scripts.flutter.external_gaf",
        description="Analyse an external GAF (layout: docs/external_gaf.md)",
    )
    ap.add_argument("gaf", help="HDF5 file in the external layout (docs/external_gaf.md)")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--through", choices=["density", "speed"], help="margin sweep variable")
    ap.add_argument("--q-ratio-max", type=float, help="top of the margin sweep, q / q_flight")
    ap.add_argument("--method", choices=["g", "g-sweep", "pk"], help="solver of poles.csv")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    cfg = default_flutter_config()
    if a.through:
        cfg["margin"]["through"] = a.through
    if a.q_ratio_max:
        cfg["margin"]["q_ratio_max"] = a.q_ratio_max
    if a.method:
        cfg["method"] = a.method
    out = {k: str(Path(a.out) / v) for k, v in OUTPUTS.items()}
    try:
        summary = analyse(a.gaf, out, cfg)
    except (ValueError, RuntimeError, OSError) as err:
        print(f"error: {err}")
        return 2
    print(summary.T.to_string(header=False))
    return 0


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    out = {k: snakemake.output[k] for k in OUTPUTS}
    analyse(snakemake.input.gaf, out, dict(snakemake.params.flutter))


if "snakemake" in globals():  # a Snakemake script job (whose __name__ is also __main__)
    main(snakemake)  # noqa: F821
elif __name__ == "__main__":
    raise SystemExit(cli())
