"""``lvae-inspect`` (the console entry point) on a real results tree: the small campaign."""

import io
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from scripts.common.h5io import read_h5


def _inspect(*args, cwd):
    exe = shutil.which("lvae-inspect", path=str(Path(sys.executable).parent))
    cmd = [exe] if exe else [sys.executable, "-m", "scripts.common.inspect_results"]
    res = subprocess.run([*cmd, *args], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return res.stdout


def test_list_show_export_depends_on_a_campaign(small_run, tmp_path):
    d = small_run
    out = tmp_path / "tree.csv"
    _inspect("list", "--csv", str(out), cwd=d)
    df = pd.read_csv(out, keep_default_na=False)
    h5 = sorted(str(p.relative_to(d / "results")) for p in (d / "results").rglob("*.h5"))
    rows = df[df["kind"] == "h5"]
    assert sorted(rows["path"]) == h5
    assert (rows["schema_version"].astype(str) == "1").all() and (rows["step"] != "").all()
    cfd = rows[rows["stage"] == "cfd"]
    assert set(cfd["adapter"]) == {"surrogate"} and (cfd["point_or_case"] != "").all()
    gaf = next(p for p in h5 if p.endswith("gaf.h5"))
    shown = _inspect("show", f"results/{gaf}", cwd=d)
    assert "step: identify_gaf" in shown and "E  (" in shown and "m^3" in shown
    csv = pd.read_csv(io.StringIO(_inspect("export", f"results/{gaf}", "E", cwd=d)))
    E = read_h5(d / "results" / gaf)[0]["E"]
    assert len(csv) == E.size
    np.testing.assert_array_equal(csv["re"] + 1j * csv["im"], E[csv["i0"], csv["i1"], csv["i2"]])
    dep = _inspect("depends", f"results/{gaf}", cwd=d)
    assert "motion" in dep and "flutter.rfa" not in dep
