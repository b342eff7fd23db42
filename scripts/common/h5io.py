"""The one HDF5 layer of the workflow: atomic writes, units, provenance.

Every file carries ``schema_version``, the producing ``step``, the adapter name and version
where one was involved, the parameters that made it (JSON) and the versions of Python and of
the packages that computed it (``package_versions_json``). Every dataset carries a
``units`` attribute ("1" for dimensionless, or what it is divided by). Writes go to a file
beside the target and are renamed into place, so an interrupted job never leaves a file that
looks complete.

Large float arrays (the Cp histories, ``compress=True``) are stored chunked and compressed
losslessly: the filter is one of :data:`FILTERS`, :data:`DEFAULT_FILTER` unless a writer names
another; what each filter costs and saves on a campaign's real arrays is measured by
``benchmarks/storage.py`` (README, "Storage"). Reading needs nothing but h5py (gzip and
shuffle are in every HDF5 build, lzf in every h5py).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import re
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from scripts import __version__

SCHEMA_VERSION = "1"

#: the packages whose versions every file records (what made the numbers)
_PACKAGES = ("numpy", "scipy", "h5py", "pandas", "meshio", "snakemake", "gmsh")


def package_versions() -> dict[str, str]:
    """Python and the versions of the installed packages that compute or store the results."""
    import platform
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        with contextlib.suppress(metadata.PackageNotFoundError):
            out[name] = metadata.version(name)
    return out


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path`` (same suffix); rename it onto ``path`` on success.

    Every output of the workflow is written through this (HDF5, CSV, PNG, VTU): the temporary
    ``.<stem>.partial-<pid><suffix>`` never has the target's name, so a writer killed at any
    moment leaves no file that looks complete. The suffix is kept for the writers that choose
    the format from it (meshio; pass matplotlib's ``format=`` all the same). A failure in the
    block removes the temporary file and leaves an existing target as it was; a writer killed
    by a signal (SIGKILL, or SIGTERM with Python's default action) cannot, and what it left is
    removed here by the next write of the same target (one writer per target at a time, which
    Snakemake's directory lock ensures).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stale = re.compile(rf"{re.escape(f'.{path.stem}.partial-')}\d+{re.escape(path.suffix)}\Z")
    for entry in os.scandir(path.parent):
        if stale.match(entry.name):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(entry.path)
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _jsonable(obj: Any):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj


_VERSIONS = package_versions()

#: lossless filters of a large float array: name -> h5py ``create_dataset`` options. "shuffle"
#: regroups the bytes of the values by significance before the compressor (HDF5's shuffle).
FILTERS: dict[str, dict[str, Any]] = {"none": {}}
for _shuffle in (False, True):
    _tail = "+shuffle" if _shuffle else ""
    FILTERS[f"lzf{_tail}"] = {"compression": "lzf", "shuffle": _shuffle}
    for _level in (1, 4, 6, 9):
        FILTERS[f"gzip-{_level}{_tail}"] = {
            "compression": "gzip",
            "compression_opts": _level,
            "shuffle": _shuffle,
        }

#: the filter of the Cp histories, chosen from the measurements of benchmarks/storage.py:
#: gzip level 1 after shuffle in :func:`chunk_shape`'s columns keeps them as small as level 6
#: in 64 x 1024 tiles (the previous storage) and writes them 1.6 to 1.9 times faster
DEFAULT_FILTER = "gzip-1+shuffle"
#: values in one chunk of a compressed 2-D array (time steps x panels): 1 MiB of float64
CHUNK_VALUES = 2**17
#: the previous chunks of a compressed 2-D array (benchmarks/storage.py, layout tiles)
CHUNK_TILE = (64, 1024)
#: arrays of at most this many elements are stored contiguous and uncompressed
_MAX_PLAIN_SIZE = 4096


def chunk_shape(shape: tuple[int, ...]) -> tuple[int, ...]:
    """The chunks of a compressed array: a 2-D array (time steps x panels) in columns, whole
    panel histories 1 MiB at a time (the compressor sees each panel's correlation in time,
    whatever the width of the mesh; reading a few time steps decompresses the whole array);
    65536 elements of a 1-D array; h5py's guess (True) else."""
    if len(shape) == 2:
        n_t, n_p = (max(1, n) for n in shape)
        return (n_t, max(1, min(n_p, CHUNK_VALUES // n_t)))
    if len(shape) == 1:
        return (max(1, min(shape[0], 65536)),)
    return True


def dataset_options(
    arr: np.ndarray, filter_name: str = DEFAULT_FILTER, chunks: tuple | None = None
) -> dict:
    """``create_dataset`` options of a numeric array stored with ``filter_name`` (a key of
    :data:`FILTERS`) in ``chunks`` (default :func:`chunk_shape`); "none" is contiguous."""
    if filter_name not in FILTERS:
        raise ValueError(f"HDF5 filter {filter_name!r}: use one of {sorted(FILTERS)}")
    if filter_name == "none":
        return {}
    return {"chunks": chunks or chunk_shape(arr.shape), **FILTERS[filter_name]}


def write_h5(
    path: str | Path,
    datasets: dict[str, tuple[Any, str]],
    *,
    step: str,
    params: dict | None = None,
    attrs: dict | None = None,
    adapter: tuple[str, str] | None = None,
    compress: bool | str = False,
) -> None:
    """Write ``datasets`` ({name: (array, units)}) and provenance to ``path`` atomically.

    Names may contain "/" to create groups. Strings and lists of strings are stored as
    variable-length UTF-8. ``compress``: numeric arrays of more than 4096 elements are stored
    chunked with :data:`DEFAULT_FILTER` (True) or the named filter of :data:`FILTERS`
    (lossless: they read back bit for bit).
    """
    filter_name = DEFAULT_FILTER if compress is True else (compress or "none")
    if filter_name not in FILTERS:
        raise ValueError(f"HDF5 filter {filter_name!r}: use one of {sorted(FILTERS)}")
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", locking=False) as f:
            f.attrs["schema_version"] = SCHEMA_VERSION
            f.attrs["step"] = step
            f.attrs["package_version"] = __version__
            f.attrs["package_versions_json"] = json.dumps(_VERSIONS, sort_keys=True)
            f.attrs["created_utc"] = _dt.datetime.now(_dt.UTC).isoformat()
            f.attrs["params_json"] = json.dumps(_jsonable(params or {}), sort_keys=True)
            if adapter is not None:
                f.attrs["adapter"] = adapter[0]
                f.attrs["adapter_version"] = adapter[1]
            for k, v in (attrs or {}).items():
                f.attrs[k] = json.dumps(_jsonable(v)) if isinstance(v, (dict, list)) else v
            for name, (value, units) in datasets.items():
                arr = np.asarray(value)
                if arr.dtype.kind in "UO":
                    arr = np.asarray(arr, dtype=h5py.string_dtype())
                    ds = f.create_dataset(name, data=arr)
                elif arr.size > _MAX_PLAIN_SIZE:
                    ds = f.create_dataset(name, data=arr, **dataset_options(arr, filter_name))
                else:
                    ds = f.create_dataset(name, data=arr)
                ds.attrs["units"] = units


def read_h5(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read every dataset and the file attributes. Strings come back as ``str`` arrays."""
    data: dict[str, np.ndarray] = {}
    with h5py.File(path, "r", locking=False) as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                v = obj[()]
                if obj.dtype.kind == "O" or h5py.check_string_dtype(obj.dtype) is not None:
                    v = np.asarray(obj.asstr()[()], dtype=str)
                data[name] = v

        f.visititems(visit)
    if attrs.get("schema_version") != SCHEMA_VERSION:
        raise ValueError(
            f"{path}: schema_version {attrs.get('schema_version')!r}, expected {SCHEMA_VERSION!r}; "
            "delete it and rerun the step that makes it"
        )
    return data, attrs


def units_of(path: str | Path) -> dict[str, str]:
    """Units attribute of every dataset of a file."""
    out: dict[str, str] = {}
    with h5py.File(path, "r", locking=False) as f:
        f.visititems(
            lambda n, o: (
                out.__setitem__(n, o.attrs.get("units")) if isinstance(o, h5py.Dataset) else None
            )
        )
    return out


def open_input(path: str | Path, field: str, what: str) -> h5py.File:
    """Open a user's HDF5 input for reading; a missing or non-HDF5 file is a one-line
    ValueError naming ``field``, the path and ``what`` the file should be."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{field} = {str(path)!r}: no such file; give the path of {what}")
    try:
        return h5py.File(p, "r", locking=False)
    except OSError as exc:
        reason = str(exc).split("(", 1)[-1].rstrip(")") if "(" in str(exc) else str(exc)
        raise ValueError(
            f"{field} = {str(path)!r}: not a readable HDF5 file ({reason}); give {what}"
        ) from None
