"""Every error a user can cause ends in one line naming the field, the value and the fix, with
no traceback, as early as it can be known, and leaves no output that looks complete.

What the configuration, the vehicle, the campaign table, the meshes, the FE files, an external
GAF, a time law and an adapter's options can tell stops ``snakemake -n`` before any job runs
(the table below). What only a job can find (an adapter that fails while it runs) stops that
job with its one line on the terminal (the traceback goes to the job's log) and leaves no
output file of it (the tests at the end).
"""

import os

import h5py
import pytest
import yaml
from workflow_helpers import ROOT, snakemake

VEHICLE = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
NASTRAN = yaml.safe_load((ROOT / "config/vehicles/vega_like_nastran.yaml").read_text())
SU2_2D_MESH = ROOT / "tests/data/su2-reference/mesh.su2"  # SU2's own 2-D test mesh
TABLE_HEAD = "case\tmach\talpha_deg\tspeed_m_s\tdensity_kg_m3\n"


def vehicle(edit, base=VEHICLE):
    """--config of a vehicle file made from ``base`` by ``edit(v)``, in the test's folder."""

    def build(d):
        v = yaml.safe_load(yaml.safe_dump(base))
        edit(v, d)
        (d / "vehicle.yaml").write_text(yaml.safe_dump(v))
        return [f"vehicle={d / 'vehicle.yaml'}"]

    return build


def file_config(key, name, text):
    """--config ``key`` naming a file ``name`` of content ``text`` (str or a writer of d)."""

    def build(d):
        path = d / name
        if callable(text):
            text(path)
        else:
            path.write_text(text)
        return [key.format(path=path)]

    return build


def config(*items):
    return lambda d: list(items)


def _set(path, value):
    """An edit of a vehicle: ``path`` (keys and indices) set to ``value``; a callable value is
    called with the test folder first."""

    def edit(v, d):
        node = v
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value(d) if callable(value) else value

    return edit


def _h5(attrs, **datasets):
    def write(path):
        with h5py.File(path, "w") as f:
            f.attrs.update(attrs)
            for k, val in datasets.items():
                f[k] = val

    return write


def _su2_header(ndime, markers):
    lines = [f"NDIME= {ndime}", "NELEM= 0", "NPOIN= 0", f"NMARK= {len(markers)}"]
    for m in markers:
        lines += [f"MARKER_TAG= {m}", "MARKER_ELEMS= 0"]
    return "\n".join(lines) + "\n"


def _file(name, text):
    def make(d):
        (d / name).write_text(text)
        return str(d / name)

    return make


GAF_ATTRS = {"reference_length_m": 2.5, "speed_m_s": 287.0, "density_kg_m3": 0.84}

# (id, the bad input as --config items made in the test folder, the line it must print)
CASES = [
    # the configuration
    (
        "n_modes_not_a_number",
        config("selection={n_modes: four}"),
        "config.selection.n_modes = 'four': 'four' is not of type 'integer'",
    ),
    ("n_modes_zero", config("selection={n_modes: 0}"), "config.selection.n_modes = 0: 0 is less"),
    (
        "unknown_mode_included",
        config("selection={include: [m999_pitch]}"),
        "selection.include = ['m999_pitch']: unknown mode ids ['m999_pitch']; choose from",
    ),
    (
        "missing_vehicle",
        config("vehicle=config/vehicles/missing.yaml"),
        "config.vehicle = 'config/vehicles/missing.yaml': no such file; give the path of a "
        "vehicle YAML",
    ),
    ("missing_campaign", config("cases=missing.tsv"), "config.cases = 'missing.tsv': no such file"),
    ("unknown_adapter", config("cfd={adapter: nonsense}"), "cfd.adapter = 'nonsense': unknown"),
    (
        "unknown_batch",
        config("cfd={batch: modes}"),
        "config.cfd.batch = 'modes': 'modes' is not one of ['auto', 'point', 'run']",
    ),
    (
        "adapter_that_does_not_import",
        config("cfd={adapter: 'nosuchmodule:Solver'}"),
        "cfd.adapter = 'nosuchmodule:Solver': cannot import it (ModuleNotFoundError",
    ),
    (
        "base_spacing_not_positive",
        config("mesh={base_spacing_m: 0}"),
        "config.mesh.base_spacing_m = 0",
    ),
    (
        "surrogate_option_out_of_range",
        config("cfd={options: {surrogate: {crossflow_eta: -1}}}"),
        "cfd.options.surrogate.crossflow_eta = -1: must be a number >= 0",
    ),
    (
        "surrogate_option_misspelt",
        config("cfd={options: {surrogate: {crossflow_etta: 0.5}}}"),
        "cfd.options.surrogate: unknown keys ['crossflow_etta']; known: crossflow_cdc",
    ),
    (
        "su2_option_misspelt",
        config("cfd={adapter: su2, options: {su2: {stedy: {max_iter: 10}}}}"),
        "cfd.options.su2.: unknown keys ['stedy']; known:",
    ),
    (
        "unknown_flutter_method",
        config("flutter={method: nonsense}"),
        "config.flutter.method = 'nonsense': 'nonsense' is not one of ['g', 'g-sweep', 'pk']",
    ),
    (
        "store_every_not_a_stride",
        config("motion={store_every: 0}"),
        "config.motion.store_every = 0: 0 is less than the minimum of 1",
    ),
    (
        "store_every_aliasing_the_pulse",
        config("motion={store_every: 8}"),
        "motion.store_every = 8: the input's spectrum above the stored Nyquist frequency 1571 "
        "rad/s is 2.0e-07 of its peak (> 1e-10), so the stored record would alias",
    ),
    (
        "store_every_not_dividing_the_record",
        config("motion={store_every: 3}"),
        "motion.store_every = 3: does not divide the record's 800 time steps",
    ),
    (
        "keep_cp_histories_not_a_boolean",
        config("storage={keep_cp_histories: no}"),
        "config.storage.keep_cp_histories = 'no': 'no' is not of type 'boolean'",
    ),
    (
        "storage_key_misspelt",
        config("storage={keep_cp_history: false}"),
        "config.storage: Additional properties are not allowed ('keep_cp_history' was "
        "unexpected); remove or rename it",
    ),
    (
        "negative_reference_length",
        config("reference_length_m=-1"),
        "config.reference_length_m = -1: -1 is less than or equal to the minimum of 0",
    ),
    (
        "coarse_surface_mesh",
        config("mesh={n_circumferential: 3}"),
        "config.mesh.n_circumferential = 3: 3 is less than the minimum of 8",
    ),
    (
        "reference_case_not_in_campaign",
        config("sensitivity={reference_case: nosuch}"),
        "config.sensitivity.reference_case = 'nosuch': not a case of",
    ),
    (
        "figure_points_not_cases",
        config("figures={aero_points: [reference, nosuch]}"),
        "config.figures.aero_points = ['reference', 'nosuch']: ['nosuch'] not a case of",
    ),
    (
        "sweep_values_not_increasing",
        config("sweeps=[{name: mach, parameter: mach, values: [0.9, 0.8, 0.85]}]"),
        "config.sweeps[mach].values = [0.9, 0.8, 0.85]: give at least 3 increasing values",
    ),
    # the motion and a user's time law
    (
        "time_step_too_coarse",
        config("motion={time_step_s: 0.01}"),
        "motion.time_step_s = 0.01: does not resolve the pulse; use dt <= kappa T / 20",
    ),
    (
        "impulsive_start",
        config("motion={kappa: 0.5}"),
        "motion.kappa = 0.5: the pulse starts at q(0)/C = 0.37",
    ),
    (
        "record_shorter_than_pulse",
        config("motion={record_s: 0.01}"),
        "motion.record_s = 0.01: shorter than the pulse window",
    ),
    (
        "law_not_module_function",
        config("motion={law: nonsense}"),
        "motion.law = 'nonsense': use 'gaussian' or 'module:function'",
    ),
    (
        "law_that_does_not_import",
        config("motion={law: nosuchmodule:q}"),
        "motion.law = 'nosuchmodule:q': cannot import it (ModuleNotFoundError",
    ),
    (
        "law_returning_one_number",
        config("motion={law: 'numpy:sum'}"),
        "motion.law = 'numpy:sum': returned shape () or non-finite values",
    ),
    (
        "law_rejecting_its_parameters",
        config("motion={law: 'numpy:sinc', parameters: {width: 1}}"),
        "motion.law = 'numpy:sinc': calling it with the time samples and motion.parameters "
        "failed (TypeError",
    ),
    # the mapping of the modes onto the surface
    (
        "mapping_method_unknown",
        config("mapping={method: splines}"),
        "mapping.method = 'splines': use rigid_sections, rbf or module:function",
    ),
    (
        "mapping_kernel_unknown",
        config("mapping={method: rbf, kernel: gauss}"),
        "config.mapping.kernel = 'gauss': 'gauss' is not one of",
    ),
    (
        "mapping_function_that_does_not_import",
        config("mapping={method: nosuchmodule:f}"),
        "mapping.method = 'nosuchmodule:f': cannot import it (ModuleNotFoundError",
    ),
    # the vehicle file
    (
        "vehicle_not_yaml",
        file_config("vehicle={path}", "vehicle.yaml", "geometry: [unclosed"),
        "not valid YAML (expected ',' or ']', but got '<stream end>'); fix it",
    ),
    (
        "negative_mass",
        vehicle(_set(["structure", "sections", 0, "mass_kg"], -1)),
        "vehicle.structure.sections.0.mass_kg = -1: -1 is less than or equal to the minimum",
    ),
    (
        "stiffness_not_a_number",
        vehicle(_set(["structure", "sections", 0, "EI_Nm2"], "stiff")),
        "vehicle.structure.sections.0.EI_Nm2 = 'stiff': 'stiff' is not of type 'number'",
    ),
    (
        "segments_backwards",
        vehicle(_set(["geometry", "segments", 2, "x_end_m"], 5.0)),
        "geometry.segments[2].x_end_m = 5.0",
    ),
    # the campaign table
    (
        "campaign_without_mach",
        file_config("cases={path}", "c.tsv", "case\talpha_deg\tspeed_m_s\nref\t1\t287\n"),
        "'mach' is a required property",
    ),
    (
        "campaign_duplicate_case",
        file_config(
            "cases={path}", "c.tsv", TABLE_HEAD + "a\t0.855\t1\t287\t0.84\na\t0.8\t1\t287\t0.84\n"
        ),
        "cases: duplicate case names ['a']; give every row its own name",
    ),
    (
        "campaign_mach_not_a_number",
        file_config("cases={path}", "c.tsv", TABLE_HEAD + "reference\tfast\t1\t287\t0.84\n"),
        "cases[0].mach = 'fast': 'fast' is not of type 'number'",
    ),
    # a user's volume mesh for SU2
    (
        "su2_mesh_missing",
        config("cfd={adapter: su2, options: {su2: {mesh_file: nosuch.su2}}}"),
        "cfd.options.su2.mesh_file = 'nosuch.su2': no such file; give the path of a .su2",
    ),
    (
        "su2_mesh_two_dimensional",
        config(f"cfd={{adapter: su2, options: {{su2: {{mesh_file: {SU2_2D_MESH}}}}}}}"),
        "NDIME = 2, a 2-D mesh; give a 3-D volume mesh",
    ),
    (
        "su2_mesh_without_wall_marker",
        file_config(
            "cfd={{adapter: su2, options: {{su2: {{mesh_file: {path}}}}}}}",
            "body.su2",
            _su2_header(3, ["body", "farfield"]),
        ),
        "no marker 'wall' (markers: ['body', 'farfield']); set cfd.options.su2.wall_marker",
    ),
    (
        "su2_mesh_with_stray_marker",
        file_config(
            "cfd={{adapter: su2, options: {{su2: {{mesh_file: {path}}}}}}}",
            "stray.su2",
            _su2_header(3, ["wall", "farfield", "symmetry"]),
        ),
        "markers ['symmetry'] have no boundary condition",
    ),
    # FE files
    (
        "punch_missing",
        vehicle(_set(["structure", "path"], "nosuch.pch"), NASTRAN),
        "structure.path = 'nosuch.pch': file not found",
    ),
    (
        "punch_not_a_punch",
        vehicle(_set(["structure", "path"], _file("bad.pch", "not a punch\n")), NASTRAN),
        "bad.pch: no $EIGENVECTOR block with $EIGENVALUE headers found",
    ),
    (
        "bulk_data_without_grids",
        vehicle(_set(["structure", "grids"], _file("g.bdf", "BEGIN BULK\nENDDATA\n")), NASTRAN),
        "g.bdf: no GRID card found; give the bulk-data file with the grids",
    ),
    (
        "fe_model_in_millimetres",
        vehicle(_set(["structure", "units"], {"length": "mm", "mass": "kg"}), NASTRAN),
        "structure.units.length = 'mm': the imported beam is",
    ),
    (
        "neutral_not_hdf5",
        vehicle(
            _set(["structure"], lambda d: {"source": "neutral", "path": _file("n.h5", "x")(d)})
        ),
        "structure.path = ",
    ),
    (
        "neutral_of_another_format",
        vehicle(
            _set(
                ["structure"],
                lambda d: {"source": "neutral", "path": _write(d / "n.h5", _h5({"format": "x"}))},
            )
        ),
        "n.h5: attribute format = 'x', expected",
    ),
    # an external GAF
    (
        "external_gaf_missing",
        config("flutter={external_gaf: nosuch.h5}"),
        "flutter.external_gaf = ",
    ),
    (
        "external_gaf_not_hdf5",
        file_config("flutter={{external_gaf: {path}}}", "gaf.h5", "not hdf5"),
        "not a readable HDF5 file (file signature not found); give an external GAF",
    ),
    (
        "external_gaf_without_k",
        file_config("flutter={{external_gaf: {path}}}", "gaf.h5", _h5(GAF_ATTRS)),
        "no dataset 'k' (reduced frequency grid)",
    ),
]


def _write(path, writer):
    writer(path)
    return str(path)


def _one_line(res, line):
    out = res.stdout + res.stderr
    assert res.returncode == 1, out
    assert line in out, out
    assert "Traceback" not in out and 'File "' not in out, out
    lines = [x for x in out.splitlines() if line in x]
    assert len(lines) == 1, lines


def test_the_matrix_has_at_least_30_inputs():
    assert len(CASES) >= 30 and len({c[0] for c in CASES}) == len(CASES)


@pytest.fixture(scope="module")
def dry_runs(tmp_path_factory):
    """Every case's dry run, three at a time (each is a Snakemake start-up and parse, a few
    seconds of one core): {case id: (completed process, its working folder)}."""
    from concurrent.futures import ThreadPoolExecutor

    def one(case):
        name, build, _ = case
        d = tmp_path_factory.mktemp(name)
        inputs = d / "inputs"
        inputs.mkdir()
        run = d / "run"
        res = snakemake("-n", "--directory", str(run), "--config", *build(inputs), check=False)
        return name, (res, run)

    tmp_path_factory.getbasetemp()  # made once here: three threads making it at once race
    with ThreadPoolExecutor(max_workers=3) as pool:
        return dict(pool.map(one, CASES))


@pytest.mark.parametrize("name,line", [(c[0], c[2]) for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_stops_the_dry_run_with_one_line(dry_runs, name, line):
    res, run = dry_runs[name]
    _one_line(res, line)
    assert not (run / "results").exists()


def test_bad_config_file_is_one_line(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump({"motion": {"kappa": 1.5}}))
    res = snakemake("-n", "--directory", str(tmp_path), "--configfile", str(cfg), check=False)
    _one_line(res, "config.motion.kappa = 1.5")


# -- what only a job can find ----------------------------------------------------------------

BAD_ADAPTER = '''
import numpy as np
from cfd_adapters.surrogate import SurrogateAdapter


class NaNAdapter(SurrogateAdapter):
    """A user's adapter whose steady solve returns NaN on one panel."""

    name = "nan_adapter"

    def steady(self, surface, flight):
        sol = super().steady(surface, flight)
        sol.cp[3] = np.nan
        return sol
'''

SMALL_MESH = "mesh={axial_spacing_m: 1.0, n_circumferential: 8, nose_cells: 2}"
STEADY = "results/cfd/M0.855_a1_V287.03/steady.h5"


def _job_fails_with_one_line(tmp_path, line, *config, env=None):
    res = snakemake(
        "--directory",
        str(tmp_path),
        "--cores",
        "1",
        "--config",
        SMALL_MESH,
        *config,
        "--",
        STEADY,
        check=False,
        env=env,
    )
    out = res.stdout + res.stderr
    assert res.returncode == 1, out
    assert line in out, out
    assert "Traceback" not in out, out
    assert not (tmp_path / STEADY).exists()
    assert not list((tmp_path / "results").rglob("*.partial-*")), "a partial file was left"
    return res


def test_an_adapter_that_returns_nan_fails_its_job_with_one_line(tmp_path):
    (tmp_path / "user_adapter.py").write_text(BAD_ADAPTER)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    _job_fails_with_one_line(
        tmp_path,
        "RuntimeError: steady user_adapter:NaNAdapter solve returned a bad Cp field",
        "cfd={adapter: 'user_adapter:NaNAdapter'}",
        env=env,
    )
    log = (tmp_path / "results/logs/cfd/M0.855_a1_V287.03/steady.log").read_text()
    assert "Traceback" in log  # the whole story is in the job's log


def test_su2_adapter_without_su2_fails_its_job_with_one_line(tmp_path):
    """No pysu2 on the path (SU2 not installed): the steady job says so in one line, before
    meshing the volume (the user's 3-D mesh is given, so no gmsh is needed)."""
    env = {k: v for k, v in os.environ.items() if k not in ("SU2_RUN", "PYTHONPATH")}
    env["PATH"] = os.pathsep.join(
        p for p in env.get("PATH", "").split(os.pathsep) if "su2" not in p.lower()
    )
    mesh = tmp_path / "volume.su2"
    mesh.write_text(_su2_header(3, ["wall", "farfield"]))
    _job_fails_with_one_line(
        tmp_path,
        "SU2Error: SU2 not found: 'import pysu2' failed (no module named 'pysu2'). Install SU2",
        f"cfd={{adapter: su2, options: {{su2: {{mesh_file: {mesh}}}}}}}",
        env=env,
    )
