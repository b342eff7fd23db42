"""The HDF5 layer: provenance (package versions) and atomic writes."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from scripts.common.artefacts import SteadyCp, UnsteadyCp
from scripts.common.h5io import (
    CHUNK_VALUES,
    DEFAULT_FILTER,
    FILTERS,
    atomic_path,
    chunk_shape,
    package_versions,
    read_h5,
    write_h5,
)

ROOT = Path(__file__).resolve().parents[2]


def test_every_file_records_the_package_versions(tmp_path):
    write_h5(tmp_path / "a.h5", {"x": (np.arange(3.0), "m")}, step="test")
    _, attrs = read_h5(tmp_path / "a.h5")
    versions = json.loads(attrs["package_versions_json"])
    assert versions == package_versions()
    assert {"python", "numpy", "scipy", "h5py"} <= set(versions)
    import numpy  # noqa: PLC0415

    assert versions["numpy"] == numpy.__version__


def test_an_interrupted_write_leaves_nothing(tmp_path):
    class Boom:
        def __array__(self, *a, **k):
            raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError):
        write_h5(tmp_path / "b.h5", {"x": (np.ones(2), "1"), "y": (Boom(), "1")}, step="test")
    assert list(tmp_path.iterdir()) == []


def test_a_killed_writer_leaves_no_target_and_the_next_write_removes_its_temporary_file(
    tmp_path,
):
    """SIGKILL in the middle of a write (no handler, no ``finally``): the target is not there,
    only the hidden temporary file with the target's suffix; the next write of the same target
    removes it and leaves the other targets' temporary files alone."""
    target = tmp_path / "poles.h5"
    code = (
        "import os, signal, sys\n"
        "from scripts.common.h5io import atomic_path\n"
        "with atomic_path(sys.argv[1]) as tmp:\n"
        "    open(tmp, 'w').write('half')\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    res = subprocess.run([sys.executable, "-c", code, str(target)], cwd=ROOT)
    assert res.returncode == -signal.SIGKILL
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(".poles.partial-") and left.suffix == ".h5"
    other = [tmp_path / ".poles.partial-1.csv", tmp_path / ".poles_x.partial-1.h5"]
    for p in other:
        p.write_text("another target's")
    write_h5(target, {"x": (np.arange(3.0), "m")}, step="test")
    assert sorted(tmp_path.iterdir()) == sorted([target, *other])
    np.testing.assert_array_equal(read_h5(target)[0]["x"], np.arange(3.0))


def test_a_failed_write_keeps_the_previous_file(tmp_path):
    target = tmp_path / "poles.csv"
    target.write_text("complete\n")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".csv" and tmp.name.startswith(".")
        tmp.write_text("half")
        raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == [target]
    assert target.read_text() == "complete\n"


def _awkward_floats(shape=(150, 1100)):
    """A Cp-like history with the values a lossy or careless filter would change: signed
    zeros, subnormals, infinities, NaN, the extremes of float64."""
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 1.0, shape[0])[:, None]
    a = 1.2 + 0.3 * np.sin(40 * t + np.linspace(0, 6, shape[1])[None, :])
    a += 1e-13 * rng.standard_normal(shape)
    special = [0.0, -0.0, 5e-324, -2.2e-308, np.inf, -np.inf, np.nan, 1.7976931348623157e308]
    a.flat[: len(special)] = special
    return a


@pytest.mark.parametrize("filter_name", sorted(FILTERS))
def test_every_filter_reads_back_bit_for_bit(tmp_path, filter_name):
    a = _awkward_floats()
    write_h5(tmp_path / "cp.h5", {"cp": (a, "1")}, step="test", compress=filter_name)
    b = read_h5(tmp_path / "cp.h5")[0]["cp"]
    assert b.dtype == a.dtype and b.shape == a.shape
    assert b.tobytes() == a.tobytes()
    with h5py.File(tmp_path / "cp.h5", "r") as f:
        ds = f["cp"]
        if filter_name == "none":
            assert ds.chunks is None and ds.compression is None
        else:
            assert ds.chunks == chunk_shape(a.shape)
            assert ds.compression == FILTERS[filter_name]["compression"]
            assert ds.shuffle == FILTERS[filter_name]["shuffle"]


def test_the_cp_histories_are_stored_with_the_default_filter_in_columns(tmp_path):
    """UnsteadyCp (cp.h5): the large history compressed with DEFAULT_FILTER in blocks of whole
    panel histories (1 MiB), the short series contiguous; read back bit for bit."""
    cp = _awkward_floats((801, 300))
    t = np.arange(801) * 2.5e-4
    run = UnsteadyCp("m07_pitch", t, np.sin(t), cp, {"mach": 0.8}, ("surrogate", "1"))
    run.to_h5(tmp_path / "cp.h5", params={})
    with h5py.File(tmp_path / "cp.h5", "r") as f:
        assert f["cp"].chunks == (801, CHUNK_VALUES // 801) == (801, 163)
        assert f["cp"].compression == FILTERS[DEFAULT_FILTER]["compression"]
        assert f["cp"].compression_opts == FILTERS[DEFAULT_FILTER]["compression_opts"]
        assert f["cp"].shuffle
        assert f["time_s"].chunks is None and f["time_s"].compression is None
    back = UnsteadyCp.from_h5(tmp_path / "cp.h5")
    assert back.cp.tobytes() == cp.tobytes() and back.time_s.tobytes() == t.tobytes()


def test_chunks_follow_the_array(tmp_path):
    assert chunk_shape((2001, 50000)) == (2001, 65)  # 1 MiB of whole panel histories
    assert chunk_shape((200000, 50)) == (200000, 1)  # one history when it is longer
    assert chunk_shape((10, 20)) == (10, 20)
    assert chunk_shape((100000,)) == (65536,)
    with pytest.raises(ValueError, match="HDF5 filter 'zstd': use one of"):
        write_h5(tmp_path / "x.h5", {"x": (np.ones(5000), "1")}, step="test", compress="zstd")
    assert not (tmp_path / "x.h5").exists()


def test_the_steady_solution_keeps_its_other_panel_fields(tmp_path):
    cp = np.linspace(-0.5, 1.0, 7)
    ratio = np.linspace(0.6, 1.3, 7)
    flight = {"mach": 0.855, "alpha_deg": 1.0}
    hist = {"rms_Rho": np.array([-1.0, -8.0])}
    path = tmp_path / "steady.h5"
    SteadyCp(cp, flight, ("su2", "1"), hist, {"wall_total_pressure_ratio": ratio}).to_h5(
        path, params={}
    )
    back = SteadyCp.from_h5(path)
    np.testing.assert_array_equal(back.fields["wall_total_pressure_ratio"], ratio)
    np.testing.assert_array_equal(back.cp, cp)
    np.testing.assert_array_equal(back.history["rms_Rho"], hist["rms_Rho"])
    # an adapter with no other fields (the surrogate) writes none
    SteadyCp(cp, flight, ("surrogate", "1"), {}).to_h5(path, params={})
    assert SteadyCp.from_h5(path).fields == {}
