"""The GAF of an SU2 run beside the bundled surrogate's exact E(i omega) for the same modes,
mesh and flight point: one row per frequency, Re and Im of every entry, the ratio of the
moduli, and the uncertainty the identification measured (the surrogate needs no run).

Run after an SU2 campaign, e.g. the demonstration (docs/su2.md):

    .venv/bin/python benchmarks/su2_vs_surrogate.py [--results results] [--point M0.855_a1_V287.03]
        [--omega 0 10 25 50 75 100 125] [--csv table.csv]
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cfd_adapters.contract import FlightCondition, SurfaceMesh  # noqa: E402
from cfd_adapters.surrogate import SurrogateAdapter  # noqa: E402
from scripts.common.artefacts import GAF, ModesOnSurface  # noqa: E402


def compare(results: Path, point: str, omegas, surrogate_options: dict) -> pd.DataFrame:
    """One row per (omega, entry): SU2's identified E, the surrogate's exact E, |ratio|."""
    gaf = GAF.from_h5(results / "aero" / point / "gaf.h5")
    modes = ModesOnSurface.from_h5(results / "mesh" / "modes_on_surface.h5")
    surface = SurfaceMesh.read(results / "mesh" / "surface.vtu")
    idx = [modes.index(str(m)) for m in gaf.mode_ids]
    fields = modes.psi_nodes_m[idx]
    flight = FlightCondition(**gaf.flight)
    w = np.asarray(omegas, dtype=float)
    exact = SurrogateAdapter(**surrogate_options).frequency_response(
        surface, flight, fields, 1j * w
    )
    su2 = np.stack(
        [
            np.interp(w, gaf.omega_rad_s, gaf.E[:, i, j].real)
            + 1j * np.interp(w, gaf.omega_rad_s, gaf.E[:, i, j].imag)
            for i in range(len(idx))
            for j in range(len(idx))
        ],
        axis=1,
    )
    unc = sum((gaf.E_uncertainty or {}).values()) if gaf.E_uncertainty else None
    rows = []
    n = len(idx)
    scale = np.abs(exact).max()  # entries the surrogate gives as zero (symmetry) get no ratio
    for a, om in enumerate(w):
        for i in range(n):
            for j in range(n):
                e_s, e_x = su2[a, i * n + j], exact[a, i, j]
                row = {
                    "omega_rad_s": om,
                    "k": om * gaf.reference_length_m / gaf.speed_m_s,
                    "entry": f"E_{i + 1}{j + 1} ({gaf.mode_ids[i]} <- {gaf.mode_ids[j]})",
                    "su2_re_m3": e_s.real,
                    "su2_im_m3": e_s.imag,
                    "surrogate_re_m3": e_x.real,
                    "surrogate_im_m3": e_x.imag,
                    "abs_ratio_su2_over_surrogate": abs(e_s) / abs(e_x)
                    if abs(e_x) > 1e-6 * scale
                    else np.nan,
                }
                if unc is not None:
                    row["su2_uncertainty_m3"] = float(np.interp(om, gaf.omega_rad_s, unc[:, i, j]))
                rows.append(row)
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--point", default="M0.855_a1_V287.03")
    ap.add_argument("--omega", type=float, nargs="+", default=[0, 10, 25, 50, 75, 100, 125])
    ap.add_argument("--csv", type=Path)
    args = ap.parse_args(argv)
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    opts = cfg["cfd"]["options"].get("surrogate", {})
    df = compare(args.results, args.point, args.omega, opts)
    attrs = json.dumps(opts)
    print(f"SU2 GAF of {args.results / 'aero' / args.point} beside the surrogate ({attrs})")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(df.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if args.csv:
        df.to_csv(args.csv, index=False)


if __name__ == "__main__":
    main()
