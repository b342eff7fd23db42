# Parse-time setup: validated configuration, vehicle, campaign table, mode ids, CFD points.
from pathlib import Path

import pandas as pd
import yaml

from cfd_adapters import adapter_class
from scripts import __version__ as SCRIPTS_VERSION
from scripts.config_check import validate as _validate
from scripts.structure import selected_mode_ids


def _workflow_file(path):
    p = Path(path)
    return p if p.is_absolute() or p.exists() else Path(workflow.basedir) / p


_validate(config, Path(workflow.basedir) / "workflow/schemas/config.schema.yaml")
VEHICLE = yaml.safe_load(_workflow_file(config["vehicle"]).read_text())
CASES = pd.read_csv(
    _workflow_file(config["cases"]), sep="\t", comment="#", dtype={"modes": str}
)
_rows = []
for _i, _row in enumerate(CASES.to_dict("records")):
    # empty cells are absent values: the schema fills their defaults
    _row = {k: v for k, v in _row.items() if not (isinstance(v, float) and v != v)}
    _validate(_row, Path(workflow.basedir) / "workflow/schemas/cases.schema.yaml", f"cases[{_i}]")
    _row.setdefault("gaf_speed_m_s", _row["speed_m_s"])
    _rows.append(_row)
CASES = pd.DataFrame(_rows)
if CASES["case"].duplicated().any():
    raise ValueError(
        f"cases: duplicate case names {sorted(set(CASES['case'][CASES['case'].duplicated()]))}; "
        "give every row its own name"
    )

# mode ids are known at parse time (a beam eigen-solve takes milliseconds): a static DAG
MODE_IDS = selected_mode_ids(VEHICLE["structure"], config["selection"])
ADAPTER = config["cfd"]["adapter"]
ADAPTER_CLASS = adapter_class(ADAPTER)
ADAPTER_OPTIONS = config["cfd"]["options"].get(ADAPTER, {})
CODE_VERSION = f"scripts {SCRIPTS_VERSION}, {ADAPTER} {ADAPTER_CLASS.version}"


def point_name(row):
    """CFD point folder: only what changes the flow (Mach, incidence, speed of the CFD)."""
    return f"M{row['mach']:g}_a{row['alpha_deg']:g}_V{row['gaf_speed_m_s']:g}"


CASES["point"] = [point_name(r) for r in CASES.to_dict("records")]
POINTS = {
    p: {
        "mach": float(g["mach"].iloc[0]),
        "alpha_deg": float(g["alpha_deg"].iloc[0]),
        "speed_m_s": float(g["gaf_speed_m_s"].iloc[0]),
    }
    for p, g in CASES.groupby("point", sort=False)
}
CASE_ROWS = {r["case"]: r for r in CASES.to_dict("records")}


wildcard_constraints:
    point=r"M[^/]+_a[^/]+_V[^/]+",
    mode=r"m\d+_[a-z]+",
    case=r"[A-Za-z0-9_.+-]+",


def flight_of_point(wildcards):
    """Flight condition of a CFD point, as a plain dict (picklable for script rules)."""
    return {
        **POINTS[wildcards.point],
        "density_kg_m3": float(config["cfd"]["density_kg_m3"]),
        "reference_length_m": float(config["reference_length_m"]),
    }


def case_variant(wildcards):
    """What the stability stage of a case depends on besides the GAF (plain, picklable)."""
    r = CASE_ROWS[wildcards.case]
    return {
        "density_kg_m3": float(r["density_kg_m3"]),
        "speed_m_s": float(r["speed_m_s"]),
        "frequency_scale": float(r["frequency_scale"]),
        "modes": str(r["modes"]),
        "structural_damping_ratio": float(r["structural_damping_ratio"]),
        "rescale_speed": bool(float(r["gaf_speed_m_s"]) != float(r["speed_m_s"])),
    }


def cfd_resources(kind):
    return ADAPTER_CLASS.resources(kind, **ADAPTER_OPTIONS)


def gaf_of_case(wildcards):
    """The GAF of the CFD point a case belongs to."""
    return f"results/aero/{CASE_ROWS[wildcards.case]['point']}/gaf.h5"
