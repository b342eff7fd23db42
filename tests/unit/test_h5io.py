"""The HDF5 layer: provenance (package versions) and atomic writes."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scripts.h5io import atomic_path, package_versions, read_h5, write_h5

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
        "from scripts.h5io import atomic_path\n"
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
