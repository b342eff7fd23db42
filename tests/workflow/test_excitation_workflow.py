"""motion.excitation: simultaneous through Snakemake: one forced run of all modes per CFD point in
the plan, and a small run whose GAF is the per-mode campaign's (small_run) to 1e-6 of every
entry."""

import numpy as np
import yaml
from workflow_helpers import SMALL, merged, planned_jobs, snakemake

from scripts.common.artefacts import GAF, ModalForces
from scripts.common.h5io import read_h5

POINT = "M0.855_a1_V287.03"
SIMULTANEOUS = merged(SMALL, {"motion": {"excitation": "simultaneous"}})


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
        ({"excitation": "mirror_pairs"}, "motion.excitation = 'mirror_pairs': not implemented yet"),
        ({"excitation": "simultaneous", "pulse_spacing_s": 0.01}, "motion.pulse_spacing_s = 0.01"),
    ):
        (tmp_path / "bad.yaml").write_text(yaml.safe_dump(merged(SMALL, {"motion": motion})))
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
    # one run of all modes, in windows of one record each
    run = ModalForces.from_h5(tmp_path / f"results/aero/{POINT}/simultaneous/forces.h5")
    assert run.driving_modes == [str(m) for m in ref.mode_ids]
    assert run.window_steps == 800 and run.q.shape == (4 * 800 + 1, 4)
    assert not (tmp_path / f"results/cfd/{POINT}/mode_m07_pitch").exists()
