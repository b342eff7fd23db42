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
CASES = pd.read_csv(_workflow_file(config["cases"]), sep="\t", comment="#")
for _i, _row in enumerate(CASES.to_dict("records")):
    _validate(
        _row,
        Path(workflow.basedir) / "workflow/schemas/cases.schema.yaml",
        f"cases[{_i}]",
    )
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
    """CFD point folder: only what changes the flow (Mach, incidence, speed)."""
    return f"M{row['mach']:g}_a{row['alpha_deg']:g}_V{row['speed_m_s']:g}"


CASES["point"] = [point_name(r) for r in CASES.to_dict("records")]
POINTS = {
    p: {
        "mach": float(g["mach"].iloc[0]),
        "alpha_deg": float(g["alpha_deg"].iloc[0]),
        "speed_m_s": float(g["speed_m_s"].iloc[0]),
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


def case_value(key):
    return lambda wildcards: float(CASE_ROWS[wildcards.case][key])


def cfd_resources(kind):
    return ADAPTER_CLASS.resources(kind, **ADAPTER_OPTIONS)


def gaf_of_case(wildcards):
    """The GAF of the CFD point a case belongs to."""
    return f"results/aero/{CASE_ROWS[wildcards.case]['point']}/gaf.h5"
