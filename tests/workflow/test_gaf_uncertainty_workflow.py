"""stability.use_linearity through the command line: the linearity table becomes an input of the
stability rule, its GAF change reaches poles.csv, and turning the switch off reruns only the
stability stage (the switch is a parameter of that rule and of no other)."""

import pandas as pd
import yaml
from workflow_helpers import SMALL, planned_jobs, snakemake

from scripts.common.h5io import read_h5

TARGET = "results/stability/reference/poles.csv"


def _config(folder, use_linearity):
    cfg = folder / f"linearity_{use_linearity}.yaml"
    cfg.write_text(yaml.safe_dump({**SMALL, "stability": {"use_linearity": use_linearity}}))
    return str(cfg)


def test_use_linearity_makes_the_check_an_input_of_the_stability_rule(tmp_path):
    on = _config(tmp_path, True)
    res = snakemake(TARGET, "-n", "--directory", str(tmp_path), "--configfile", on)
    jobs = planned_jobs(res.stdout + res.stderr)
    assert jobs["linearity_check"] == ["results/aero/M0.855_a1_V287.03/linearity.csv"]
    assert len(jobs["cfd_unsteady_second_amplitude"]) == 1  # the point's 4 runs, one job
    off = _config(tmp_path, False)
    res = snakemake(TARGET, "-n", "--directory", str(tmp_path), "--configfile", off)
    jobs = planned_jobs(res.stdout + res.stderr)
    assert "linearity_check" not in jobs and "cfd_unsteady_second_amplitude" not in jobs

    snakemake(TARGET, "--cores", "2", "--directory", str(tmp_path), "--configfile", on)
    t = pd.read_csv(tmp_path / TARGET)
    for col in ("unstable", "damping_uncertainty_rad_s", "damping_sign_known"):
        assert col in t.columns
    # the surrogate is linear to roundoff and has no memory: tiny bounds, every sign known
    assert t["damping_uncertainty_linearity_rad_s"].notna().all()
    assert (t["damping_uncertainty_rad_s"] < 1e-6 * t["s_real_rad_s"].abs()).all()
    assert t["damping_sign_known"].all() and not t["unstable"].any()
    _, attrs = read_h5(tmp_path / "results/stability/reference/poles.h5")
    assert '"use_linearity": true' in attrs["params_json"]
    log = (tmp_path / "results/logs/stability/reference.log").read_text()
    assert "GAF uncertainty from linearity, noise, truncation" in log
    assert " WARNING " not in log

    # off again: the stability rule alone reruns (its params changed), no CFD and no GAF
    res = snakemake(TARGET, "-n", "--directory", str(tmp_path), "--configfile", off)
    assert list(planned_jobs(res.stdout + res.stderr)) == ["stability_reference"]
