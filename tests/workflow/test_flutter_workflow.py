"""Issue 4 through the command line: the new targets dry-run, and the external GAF target on
the typical section (closed-form flutter speed) end to end."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def snakemake(*args, cwd=ROOT, check=True):
    env = {**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE"}
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"), *args]
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env, timeout=900)
    if check and res.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
    return res


def test_margin_and_rfa_targets_dry_run(tmp_path):
    res = snakemake("all_margin", "all_rfa", "-n", "--directory", str(tmp_path), "--quiet", "rules")
    out = res.stdout + res.stderr
    counts = {ln.split()[0]: ln.split()[1] for ln in out.splitlines() if len(ln.split()) == 2}
    # one margin and one fit per case, on the poles of the stability job of that case (the
    # reference's is the rule stability_reference)
    cases = int(counts["stability"]) + int(counts["stability_reference"])
    assert int(counts["flutter_margin"]) == int(counts["rfa"]) == cases, out


def test_bad_flutter_config_is_one_line_error(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump({"flutter": {"margin": {"through": "mach"}}}))
    res = snakemake("-n", "--directory", str(tmp_path), "--configfile", str(cfg), check=False)
    assert res.returncode != 0
    assert "config.flutter.margin.through = 'mach'" in res.stdout + res.stderr


def test_external_stability_target_on_the_typical_section(tmp_path):
    from scripts.flutter.external_gaf import write_external
    from scripts.flutter.typical_section import FLUTTER_SPEED, TypicalSection

    ts = TypicalSection()
    g = ts.gaf()
    write_external(
        tmp_path / "section.h5",
        g.k,
        g.E,
        1.0,
        1.0,
        ts.density,
        M=ts.M,
        K=ts.K,
        mode_id=list(ts.mode_ids),
    )
    cfg = tmp_path / "ext.yaml"
    cfg.write_text(
        yaml.safe_dump(
            {
                "flutter": {
                    "external_gaf": str(tmp_path / "section.h5"),
                    "margin": {"through": "speed", "q_ratio_max": 9.0, "n_points": 31},
                }
            }
        )
    )
    snakemake(
        "--directory", str(tmp_path), "--configfile", str(cfg), "--cores", "1", "external_stability"
    )
    out = tmp_path / "results" / "external" / "section"
    with open(out / "margin.csv") as fh:
        row = next(csv.DictReader(fh))
    assert float(row["flutter_speed_m_s"]) == pytest.approx(FLUTTER_SPEED, rel=5e-3)
    assert (out / "rfa.h5").exists() and (out / "vg.png").stat().st_size > 10_000
    # no CFD ran: the external GAF alone
    assert not (tmp_path / "results" / "cfd").exists()
