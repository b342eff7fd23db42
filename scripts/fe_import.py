"""Import free-free modes from an FE code into the workflow's :class:`~scripts.structure.FEModes`.

Two sources (the vehicle file's ``structure.source``; the full description, with examples, is
``docs/fe_import.md``):

``nastran_punch``
    Nastran SOL 103 eigenvectors punched with ``DISPLACEMENT(PUNCH) = ALL`` (real format), the
    grid positions from the ``GRID`` cards of the bulk data, and optionally the generalized
    masses from the ``REAL EIGENVALUES`` table of the ``.f06``. pyNastran is not used: its last
    release (1.4.1) pins numpy < 2 and does not install with this project's numpy, and it reads
    OP2/F06, not eigenvector punch files. The layouts read here are the ones Nastran's output
    processor writes (NASTRAN-95 ``OFPPUN``; MSC and NX write the same cards)::

        $TITLE   = ...                                     (10H$TITLE   =,15A4,2X,I8)
        $EIGENVECTOR                                       (12H$EIGENVECTOR,60X,I8)
        $REAL OUTPUT                                       (12H$REAL OUTPUT,60X,I8)
        $SUBCASE ID =           1                          (13H$SUBCASE ID =,I12,47X,I8)
        $EIGENVALUE =  1.5791367E+03  MODE =     7         (13H$EIGENVALUE =,E15.7,2X,
                                                             6HMODE =,I6,30X,I8)
                 1       G      1.000000E-01 ...           (I10,7X,A1,3(1P,E18.6),I8)
        -CONT-                  3.000000E-03 ...           (6H-CONT-,12X,3(1P,E18.6),I8)

    i.e. per grid point a line with the id in columns 1-10, the type ``G`` in column 18 and
    T1, T2, T3 in columns 19-36, 37-54, 55-72, then a ``-CONT-`` line with R1, R2, R3 in the
    same columns; columns 73-80 hold a sequence number that is ignored. Scalar points (type
    ``S``) are skipped. Blocks other than ``$EIGENVECTOR`` / ``$DISPLACEMENTS`` with an
    ``$EIGENVALUE`` header (element stresses, forces, ...) are skipped; complex output is an
    error.

``neutral``
    An HDF5 file with the beam stations, 6-dof shapes, frequencies and modal masses, each
    dataset with a ``units`` attribute (written by :func:`write_neutral`; layout in
    docs/fe_import.md).

What the import does (the same as the stick model, so an imported model runs the same DAG):
rigid-body modes are found by ``rigid_tolerance_hz`` and their number is checked; shapes are
converted to SI and renormalised to unit modal mass with the generalized masses of the file;
degenerate pairs (frequencies agreeing to ``degenerate_rtol``) are rotated to plane-pure pitch /
yaw modes; each mode is classified (axial, torsion, bending pitch/yaw) by its kinetic-energy
split and named ``m<FE mode number>_<plane or kind>``. The classification weights are a lumped
approximation of the mass (tributary length of each beam grid, ``classification_radius_m``
squared on the torsion rotation, or the neutral file's ``node_mass``): an FE result file carries
no mass matrix. The external strain-energy fraction of the selection criterion comes from the
neutral file's ``strain_energy_external_fraction``, or from ``internal_springs`` (translational
springs, N/m, of the internal structure: ``1 - sum k du^2 / omega^2`` for a unit-mass mode,
exact), or is 1 (everything external).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from scripts.modal_data import DOF_NAMES, N_RIGID, FEModes, mode_ids
from scripts.mode_classification import finish_modes, group_masks
from scripts.structure_config import checked_number, structure_source

ROOT = Path(__file__).resolve().parents[1]
NEUTRAL_FORMAT = "lv-aeroelastic-neutral-modes"
NEUTRAL_VERSION = 1
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": 0.0254, "ft": 0.3048}
MASS_UNITS: dict[str, float] = {
    "kg": 1.0,
    "t": 1e3,
    "Mg": 1e3,
    "g": 1e-3,
    "slug": 14.5939029,
    "slinch": 175.126836,
}
LENGTH_TOLERANCE = 0.10  # relative mismatch of the imported length and the geometry's
_AXIS_TOL = 1e-6  # off-axis tolerance of beam grids, relative to the beam length
_FIX_PUNCH = "punch the eigenvectors with DISPLACEMENT(PUNCH) = ALL (real, SORT1)"


# --------------------------------------------------------------------------------------------
# Paths
# --------------------------------------------------------------------------------------------


def resolve_path(path: str | Path, field: str) -> Path:
    """An input file named in the vehicle file: absolute, relative to the working directory,
    or else relative to the workflow directory (as ``config.vehicle``).

    Raises
    ------
    ValueError
        One line naming ``field`` when the file exists in neither place.
    """
    p = Path(str(path))
    if p.is_absolute():
        if p.exists():
            return p
    elif p.exists():
        return p
    elif (ROOT / p).exists():
        return ROOT / p
    raise ValueError(
        f"{field} = {str(path)!r}: file not found (relative paths are taken from the working "
        f"directory, then from {ROOT}); give the path of the file"
    )


def source_files(structure: dict) -> list[str]:
    """The files an imported model is read from (empty for ``source: beam``), resolved.

    Used by the ``fe_modes`` rule as its input, so a changed file reruns the structure stage.
    """
    src = structure_source(structure)
    if src == "beam":
        return []
    keys = ["path", "grids", "eigenvalues_f06"] if src == "nastran_punch" else ["path"]
    return [
        str(resolve_path(structure[k], f"structure.{k}"))
        for k in keys
        if structure.get(k) is not None
    ]


# --------------------------------------------------------------------------------------------
# Nastran readers
# --------------------------------------------------------------------------------------------


@dataclass
class PunchModes:
    """Real eigenvectors of a punch file.

    Attributes
    ----------
    mode_number : ndarray of int, shape (n_modes,)
        Nastran's MODE number.
    eigenvalue : ndarray, shape (n_modes,)
        omega^2 in (rad/s)^2 (seconds assumed, whatever the length and mass units).
    grid_id : ndarray of int, shape (n_grids,)
        Grid ids in the order of the first mode.
    shapes : ndarray, shape (n_modes, n_grids, 6)
        T1, T2, T3, R1, R2, R3 in the model's units.
    """

    mode_number: np.ndarray
    eigenvalue: np.ndarray
    grid_id: np.ndarray
    shapes: np.ndarray


def _float(text: str, where: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(
            f"{where}: {text.strip()!r} is not a number; expected the punch layout "
            "(I10,7X,A1,3E18.6) / (-CONT-,12X,3E18.6) of docs/fe_import.md"
        ) from None


def read_punch(path: str | Path) -> PunchModes:
    """Read the real eigenvectors of a Nastran punch file (layout in the module docstring).

    Raises
    ------
    ValueError
        One line naming the file, the line, the grid or mode and the fix: complex output, a
        grid without its ``-CONT-`` (rotation) line, grids missing in some modes, no modes.
    """
    path = Path(path)
    modes: list[tuple[int, float, dict[int, np.ndarray]]] = []
    block: str | None = None
    current: dict[int, np.ndarray] | None = None
    pending: tuple[int, int, list[float]] | None = None  # (line no, grid, T1..T3)
    subcases: set[str] = set()

    def close_pending(lineno: int) -> None:
        nonlocal pending
        if pending is not None:
            ln, gid, _ = pending
            mode = modes[-1][0] if modes else "?"
            raise ValueError(
                f"{path.name} line {ln}: grid {gid} of mode {mode} has no -CONT- line with "
                f"its rotations R1 R2 R3 (missing dofs); {_FIX_PUNCH}"
            )

    with open(path, encoding="latin-1") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.rstrip("\n\r")[:72]
            if not line.strip():
                continue
            if line.startswith("$"):
                close_pending(lineno)
                head = line[1:].strip().upper()
                if head.startswith("EIGENVALUE"):
                    if "(" in head:
                        raise ValueError(
                            f"{path.name} line {lineno}: complex eigenvalue; import real modes "
                            "(SOL 103) only"
                        )
                    m = re.match(r"EIGENVALUE\s*=\s*(\S+)\s+MODE\s*=\s*(\d+)", head)
                    if not m:
                        raise ValueError(
                            f"{path.name} line {lineno}: {line.strip()!r} is not "
                            "'$EIGENVALUE = <value>  MODE = <n>'"
                        )
                    current = {}
                    modes.append(
                        (int(m.group(2)), _float(m.group(1), f"{path.name} line {lineno}"), current)
                    )
                    if block not in ("EIGENVECTOR", "DISPLACEMENTS"):
                        current = None  # an eigenvalue header of another result block
                        modes.pop()
                elif head.startswith(("COMPLEX", "REAL-IMAGINARY", "MAGNITUDE-PHASE")):
                    if block in ("EIGENVECTOR", "DISPLACEMENTS"):
                        raise ValueError(
                            f"{path.name} line {lineno}: {head} eigenvectors; import real "
                            "modes (SOL 103) only"
                        )
                elif head.startswith("SUBCASE ID"):
                    subcases.add(head.split("=", 1)[1].strip())
                elif head.startswith("EIGENVECTOR") or head.startswith("DISPLACEMENTS"):
                    block = "EIGENVECTOR" if head.startswith("EIGENVECTOR") else "DISPLACEMENTS"
                    current = None
                elif head.startswith(("TITLE", "SUBTITLE", "LABEL", "REAL OUTPUT")):
                    pass
                else:
                    block = head  # another result block: skipped up to the next header
                    current = None
                continue
            if current is None:
                continue
            where = f"{path.name} line {lineno}"
            if line.startswith("-CONT-"):
                if pending is None:
                    continue  # continuation of a skipped scalar point
                _, gid, t = pending
                r = [_float(line[c : c + 18], where) for c in (18, 36, 54)]
                if gid in current:
                    raise ValueError(
                        f"{where}: grid {gid} appears twice in mode {modes[-1][0]}; punch one "
                        "subcase of real eigenvectors"
                    )
                current[gid] = np.asarray(t + r)
                pending = None
                continue
            close_pending(lineno)
            try:
                gid = int(line[0:10])
            except ValueError:
                raise ValueError(
                    f"{where}: {line.strip()!r} is not a grid line (id in columns 1-10); "
                    f"{_FIX_PUNCH}"
                ) from None
            kind = line[17:18].strip() or line[10:18].strip()
            if kind == "S":
                continue  # scalar point: not a beam dof
            if kind != "G":
                raise ValueError(
                    f"{where}: point type {kind!r} of grid {gid} (column 18) is not G; {_FIX_PUNCH}"
                )
            pending = (lineno, gid, [_float(line[c : c + 18], where) for c in (18, 36, 54)])
    close_pending(-1)
    if len(subcases) > 1:
        raise ValueError(
            f"{path.name}: {len(subcases)} subcases ({sorted(subcases)}); punch the eigenvectors "
            "of one SOL 103 subcase"
        )
    if not modes:
        raise ValueError(
            f"{path.name}: no $EIGENVECTOR block with $EIGENVALUE headers found; {_FIX_PUNCH}"
        )
    grid_ids = list(modes[0][2])
    ref = set(grid_ids)
    for number, _, vec in modes:
        got = set(vec)
        if got != ref:
            missing = sorted(ref - got)[:5]
            extra = sorted(got - ref)[:5]
            raise ValueError(
                f"{path.name}: mode {number} lacks grids {missing} / has extra grids {extra} "
                f"against mode {modes[0][0]} (missing dofs); {_FIX_PUNCH}"
            )
    numbers = np.asarray([m[0] for m in modes], dtype=int)
    if np.unique(numbers).size != numbers.size:
        raise ValueError(f"{path.name}: repeated MODE numbers; punch one subcase")
    return PunchModes(
        mode_number=numbers,
        eigenvalue=np.asarray([m[1] for m in modes], dtype=float),
        grid_id=np.asarray(grid_ids, dtype=int),
        shapes=np.stack([np.stack([m[2][g] for g in grid_ids]) for m in modes]),
    )


_NASTRAN_REAL = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)$")


def _nastran_real(text: str, where: str) -> float:
    """A Nastran bulk-data real: ``1.5``, ``1.5E+3``, ``1.5D3`` or ``1.5+3`` (no E)."""
    t = text.strip().upper().replace("D", "E")
    if not t:
        return 0.0
    m = _NASTRAN_REAL.match(t)
    if m:
        t = f"{m.group(1)}E{m.group(2)}"
    try:
        return float(t)
    except ValueError:
        raise ValueError(f"{where}: {text.strip()!r} is not a number") from None


def read_grids(path: str | Path) -> dict[int, np.ndarray]:
    """``GRID`` cards of a Nastran bulk-data file: {id: (x, y, z)} in the basic system.

    Small field (8-column fields), large field (``GRID*``, 16-column fields with a ``*``
    continuation) and free field (comma separated) are read; ``$`` comments are skipped;
    ``INCLUDE`` is not followed (give the file holding the grids).

    Raises
    ------
    ValueError
        A grid in a coordinate system other than the basic one (CP), no grid at all.
    """
    path = Path(path)
    lines = path.read_text(encoding="latin-1").splitlines()
    grids: dict[int, np.ndarray] = {}
    i = 0
    while i < len(lines):
        line = lines[i].split("$", 1)[0].rstrip()
        i += 1
        up = line.upper()
        if not up.startswith("GRID"):
            continue
        where = f"{path.name} line {i}"
        if "," in line:
            f = [s.strip() for s in line.split(",")]
            fields = (f + [""] * 9)[1:7]  # ID CP X1 X2 X3 CD
        elif up.startswith("GRID*"):
            f1 = [line[8 + 16 * k : 24 + 16 * k] for k in range(4)]  # ID CP X1 X2
            nxt = lines[i] if i < len(lines) else ""
            if nxt.startswith("*"):
                f2 = [nxt[8 + 16 * k : 24 + 16 * k] for k in range(2)]  # X3 CD
                i += 1
            else:
                f2 = ["", ""]
            fields = f1 + f2
        else:
            fields = [line[8 + 8 * k : 16 + 8 * k] for k in range(6)]
        try:
            gid = int(fields[0])
        except ValueError:
            raise ValueError(f"{where}: GRID id {fields[0].strip()!r} is not an integer") from None
        cp = fields[1].strip()
        if cp not in ("", "0"):
            raise ValueError(
                f"{where}: GRID {gid} has CP = {cp}; give the grid positions in the basic "
                "system (CP blank or 0)"
            )
        grids[gid] = np.array([_nastran_real(fields[k], where) for k in (2, 3, 4)])
    if not grids:
        raise ValueError(f"{path.name}: no GRID card found; give the bulk-data file with the grids")
    return grids


def read_f06_eigenvalues(path: str | Path) -> dict[int, tuple[float, float]]:
    """{MODE: (eigenvalue, generalized mass)} from the ``R E A L   E I G E N V A L U E S``
    table(s) of a Nastran ``.f06`` (columns MODE NO., EXTRACTION ORDER, EIGENVALUE, RADIANS,
    CYCLES, GENERALIZED MASS, GENERALIZED STIFFNESS)."""
    path = Path(path)
    out: dict[int, tuple[float, float]] = {}
    inside, rows = False, 0
    for line in path.read_text(encoding="latin-1").splitlines():
        if "R E A L   E I G E N V A L U E S" in line:
            inside, rows = True, 0
            continue
        if not inside:
            continue
        tok = line.split()
        if not tok or "MODE" in line or "ORDER" in line:
            continue  # blank lines and the column headers
        try:
            if len(tok) != 7:
                raise ValueError
            mode, _ = int(tok[0]), int(tok[1])
            vals = [float(t) for t in tok[2:]]
        except ValueError:
            if rows:
                inside = False  # the table ended
            continue
        out[mode] = (vals[0], vals[3])
        rows += 1
    if not out:
        raise ValueError(
            f"{path.name}: no REAL EIGENVALUES table; give the .f06 of the SOL 103 run or "
            "remove structure.eigenvalues_f06"
        )
    return out


def write_punch(
    path: str | Path,
    grid_ids: np.ndarray,
    shapes: np.ndarray,
    eigenvalues: np.ndarray,
    mode_numbers: np.ndarray | None = None,
    title: str = "",
) -> None:
    """Write real eigenvectors in Nastran's punch layout (the one :func:`read_punch` reads).

    Parameters
    ----------
    grid_ids : ndarray of int, shape (n_grids,)
    shapes : ndarray, shape (n_modes, n_grids, 6)
    eigenvalues : ndarray, shape (n_modes,)
        omega^2 in (rad/s)^2.
    mode_numbers : ndarray of int, optional
        Default 1..n_modes.
    """
    shapes = np.asarray(shapes, dtype=float)
    n_modes = shapes.shape[0]
    numbers = np.arange(1, n_modes + 1) if mode_numbers is None else np.asarray(mode_numbers)
    card = 0
    out: list[str] = []

    def put(text: str) -> None:
        nonlocal card
        card += 1
        out.append(f"{text:<72.72}{card:>8d}")

    def e18(v: float) -> str:
        return f"{v:18.6E}"

    for j in range(n_modes):
        put(f"$TITLE   ={title[:60]:<60}")
        put("$SUBTITLE=")
        put("$LABEL   =")
        put("$EIGENVECTOR")
        put("$REAL OUTPUT")
        put(f"$SUBCASE ID ={1:>12d}")
        put(f"$EIGENVALUE ={float(eigenvalues[j]):>15.7E}  MODE ={int(numbers[j]):>6d}")
        for g, row in zip(grid_ids, shapes[j], strict=True):
            put(f"{int(g):>10d}{'':7}G" + "".join(e18(v) for v in row[:3]))
            put("-CONT-" + " " * 12 + "".join(e18(v) for v in row[3:]))
    Path(path).write_text("\n".join(out) + "\n", encoding="latin-1")


# --------------------------------------------------------------------------------------------
# Neutral format
# --------------------------------------------------------------------------------------------


def write_neutral(
    path: str | Path,
    node_x: np.ndarray,
    frequency_hz: np.ndarray,
    shapes: np.ndarray,
    modal_mass: np.ndarray,
    *,
    length_unit: str = "m",
    mass_unit: str = "kg",
    mode_number: np.ndarray | None = None,
    node_id: np.ndarray | None = None,
    node_mass: np.ndarray | None = None,
    internal_x: np.ndarray | None = None,
    internal_id: np.ndarray | None = None,
    internal_shapes: np.ndarray | None = None,
    strain_energy_external_fraction: np.ndarray | None = None,
) -> None:
    """Write a neutral modal file (layout in docs/fe_import.md).

    Shapes are translations in ``length_unit`` and rotations in rad per unit modal
    coordinate; ``modal_mass`` is ``phi^T M phi`` in ``mass_unit length_unit^2``.
    """
    import h5py

    def ds(f, name, value, units):
        if value is not None:
            f.create_dataset(name, data=np.asarray(value)).attrs["units"] = units

    with h5py.File(path, "w", locking=False) as f:
        f.attrs["format"] = NEUTRAL_FORMAT
        f.attrs["format_version"] = NEUTRAL_VERSION
        f.attrs["dof_order"] = " ".join(DOF_NAMES)
        ds(f, "node_x", node_x, length_unit)
        ds(f, "frequency", frequency_hz, "Hz")
        ds(f, "shapes", shapes, length_unit)
        ds(f, "modal_mass", modal_mass, f"{mass_unit} {length_unit}^2")
        ds(f, "mode_number", mode_number, "1")
        ds(f, "node_id", node_id, "1")
        ds(f, "node_mass", node_mass, mass_unit)
        ds(f, "internal_x", internal_x, length_unit)
        ds(f, "internal_id", internal_id, "1")
        ds(f, "internal_shapes", internal_shapes, length_unit)
        ds(f, "strain_energy_external_fraction", strain_energy_external_fraction, "1")


def unit_factor(table: dict[str, float], unit: Any, field: str) -> float:
    if unit not in table:
        raise ValueError(f"{field} = {unit!r}: unknown unit; use one of {', '.join(table)}")
    return table[unit]


def read_neutral(path: str | Path) -> dict[str, Any]:
    """Read a neutral modal file and convert it to SI.

    Returns
    -------
    dict
        ``node_x_m``, ``node_id``, ``frequency_hz``, ``shapes`` (m, rad), ``modal_mass``
        (kg m^2), ``mode_number`` (or None), optional ``node_mass_kg``, ``internal_x_m``,
        ``internal_id``, ``internal_shapes`` (m), ``strain_energy_external_fraction``.

    Raises
    ------
    ValueError
        One line naming the file, the dataset, the value and the fix: wrong format, missing
        dataset, missing or unknown units, wrong shape (missing dofs).
    """
    from scripts.h5io import open_input

    path = Path(path)
    name = path.name
    with open_input(path, "structure.path", "a neutral modal file (docs/fe_import.md)") as f:
        if f.attrs.get("format") != NEUTRAL_FORMAT:
            raise ValueError(
                f"{name}: attribute format = {f.attrs.get('format')!r}, expected "
                f"{NEUTRAL_FORMAT!r}; write the file with scripts.fe_import.write_neutral"
            )

        def get(key, required=True):
            if key not in f:
                if required:
                    raise ValueError(
                        f"{name}: dataset {key} is missing; add it (docs/fe_import.md)"
                    )
                return None, None
            d = f[key]
            u = d.attrs.get("units")
            u = u.decode() if isinstance(u, bytes) else u
            if u is None:
                raise ValueError(
                    f"{name}: dataset {key} has no units attribute; add units (e.g. 'm')"
                )
            return np.asarray(d[()]), str(u)

        x, ux = get("node_x")
        fr, uf = get("frequency")
        sh, us = get("shapes")
        mm, um = get("modal_mass")
        out: dict[str, Any] = {}
        lx = unit_factor(LENGTH_UNITS, ux, f"{name}: node_x units")
        ls = unit_factor(LENGTH_UNITS, us, f"{name}: shapes units")
        if uf == "Hz":
            out["frequency_hz"] = fr.astype(float)
        elif uf == "rad/s":
            out["frequency_hz"] = fr.astype(float) / (2 * np.pi)
        else:
            raise ValueError(f"{name}: frequency units = {uf!r}: use 'Hz' or 'rad/s'")
        parts = um.replace("^2", "").split()
        if len(parts) != 2 or not um.endswith("^2"):
            raise ValueError(
                f"{name}: modal_mass units = {um!r}: give '<mass> <length>^2', e.g. 'kg m^2'"
            )
        mf = unit_factor(MASS_UNITS, parts[0], f"{name}: modal_mass mass unit")
        lm = unit_factor(LENGTH_UNITS, parts[1], f"{name}: modal_mass length unit")
        n_modes, n_nodes = fr.size, x.size
        if sh.shape != (n_modes, n_nodes, 6):
            raise ValueError(
                f"{name}: shapes has shape {sh.shape}, expected (n_modes, n_nodes, 6) = "
                f"({n_modes}, {n_nodes}, 6) (missing dofs?); give ux uy uz rx ry rz of every node"
            )
        if mm.shape != (n_modes,):
            raise ValueError(f"{name}: modal_mass has shape {mm.shape}, expected ({n_modes},)")
        shapes = sh.astype(float).copy()
        shapes[..., :3] *= ls
        out["node_x_m"] = x.astype(float) * lx
        out["shapes"] = shapes
        out["modal_mass"] = mm.astype(float) * mf * lm**2
        num, _ = get("mode_number", required=False)
        out["mode_number"] = None if num is None else num.astype(int)
        nid, _ = get("node_id", required=False)
        out["node_id"] = np.arange(1, n_nodes + 1) if nid is None else nid.astype(int)
        nm, unm = get("node_mass", required=False)
        if nm is not None:
            out["node_mass_kg"] = nm.astype(float) * unit_factor(
                MASS_UNITS, unm, f"{name}: node_mass"
            )
        ix, uix = get("internal_x", required=False)
        if ix is not None:
            ish, uis = get("internal_shapes")
            if ish.shape != (n_modes, ix.size, 3):
                raise ValueError(
                    f"{name}: internal_shapes has shape {ish.shape}, expected "
                    f"({n_modes}, {ix.size}, 3); give ux uy uz of every internal point"
                )
            iid, _ = get("internal_id", required=False)
            out["internal_x_m"] = ix.astype(float) * unit_factor(
                LENGTH_UNITS, uix, f"{name}: internal_x"
            )
            out["internal_shapes"] = ish.astype(float) * unit_factor(
                LENGTH_UNITS, uis, f"{name}: internal_shapes"
            )
            out["internal_id"] = (
                n_nodes + 1 + np.arange(ix.size) if iid is None else iid.astype(int)
            )
        se, _ = get("strain_energy_external_fraction", required=False)
        if se is not None:
            if se.shape != (n_modes,) or np.any((se < -1e-9) | (se > 1 + 1e-9)):
                raise ValueError(
                    f"{name}: strain_energy_external_fraction must hold {n_modes} fractions "
                    "in [0, 1]"
                )
            out["strain_energy_external_fraction"] = se.astype(float)
    return out


# --------------------------------------------------------------------------------------------
# Import
# --------------------------------------------------------------------------------------------


def geometry_length_m(geometry: dict | None) -> float | None:
    """Length of the vehicle's aerodynamic body (last ``x_end_m`` of its segments)."""
    try:
        return float(geometry["segments"][-1]["x_end_m"])  # type: ignore[index]
    except (TypeError, KeyError, IndexError, ValueError):
        return None


def _raw_nastran(structure: dict) -> dict[str, Any]:
    """Punch + grids (+ f06) in SI, unnormalised: the same keys as :func:`read_neutral`."""
    units = structure.get("units")
    if not isinstance(units, dict) or "length" not in units or "mass" not in units:
        raise ValueError(
            f"structure.units = {units!r}: give the FE model's units, e.g. "
            "{length: m, mass: kg} (or {length: mm, mass: t}); Nastran files carry none"
        )
    lf = unit_factor(LENGTH_UNITS, units["length"], "structure.units.length")
    mf = unit_factor(MASS_UNITS, units["mass"], "structure.units.mass")
    if structure.get("grids") is None:
        raise ValueError(
            "structure.grids is missing: give the bulk-data file with the GRID cards of the "
            "punched grids"
        )
    pch = read_punch(resolve_path(structure["path"], "structure.path"))
    grids = read_grids(resolve_path(structure["grids"], "structure.grids"))
    missing = [int(g) for g in pch.grid_id if int(g) not in grids]
    if missing:
        raise ValueError(
            f"structure.grids = {structure['grids']!r}: no GRID card for punched grids "
            f"{missing[:5]}; give the bulk-data file of the same model"
        )
    xyz = np.stack([grids[int(g)] for g in pch.grid_id]) * lf
    shapes = pch.shapes.copy()
    shapes[..., :3] *= lf
    gm = structure.get("generalized_mass", "mass")
    if structure.get("eigenvalues_f06") is not None:
        table = read_f06_eigenvalues(
            resolve_path(structure["eigenvalues_f06"], "structure.eigenvalues_f06")
        )
        absent = [int(n) for n in pch.mode_number if int(n) not in table]
        if absent:
            raise ValueError(
                f"structure.eigenvalues_f06 = {structure['eigenvalues_f06']!r}: modes "
                f"{absent[:5]} of the punch are not in its eigenvalue table; give the .f06 of "
                "the same run"
            )
        mu = np.asarray([table[int(n)][1] for n in pch.mode_number])
    elif gm == "mass":
        mu = np.ones(pch.mode_number.size)  # EIGRL NORM = MASS (the default)
    elif isinstance(gm, (list, tuple)) and len(gm) == pch.mode_number.size:
        mu = np.asarray(
            [
                checked_number(f"structure.generalized_mass[{i}]", v, "give it")
                for i, v in enumerate(gm)
            ]
        )
    else:
        raise ValueError(
            f"structure.generalized_mass = {gm!r}: use 'mass' (EIGRL NORM = MASS) or one value "
            f"per punched mode ({pch.mode_number.size}), or give structure.eigenvalues_f06"
        )
    freq = np.sign(pch.eigenvalue) * np.sqrt(np.abs(pch.eigenvalue)) / (2 * np.pi)
    internal = [int(g) for g in (structure.get("internal_grids") or [])]
    unknown = [g for g in internal if g not in set(pch.grid_id.tolist())]
    if unknown:
        raise ValueError(
            f"structure.internal_grids = {internal!r}: grids {unknown} are not in the punch; "
            "list punched grid ids"
        )
    is_int = np.isin(pch.grid_id, internal)
    beam = ~is_int
    out = {
        "node_xyz_m": xyz[beam],
        "node_id": pch.grid_id[beam],
        "frequency_hz": freq,
        "shapes": shapes[:, beam],
        "modal_mass": mu * mf * lf**2,
        "mode_number": pch.mode_number,
    }
    if is_int.any():
        out["internal_x_m"] = xyz[is_int, 0]
        out["internal_id"] = pch.grid_id[is_int]
        out["internal_shapes"] = shapes[:, is_int, :3]
    return out


def import_fe_modes(
    structure: dict, geometry: dict | None = None, rigid_tolerance_hz: float = 0.05
) -> FEModes:
    """Free-free modes from an FE result file, as :func:`scripts.structure.free_free_modes`.

    Parameters
    ----------
    structure : dict
        The vehicle's ``structure:`` with ``source`` (``nastran_punch`` or ``neutral``),
        ``path`` and the keys of docs/fe_import.md (``grids``, ``units``,
        ``eigenvalues_f06``, ``generalized_mass``, ``internal_grids``, ``internal_springs``,
        ``x_offset_m``, ``rigid_modes``, ``degenerate_rtol``, ``classification_radius_m``).
    geometry : dict, optional
        The vehicle's ``geometry:``; the imported beam length must match its length within
        10 % (else the units are wrong).
    rigid_tolerance_hz : float
        Modes below it are rigid-body modes; their number must be ``rigid_modes`` (6).

    Returns
    -------
    FEModes
        Elastic modes in file order (frequency order), unit modal mass, plane-pure pairs,
        ids from the FE mode numbers.

    Raises
    ------
    ValueError
        One line naming the field, the value and the fix.
    """
    src = structure_source(structure)
    if src == "beam":
        raise ValueError("structure.source = 'beam': nothing to import; use free_free_modes")
    if structure.get("path") is None:
        raise ValueError(f"structure.path is missing: give the {src} file to import")
    if structure.get("thrust") is not None:
        raise ValueError(
            f"structure.thrust = {structure['thrust']!r}: thrust softening needs the stick "
            "model (source: beam); remove it, or include the preload in the FE run"
        )
    for key in ("sections", "lumped_masses", "payloads", "elements_per_metre"):
        if structure.get(key):
            raise ValueError(
                f"structure.{key} is given with source {src!r}: the imported file replaces the "
                "stick model; remove it or set source: beam"
            )
    if src == "nastran_punch":
        raw = _raw_nastran(structure)
        xyz = raw["node_xyz_m"]
    else:
        raw = read_neutral(resolve_path(structure["path"], "structure.path"))
        xyz = np.column_stack([raw["node_x_m"], np.zeros((raw["node_x_m"].size, 2))])
    x_off = float(structure.get("x_offset_m", 0.0) or 0.0)
    xyz = xyz + np.array([x_off, 0.0, 0.0])
    ids_b = np.asarray(raw["node_id"], dtype=int)

    # beam grids on the x axis, increasing x
    order = np.argsort(xyz[:, 0], kind="stable")
    xyz, ids_b = xyz[order], ids_b[order]
    shapes = raw["shapes"][:, order]
    x = xyz[:, 0]
    length = float(x[-1] - x[0]) if x.size else 0.0
    if x.size < 2 or length <= 0:
        raise ValueError(
            f"structure.path = {structure['path']!r}: {x.size} beam grids; a stick model needs "
            "at least 2 grids along x"
        )
    off = np.hypot(xyz[:, 1], xyz[:, 2])
    if np.any(off > _AXIS_TOL * length):
        k = int(np.argmax(off))
        raise ValueError(
            f"structure.internal_grids: grid {ids_b[k]} at (y, z) = ({xyz[k, 1]:g}, "
            f"{xyz[k, 2]:g}) m is off the x axis; list it in internal_grids or give a stick "
            "model along x"
        )
    dup = np.flatnonzero(np.diff(x) <= 1e-9 * length)
    if dup.size:
        a, b = ids_b[dup[0]], ids_b[dup[0] + 1]
        raise ValueError(
            f"structure.internal_grids: grids {a} and {b} coincide at x = {x[dup[0]]:g} m; "
            "list the one that is not a beam node (e.g. a payload) in internal_grids"
        )
    glen = geometry_length_m(geometry)
    if glen is not None and abs(length - glen) > LENGTH_TOLERANCE * glen:
        unit = (structure.get("units") or {}).get("length", "the file's")
        raise ValueError(
            f"structure.units.length = {unit!r}: the imported beam is {length:.6g} m long but the "
            f"geometry is {glen:g} m (ratio {length / glen:.4g}); give the length unit of the "
            "FE model (m, mm, in, ...)"
        )

    # rigid-body modes
    freq_all = np.asarray(raw["frequency_hz"], dtype=float)
    n_rigid_expected = int(structure.get("rigid_modes", N_RIGID))
    rigid = freq_all < rigid_tolerance_hz
    n_rigid = int(rigid.sum())
    if n_rigid != n_rigid_expected:
        lowest = ", ".join(f"{f:.4g}" for f in np.sort(freq_all)[: n_rigid_expected + 2])
        raise ValueError(
            f"structure.rigid_tolerance_hz = {rigid_tolerance_hz!r}: {n_rigid} imported modes "
            f"lie below it, expected rigid_modes = {n_rigid_expected} (lowest {lowest} Hz); "
            "adjust the tolerance, or set structure.rigid_modes to the number of rigid-body "
            "modes in the file (0 if it holds elastic modes only)"
        )
    if np.any(np.diff(freq_all) < -1e-9 * np.abs(freq_all[1:])):
        raise ValueError(
            f"structure.path = {structure['path']!r}: modes are not in increasing frequency; "
            "export them in eigenvalue order"
        )
    el = ~rigid
    mu = np.asarray(raw["modal_mass"], dtype=float)[el]
    if np.any(~np.isfinite(mu) | (mu <= 0)):
        raise ValueError(
            f"structure.path = {structure['path']!r}: non-positive generalized masses "
            f"{mu[mu <= 0][:3]}; give the generalized masses of the run (eigenvalues_f06 or "
            "generalized_mass)"
        )
    numbers = raw["mode_number"]
    if numbers is None:  # numbered as an FE code would, rigid modes first
        numbers = np.arange(freq_all.size) + 1 + (N_RIGID - n_rigid_expected)
    numbers = np.asarray(numbers, dtype=int)[el]
    freq = freq_all[el]
    n_modes, n_nodes = freq.size, x.size
    shapes = shapes[el] / np.sqrt(mu)[:, None, None]
    int_shapes = raw.get("internal_shapes")
    n_int = 0 if int_shapes is None else int_shapes.shape[1]
    if int_shapes is not None:
        int_shapes = int_shapes[el] / np.sqrt(mu)[:, None, None]

    # global vectors in the stick model's dof layout, lumped classification weights
    dm = {
        "beam": np.arange(6 * n_nodes).reshape(n_nodes, 6),
        "payload": 6 * n_nodes + np.arange(3 * n_int).reshape(n_int, 3),
    }
    n_dof = 6 * n_nodes + 3 * n_int
    phi = np.zeros((n_dof, n_modes))
    phi[dm["beam"].ravel()] = shapes.reshape(n_modes, -1).T
    if n_int:
        phi[dm["payload"].ravel()] = int_shapes.reshape(n_modes, -1).T
    node_mass = raw.get("node_mass_kg")
    if node_mass is not None:
        wt = np.asarray(node_mass, dtype=float)[order]
    else:
        wt = np.zeros(n_nodes)
        dx = np.diff(x)
        wt[:-1] += 0.5 * dx
        wt[1:] += 0.5 * dx
    r_cls = checked_number(
        "structure.classification_radius_m",
        structure.get("classification_radius_m", 1.0),
        "give a typical section radius in m",
    )
    w = np.zeros(n_dof)
    b = dm["beam"]
    w[b[:, :3].ravel()] = np.repeat(wt, 3)
    w[b[:, 3]] = wt * r_cls**2
    if n_int:
        w[dm["payload"].ravel()] = float(np.mean(wt))
    masks = group_masks(n_dof, dm)
    rtol = checked_number(
        "structure.degenerate_rtol",
        structure.get("degenerate_rtol", 1e-4),
        "give the relative frequency agreement of a degenerate pair, e.g. 1e-4",
    )
    fin = finish_modes(
        phi, (2 * np.pi * freq) ** 2, np.diag(w), masks, dm, orthonormalise=False, cluster_rtol=rtol
    )
    freq = fin["freq"]
    omega = 2 * np.pi * freq

    # external strain-energy fraction
    int_ids = raw.get("internal_id")
    se = raw.get("strain_energy_external_fraction")
    springs = structure.get("internal_springs") or []
    if se is not None:
        if springs:
            raise ValueError(
                "structure.internal_springs is given but the neutral file carries "
                "strain_energy_external_fraction; remove one of them"
            )
        se = np.asarray(se, dtype=float)[el]
    elif springs:
        where_id: dict[int, tuple[str, int]] = {int(g): ("beam", k) for k, g in enumerate(ids_b)}
        if int_ids is not None:
            where_id.update({int(g): ("internal", k) for k, g in enumerate(int_ids)})

        def trans(gid: Any, field: str) -> np.ndarray:
            try:
                kind, k = where_id[int(gid)]
            except (KeyError, TypeError, ValueError):
                raise ValueError(
                    f"{field} = {gid!r}: no such grid in the imported file; give a grid id of "
                    f"the model ({sorted(where_id)[:6]} ...)"
                ) from None
            return fin["shapes"][:, k, :3] if kind == "beam" else fin["payload_shapes"][:, k]

        e_int = np.zeros(n_modes)
        for i, sp in enumerate(springs):
            wsp = f"structure.internal_springs[{i}]"
            if not isinstance(sp, dict):
                raise ValueError(f"{wsp} = {sp!r}: give {{grid, to_grid, stiffness_N_m}}")
            k3 = sp.get("stiffness_N_m")
            k3 = [k3] * 3 if not isinstance(k3, (list, tuple)) else list(k3)
            if len(k3) != 3:
                raise ValueError(f"{wsp}.stiffness_N_m = {k3!r}: give one value or [kx, ky, kz]")
            kk = np.asarray(
                [
                    checked_number(
                        f"{wsp}.stiffness_N_m",
                        v,
                        "give the spring stiffness in N/m",
                        positive=False,
                    )
                    for v in k3
                ]
            )
            du = trans(sp.get("grid"), f"{wsp}.grid") - trans(sp.get("to_grid"), f"{wsp}.to_grid")
            e_int += np.sum(kk[None, :] * du**2, axis=1)
        ratio = e_int / omega**2
        if np.any(ratio > 1.0 + 1e-3):
            j = int(np.argmax(ratio))
            raise ValueError(
                f"structure.internal_springs: the springs would hold {100 * ratio[j]:.4g} % of the "
                f"strain energy of mode {numbers[j]} ({freq[j]:.4g} Hz); check stiffness_N_m (N/m) "
                "and structure.units"
            )
        se = 1.0 - np.minimum(ratio, 1.0)
    else:
        se = np.ones(n_modes)

    int_x = raw.get("internal_x_m")
    return FEModes(
        beam_x_m=x,
        frequency_hz=freq,
        omega_rad_s=omega,
        mode_id=mode_ids(numbers, fin["kind"], fin["plane"]),
        kind=fin["kind"],
        plane=fin["plane"],
        shapes=fin["shapes"],
        payload_shapes=fin["payload_shapes"],
        payload_x_m=np.zeros(0) if int_x is None else np.asarray(int_x, dtype=float) + x_off,
        modal_mass=np.ones(n_modes),
        strain_energy_external_fraction=se,
        kinetic_energy_fraction=fin["ke"],
        n_rigid=n_rigid,
        rigid_frequency_hz=freq_all[rigid],
    )


def check_against_geometry(structure: dict, geometry: dict | None) -> None:
    """Parse-time check of an imported model against the vehicle geometry (units, length)."""
    if structure_source(structure) != "beam":
        import_fe_modes(structure, geometry=geometry, rigid_tolerance_hz=_tol(structure))


def _tol(structure: dict) -> float:
    from scripts.structure_config import rigid_tolerance_of

    return rigid_tolerance_of(structure)


__all__ = [
    "LENGTH_UNITS",
    "MASS_UNITS",
    "PunchModes",
    "check_against_geometry",
    "import_fe_modes",
    "read_f06_eigenvalues",
    "read_grids",
    "read_neutral",
    "read_punch",
    "resolve_path",
    "source_files",
    "write_neutral",
    "write_punch",
]
