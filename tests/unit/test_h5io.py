"""The HDF5 layer: provenance (package versions) and atomic writes."""

import json

import numpy as np
import pytest

from scripts.h5io import package_versions, read_h5, write_h5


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
