"""The reuse map of DESIGN.md, read from the dry-run job table after a full small campaign:
variants that leave the flow alone rerun no CFD; a new Mach number reruns only its point; a
changed value of any stage reruns exactly that stage and what depends on it."""

import copy
import sys

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml
from workflow_helpers import (
    CFD_RULES,
    REUSE_MAP,
    ROOT,
    SMALL,
    merged,
    planned_jobs,
    snakemake,
    workflow_copy,
)


def _dry_run_with_cases(run_dir, edit):
    cases = pd.read_csv(ROOT / "config/flight_points.tsv", sep="\t", comment="#", dtype=str)
    edit(cases)
    path = run_dir / "cases_edited.tsv"
    cases.to_csv(path, sep="\t", index=False)
    res = snakemake(
        "-n",
        "--directory",
        str(run_dir),
        "--configfile",
        str(run_dir / "small.yaml"),
        "--config",
        f"cases={path}",
    )
    return planned_jobs(res.stdout + res.stderr)


@pytest.mark.parametrize(
    "column,case,value",
    [
        ("density_kg_m3", "density_+15", "0.99"),
        ("frequency_scale", "frequency_+5", "1.07"),
        ("modes", "in_plane", "yaw"),
        ("structural_damping_ratio", "reference", "0.005"),
    ],
)
def test_variants_that_leave_the_flow_rerun_no_cfd(small_run, column, case, value):
    def edit(df):
        if column not in df:
            df[column] = ""
        df.loc[df["case"] == case, column] = value

    jobs = _dry_run_with_cases(small_run, edit)
    assert not any(r in jobs for r in CFD_RULES), jobs
    if case != "reference":
        # that case's one job (its figure against the reference with it), not the other cases'
        assert jobs["stability"] == [f"results/stability/{case}/poles.csv"]
        assert "stability_reference" not in jobs
        assert "pole_sensitivity" not in jobs
    else:
        # every case's figure against the reference is drawn again, with its case's poles
        assert jobs["stability_reference"] == ["results/stability/reference/poles.csv"]
        assert len(jobs["stability"]) == 7


def test_new_mach_reruns_only_that_point(small_run):
    def edit(df):
        df.loc[df["case"] == "mach_0.875", "mach"] = "0.88"

    jobs = _dry_run_with_cases(small_run, edit)
    assert len(jobs["cfd_steady"]) == 1
    assert jobs["cfd_steady"][0].startswith("results/cfd/M0.88_a1_V293.744/")
    # its forced runs: one job of the 4 modes (cfd.batch: auto on the surrogate)
    assert len(jobs["cfd_unsteady"]) == 1
    assert jobs["cfd_unsteady"][0].startswith("results/cfd/M0.88_a1_V293.744/")
    assert jobs["project_forces"][0].startswith("results/aero/M0.88_a1_V293.744/")
    assert jobs["identify_gaf"] == ["results/aero/M0.88_a1_V293.744/gaf.h5"]
    assert jobs["stability"] == ["results/stability/mach_0.875/poles.csv"]


def test_changed_adapter_option_reruns_the_cfd_and_nothing_before_it(small_run):
    """A key under cfd.options.<adapter> reaches the CFD rules as a plain param: a change
    reruns every CFD job and what depends on it, and nothing upstream (it used to be a param
    computed from input, which Snakemake does not rerun for: issue #3895)."""
    overlay = small_run / "eta.yaml"
    overlay.write_text(
        yaml.safe_dump({**SMALL, "cfd": {"options": {"surrogate": {"crossflow_eta": 0.5}}}})
    )
    res = snakemake("-n", "--directory", str(small_run), "--configfile", str(overlay))
    jobs = planned_jobs(res.stdout + res.stderr)
    done = planned_jobs(
        snakemake(
            "-n",
            "--directory",
            str(small_run),
            "--configfile",
            str(small_run / "small.yaml"),
            "--forceall",
        ).stdout
    )
    for rule in CFD_RULES + ("stability",):
        assert sorted(jobs[rule]) == sorted(done[rule]), rule
    for rule in ("surface_mesh", "fe_modes", "select_modes", "modes_on_surface"):
        assert rule not in jobs


def _dry_run_with(snakefile, run_dir, *extra):
    cmd = ["-n", "--snakefile", str(snakefile), "--directory", str(run_dir), *extra]
    res = snakemake(*cmd, "--configfile", str(run_dir / "small.yaml"))
    return planned_jobs(res.stdout + res.stderr)


def test_editing_an_imported_module_reruns_its_stage_and_dependents_only(small_run, tmp_path):
    """The code hash of a stage follows the imports of its step scripts: scripts/stability/pk.py is
    imported by the stability step only through scripts/stability/case_system.py, never named in a
    rule; editing it reruns the stability stage and what depends on it, no CFD, no GAF."""
    snakefile = workflow_copy(tmp_path)
    assert _dry_run_with(snakefile, small_run) == {}  # the copy itself changes nothing
    pk = tmp_path / "scripts" / "stability" / "pk.py"
    pk.write_text(pk.read_text() + "\n# edited\n")
    jobs = _dry_run_with(snakefile, small_run)
    assert "stability" in jobs and "sensitivity_summary" in jobs
    for rule in CFD_RULES + ("surface_mesh", "fe_modes", "modes_on_surface"):
        assert rule not in jobs, jobs


VEHICLE = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())


def _sections_mass(v):
    v["structure"]["sections"][2]["mass_kg"] = 27000.0


def _ogive_radius(v):
    v["geometry"]["segments"][0]["radius_end_m"] = 1.31


def _keys_reversed(v):
    """The same vehicle written with its mappings' keys in another order."""

    def rev(node):
        if isinstance(node, dict):
            return {k: rev(node[k]) for k in reversed(list(node))}
        return [rev(x) for x in node] if isinstance(node, list) else node

    reversed_v = rev(v)
    v.clear()
    v.update(reversed_v)


@pytest.mark.parametrize(
    "overlay,vehicle_edit,rerun",
    [
        # vehicle file content
        ({}, _sections_mass, REUSE_MAP["vehicle: structure"]),  # no mesh, no steady CFD
        ({}, _ogive_radius, REUSE_MAP["vehicle: geometry"]),  # the shape: every stage
        ({}, _keys_reversed, set()),  # same content, another key order
        # configuration, stage by stage: every entry of the reuse map
        ({"mesh": {"n_circumferential": 20}}, None, REUSE_MAP["mesh"]),
        ({"selection": {"strain_energy_threshold": 0.25}}, None, REUSE_MAP["selection"]),
        ({"motion": {"amplitude": 0.3}}, None, REUSE_MAP["motion"]),
        ({"mapping": {"method": "rbf"}}, None, REUSE_MAP["mapping"]),
        # a key the method does not use (the rbf kernel under rigid_sections): nothing
        ({"mapping": {"kernel": "wendland_c2"}}, None, set()),
        (
            {"mapping": {"points": "beam_sections"}},
            None,
            REUSE_MAP["mapping.points: beam_sections spelled out"],
        ),
        (  # rbf with its default grid spelled out: what rbf alone reruns
            {"mapping": {"method": "rbf", "points": "beam_sections"}},
            None,
            REUSE_MAP["mapping"],
        ),
        (
            {"cfd": {"density_kg_m3": 0.9}},
            None,
            REUSE_MAP["cfd (flight values, adapter and its options)"],
        ),
        ({"gaf": {"max_decay": 0.02}}, None, REUSE_MAP["gaf"]),
        (
            {"gaf": {"steady_pressure_term": True}},
            None,
            REUSE_MAP["gaf.steady_pressure_term"],
        ),
        ({"reference_length_m": 3.0}, None, REUSE_MAP["reference_length_m"]),  # no CFD
        ({"gaf": {"uncertainty": {"noise_coverage": 2.0}}}, None, REUSE_MAP["gaf.uncertainty"]),
        ({"flutter": {"tolerance": 1e-11}}, None, REUSE_MAP["flutter.tolerance"]),
        ({"flutter": {"rfa": {"n_lags": 3}}}, None, REUSE_MAP["flutter.rfa"]),
        ({"flutter": {"margin": {"n_points": 21}}}, None, REUSE_MAP["flutter.margin"]),
        (
            {"sensitivity": {"uncertainty": {"samples": 30}}},
            None,
            REUSE_MAP["sensitivity.uncertainty"],
        ),
        (  # new forced runs at twice the amplitude
            {"stability": {"use_linearity": True}},
            None,
            REUSE_MAP["stability.use_linearity"],
        ),
        # the Cp histories become temp files: what is there stays, nothing reruns
        (
            {"storage": {"keep_cp_histories": False}},
            None,
            REUSE_MAP["storage.keep_cp_histories"],
        ),
        # all modes in one run per point: that run and what follows, no steady CFD
        ({"motion": {"excitation": "simultaneous"}}, None, REUSE_MAP["motion.excitation"]),
        # a pitch and a yaw mode per run: those runs, every mode's projection and what follows
        (  # (one job per run: the pairs' own rule; cfd.batch: point has one rule for all)
            {"motion": {"excitation": "mirror_pairs"}, "cfd": {"batch": "run"}},
            None,
            REUSE_MAP["motion.excitation: mirror_pairs"],
        ),
        # one job per forced run instead of one per point: Snakemake sees the files made by
        # another rule and reruns them (and what follows) once
        ({"cfd": {"batch": "run"}}, None, REUSE_MAP["cfd.batch"]),
        (
            {"motion": {"pulse_spacing_s": 0.1}},
            None,
            REUSE_MAP["motion.pulse_spacing_s (per_mode)"],
        ),
    ],
    ids=[
        "vehicle_structure",
        "vehicle_geometry",
        "vehicle_key_order",
        "mesh",
        "selection",
        "motion",
        "mapping",
        "mapping_unused_key",
        "mapping_points_default",
        "mapping_rbf_points_default",
        "cfd_density",
        "gaf",
        "gaf_steady_pressure_term",
        "reference_length",
        "gaf_uncertainty",
        "flutter",
        "rfa",
        "margin",
        "sensitivity",
        "stability_linearity",
        "storage_lean",
        "excitation_simultaneous",
        "excitation_mirror_pairs",
        "batch_run",
        "pulse_spacing_per_mode",
    ],
)
def test_a_changed_value_reruns_its_stage_and_dependents_only(
    small_run, tmp_path, overlay, vehicle_edit, rerun
):
    """After a complete run, one value changed: the dry run plans every job of the stages
    that depend on it (all their jobs: e.g. every forced run, every case) and nothing else."""
    cfg = merged(SMALL, overlay)
    if vehicle_edit is not None:
        v = copy.deepcopy(VEHICLE)
        vehicle_edit(v)
        (tmp_path / "vehicle.yaml").write_text(yaml.safe_dump(v, sort_keys=False))
        cfg["vehicle"] = str(tmp_path / "vehicle.yaml")
    (tmp_path / "changed.yaml").write_text(yaml.safe_dump(cfg))
    res = snakemake(
        "-n", "--directory", str(small_run), "--configfile", str(tmp_path / "changed.yaml")
    )
    jobs = planned_jobs(res.stdout + res.stderr)
    assert set(jobs) == rerun, sorted(jobs)
    # every job of the campaign, of the changed configuration where it changes the jobs
    full = _full_job_table(small_run) if "cfd" not in overlay else _full_with(small_run, tmp_path)
    # not in the per-mode campaign
    extra = ("linearity", "second_amplitude", "simultaneous", "mirror_pair")
    for rule in {r for r in rerun if not any(e in r for e in extra)}:
        assert sorted(jobs[rule]) == sorted(full[rule]), rule


def test_more_figure_points_draw_their_figures_only(small_run, tmp_path):
    """figures.aero_points from the reference case's point to all: the other points' figure
    jobs, nothing that is made reruns (the reuse map's empty entry)."""
    cfg = merged(SMALL, {"figures": {"aero_points": "all"}})
    (tmp_path / "changed.yaml").write_text(yaml.safe_dump(cfg))
    res = snakemake(
        "-n", "--directory", str(small_run), "--configfile", str(tmp_path / "changed.yaml")
    )
    jobs = planned_jobs(res.stdout + res.stderr)
    assert set(jobs) - {"aero_figures"} == REUSE_MAP["figures.aero_points"], sorted(jobs)
    points = sorted(p.name for p in (small_run / "results/aero").iterdir() if p.is_dir())
    assert len(points) == 5
    drawn = [p for p in points if (small_run / "results/aero" / p / "figures/pulse.png").exists()]
    assert drawn == ["M0.855_a1_V287.03"]
    assert sorted(jobs["aero_figures"]) == [
        f"results/aero/{p}/figures/pulse.png" for p in points if p not in drawn
    ]


_FULL = {}


def _full_with(run_dir, tmp_path):
    """Every job of the campaign with the configuration ``tmp_path/changed.yaml``."""
    cmd = ["-n", "--directory", str(run_dir), "--forceall"]
    res = snakemake(*cmd, "--configfile", str(tmp_path / "changed.yaml"))
    return planned_jobs(res.stdout + res.stderr)


def _full_job_table(run_dir):
    """Every job of the complete campaign (a forced dry run), computed once per run folder."""
    if run_dir not in _FULL:
        _FULL[run_dir] = _dry_run_with(ROOT / "Snakefile", run_dir, "--forceall")
    return _FULL[run_dir]


# --------------------------------------------------------------------------------------------
# a vehicle with FE surface grids (structure.surface_grids, mapping.points: fe_grids)
# --------------------------------------------------------------------------------------------

#: the rules up to the mapping's figure, the target of the surface-grid campaign below
MAPPING_STAGE = frozenset(
    {"fe_modes", "select_modes", "surface_mesh", "modes_on_surface", "modes_on_surface_figure"}
)
MAPPING_TARGET = "results/mesh/modes_on_surface.png"


def _shell_vehicle(dest):
    """The Vega-like vehicle with its stick and skin grids in Nastran's layouts (written by
    tests/data/make_fe_files.write_vega_shell, not by Nastran) in ``dest``."""
    sys.path.insert(0, str(ROOT / "tests" / "data"))
    from make_fe_files import write_vega_shell

    v = copy.deepcopy(VEHICLE)
    v["name"] = "vega_like_shell"
    v["structure"] = write_vega_shell(dest, max_hz=12.0)  # the small campaign's 4 modes
    path = dest / "vehicle.yaml"
    path.write_text(yaml.safe_dump(v, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def shell_run(tmp_path_factory):
    """The small campaign's mesh with the shell vehicle and the rbf mapping from its skin
    grids, run up to the mapping's figure (the stages a surface-grid key can touch before the
    CFD, which the full campaign's reuse map above covers)."""
    d = tmp_path_factory.mktemp("shell")
    cfg = merged(
        SMALL,
        {"vehicle": str(_shell_vehicle(d)), "mapping": {"method": "rbf", "points": "fe_grids"}},
    )
    (d / "shell.yaml").write_text(yaml.safe_dump(cfg))
    snakemake(
        "--directory",
        str(d),
        "--configfile",
        str(d / "shell.yaml"),
        "--cores",
        "1",
        MAPPING_TARGET,
    )
    return d, cfg


def test_the_mapping_uses_and_shows_the_fe_surface_grids(shell_run):
    d, _ = shell_run
    with h5py.File(d / "results/structure/modes.h5", "r") as f:
        grids = f["surface_xyz_m"][()]
    with h5py.File(d / "results/mesh/modes_on_surface.h5", "r") as f:
        np.testing.assert_array_equal(f["fe_points_m"][()], grids)
        assert "960 surface grids of the FE model" in f.attrs["params_json"]
    assert grids.shape == (960, 3) and (d / MAPPING_TARGET).stat().st_size > 0


@pytest.mark.parametrize(
    "mapping,structure_edit,key",
    [
        (
            {"method": "rbf", "points": "beam_sections"},
            {},
            "mapping.points (rbf: beam_sections <-> fe_grids)",
        ),
        # the same grids by the rule instead of their ids: the structure's params change
        (None, {"surface_grids": "off_axis"}, "vehicle: structure"),
    ],
    ids=["points", "surface_grids"],
)
def test_surface_grid_keys_rerun_their_stages(shell_run, tmp_path, mapping, structure_edit, key):
    """After the run up to the mapping, one surface-grid value changed: the dry run plans the
    rules of the reuse map's entry that this target needs, every job of them, nothing else."""
    d, cfg = shell_run
    cfg = copy.deepcopy(cfg)
    if mapping is not None:
        cfg["mapping"] = mapping
    if structure_edit:  # the same files, another selection of their grids
        v = yaml.safe_load((d / "vehicle.yaml").read_text())
        v["structure"].update(structure_edit)
        (tmp_path / "vehicle.yaml").write_text(yaml.safe_dump(v, sort_keys=False))
        cfg["vehicle"] = str(tmp_path / "vehicle.yaml")
    (tmp_path / "changed.yaml").write_text(yaml.safe_dump(cfg))
    res = snakemake(  # the target first: --configfile takes every following word
        MAPPING_TARGET,
        "-n",
        "--directory",
        str(d),
        "--configfile",
        str(tmp_path / "changed.yaml"),
    )
    assert set(planned_jobs(res.stdout + res.stderr)) == REUSE_MAP[key] & MAPPING_STAGE
