"""Step: linearity check of the identified GAF (DESIGN.md section 7).

The forced-motion runs of a point are repeated at a second amplitude (``gaf.linearity``:
amplitude factor); the GAF identified from them is compared entry by entry with the GAF of the
first amplitude over the band of interest. A linear flow gives the same E; the difference
measures the nonlinearity (and, with the surrogate, the second-order effect of the deformed
normals in Eq. 10).
"""

import logging

import numpy as np
import pandas as pd

from scripts.aero.identify_gaf import identify_gaf
from scripts.common.artefacts import GAF, ModalForces
from scripts.common.h5io import atomic_path

log = logging.getLogger(__name__)


def compare_gafs(base: GAF, other: GAF, floor: float = 1e-6) -> pd.DataFrame:
    """Per entry: max |E_other - E_base| / max |E_base| over the band (entries above a floor)."""
    band = base.omega_rad_s <= base.band_omega_max_rad_s
    if not np.allclose(base.omega_rad_s[band], other.omega_rad_s[: band.sum()]):
        raise ValueError("linearity: the two GAFs are on different frequency grids")
    a = base.E[band]
    b = other.E[: band.sum()]
    size = np.abs(a).max(axis=0)
    rows = []
    ids = list(base.mode_ids)
    for n, row_id in enumerate(ids):
        for m, col_id in enumerate(ids):
            if size[n, m] <= floor * size.max():
                continue
            rows.append(
                {
                    "projection_mode": row_id,
                    "driving_mode": col_id,
                    "max_abs_E_m3": size[n, m],
                    "relative_difference": float(
                        np.abs(b[:, n, m] - a[:, n, m]).max() / size[n, m]
                    ),
                }
            )
    return pd.DataFrame(rows)


def linearity_uncertainty(table: pd.DataFrame, mode_ids) -> np.ndarray:
    """(n, n) bound on |delta E| per entry from a linearity table (:func:`compare_gafs`): the
    largest change over the band between the two amplitudes, relative_difference times
    max_abs_E_m3, for every frequency. Entries the table leaves out (below its floor) get 0."""
    ids = [str(m) for m in mode_ids]
    out = np.zeros((len(ids), len(ids)))
    named = set(table.get("projection_mode", [])) | set(table.get("driving_mode", []))
    unknown = sorted(str(m) for m in named if str(m) not in ids)
    if unknown:
        raise ValueError(
            f"linearity table: modes {unknown} are not GAF modes {ids}; rerun the linearity check"
        )
    for r in table.itertuples(index=False):
        n, m = ids.index(str(r.projection_mode)), ids.index(str(r.driving_mode))
        out[n, m] = float(r.relative_difference) * float(r.max_abs_E_m3)
    return out


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake)
    p = snakemake.params
    # the second-amplitude runs, steady part removed and projected by the workflow's own rules
    runs = [ModalForces.from_h5(path) for path in snakemake.input.forces]
    g = p.gaf
    other = identify_gaf(
        runs,
        p.reference_length_m,
        p.speed_m_s,
        g["k_max"],
        g["frequency_resolution_rad_s"],
        g["min_pulse_floor"],
        g["max_decay"],
        tail_fraction=g["uncertainty"]["tail_fraction"],
        noise_coverage=g["uncertainty"]["noise_coverage"],
    )
    table = compare_gafs(GAF.from_h5(snakemake.input.gaf), other)
    worst = table["relative_difference"].max()
    log.info(
        "linearity, amplitude x %g: worst relative GAF difference %.3e\n%s",
        g["linearity"]["amplitude_factor"],
        worst,
        table.to_string(index=False),
    )
    if worst > g["linearity"]["max_relative_difference"]:
        log.warning(
            "the GAF changes by %.2e with the amplitude (limit %g): the flow is not "
            "linear at this amplitude; lower motion.amplitude",
            worst,
            g["linearity"]["max_relative_difference"],
        )
    with atomic_path(snakemake.output[0]) as tmp:
        table.to_csv(tmp, index=False, float_format="%.6g")


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
