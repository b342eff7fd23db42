"""Nastran files of an FE import (``structure.source: nastran_punch``,
:mod:`scripts.structure.fe_import`).

Nastran SOL 103 eigenvectors punched with ``DISPLACEMENT(PUNCH) = ALL`` (real format), the
grid positions from the ``GRID`` cards of the bulk data with their position (CP) and displacement
(CD) coordinate systems (``CORD2R/C/S``, chained through RID, :func:`read_bulk_grids`), and
optionally the generalized masses from the ``REAL EIGENVALUES`` table and the element strain
energies from the ``ELEMENT STRAIN ENERGIES`` tables of the ``.f06``.

pyNastran is not used: its last release (1.4.1) pins numpy < 2 and does not install with this
project's numpy, and it reads OP2/F06, not eigenvector punch files. The layouts read here are
the ones Nastran's output processor writes (NASTRAN-95 ``OFPPUN``; MSC and NX write the same
cards)::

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


def _bulk_cards(path: Path) -> list[tuple[str, list[str], int]]:
    """The cards of a bulk-data file as (NAME, data fields, line number of the first line).

    Small field (8-column fields 2-9 of each line), large field (``NAME*``: 16-column fields,
    4 a line, ``*`` continuation) and free field (comma separated, 8 data fields a line); a
    continuation is a line starting with ``+``, ``*``, ``,`` or a blank first field;
    ``$`` comments are skipped, columns 73-80 (continuation markers) ignored."""
    cards: list[tuple[str, list[str], int]] = []
    for lineno, raw in enumerate(path.read_text(encoding="latin-1").splitlines(), start=1):
        line = raw.split("$", 1)[0].rstrip()
        if not line.strip():
            continue
        first = line[:1]
        cont = first in "+*," or (first == " " and not line[:8].strip())
        if "," in line:
            tok = [t.strip() for t in line.split(",")]
            name, data = tok[0], (tok[1:9] + [""] * 8)[:8]
            if len(tok) > 10:  # one long free-field line: field 10 is a continuation marker
                data += (tok[10:18] + [""] * 8)[:8]
        elif line[:8].rstrip().endswith("*") or first == "*":
            name = line[:8].strip()
            data = [line[8 + 16 * k : 24 + 16 * k] for k in range(4)]
        else:
            name = line[:8].strip()
            data = [line[8 + 8 * k : 16 + 8 * k] for k in range(8)]
        if cont and cards:
            cards[-1][1].extend(data)
        elif not cont:
            cards.append((name.upper().rstrip("*"), data, lineno))
    return cards


def _int_field(text: str, where: str, what: str, default: int = 0) -> int:
    t = text.strip()
    if not t:
        return default
    try:
        return int(t)
    except ValueError:
        raise ValueError(f"{where}: {what} {t!r} is not an integer") from None


@dataclass
class CoordSystem:
    """A Nastran coordinate system resolved to the basic one: ``kind`` "R" (rectangular),
    "C" (cylindrical r, theta, z) or "S" (spherical r, theta from z, phi); ``origin`` and the
    rectangular axes ``axes`` (3x3, columns e1 e2 e3) in the basic system."""

    kind: str
    origin: np.ndarray
    axes: np.ndarray

    def _rectangular(self, coords: np.ndarray) -> np.ndarray:
        c = np.asarray(coords, dtype=float).reshape(-1, 3)
        if self.kind == "R":
            return c
        if self.kind == "C":
            th = np.deg2rad(c[:, 1])
            return np.column_stack([c[:, 0] * np.cos(th), c[:, 0] * np.sin(th), c[:, 2]])
        th, ph = np.deg2rad(c[:, 1]), np.deg2rad(c[:, 2])
        return c[:, :1] * np.column_stack(
            [np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)]
        )

    def to_basic(self, coords: np.ndarray) -> np.ndarray:
        """Points given in this system's coordinates, (n, 3), in the basic system."""
        return self.origin + self._rectangular(coords) @ self.axes.T

    def component_axes(self, xyz_basic: np.ndarray) -> np.ndarray:
        """(n, 3, 3): at each basic point, the unit vectors (columns) along which a vector's
        components are given in this system (a grid's CD: e.g. r, theta, z for "C")."""
        p = (np.asarray(xyz_basic, dtype=float).reshape(-1, 3) - self.origin) @ self.axes
        n = p.shape[0]
        if self.kind == "R":
            return np.broadcast_to(self.axes, (n, 3, 3)).copy()
        ph = np.arctan2(p[:, 1], p[:, 0])  # azimuth (theta of "C", phi of "S")
        cp, sp = np.cos(ph), np.sin(ph)
        z, o = np.zeros(n), np.ones(n)
        if self.kind == "C":
            local = np.stack(
                [np.stack([cp, sp, z], -1), np.stack([-sp, cp, z], -1), np.stack([z, z, o], -1)],
                axis=-1,
            )
        else:
            th = np.arctan2(np.hypot(p[:, 0], p[:, 1]), p[:, 2])
            ct, st = np.cos(th), np.sin(th)
            local = np.stack(
                [
                    np.stack([st * cp, st * sp, ct], -1),
                    np.stack([ct * cp, ct * sp, -st], -1),
                    np.stack([-sp, cp, z], -1),
                ],
                axis=-1,
            )
        return self.axes @ local


BASIC = CoordSystem("R", np.zeros(3), np.eye(3))


def read_coord_systems(path: str | Path) -> dict[int, CoordSystem]:
    """``CORD2R``, ``CORD2C`` and ``CORD2S`` cards of a bulk-data file, resolved to the basic
    system through their reference systems (RID, chained to any depth); 0 is the basic system.

    Raises
    ------
    ValueError
        A ``CORD1*`` card (defined by grid points: not read), a reference to an undefined
        system, a cycle of references, or three points that do not define axes.
    """
    path = Path(path)
    raw: dict[int, tuple[str, int, np.ndarray, str]] = {}
    for name, f, lineno in _bulk_cards(path):
        where = f"{path.name} line {lineno}"
        if name in ("CORD1R", "CORD1C", "CORD1S"):
            raise ValueError(
                f"{where}: {name} (a system defined by grid points) is not read; give it as "
                f"CORD2{name[-1]} (origin, z-axis and xz-plane points)"
            )
        if name not in ("CORD2R", "CORD2C", "CORD2S"):
            continue
        cid = _int_field(f[0], where, f"{name} CID")
        rid = _int_field(f[1], where, f"{name} RID")
        vals = np.array([_nastran_real(v, where) for v in (f[2:11] + [""] * 9)[:9]])
        if cid <= 0:
            raise ValueError(f"{where}: {name} CID = {cid}; give a positive system id")
        raw[cid] = (name[-1], rid, vals.reshape(3, 3), where)
    out: dict[int, CoordSystem] = {0: BASIC}

    def resolve(cid: int, chain: tuple[int, ...]) -> CoordSystem:
        if cid in out:
            return out[cid]
        if cid in chain:
            raise ValueError(
                f"{path.name}: coordinate systems {list(chain)} refer to each other in a "
                "cycle (RID); make one of them refer to the basic system"
            )
        kind, rid, abc, where = raw[cid]
        if rid not in raw and rid != 0:
            raise ValueError(
                f"{where}: CORD2{kind} {cid} has RID = {rid}, which is not defined in "
                f"{path.name}; add that CORD2R/C/S card"
            )
        ref = resolve(rid, (*chain, cid))
        a, b, c = ref.to_basic(abc)
        e3 = b - a
        e1 = c - a
        e2 = np.cross(e3, e1)
        if np.linalg.norm(e3) == 0 or np.linalg.norm(e2) <= 1e-12 * np.linalg.norm(e3) * max(
            np.linalg.norm(e1), 1e-300
        ):
            raise ValueError(
                f"{where}: CORD2{kind} {cid}: points A, B, C are coincident or collinear; give "
                "the origin A, a point B on the z axis and a point C in the xz plane"
            )
        e3 = e3 / np.linalg.norm(e3)
        e2 = e2 / np.linalg.norm(e2)
        out[cid] = CoordSystem(kind, a, np.column_stack([np.cross(e2, e3), e2, e3]))
        return out[cid]

    for cid in raw:
        resolve(cid, ())
    return out


@dataclass
class BulkGrids:
    """The ``GRID`` cards of a bulk-data file resolved to the basic system: ``xyz`` {id: (x, y,
    z) basic}, ``cd`` {id: displacement system id}, ``systems`` {id: CoordSystem}."""

    xyz: dict[int, np.ndarray]
    cd: dict[int, int]
    systems: dict[int, CoordSystem]

    def displacements_to_basic(self, grid_ids: np.ndarray, shapes: np.ndarray) -> np.ndarray:
        """(n_modes, n_grids, 6) T1 T2 T3 R1 R2 R3 in each grid's CD system (as Nastran
        prints them) -> the same in the basic system (translations and rotations alike)."""
        out = np.array(shapes, dtype=float, copy=True)
        ids = [int(g) for g in grid_ids]
        for cd in sorted({self.cd[g] for g in ids} - {0}):
            k = np.flatnonzero([self.cd[g] == cd for g in ids])
            axes = self.systems[cd].component_axes(np.stack([self.xyz[ids[j]] for j in k]))
            for sl in (slice(0, 3), slice(3, 6)):
                out[:, k, sl] = np.einsum("gij,mgj->mgi", axes, out[:, k, sl])
        return out


def read_bulk_grids(path: str | Path) -> BulkGrids:
    """``GRID`` cards (ID CP X1 X2 X3 CD) with their coordinate systems (CORD2R/C/S, chained
    through RID) resolved: positions in the basic system and each grid's CD.

    ``INCLUDE`` is not followed (give the file holding the grids and the systems).

    Raises
    ------
    ValueError
        A CP or CD system not defined in the file, no grid at all, a bad number.
    """
    path = Path(path)
    systems = read_coord_systems(path)
    xyz: dict[int, np.ndarray] = {}
    cds: dict[int, int] = {}
    for name, f, lineno in _bulk_cards(path):
        if name != "GRID":
            continue
        where = f"{path.name} line {lineno}"
        try:
            gid = int(f[0])
        except ValueError:
            raise ValueError(f"{where}: GRID id {f[0].strip()!r} is not an integer") from None
        cp = _int_field(f[1], where, f"GRID {gid} CP")
        cd = _int_field(f[5], where, f"GRID {gid} CD")
        for field_name, cid in (("CP", cp), ("CD", cd)):
            if cid not in systems:
                raise ValueError(
                    f"{where}: GRID {gid} has {field_name} = {cid}, a coordinate system not "
                    f"defined in {path.name}; add its CORD2R/C/S card (or give the file with it)"
                )
        local = np.array([_nastran_real(f[k], where) for k in (2, 3, 4)])
        xyz[gid] = systems[cp].to_basic(local)[0]
        cds[gid] = cd
    if not xyz:
        raise ValueError(f"{path.name}: no GRID card found; give the bulk-data file with the grids")
    return BulkGrids(xyz, cds, systems)


def read_grids(path: str | Path) -> dict[int, np.ndarray]:
    """``GRID`` cards of a Nastran bulk-data file: {id: (x, y, z)} in the basic system, each
    grid's CP resolved through the CORD2R/C/S cards of the file (:func:`read_bulk_grids`)."""
    return read_bulk_grids(path).xyz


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


_ESE_HEAD = "E L E M E N T   S T R A I N   E N E R G I E S"


def read_f06_strain_energy(path: str | Path) -> dict[int, tuple[float, dict[int, float]]]:
    """{MODE: (total strain energy, {element id: strain energy})} from the
    ``E L E M E N T   S T R A I N   E N E R G I E S`` tables of a Nastran ``.f06`` (case
    control ``ESE = ALL`` in a SOL 103 run), one table per mode and element type::

        ELEMENT-TYPE = BAR        * TOTAL ENERGY OF ALL ELEMENTS IN PROBLEM     =   1.234E+03
        MODE               7      * TOTAL ENERGY OF ALL ELEMENTS IN SET      -1 =   1.234E+03

           ELEMENT-ID   STRAIN-ENERGY  PERCENT OF TOTAL  STRAIN-ENERGY-DENSITY
                   12   2.291087E+02        18.5579            2.291087E+00

    The total is the problem's (all element types); without it, the sum of the rows read.
    ``TYPE = ... SUBTOTAL`` lines and page headers are skipped.

    Raises
    ------
    ValueError
        No table, or a table without its ``MODE`` number (e.g. a static subcase).
    """
    path = Path(path)
    out: dict[int, tuple[float, dict[int, float]]] = {}
    totals: dict[int, float] = {}
    mode: int | None = None
    pending_total: float | None = None
    inside = False
    for lineno, line in enumerate(path.read_text(encoding="latin-1").splitlines(), start=1):
        if _ESE_HEAD in line:
            inside, mode, pending_total = True, None, None
            continue
        if not inside:
            continue
        up = line.upper()
        m = re.search(r"TOTAL ENERGY OF ALL ELEMENTS IN PROBLEM\s*=\s*(\S+)", up)
        mm = re.match(r"\s*MODE\s+(\d+)", up)
        if mm:
            mode = int(mm.group(1))
            out.setdefault(mode, (0.0, {}))
            if pending_total is not None:
                totals[mode] = pending_total
        if m:
            pending_total = _float(m.group(1), f"{path.name} line {lineno}")
            if mode is not None:
                totals[mode] = pending_total
            continue
        tok = line.split()
        if not tok or mm or "ELEMENT-ID" in up or up.strip().startswith("TYPE ="):
            continue
        if len(tok) == 4 and tok[0].isdigit():
            if mode is None:
                raise ValueError(
                    f"{path.name} line {lineno}: a strain-energy table without its MODE number; "
                    "give the .f06 of a SOL 103 run with ESE = ALL"
                )
            out[mode][1][int(tok[0])] = _float(tok[1], f"{path.name} line {lineno}")
            continue
        inside = False  # the table ended (page header or another output)
        pending_total = None
    if not out:
        raise ValueError(
            f"{path.name}: no ELEMENT STRAIN ENERGIES table; give the .f06 of the SOL 103 run "
            "with ESE = ALL in its case control, or remove structure.strain_energy_f06"
        )
    return {k: (totals.get(k, float(sum(e.values()))), e) for k, (_, e) in sorted(out.items())}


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
