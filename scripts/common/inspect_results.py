"""See what a results tree holds: every cached artefact, one file's datasets, CSV export, and the
configuration a file depends on.

Command line (``lvae-inspect``, or ``python -m scripts.common.inspect_results``)::

    lvae-inspect list [RESULTS] [--stage STAGE] [--csv OUT]   one row per file
    lvae-inspect show FILE                                    provenance and datasets with units
    lvae-inspect export FILE DATASET [-o OUT.csv]             a dataset as CSV
    lvae-inspect depends FILE                                 what its producing step depends on

Python API::

    from scripts.common.inspect_results import tree, load, frame
    tree("results")                       # pandas DataFrame, one row per file
    art = load("results/aero/M0.855_a1_V287.03/gaf.h5")
    art.data["E"], art.units["E"], art.attrs["adapter"], art.params
    frame(art, "E")                       # pandas DataFrame (long form, complex as re/im)

Arrays come back as numpy arrays exactly as stored (the HDF5 layer, scripts/common/h5io.py);
``frame`` flattens any dataset to one row per element with an index column per axis; an axis
whose length matches a 1-D axis dataset of the file gets its values as columns (the first
axis: ``time_s``, ``omega_rad_s`` and ``k``, or ``mode_id``; the others: ``mode_id``).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from scripts.common.h5io import read_h5, units_of
from scripts.common.reuse_map import SIMULTANEOUS_RULES, depends_on

#: 1-D datasets that label the first axis of the others, in order of preference
_AXES = ("time_s", "omega_rad_s", "k", "mode_id")


@dataclass
class Artefact:
    """One HDF5 artefact: its datasets, their units, the file attributes and its params."""

    path: Path
    data: dict[str, np.ndarray]
    units: dict[str, str]
    attrs: dict
    params: dict


def load(path) -> Artefact:
    """Every dataset (numpy), their units, the file's attributes and parameters."""
    path = Path(path)
    data, attrs = read_h5(path)
    return Artefact(path, data, units_of(path), attrs, json.loads(attrs.get("params_json", "{}")))


def _where(rel: Path) -> dict:
    """stage, point or case and mode of a file from its place in the tree."""
    parts = rel.parts
    stage = parts[0] if len(parts) > 1 else ""
    mode = next((p[len("mode_") :] for p in parts if p.startswith("mode_")), "")
    inner = [p for p in parts[1:-1] if not p.startswith("mode_")]
    return {"stage": stage, "point_or_case": inner[0] if inner else "", "mode": mode}


def tree(results="results", stage: str | None = None) -> pd.DataFrame:
    """One row per file under ``results``: path, stage, point or case, mode, size and, for HDF5
    artefacts, schema version, producing step, adapter and version, creation time and the
    names of the parameters that made it."""
    root = Path(results)
    if not root.is_dir():
        raise ValueError(f"results = {str(root)!r}: no such directory; give a results tree")
    rows = []
    for p in sorted(f for f in root.rglob("*") if f.is_file() and ".partial-" not in f.name):
        rel = p.relative_to(root)
        row = {
            "path": str(rel),
            **_where(rel),
            "kind": p.suffix.lstrip("."),
            "bytes": p.stat().st_size,
        }
        if p.suffix == ".h5":
            try:
                a = load(p)
            except (OSError, ValueError) as exc:
                row["error"] = str(exc).splitlines()[0]
            else:
                row |= {
                    "schema_version": a.attrs.get("schema_version", ""),
                    "step": a.attrs.get("step", ""),
                    "adapter": a.attrs.get("adapter", ""),
                    "adapter_version": a.attrs.get("adapter_version", ""),
                    "created_utc": a.attrs.get("created_utc", ""),
                    "params": ",".join(sorted(a.params)),
                }
        rows.append(row)
    df = pd.DataFrame(rows)
    if stage is not None and not df.empty:
        df = df[df["stage"] == stage].reset_index(drop=True)
    return df


def frame(artefact: Artefact | str | Path, dataset: str) -> pd.DataFrame:
    """A dataset as a table: one row per element, one index column per axis, the values of the
    file's axis datasets of matching length (module docstring), ``value`` or ``re``/``im``."""
    art = artefact if isinstance(artefact, Artefact) else load(artefact)
    if dataset not in art.data:
        raise ValueError(f"dataset = {dataset!r}: not in {art.path}; use one of {sorted(art.data)}")
    v = np.asarray(art.data[dataset])
    if v.ndim == 0:
        v = v[None]
    idx = np.indices(v.shape).reshape(v.ndim, -1)
    out = {f"i{d}": idx[d] for d in range(v.ndim)}
    for d in range(v.ndim):  # label the axes: time or frequency first, modes after
        for a in _AXES if d == 0 else ("mode_id",):
            if a != dataset and a in art.data and art.data[a].shape == (v.shape[d],):
                out[a if d == 0 else f"mode_id_{d}"] = np.asarray(art.data[a])[idx[d]]
    flat = v.reshape(-1)
    if np.iscomplexobj(flat):
        out |= {"re": flat.real, "im": flat.imag}
    else:
        out["value"] = flat
    return pd.DataFrame(out)


def describe(path) -> str:
    """Provenance and datasets (shape, type, units, range) of one HDF5 file, as text."""
    a = load(path)
    lines = [str(a.path)]
    for k in ("schema_version", "step", "adapter", "adapter_version", "created_utc"):
        if k in a.attrs:
            lines.append(f"  {k}: {a.attrs[k]}")
    other = {
        k: v
        for k, v in a.attrs.items()
        if k not in ("params_json", "package_versions_json")
        and k not in ("schema_version", "step", "adapter", "adapter_version", "created_utc")
    }
    for k, v in sorted(other.items()):
        lines.append(f"  {k}: {v}")
    lines.append(f"  params: {json.dumps(a.params, sort_keys=True)}")
    lines.append(f"  package versions: {a.attrs.get('package_versions_json', '')}")
    lines.append("  datasets:")
    for name in sorted(a.data):
        v = np.asarray(a.data[name])
        rng = ""
        if v.size and v.dtype.kind in "fiu":
            rng = f"  [{np.nanmin(v):.6g}, {np.nanmax(v):.6g}]"
        elif v.size and v.dtype.kind == "c":
            rng = f"  |max| {np.nanmax(np.abs(v)):.6g}"
        lines.append(f"    {name}  {v.shape} {v.dtype}  ({a.units.get(name, '?')}){rng}")
    return "\n".join(lines)


def dependencies(path) -> list[str]:
    """The configuration values a change of which reruns the step that made ``path``."""
    a = load(path)
    step = a.attrs.get("step", "")
    if Path(path).stem.endswith("_linearity"):  # the second-amplitude runs: the same script
        step = f"{step}_second_amplitude"
    if Path(path).parent.name == "simultaneous":  # the one run of all modes: the same scripts
        step = {v: k for k, v in SIMULTANEOUS_RULES.items()}.get(step, step)
    keys = depends_on(step)
    if not keys:
        raise ValueError(
            f"{path}: step {step!r} is not in the reuse map (scripts/common/reuse_map.py)"
        )
    return keys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="lvae-inspect", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="one row per file of a results tree")
    p.add_argument("results", nargs="?", default="results")
    p.add_argument("--stage", help="only this stage (structure, mesh, cfd, aero, stability, ...)")
    p.add_argument("--csv", type=Path, help="write the table as CSV")
    p = sub.add_parser("show", help="provenance and datasets of one HDF5 file")
    p.add_argument("file", type=Path)
    p = sub.add_parser("export", help="one dataset of an HDF5 file as CSV")
    p.add_argument("file", type=Path)
    p.add_argument("dataset")
    p.add_argument("-o", "--output", type=Path, help="CSV file (default: standard output)")
    p = sub.add_parser("depends", help="the configuration values the file depends on")
    p.add_argument("file", type=Path)
    args = ap.parse_args(argv)
    try:
        if args.command == "list":
            df = tree(args.results, args.stage)
            if args.csv:
                df.to_csv(args.csv, index=False)
            else:
                cols = [
                    c for c in ("path", "bytes", "step", "adapter", "adapter_version") if c in df
                ]
                print(df[cols].to_string(index=False) if not df.empty else "(no files)")
        elif args.command == "show":
            print(describe(args.file))
        elif args.command == "export":
            df = frame(args.file, args.dataset)
            df.to_csv(args.output if args.output else sys.stdout, index=False)
        else:
            keys = dependencies(args.file)
            print(f"{args.file} reruns when one of these changes:")
            for key in keys:
                print(f"  {key}")
    except (OSError, ValueError) as exc:
        print(f"lvae-inspect: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
