"""motion.excitation through Snakemake: simultaneous, one forced run of all modes per CFD point
in the plan, and a small run whose GAF is the per-mode campaign's (small_run) to 1e-6 of every
entry; mirror_pairs, one run per pitch-yaw pair, the same comparison."""

import numpy as np
import yaml
from workflow_helpers import SMALL, merged, planned_jobs, snakemake

from scripts.common.artefacts import GAF, ModalForces, UnsteadyCp
from scripts.common.h5io import read_h5

POINT = "M0.855_a1_V287.03"
SIMULTANEOUS = merged(SMALL, {"motion": {"excitation": "simultaneous"}})
PAIRED = merged(SMALL, {"motion": {"excitation": "mirror_pairs"}})


def test_dry_run_plans_one_forced_run_per_point(tmp_path):
    (tmp_path / "sim.yaml").write_text(yaml.safe_dump(SIMULTANEOUS))
    res = snakemake("-n", "--directory", str(tmp_path), "--configfile", str(tmp_path / "sim.yaml"))
    jobs = planned_jobs(res.stdout + res.stderr)
    points = sorted(j.split("/")[2] for j in jobs["cfd_steady"])
    assert "cfd_unsteady" not in jobs and "project_forces" not in jobs
    assert sorted(j.split("/")[2] for j in jobs["cfd_simultaneous"]) == points
    assert jobs["cfd_simultaneous"][0].endswith("/simultaneous/cp.h5")
    assert len(jobs["project_forces_simultaneous"]) == len(points) == len(jobs["identify_gaf"])


def test_bad_excitation_stops_the_dry_run(tmp_path):
    for motion, msg in (
        (
            {"motion": {"excitation": "simultaneous", "pulse_spacing_s": 0.01}},
            "pulse_spacing_s = 0.01",
        ),
        (
            {"motion": {"excitation": "mirror_pairs"}, "mesh": {"n_circumferential": 15}},
            "mesh.n_circumferential = 15: motion.excitation: mirror_pairs needs a surface mesh "
            "symmetric about the x-z plane",
        ),
        (
            {"motion": {"excitation": "mirror_pairs"}, "cfd": {"adapter": "su2"}},
            "motion.excitation = 'mirror_pairs' with cfd.adapter = 'su2': its volume mesh is "
            "not mirror-symmetric about the x-z plane; set "
            "cfd.options.su2.volume_mesh.mirror: true",
        ),
        (
            {"motion": {"excitation": "simultaneous"}, "stability": {"use_linearity": True}},
            "motion.excitation = 'simultaneous': not implemented yet",
        ),
    ):
        (tmp_path / "bad.yaml").write_text(yaml.safe_dump(merged(SMALL, motion)))
        res = snakemake(
            "-n",
            "--directory",
            str(tmp_path),
            "--configfile",
            str(tmp_path / "bad.yaml"),
            check=False,
        )
        assert res.returncode != 0
        assert msg in res.stderr, res.stderr[-2000:]


def test_simultaneous_gaf_is_the_per_mode_gaf(small_run, tmp_path):
    (tmp_path / "sim.yaml").write_text(yaml.safe_dump(SIMULTANEOUS))
    target = f"results/aero/{POINT}/gaf.h5"
    snakemake(
        "--directory",
        str(tmp_path),
        "--configfile",
        str(tmp_path / "sim.yaml"),
        "--cores",
        "1",
        "--",
        target,
        f"results/aero/{POINT}/figures/pulse.png",
    )
    sim = GAF.from_h5(tmp_path / target)
    ref = GAF.from_h5(small_run / target)
    assert np.array_equal(sim.omega_rad_s, ref.omega_rad_s)
    assert list(sim.mode_ids) == list(ref.mode_ids)
    band = (ref.k > 0) & (ref.k <= 1.1)
    size = np.abs(ref.E[band]).max(axis=0)
    above = size > 1e-6 * size.max()
    rel = np.abs(sim.E[band] - ref.E[band]).max(axis=0) / size
    assert rel[above].max() < 1e-6, rel
    # same datasets, so the stability stage reads it unchanged
    assert set(read_h5(tmp_path / target)[0]) == set(read_h5(small_run / target)[0])
    # one run of all modes, in windows of one record each (800 CFD steps), stored one step in
    # 4 (motion.store_every: auto on the surrogate): 200 stored steps a window
    run = ModalForces.from_h5(tmp_path / f"results/aero/{POINT}/simultaneous/forces.h5")
    assert run.driving_modes == [str(m) for m in ref.mode_ids]
    assert run.window_steps == 200 and run.q.shape == (4 * 200 + 1, 4)
    cp = UnsteadyCp.from_h5(tmp_path / f"results/cfd/{POINT}/simultaneous/cp.h5")
    assert cp.store_every == 4 and cp.window_steps == 200
    assert not (tmp_path / f"results/cfd/{POINT}/mode_m07_pitch").exists()


def test_dry_run_of_su2_on_its_mirrored_volume_mesh(tmp_path):
    cfg = merged(
        PAIRED,
        {"cfd": {"adapter": "su2", "options": {"su2": {"volume_mesh": {"mirror": True}}}}},
    )
    (tmp_path / "pairs.yaml").write_text(yaml.safe_dump(cfg))
    res = snakemake(
        "-n", "--directory", str(tmp_path), "--configfile", str(tmp_path / "pairs.yaml")
    )
    jobs = planned_jobs(res.stdout + res.stderr)
    assert "cfd_unsteady" not in jobs and len(jobs["su2_volume_mesh"]) == 1
    assert len(jobs["cfd_mirror_pair"]) == 2 * len(jobs["cfd_steady"])


def test_dry_run_plans_one_forced_run_per_mirror_pair(tmp_path):
    # cfd.batch: auto on the surrogate: one job for the point's two pair runs
    (tmp_path / "auto.yaml").write_text(yaml.safe_dump(PAIRED))
    res = snakemake("-n", "--directory", str(tmp_path), "--configfile", str(tmp_path / "auto.yaml"))
    jobs = planned_jobs(res.stdout + res.stderr, batched_as_per_run=False)
    assert {"cfd_unsteady", "cfd_mirror_pair", "project_forces"}.isdisjoint(jobs)
    assert len(jobs["cfd_forced_runs_of_point"]) == len(jobs["cfd_steady"])
    assert all("/pair_m07_pitch+m08_yaw/" in j for j in jobs["cfd_forced_runs_of_point"])
    # one job per run
    (tmp_path / "pairs.yaml").write_text(yaml.safe_dump(merged(PAIRED, {"cfd": {"batch": "run"}})))
    res = snakemake(
        "-n", "--directory", str(tmp_path), "--configfile", str(tmp_path / "pairs.yaml")
    )
    jobs = planned_jobs(res.stdout + res.stderr)
    points = sorted(j.split("/")[2] for j in jobs["cfd_steady"])
    assert "cfd_unsteady" not in jobs  # the 4 modes are 2 pitch-yaw pairs
    pairs = sorted({j.split("/")[3] for j in jobs["cfd_mirror_pair"]})
    assert pairs == ["pair_m07_pitch+m08_yaw", "pair_m10_pitch+m11_yaw"]
    assert len(jobs["cfd_mirror_pair"]) == 2 * len(points)
    assert len(jobs["project_forces"]) == 4 * len(points)
    # the linearity check: the pairs again at the second amplitude, each mode's forces from them
    (tmp_path / "lin.yaml").write_text(
        yaml.safe_dump(
            merged(PAIRED, {"stability": {"use_linearity": True}, "cfd": {"batch": "run"}})
        )
    )
    res = snakemake("-n", "--directory", str(tmp_path), "--configfile", str(tmp_path / "lin.yaml"))
    jobs = planned_jobs(res.stdout + res.stderr)
    assert "cfd_unsteady_second_amplitude" not in jobs
    second = jobs["cfd_mirror_pair_second_amplitude"]
    checked = len(jobs["linearity_check"])  # the CFD points of the cases
    assert checked > 0 and len(second) == 2 * checked and second[0].endswith("/cp_linearity.h5")
    assert len(jobs["project_forces_second_amplitude"]) == 4 * checked


def test_mirror_pairs_gaf_is_the_per_mode_gaf(small_run, tmp_path):
    """Half the forced runs, the same GAF: the in-plane entries to 1e-6 of each entry (measured
    on the default campaign: 5e-9 of the largest), the cross-plane entries zero as in the
    per-mode runs on this symmetric mesh (both below 1e-6 of the largest entry)."""
    (tmp_path / "pairs.yaml").write_text(yaml.safe_dump(PAIRED))
    target = f"results/aero/{POINT}/gaf.h5"
    snakemake(
        "--directory",
        str(tmp_path),
        "--configfile",
        str(tmp_path / "pairs.yaml"),
        "--cores",
        "1",
        "--",
        target,
    )
    pair = GAF.from_h5(tmp_path / target)
    ref = GAF.from_h5(small_run / target)
    assert np.array_equal(pair.omega_rad_s, ref.omega_rad_s)
    assert list(pair.mode_ids) == list(ref.mode_ids)
    band = (ref.k > 0) & (ref.k <= 1.1)
    plane = np.array([str(m).rsplit("_", 1)[1] for m in ref.mode_ids])
    same = plane[:, None] == plane[None, :]
    size = np.abs(ref.E[band]).max(axis=0)
    rel = np.abs(pair.E[band] - ref.E[band]).max(axis=0) / size
    assert rel[same].max() < 1e-6, rel
    assert np.abs(pair.E[band][:, ~same]).max() < 1e-6 * size.max()
    assert np.abs(ref.E[band][:, ~same]).max() < 1e-6 * size.max()
    assert set(read_h5(tmp_path / target)[0]) == set(read_h5(small_run / target)[0])
    # two forced runs, each mode's forces from its pair's run as from its own
    cfd = tmp_path / f"results/cfd/{POINT}"
    assert sorted(p.name for p in cfd.iterdir() if p.is_dir()) == [
        "pair_m07_pitch+m08_yaw",
        "pair_m10_pitch+m11_yaw",
    ]
    run = ModalForces.from_h5(tmp_path / f"results/aero/{POINT}/mode_m08_yaw/forces.h5")
    own = ModalForces.from_h5(small_run / f"results/aero/{POINT}/mode_m08_yaw/forces.h5")
    assert run.driving_mode == "m08_yaw" and np.array_equal(run.q, own.q)
