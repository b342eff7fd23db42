"""External GAF: the typical section through the external layout, and one-line input errors."""

import h5py
import numpy as np
import pytest

from scripts.flutter.external_gaf import (
    OUTPUTS,
    analyse,
    cli,
    default_flutter_config,
    write_external,
)
from scripts.flutter.typical_section import FLUTTER_FREQUENCY, FLUTTER_SPEED, TypicalSection


@pytest.fixture()
def section_file(tmp_path):
    ts = TypicalSection()
    g = ts.gaf()
    path = tmp_path / "section.h5"
    write_external(path, g.k, g.E, 1.0, 1.0, ts.density, M=ts.M, K=ts.K, mode_id=list(ts.mode_ids))
    return path


def test_external_typical_section_margin(section_file, tmp_path):
    cfg = default_flutter_config()
    cfg["margin"].update(through="speed", q_ratio_max=9.0, n_points=31)
    out = {k: str(tmp_path / "out" / v) for k, v in OUTPUTS.items()}
    row = analyse(section_file, out, cfg).iloc[0]
    assert row["flutter_speed_m_s"] == pytest.approx(FLUTTER_SPEED, rel=5e-3)
    assert row["flutter_omega_rad_s"] == pytest.approx(FLUTTER_FREQUENCY, rel=5e-3)
    for v in OUTPUTS.values():
        assert (tmp_path / "out" / v).stat().st_size > 100


def _rewrite(path, **changes):
    with h5py.File(path, "r+") as f:
        for name, value in changes.items():
            del f[name]
            f[name] = value


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda k, E, M: {"E": np.where(np.arange(E.shape[0])[:, None, None] == 3, np.nan, E)},
            "NaN",
        ),
        (lambda k, E, M: {"k": k[::-1].copy()}, "strictly increasing"),
        (lambda k, E, M: {"k": k[::60].copy(), "E": E[::60].copy()}, "too coarse"),
        (lambda k, E, M: {"M": np.eye(3)}, "shape"),
        (lambda k, E, M: {"M": np.array([[1.0, 1.0], [1.0, 1.0]])}, "singular"),
    ],
)
def test_bad_external_gaf_is_one_line_error(section_file, tmp_path, change, message, capsys):
    with h5py.File(section_file, "r") as f:
        k, E, M = f["k"][()], f["E"][()], f["M"][()]
    _rewrite(section_file, **change(k, E, M))
    rc = cli([str(section_file), "--out", str(tmp_path / "o")])
    out = capsys.readouterr().out.strip()
    assert rc == 2 and message in out and "\n" not in out, out
