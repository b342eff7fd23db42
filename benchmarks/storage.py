"""Storage of the Cp histories: size, write and read time of every lossless HDF5 filter of
scripts/common/h5io.py (FILTERS) and of three chunk layouts, on the real arrays of a campaign, as
ratios against the uncompressed contiguous baseline measured in the same run (never as absolute
figures: the machine is shared). Every array read back is checked bit for bit.

Run after a campaign (the default one: `.venv/bin/snakemake`):

    .venv/bin/python benchmarks/storage.py [--results results] [--point M0.855_a1_V287.03]

It reads the raw Cp (results/cfd/<point>/mode_*/cp.h5) of ``--modes`` modes of the point (the
workflow writes no other history since the steady-removed dcp.h5 went), writes each with every
filter into a temporary folder (best of ``--repeat`` writes and reads, the page cache warm: the
times are the filters' CPU cost, not the disk's), and prints one row per filter and layout.
Chunk layouts: ``columns`` (scripts/common/h5io.py, chunk_shape: 1 MiB blocks of whole panel
histories, the workflow's), ``tiles`` (CHUNK_TILE: blocks of 64 time steps x 1024 panels, the
workflow's before), ``rows`` (1 MiB blocks of whole time steps), ``rows-2`` (blocks of 2 whole
time steps: what 1 MiB holds on a 50k-panel mesh) and ``auto`` (h5py's guess, the workflow's
layout before the tiles).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from scripts.common.h5io import (
    CHUNK_TILE,
    DEFAULT_FILTER,
    FILTERS,
    chunk_shape,
    dataset_options,
    read_h5,
)

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ("none", "contiguous")
#: how the workflow stored the Cp histories before (before this benchmark: gzip-4+shuffle, auto)
PREVIOUS = ("gzip-6+shuffle", "tiles")


def _arrays(results: Path, point: str, n_modes: int) -> list[tuple[str, np.ndarray]]:
    """(label, array) of the Cp histories of the first ``n_modes`` modes of a point."""
    out = []
    cps = sorted((results / "cfd" / point).glob("mode_*/cp.h5"))[:n_modes]
    if not cps:
        raise SystemExit(
            f"{results / 'cfd' / point}: no mode_*/cp.h5; run the campaign first "
            "(.venv/bin/snakemake) or give --results and --point"
        )
    for cp in cps:
        mode = cp.parent.name
        out.append((f"cp {mode}", read_h5(cp)[0]["cp"]))
    return out


def chunks_of(layout: str, shape: tuple[int, int]) -> tuple | bool | None:
    """The chunk shape of a layout for an array of ``shape`` (time steps x panels)."""
    n_t, n_p = shape
    mib = 2**20 // 8  # float64 values in 1 MiB
    return {
        "columns": None,  # h5io's default, chunk_shape
        "tiles": tuple(max(1, min(n, c)) for n, c in zip(shape, CHUNK_TILE, strict=True)),
        "rows": (max(1, min(n_t, mib // n_p)), n_p),
        "rows-2": (min(n_t, 2), n_p),
        "auto": True,
    }[layout]


def _write(path: Path, arr: np.ndarray, filter_name: str, layout: str) -> None:
    opts = (
        {}
        if layout == "contiguous"
        else dataset_options(arr, filter_name, chunks_of(layout, arr.shape))
    )
    with h5py.File(path, "w", locking=False) as f:
        f.create_dataset("cp", data=arr, **opts)


def _read(path: Path) -> np.ndarray:
    with h5py.File(path, "r", locking=False) as f:
        return f["cp"][()]


def _best(f, repeat: int, *args) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f(*args)
        best = min(best, time.perf_counter() - t0)
    return best, out


def measure(arrays, filter_name: str, layout: str, folder: Path, repeat: int) -> dict:
    """Size (bytes) and best write and read times (s), summed over arrays."""
    size = 0
    t_write = t_read = 0.0
    for i, (label, arr) in enumerate(arrays):
        path = folder / f"{i}.h5"
        tw, _ = _best(_write, repeat, path, arr, filter_name, layout)
        tr, back = _best(_read, repeat, path)
        if back.dtype != arr.dtype or back.shape != arr.shape or back.tobytes() != arr.tobytes():
            raise SystemExit(f"{filter_name} {layout}: {label} does not read back bit for bit")
        size += os.path.getsize(path)
        t_write += tw
        t_read += tr
        path.unlink()
    return {"size": size, "write": t_write, "read": t_read}


def combinations(layouts: list[str]) -> list[tuple[str, str]]:
    """Every filter in the workflow's columns, then the other layouts for the default filter
    and for the fastest compressor, and the previous storage."""
    combos = [(f, "columns") for f in FILTERS if f != "none"]
    for layout in layouts:
        if layout != "columns":
            combos += [(DEFAULT_FILTER, layout), ("lzf+shuffle", layout)]
    return [*dict.fromkeys([*combos, PREVIOUS])]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    ap.add_argument("--point", default="M0.855_a1_V287.03")
    ap.add_argument("--modes", type=int, default=2, help="modes of the point measured")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many writes and reads")
    ap.add_argument("--layouts", default="columns,tiles,rows,rows-2,auto")
    args = ap.parse_args(argv)
    arrays = _arrays(args.results, args.point, args.modes)
    shapes = sorted({a.shape for _, a in arrays})
    raw = sum(a.nbytes for _, a in arrays)
    print(
        f"{len(arrays)} arrays of {args.point} ({', '.join(lbl for lbl, _ in arrays)}), "
        f"shapes {shapes} (time steps x panels), float64, {raw / 2**20:.1f} MiB in memory; "
        f"best of {args.repeat}; tiles {CHUNK_TILE}, columns {chunk_shape(shapes[0])}"
    )
    with tempfile.TemporaryDirectory(prefix="lvae-storage-") as tmp:
        folder = Path(tmp)
        base = measure(arrays, *BASELINE, folder, args.repeat)
        rows = [(BASELINE, base)]
        for combo in combinations(args.layouts.split(",")):
            rows.append((combo, measure(arrays, *combo, folder, args.repeat)))
        # the baseline again at the end: the drift of the machine's speed during the run
        again = measure(arrays, *BASELINE, folder, args.repeat)
    print(
        f"baseline ({BASELINE[0]}, {BASELINE[1]}): {base['size'] / 2**20:.2f} MiB; "
        f"write {raw / base['write'] / 2**20:.0f} "
        f"MiB/s, read {raw / base['read'] / 2**20:.0f} MiB/s (again at the end: write "
        f"{raw / again['write'] / 2**20:.0f}, read {raw / again['read'] / 2**20:.0f} MiB/s)"
    )
    base_w = min(base["write"], again["write"])
    base_r = min(base["read"], again["read"])
    head = f"{'filter':<16} {'chunks':<10} {'size':>8} {'write':>7} {'read':>7}"
    print(head)
    print("-" * len(head))
    for (name, layout), m in rows:
        mark = {(DEFAULT_FILTER, "columns"): "  <- default", PREVIOUS: "  <- before"}.get(
            (name, layout), ""
        )
        print(
            f"{name:<16} {layout:<10} {m['size'] / base['size']:>8.3f} "
            f"{m['write'] / base_w:>7.2f} {m['read'] / base_r:>7.2f}{mark}"
        )
    print("size, write and read: ratios to the baseline (smaller is better); all bit for bit")
    chosen = dict(rows)[(DEFAULT_FILTER, "columns")]
    ms = 1e3 / len(arrays)
    print(
        f"per array: baseline write {ms * base_w:.0f} ms, read {ms * base_r:.0f} ms; "
        f"default write {ms * chosen['write']:.0f} ms, read {ms * chosen['read']:.0f} ms"
    )


if __name__ == "__main__":
    main()
