"""Pole shifts of the cases against the reference case (the sensitivity study's tables), on the
pole columns of a case's poles.h5 (scripts/stability/comparison.py, which also draws a case
against the reference in the case's stability job)."""

from __future__ import annotations


def shift_table(reference, cases: dict):
    """Per variant and pole: reference and perturbed pole, change of frequency and damping
    (the poles as scripts.stability.comparison.pole_columns, or their DataFrame).

    Poles are matched through the structural mode each root started from (the g-method follows
    one root per structural mode), so a mode subset compares only its own poles.
    """
    import pandas as pd

    rows = []
    ref = pd.DataFrame(reference).set_index("mode")
    for name, df in cases.items():
        for _, r in pd.DataFrame(df).iterrows():
            if r["mode"] not in ref.index:
                continue
            q = ref.loc[r["mode"]]
            rows.append(
                {
                    "case": name,
                    "mode": r["mode"],
                    "plane": r["plane"],
                    "s_ref_real_rad_s": q["s_real_rad_s"],
                    "s_ref_imag_rad_s": q["s_imag_rad_s"],
                    "s_real_rad_s": r["s_real_rad_s"],
                    "s_imag_rad_s": r["s_imag_rad_s"],
                    "delta_frequency_hz": r["frequency_hz"] - q["frequency_hz"],
                    "delta_frequency_rel": r["frequency_hz"] / q["frequency_hz"] - 1.0,
                    "zeta_ref": q["zeta"],
                    "zeta": r["zeta"],
                    "delta_zeta": r["zeta"] - q["zeta"],
                    "delta_zeta_rel": r["zeta"] / q["zeta"] - 1.0,
                }
            )
    return pd.DataFrame(rows)


def ranking(shifts):
    """For every pole, the variants ordered by how much they move its damping ratio."""
    if shifts.empty:
        return shifts
    df = shifts.assign(abs_delta_zeta=shifts["delta_zeta"].abs())
    df = df.sort_values(["mode", "abs_delta_zeta"], ascending=[True, False])
    df["rank"] = df.groupby("mode").cumcount() + 1
    cols = ["mode", "rank", "case", "delta_zeta", "delta_zeta_rel", "delta_frequency_rel"]
    return df[cols].reset_index(drop=True)
