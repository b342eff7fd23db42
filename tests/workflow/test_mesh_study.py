"""The mesh study (config.mesh_study, the paper's Fig. 8) on the small campaign: it runs only
the forced runs of its entry's driving mode on each mesh, through the campaign's rules; on the
campaign's own mesh its GAF entry is the campaign's, bit for bit; a finer mesh gives another."""

import shutil

import numpy as np
import yaml
from workflow_helpers import REUSE_MAP, SMALL, assert_same_h5, planned_jobs, snakemake

from scripts.common.artefacts import GAF
from scripts.common.h5io import read_h5

POINT = "M0.855_a1_V287.03"
ENTRY = ["m07_pitch", "m07_pitch"]
STUDY = {
    "entries": [ENTRY],
    "meshes": [
        {"name": "campaign"},  # the campaign's mesh: SMALL's values unchanged
        {"name": "finer", "mesh": {"axial_spacing_m": 0.35, "n_circumferential": 20}},
    ],
}


def test_mesh_study_runs_only_its_forced_runs_and_reproduces_the_campaigns_gaf(small_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(small_run, run, symlinks=True)  # the campaign, its record kept
    cfg = run / "study.yaml"
    cfg.write_text(yaml.safe_dump({**SMALL, "mesh_study": STUDY}))
    args = ("--directory", str(run), "--configfile", str(cfg))

    jobs = planned_jobs((r := snakemake("-n", *args)).stdout + r.stderr)
    assert set(jobs) == REUSE_MAP["mesh_study"], jobs  # the reuse map's entry, checked
    assert sorted(jobs["mesh_study_cfd_unsteady"]) == [
        f"results/mesh_study/{m}/cfd/{POINT}/mode_m07_pitch/cp.h5" for m in ("campaign", "finer")
    ]

    snakemake(*args, "--cores", "2")
    res = run / "results"
    png = res / "mesh_study" / POINT / "gaf_m07_pitch_from_m07_pitch.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000

    main = GAF.from_h5(res / "aero" / POINT / "gaf.h5")
    same = GAF.from_h5(res / "mesh_study" / "campaign" / "aero" / POINT / "gaf.h5")
    finer = GAF.from_h5(res / "mesh_study" / "finer" / "aero" / POINT / "gaf.h5")
    assert list(same.driving_mode_ids) == ["m07_pitch"] and same.E.shape[2] == 1
    np.testing.assert_array_equal(same.omega_rad_s, main.omega_rad_s)
    for n in main.mode_ids:
        np.testing.assert_array_equal(same.entry(n, "m07_pitch"), main.entry(n, "m07_pitch"))
    assert_same_h5(
        res / "mesh_study" / "campaign" / "aero" / POINT / "mode_m07_pitch" / "forces.h5",
        res / "aero" / POINT / "mode_m07_pitch" / "forces.h5",
        attrs=False,
    )
    # the finer mesh: more panels, another E_nm, close to the coarse one (the surrogate's
    # slender-body loads converge fast with the panel size)
    n_panels = {
        m: read_h5(res / "mesh_study" / m / "mesh" / "modes_on_surface.h5")[0][
            "psi_centroids_m"
        ].shape[1]
        for m in ("campaign", "finer")
    }
    assert n_panels["finer"] > n_panels["campaign"]
    band = main.k <= 1.1
    e_main, e_fine = main.entry(*ENTRY)[band], finer.entry(*ENTRY)[band]
    rel = np.abs(e_fine - e_main).max() / np.abs(e_main).max()
    assert 1e-5 < rel < 0.05, rel

    assert planned_jobs(snakemake("-n", *args).stdout) == {}


def test_with_su2_each_study_mesh_has_its_own_volume_mesh(tmp_path):
    """The su2 adapter meshes a volume around each study mesh (with that mesh's volume_mesh
    overrides) and the study's CFD jobs take it (a dry run: no SU2 needed)."""
    cfg = tmp_path / "su2.yaml"
    study = {
        "entries": [ENTRY],
        "meshes": [{"name": "A", "volume_mesh": {"farfield_body_lengths": 8}}, {"name": "B"}],
    }
    cfg.write_text(
        yaml.safe_dump(
            {"cfd": {"adapter": "su2"}, "selection": {"n_modes": 2}, "mesh_study": study}
        )
    )
    res = snakemake(
        "-n", "--directory", str(tmp_path), "--configfile", str(cfg), "--", "all_mesh_study"
    )
    jobs = planned_jobs(res.stdout)
    assert sorted(jobs["mesh_study_su2_volume_mesh"]) == [
        f"results/mesh_study/{m}/mesh/volume.su2" for m in ("A", "B")
    ]
    for m in ("A", "B"):
        d = f"results/mesh_study/{m}/mesh"
        assert f"input: {d}/volume.su2, {d}/surface.vtu, {d}/modes_on_surface.h5" in res.stdout
