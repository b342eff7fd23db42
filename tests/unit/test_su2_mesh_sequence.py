"""benchmarks/su2_mesh_sequence.py: the mesh-limit estimate of a refinement sequence is exact for
a geometric sequence, refuses sequences whose changes do not shrink, and the region sums add up."""

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

_PATH = Path(__file__).resolve().parents[2] / "benchmarks/su2_mesh_sequence.py"
_spec = importlib.util.spec_from_file_location("su2_mesh_sequence", _PATH)
seq = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(seq)


@pytest.mark.parametrize(("limit", "c", "rho"), [(5.5, -0.8, 0.75), (-0.2, 0.3, 0.5)])
def test_geometric_sequence_gives_its_limit(limit, c, rho):
    f = [limit + c * rho**k for k in range(3)]
    got_rho, est = seq.limit_estimate(*f)
    assert got_rho == pytest.approx(rho, rel=1e-12)
    assert est == pytest.approx(limit, abs=1e-12)


@pytest.mark.parametrize("f", [(1.0, 1.25, 1.5), (1.0, 1.2, 1.0), (1.0, 1.1, 1.3)])
def test_no_estimate_where_the_changes_do_not_shrink(f):
    assert seq.limit_estimate(*f)[1] is None


def _rows(setting, source, values):
    regions = [(0.0, 6.0), (6.0, 26.0), (26.0, 30.0)]
    return [
        dict(
            su2_setting=setting,
            sections="rigid",
            source=source,
            entry="E_22",
            x_from_m=a,
            x_to_m=b,
            omega_rad_s=50.0,
            re=v.real,
            im=v.imag,
        )
        for (a, b), v in zip(regions, values, strict=True)
    ]


def test_region_sums_and_limits():
    # each region converges geometrically (ratio 0.5) toward 1+1j, 2-1j and a base value
    meshes = ["m1", "m2", "m3"]
    rows = []
    for k, m in enumerate(meshes):
        e = 0.5**k
        rows += _rows(m, "su2", [1 + 1j - 0.4 * e, 2 - 1j + 0.2j * e, -1j + 0.1 * e])
    rows += _rows("m3", seq.THEORY, [1 + 1j, 2 - 1j, -2j])
    table = seq.sequence_table(pd.DataFrame(rows), "rigid", meshes).set_index("region")
    body = table.loc["x < 26 m"]
    assert body["m1"] == pytest.approx(3 - 0.4 + 0.2j)
    assert body["theory"] == pytest.approx(3 + 0j)
    assert (body["limit_re"], body["limit_im"]) == (pytest.approx(3.0), pytest.approx(0.0))
    base = table.loc["x >= 26 m (with the base)"]
    assert (base["limit_re"], base["limit_im"]) == (pytest.approx(0.0), -1.0)  # Im converged
    assert table.loc["whole body", "m3"] == pytest.approx(body["m3"] + base["m3"])
    text = seq.report(table.reset_index(), meshes)
    assert "x < 26 m" in text and "3.000+0.000i" in text


def test_a_missing_mesh_is_one_line():
    rows = _rows("m1", "su2", [1, 2, 3]) + _rows("m1", seq.THEORY, [1, 2, 3])
    with pytest.raises(SystemExit, match="--meshes: no rigid rows for m2, m3"):
        seq.sequence_table(pd.DataFrame(rows), "rigid", ["m1", "m2", "m3"])
