# Parse-time setup: validated configuration, vehicle, campaign table, mode ids, CFD points.
from pathlib import Path
from types import SimpleNamespace
import inspect
import re
import sys

import pandas as pd
import yaml
from threadpoolctl import threadpool_limits

from cfd_adapters import adapter_class
from scripts.common.code_hash import code_hash, file_hash
from scripts.common.in_process import run_step
from scripts.common.run_end import cancel_scheduler_timers
from scripts.common.config_check import mesh_study_plan
from scripts.common.config_check import validate as _validate
from scripts.common.memo import read_memo, write_memo
from scripts.mesh.mirror import mirror_pairs, pair_name
from scripts.mesh.mode_mapping import Mapping
from scripts.cfd.motion import EXCITATION_KEYS, Excitation, MotionLaw, law_params
from scripts.structure.structure import selected_mode_ids
from scripts.mesh.surface_mesh import parse_geometry


def _workflow_file(path):
    p = Path(path)
    return p if p.is_absolute() or p.exists() else Path(workflow.basedir) / p


def _stop(message):
    """A user's error at parse time: its one line on stderr, no traceback, exit status 1
    (so `snakemake -n` shows it before any job runs)."""
    sys.exit(str(message).splitlines()[0] if str(message) else "configuration error")


def _checked(check, *args):
    """Run a parse-time check; a ValueError (the checks' one-line messages) stops the run."""
    try:
        return check(*args)
    except ValueError as exc:
        _stop(exc)


def _input_file(key, what):
    """The file named by config[key], or a one-line error naming the field and the fix."""
    path = _workflow_file(config[key])
    if not path.is_file():
        _stop(f"config.{key} = {config[key]!r}: no such file; give the path of {what}")
    return path


def _canonical(obj):
    """Mappings with their keys sorted, recursively (lists keep their order): Snakemake compares
    a rule's params by their text, so the same vehicle or config written with its keys in
    another order must not rerun anything."""
    if isinstance(obj, dict):
        return {k: _canonical(obj[k]) for k in sorted(obj, key=str)}
    if isinstance(obj, list):
        return [_canonical(v) for v in obj]
    return obj


def _read_vehicle(path):
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        _stop(
            f"config.vehicle = {config['vehicle']!r}: not valid YAML ({exc.problem}); fix it"
        )


def _read_cases(path):
    try:
        return pd.read_csv(path, sep="\t", comment="#", dtype={"modes": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        _stop(
            f"config.cases = {config['cases']!r}: not a tab-separated table ({exc}); fix it"
        )


# a validation that passed is remembered in .snakemake/lvae/ (scripts/common/config_check.py)
_VALID_MEMO = Path(".snakemake/lvae")
_checked(
    _validate,
    config,
    Path(workflow.basedir) / "workflow/schemas/config.schema.yaml",
    "config",
    True,  # nested --config values arrive as strings
    _VALID_MEMO,
)
VEHICLE = _read_vehicle(_input_file("vehicle", "a vehicle YAML (see config/vehicles/)"))
_checked(
    _validate,
    VEHICLE,
    Path(workflow.basedir) / "workflow/schemas/vehicle.schema.yaml",
    "vehicle",
    False,
    _VALID_MEMO,
)
VEHICLE = _canonical(VEHICLE)
for _key in list(config):
    config[_key] = _canonical(config[_key])
CASES = _read_cases(
    _input_file("cases", "a campaign table (see config/flight_points.tsv)")
)
_rows = []
for _i, _row in enumerate(CASES.to_dict("records")):
    # empty cells are absent values: the schema fills their defaults
    _row = {k: v for k, v in _row.items() if not (isinstance(v, float) and v != v)}
    _checked(
        _validate,
        _row,
        Path(workflow.basedir) / "workflow/schemas/cases.schema.yaml",
        f"cases[{_i}]",
        False,
        _VALID_MEMO,
    )
    _row.setdefault("gaf_speed_m_s", _row["speed_m_s"])
    _rows.append(_row)
CASES = pd.DataFrame(_rows)
if CASES["case"].duplicated().any():
    _stop(
        f"cases: duplicate case names {sorted(set(CASES['case'][CASES['case'].duplicated()]))}; "
        "give every row its own name"
    )

# what the motion and the geometry can tell is checked before any job runs
MOTION = _checked(MotionLaw.from_params, config["motion"])
# the mapping of the modes onto the surface (a user's function is imported here); a user's
# mapping reruns the mapping stage when its module's file changes
MAPPING = _checked(Mapping.from_params, config["mapping"])
MAPPING_CODE = MAPPING.source_hash()
if MAPPING.points == "fe_grids":
    # the FE model's surface grids: only an imported model with structure.surface_grids
    from scripts.structure.fe_import import check_surface_grids_given

    _checked(check_surface_grids_given, VEHICLE["structure"])
# the time law alone: what a per-mode forced run depends on (not the excitation's keys)
MOTION_LAW = law_params(config["motion"])
# the linearity check's forced runs: the same law at amplitude x gaf.linearity.amplitude_factor
MOTION_LAW_SECOND = {
    **MOTION_LAW,
    "amplitude": config["motion"]["amplitude"]
    * config["gaf"]["linearity"]["amplitude_factor"],
}
# per_mode (one forced run per mode), simultaneous (all modes in one run per CFD point) or
# mirror_pairs (a pitch and a yaw mode per run)
EXCITATION = _checked(Excitation.from_params, config["motion"])
EXCITATION_PARAMS = {k: config["motion"][k] for k in EXCITATION_KEYS}
SIMULTANEOUS = EXCITATION.kind == "simultaneous"
MIRROR_PAIRS = EXCITATION.kind == "mirror_pairs"
if SIMULTANEOUS and config["stability"]["use_linearity"]:
    _stop(
        "stability.use_linearity = true with motion.excitation = 'simultaneous': not "
        "implemented yet; use motion.excitation: per_mode or mirror_pairs for the linearity "
        "check"
    )
if MIRROR_PAIRS and config["mesh"]["n_circumferential"] % 2:
    _stop(
        f"mesh.n_circumferential = {config['mesh']['n_circumferential']}: "
        "motion.excitation: mirror_pairs needs a surface mesh symmetric about the x-z plane, "
        "an even number of panels around; give an even number or use per_mode"
    )
# a user's time law reruns the forced runs when its module's file changes
LAW_CODE = MOTION.law_source_hash()
_checked(parse_geometry, VEHICLE["geometry"])

# mode ids are known at parse time (one beam eigen-solve): a static DAG. Snakemake parses this
# file in every dry run and every SLURM job; on one BLAS thread, as the step jobs run (Snakemake
# sets OPENBLAS_NUM_THREADS to a job's threads), since OpenBLAS's threads spinning against other
# processes on the same cores made the solve many times slower (benchmarks/parse_time.py)


def _mode_ids(structure, selection):
    """selected_mode_ids, remembered in .snakemake/lvae/ (scripts/common/memo.py) for a beam
    model: the key is the structure and selection (canonical JSON), the code that computes them
    (the import closure of scripts/structure/structure.py) and the numpy and scipy versions, so
    a change of any solves again. The solve is 0.3 s of every `snakemake` call (a no-op, a dry
    run, each SLURM job); an imported FE file is read each time (milliseconds). A bad input is
    never remembered: its error shows on every call."""
    import hashlib
    import json

    if structure.get("source", "beam") != "beam":
        with threadpool_limits(limits=1, user_api="blas"):
            return selected_mode_ids(structure, selection)
    from importlib.metadata import version

    key = hashlib.sha256(
        json.dumps([structure, selection], sort_keys=True, default=str).encode()
        + code_hash(["scripts/structure/structure.py"], workflow.basedir).encode()
        + f"numpy {version('numpy')} scipy {version('scipy')}".encode()
    ).hexdigest()[:24]
    path = Path(".snakemake/lvae") / f"mode_ids-{key}.json"
    try:
        return [str(i) for i in json.loads(read_memo(path))]
    except (TypeError, ValueError):  # none remembered (None), or not a list of ids
        pass
    with threadpool_limits(limits=1, user_api="blas"):
        ids = selected_mode_ids(structure, selection)
    write_memo(path, json.dumps(ids))  # kept nowhere if read-only: solved again
    return ids


MODE_IDS = _checked(_mode_ids, VEHICLE["structure"], config["selection"])
# motion.excitation: mirror_pairs: the k-th pitch mode with the k-th yaw mode in one run
PAIRS, UNPAIRED = mirror_pairs(MODE_IDS) if MIRROR_PAIRS else ([], list(MODE_IDS))
ADAPTER = config["cfd"]["adapter"]
ADAPTER_CLASS = _checked(adapter_class, ADAPTER)
ADAPTER_OPTIONS = config["cfd"]["options"].get(ADAPTER, {})
# the adapter checks its options when it is made: a bad one stops the dry run
_checked(lambda: ADAPTER_CLASS(**ADAPTER_OPTIONS))
# motion.store_every resolved here (auto: the stride of this law on this adapter), so that the
# forced runs' params hold the stride they store, given or found: auto and the number it finds
# are the same runs. A given one that does not divide the records or would alias the input
# stops the dry run
STORE_STRIDE = _checked(
    MOTION.store_stride,
    ADAPTER_CLASS.exact_history(**ADAPTER_OPTIONS),
    EXCITATION.window_steps(MOTION) if SIMULTANEOUS else MOTION.time_grid().size - 1,
    EXCITATION.q(MOTION, len(MODE_IDS)) if SIMULTANEOUS else None,
)
MOTION_LAW["store_every"] = MOTION_LAW_SECOND["store_every"] = STORE_STRIDE
# cfd.batch: the forced runs of a CFD point in one job, and their projections in another, where
# a run costs less than a job's start-up (the surrogate); one job per run otherwise (a real CFD
# code). The one run of simultaneous excitation is one job either way
BATCH_POINT = not SIMULTANEOUS and (
    config["cfd"]["batch"] == "point"
    or (
        config["cfd"]["batch"] == "auto"
        and ADAPTER_CLASS.runs_in_seconds(**ADAPTER_OPTIONS)
    )
)
# the forced runs of a point: each mirror pair, each unpaired mode; and each one's folder
RUNS = [list(p) for p in PAIRS] + [[m] for m in UNPAIRED]
RUN_DIRS = [f"pair_{pair_name(r)}" if len(r) > 1 else f"mode_{r[0]}" for r in RUNS]
# the run each mode's forces come from (index into RUNS)
RUN_OF_MODE = [next(i for i, r in enumerate(RUNS) if m in r) for m in MODE_IDS]
if MIRROR_PAIRS and ADAPTER_CLASS.mirror_symmetric(**ADAPTER_OPTIONS) is False:
    _stop(
        f"motion.excitation = 'mirror_pairs' with cfd.adapter = {ADAPTER!r}: its volume mesh "
        "is not mirror-symmetric about the x-z plane; set "
        f"cfd.options.{ADAPTER}.volume_mesh.mirror: true (or use per_mode)"
    )


_adapter_source = Path(inspect.getsourcefile(ADAPTER_CLASS)).resolve()
if _adapter_source.is_relative_to(Path(workflow.basedir).resolve()):
    _ADAPTER_ROOT = [str(_adapter_source.relative_to(Path(workflow.basedir).resolve()))]
    _ADAPTER_FILE_HASH = ""
else:
    _ADAPTER_ROOT = []
    _ADAPTER_FILE_HASH = f" {file_hash(_adapter_source)[:16]}"


def stage_code(*roots):
    """Hash of the code a stage runs: its step scripts and every project module they import,
    found from the imports themselves (scripts.common.code_hash), so the list cannot drift.
    Snakemake's code trigger sees only a rule's own script; this goes in as the ``code`` param.
    """
    return code_hash(roots, workflow.basedir)


CODE = {
    "structure": stage_code(
        "scripts/structure/fe_modes.py", "scripts/structure/select_modes.py"
    ),
    "su2_mesh": stage_code("cfd_adapters/su2_mesh.py"),
    "mesh": stage_code("scripts/mesh/surface_mesh.py"),
    "mapping": stage_code("scripts/mesh/modes_on_surface.py"),
    # the adapter is imported by name at run time (registry): its module is a root (a user's
    # adapter outside the project: its file's hash)
    "cfd": stage_code(
        "scripts/cfd/cfd_steady.py", "scripts/cfd/cfd_unsteady.py", *_ADAPTER_ROOT
    )
    + f" {ADAPTER} {ADAPTER_CLASS.version}{_ADAPTER_FILE_HASH}",
    # the projection apart from the GAF: an edit of the GAF's code alone does not rerun the
    # projection (nor, with the Cp histories gone, the forced runs it reads)
    "forces": stage_code("scripts/aero/project_forces.py"),
    "gaf": stage_code("scripts/aero/identify_gaf.py", "scripts/aero/linearity.py"),
    "stability": stage_code("scripts/stability/stability.py"),
    "figures": stage_code("scripts/figures/aero_figures.py"),
    "mapping_figure": stage_code("scripts/figures/modes_on_surface_figure.py"),
    "mesh_study": stage_code("scripts/mesh_study/mesh_study_figure.py"),
    "flutter": stage_code(
        "scripts/flutter/rfa.py",
        "scripts/flutter/flutter_margin.py",
        "scripts/flutter/external_gaf.py",
    ),
    "sensitivity": stage_code(
        "scripts/sensitivity/sensitivity_summary.py",
        "scripts/sensitivity/pole_sensitivity.py",
        "scripts/sensitivity/sweep.py",
    ),
}


def cp_history(path):
    """An output that is a Cp history: kept, or with storage.keep_cp_histories false a
    temp() file, removed once the jobs that read it have run, made again when one reruns.
    """
    return path if config["storage"]["keep_cp_histories"] else temp(path)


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
for _p, _g in CASES.groupby("point", sort=False):
    if len(_g[["mach", "alpha_deg", "gaf_speed_m_s"]].drop_duplicates()) > 1:
        _stop(
            f"cases {list(_g['case'])}: one CFD point name {_p} for different flow values; give "
            "Mach, alpha and speed to at most 6 significant digits"
        )
CASE_ROWS = {r["case"]: r for r in CASES.to_dict("records")}


wildcard_constraints:
    point=r"M[^/]+_a[^/]+_V[^/]+",
    mesh=r"[A-Za-z0-9_.+-]+",
    mode=r"m\d+_[a-z]+",
    case=r"[A-Za-z0-9_.+-]+",


def flight_of_point(wildcards):
    """Flight condition of a CFD point, as a plain dict (picklable for script rules). No
    reference length: it scales k only, so a change of it reruns the GAF, not the CFD.
    """
    return {
        **POINTS[wildcards.point],
        "density_kg_m3": float(config["cfd"]["density_kg_m3"]),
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


def simultaneous_runtime_min():
    """Runtime of the one run of all modes: a per-mode run's, times its steps over a record's."""
    steps = len(MODE_IDS) * EXCITATION.window_steps(MOTION) + 1
    factor = steps / MOTION.time_grid().size
    return int(-(-cfd_resources("unsteady")["runtime_min"] * factor // 1))


def cp_of_mode(wildcards, name="cp.h5"):
    """The forced run a mode's forces come from: its own, or its mirror pair's (``name``:
    cp.h5, or cp_linearity.h5 at the linearity check's second amplitude)."""
    run_dir = RUN_DIRS[RUN_OF_MODE[MODE_IDS.index(wildcards.mode)]]
    return f"results/cfd/{wildcards.point}/{run_dir}/{name}"


def cfd_runs_of_points():
    """The Cp histories of every CFD point, one per forced run of the excitation."""
    if SIMULTANEOUS:
        return expand("results/cfd/{point}/simultaneous/cp.h5", point=POINTS)
    return expand("results/cfd/{point}/{run_dir}/cp.h5", point=POINTS, run_dir=RUN_DIRS)


def forces_of_point(wildcards):
    """The forces.h5 the GAF of a CFD point is identified from: one per mode, or the one
    simultaneous run of all modes (motion.excitation)."""
    if SIMULTANEOUS:
        return [f"results/aero/{wildcards.point}/simultaneous/forces.h5"]
    return expand(
        f"results/aero/{wildcards.point}/mode_{{mode}}/forces.h5", mode=MODE_IDS
    )


def gaf_of_case(wildcards):
    """The GAF of the CFD point a case belongs to."""
    return f"results/aero/{CASE_ROWS[wildcards.case]['point']}/gaf.h5"


def linearity_of_case(wildcards):
    """The linearity check of a case's CFD point when stability.use_linearity is on (its GAF
    change joins the GAF's uncertainty), else nothing."""
    if not config["stability"]["use_linearity"]:
        return []
    return f"results/aero/{CASE_ROWS[wildcards.case]['point']}/linearity.csv"


REFERENCE_CASE = config["sensitivity"]["reference_case"]
if REFERENCE_CASE not in CASE_ROWS:
    _stop(
        f"config.sensitivity.reference_case = {REFERENCE_CASE!r}: not a case of "
        f"{config['cases']}; use one of {list(CASE_ROWS)}"
    )


def figure_points(which, points, case_rows, reference_case):
    """The CFD points drawn by the aero figures (config.figures.aero_points): the reference
    case's, every CFD point (the sweeps' grid points too), or the points of the named cases,
    each once, in case order."""
    if which == "all":
        return list(points)
    if which == "reference":
        which = [reference_case]
    unknown = [c for c in which if c not in case_rows]
    if unknown:
        _stop(
            f"config.figures.aero_points = {which!r}: {unknown} not a case of "
            f"{config['cases']}; use case names of {list(case_rows)}, reference or all"
        )
    return list(dict.fromkeys(case_rows[c]["point"] for c in which))


def describe_case(row, ref):
    """What a case changes against the reference, in words (figure titles)."""
    out = []
    for key, unit in [
        ("mach", ""),
        ("alpha_deg", " deg"),
        ("speed_m_s", " m/s"),
        ("density_kg_m3", " kg/m3"),
        ("frequency_scale", ""),
        ("structural_damping_ratio", ""),
    ]:
        a, b = row[key], ref[key]
        if a != b:
            rel = f" ({a / b - 1:+.1%})" if b else ""
            out.append(f"{key} {a:g}{unit}{rel}")
    if row["modes"] != ref["modes"]:
        out.append(f"modes: {row['modes']}")
    if row["gaf_speed_m_s"] != row["speed_m_s"]:
        out.append("GAF read in reduced frequency")
    return ", ".join(out) or "same as the reference"


# the mesh study (config.mesh_study, the paper's Fig. 8): None, or its point, entries, driving
# modes and every mesh's values (workflow/rules/mesh_study.smk)
MESH_STUDY = _checked(
    mesh_study_plan,
    config["mesh_study"],
    config["mesh"],
    MODE_IDS,
    {c: r["point"] for c, r in CASE_ROWS.items()},
    REFERENCE_CASE,
    ADAPTER,
    ADAPTER_OPTIONS,
)


STUDY = "results/mesh_study/{mesh}"
STUDY_DRIVING = MESH_STUDY["driving_modes"] if MESH_STUDY else []


def study_mesh_values(wildcards):
    """The mesh: values of a study mesh (the campaign's, with the mesh's overrides)."""
    return MESH_STUDY["meshes"][wildcards.mesh]["mesh"]


def study_volume_mesh_params(wildcards):
    """su2: the volume-mesh settings of a study mesh (the campaign's, with its overrides)."""
    su2 = config["cfd"]["options"].get("su2", {})
    own = MESH_STUDY["meshes"][wildcards.mesh]["volume_mesh"]
    return volume_mesh_params(
        {**su2, "volume_mesh": {**su2.get("volume_mesh", {}), **own}}
    )


def study_extra_input(wildcards):
    """The CFD rules' extra input on a study mesh: su2's volume mesh of that mesh."""
    if "volume" not in workflow_extra_input(ADAPTER, ADAPTER_OPTIONS):
        return {}
    return {"volume": f"results/mesh_study/{wildcards.mesh}/mesh/volume.su2"}


def study_adapter_options(kind=None):
    """The CFD rules' adapter options on a study mesh (su2: mesh_file its volume mesh)."""
    options = workflow_adapter_options(ADAPTER, ADAPTER_OPTIONS, kind)

    def of_mesh(wildcards):
        extra = study_extra_input(wildcards)
        return {**options, "mesh_file": extra["volume"]} if extra else options

    return of_mesh


CASE_DESCRIPTIONS = {
    c: describe_case(r, CASE_ROWS[REFERENCE_CASE]) for c, r in CASE_ROWS.items()
}


def _sweep_points(sw):
    """CFD points of a sweep: the reference case with one flow parameter changed (the speed
    follows the Mach number at the reference temperature)."""
    ref = CASE_ROWS[REFERENCE_CASE]
    sound = float(ref["gaf_speed_m_s"]) / float(ref["mach"])
    pts = []
    for v in sw["values"]:
        row = {"mach": float(ref["mach"]), "alpha_deg": float(ref["alpha_deg"])}
        row[sw["parameter"]] = float(v)
        # rounded to 1 mm/s, the precision of the point's name, so names never alias speeds
        row["gaf_speed_m_s"] = (
            round(row["mach"] * sound, 3)
            if sw["parameter"] == "mach"
            else float(ref["gaf_speed_m_s"])
        )
        pts.append((point_name(row), row))
    return pts


SWEEPS = {}
for _sw in config["sweeps"]:
    if sorted(_sw["values"]) != list(_sw["values"]) or len(set(_sw["values"])) < 3:
        _stop(
            f"config.sweeps[{_sw['name']}].values = {_sw['values']}: give at least 3 increasing "
            "values"
        )
    _pts = _sweep_points(_sw)
    SWEEPS[_sw["name"]] = {
        "sweep": dict(_sw),
        "points": [n for n, _ in _pts],
        "speeds": [r["gaf_speed_m_s"] for _, r in _pts],
    }
    for _n, _r in _pts:
        POINTS.setdefault(
            _n,
            {
                "mach": _r["mach"],
                "alpha_deg": _r["alpha_deg"],
                "speed_m_s": _r["gaf_speed_m_s"],
            },
        )


# (after the sweeps' grid points have joined POINTS)
FIGURE_POINTS = figure_points(
    config["figures"]["aero_points"], POINTS, CASE_ROWS, REFERENCE_CASE
)


def aero_figure(name, caption, figure, **labels):
    """A figure of the aero stage at a CFD point, in the report (workflow/rules/figures.smk)."""
    return report(
        f"results/aero/{{point}}/figures/{name}.png",
        caption=f"../report/{caption}.rst",
        category="Aerodynamics",
        subcategory="{point}",
        labels={"figure": figure, **labels},
    )
