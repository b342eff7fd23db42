"""Nastran files of an FE import (``structure.source: nastran_punch``, :mod:`scripts.fe_import`).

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
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

_FIX_PUNCH = "punch the eigenvectors with DISPLACEMENT(PUNCH) = ALL (real, SORT1)"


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
    reader = _PunchReader(path.name)
    with open(path, encoding="latin-1") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.rstrip("\n\r")[:72]
            if not line.strip():
                continue
            if line.startswith("$"):
                reader.header(line, lineno)
            elif reader.current is None:
                continue  # outside an eigenvector block
            elif line.startswith("-CONT-"):
                reader.rotations(line, lineno)
            else:
                reader.translations(line, lineno)
    reader.close_pending()
    return _punch_modes(path.name, reader.modes, reader.subcases)


class _PunchReader:
    """What :func:`read_punch` has read so far: the modes (number, eigenvalue, {grid: T1..R3}),
    the result block it is in, the grid waiting for its ``-CONT-`` line, the subcases."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.modes: list[tuple[int, float, dict[int, np.ndarray]]] = []
        self.block: str | None = None
        self.current: dict[int, np.ndarray] | None = None  # the mode being read, if any
        self.pending: tuple[int, int, list[float]] | None = None  # (line no, grid, T1..T3)
        self.subcases: set[str] = set()

    def close_pending(self) -> None:
        """A grid line must be followed by its ``-CONT-`` line."""
        if self.pending is not None:
            ln, gid, _ = self.pending
            mode = self.modes[-1][0] if self.modes else "?"
            raise ValueError(
                f"{self.name} line {ln}: grid {gid} of mode {mode} has no -CONT- line with "
                f"its rotations R1 R2 R3 (missing dofs); {_FIX_PUNCH}"
            )

    def header(self, line: str, lineno: int) -> None:
        """A ``$`` line: a mode's eigenvalue, a result block, a subcase, or a title."""
        self.close_pending()
        head = line[1:].strip().upper()
        if head.startswith("EIGENVALUE"):
            self._eigenvalue(line, head, lineno)
        elif head.startswith(("COMPLEX", "REAL-IMAGINARY", "MAGNITUDE-PHASE")):
            if self.block in ("EIGENVECTOR", "DISPLACEMENTS"):
                raise ValueError(
                    f"{self.name} line {lineno}: {head} eigenvectors; import real "
                    "modes (SOL 103) only"
                )
        elif head.startswith("SUBCASE ID"):
            self.subcases.add(head.split("=", 1)[1].strip())
        elif head.startswith("EIGENVECTOR") or head.startswith("DISPLACEMENTS"):
            self.block = "EIGENVECTOR" if head.startswith("EIGENVECTOR") else "DISPLACEMENTS"
            self.current = None
        elif head.startswith(("TITLE", "SUBTITLE", "LABEL", "REAL OUTPUT")):
            pass
        else:
            self.block = head  # another result block: skipped up to the next header
            self.current = None

    def _eigenvalue(self, line: str, head: str, lineno: int) -> None:
        """``$EIGENVALUE = <value>  MODE = <n>``: a new mode, if in an eigenvector block."""
        if "(" in head:
            raise ValueError(
                f"{self.name} line {lineno}: complex eigenvalue; import real modes (SOL 103) only"
            )
        m = re.match(r"EIGENVALUE\s*=\s*(\S+)\s+MODE\s*=\s*(\d+)", head)
        if not m:
            raise ValueError(
                f"{self.name} line {lineno}: {line.strip()!r} is not "
                "'$EIGENVALUE = <value>  MODE = <n>'"
            )
        self.current = {}
        self.modes.append(
            (int(m.group(2)), _float(m.group(1), f"{self.name} line {lineno}"), self.current)
        )
        if self.block not in ("EIGENVECTOR", "DISPLACEMENTS"):
            self.current = None  # an eigenvalue header of another result block
            self.modes.pop()

    def translations(self, line: str, lineno: int) -> None:
        """A grid line: id, point type and T1 T2 T3 (a scalar point is skipped)."""
        where = f"{self.name} line {lineno}"
        self.close_pending()
        try:
            gid = int(line[0:10])
        except ValueError:
            raise ValueError(
                f"{where}: {line.strip()!r} is not a grid line (id in columns 1-10); {_FIX_PUNCH}"
            ) from None
        kind = line[17:18].strip() or line[10:18].strip()
        if kind == "S":
            return  # scalar point: not a beam dof
        if kind != "G":
            raise ValueError(
                f"{where}: point type {kind!r} of grid {gid} (column 18) is not G; {_FIX_PUNCH}"
            )
        self.pending = (lineno, gid, [_float(line[c : c + 18], where) for c in (18, 36, 54)])

    def rotations(self, line: str, lineno: int) -> None:
        """A ``-CONT-`` line: R1 R2 R3 of the pending grid, which joins the current mode."""
        if self.pending is None:
            return  # continuation of a skipped scalar point
        where = f"{self.name} line {lineno}"
        _, gid, t = self.pending
        r = [_float(line[c : c + 18], where) for c in (18, 36, 54)]
        if gid in self.current:
            raise ValueError(
                f"{where}: grid {gid} appears twice in mode {self.modes[-1][0]}; punch one "
                "subcase of real eigenvectors"
            )
        self.current[gid] = np.asarray(t + r)
        self.pending = None


def _punch_modes(
    name: str, modes: list[tuple[int, float, dict[int, np.ndarray]]], subcases: set[str]
) -> PunchModes:
    """The modes read, checked: one subcase, at least one mode, the same grids in every mode,
    distinct mode numbers."""
    if len(subcases) > 1:
        raise ValueError(
            f"{name}: {len(subcases)} subcases ({sorted(subcases)}); punch the eigenvectors "
            "of one SOL 103 subcase"
        )
    if not modes:
        raise ValueError(
            f"{name}: no $EIGENVECTOR block with $EIGENVALUE headers found; {_FIX_PUNCH}"
        )
    grid_ids = list(modes[0][2])
    ref = set(grid_ids)
    for number, _, vec in modes:
        got = set(vec)
        if got != ref:
            missing = sorted(ref - got)[:5]
            extra = sorted(got - ref)[:5]
            raise ValueError(
                f"{name}: mode {number} lacks grids {missing} / has extra grids {extra} "
                f"against mode {modes[0][0]} (missing dofs); {_FIX_PUNCH}"
            )
    numbers = np.asarray([m[0] for m in modes], dtype=int)
    if np.unique(numbers).size != numbers.size:
        raise ValueError(f"{name}: repeated MODE numbers; punch one subcase")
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
