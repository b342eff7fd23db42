"""Regenerate the FE import files of tests/data (run from the repository root).

These are *not* Nastran runs: the eigenvectors come from this project's stick-model solver
(scripts.structure.structure, Hermite beams, consistent mass) of the model that the bulk data
describes, written in Nastran's real punch layout by scripts.structure.fe_import.write_punch and,
for the f06, in the layout of its REAL EIGENVALUES table. They exercise the readers on the real card
formats.

free_beam_5node.bdf / .pch / .f06
    Aluminium tube (R = 0.1 m, t = 5 mm, E = 70 GPa, nu = 0.3, rho = 2700 kg/m^3), 4 m, four
    CBAR elements along x (grids 1-5 at x = 0, 1, 2, 3, 4 m), free-free. The first 16 modes
    (6 rigid + 10 elastic), normalised as EIGRL NORM = MAX (largest component 1): the
    generalized masses are in the .f06 table. The degenerate pitch/yaw pairs are mixed by a
    30 degree rotation, as an eigensolver may return them.

free_beam_5node_local.bdf / .pch
    The same beam and modes as free_beam_5node, written in local coordinate systems: grid
    positions (CP) and displacement output systems (CD) in a rotated CORD2R (10), a CORD2C (20)
    defined in system 10 (a chained RID) and a CORD2S (30), as a Nastran model may have them.
    Local coordinates and displacement components are computed here by explicit formulas for
    these three systems (not by the reader's transformation code); the .f06 of free_beam_5node
    holds the generalized masses of both. Imported, both files must give the same modes.

vega_like_stick.bdf / .pch / _ese.f06
    The Vega-like stick model of config/vehicles/vega_like.yaml at 1 element per metre (grids
    1..n along x from the nose; the payload grid 1001 at x = 7.5 m on springs of 1.179e7 N/m to
    the beam grid there), NORM = MASS, modes up to 60 Hz. The _ese.f06 holds the element strain
    energies of the elastic modes (ESE = ALL): CBAR 1..n-1 and the payload's CELAS2 springs
    2001-2003 (x, y, z), from the element matrices of scripts.structure.beam_model.

shell_tube.bdf / .pch / .f06
    A stick with skin grids, as a Nastran user's model of a shell may carry them: an aluminium
    tube (R = 0.3 m, t = 4 mm, L = 3 m), twelve CBAR along x (beam grids 1-13 at x = 0, 0.25, ...,
    3 m) and at each beam grid a ring of 8 skin grids on the tube's surface (ids 100 k + 1 ..
    100 k + 8 for beam grid k, azimuth 0, 45, ... degrees from +y towards +z), each ring tied to
    its beam grid by an RBE2 (massless, rigid): the skin grids move as rigid cross-sections,
    d = u + theta x (p - p_node), and rotate with the node. Skin grids are given in a cylindrical
    CORD2C 100 (z along the basic x, theta = 0 along +y): CP 100 for all, CD 100 on odd rings
    and CD 0 on even ones (the r, theta, z components computed here by explicit formulas). The
    first 13 modes (6 rigid + 7 elastic: two bending pairs, two torsion, axial), NORM = MAX with the
    generalized masses in the .f06, the degenerate pairs mixed by 30 degrees.
    :func:`write_shell_tube_punch` also writes the same modes with an ovalling added on the skin
    of the torsion mode (``ovalling_m``; written by the tests, not shipped): not an eigenvector of
    the model, a field rigid cross-sections cannot represent.

vega_like_shell (not shipped: written by benchmarks/mapping_effect.py into a temporary folder)
    :func:`write_vega_shell`: the Vega-like stick of config/vehicles/vega_like.yaml (4 elements
    per metre, the payload grid 1001) with a ring of 16 skin grids on the aerodynamic surface
    at every second beam grid aft of the nose tip, tied by RBE2s as in shell_tube.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import scipy.linalg
import yaml

from scripts.structure.fe_import import write_punch
from scripts.structure.structure import assemble, build_beam_model

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

R, T, E, NU, RHO, L = 0.1, 0.005, 70e9, 0.3, 2700.0, 4.0
A = 2 * np.pi * R * T
I_AREA = np.pi * R**3 * T


def free_beam_structure() -> dict:
    return {
        "elements_per_metre": 1,
        "sections": [
            {
                "name": "tube",
                "x_start_m": 0.0,
                "x_end_m": L,
                "mass_kg": RHO * A * L,
                "EI_Nm2": E * I_AREA,
                "radius_m": R,
            }
        ],
    }


def _real(v: float) -> str:
    """A Nastran real in at most 8 characters (``1.5708-5`` is 1.5708e-5)."""
    best = None
    for p in range(7, 0, -1):
        s = f"{v:.{p}g}"
        if "e" in s:
            mant, ex = s.split("e")
            mant = mant if "." in mant else mant + "."
            s = f"{mant}{int(ex):+d}"
        elif "." not in s:
            s += "."
        if len(s) <= 8:
            best = s
            break
    assert best is not None, v
    return best


def _grid(gid: int, x: float) -> str:
    return f"{'GRID':<8}{gid:>8d}{'':>8}{_real(x):>8}{'0.':>8}{'0.':>8}"


def _modes(structure: dict):
    model = build_beam_model(structure)
    K, M, _, _, dm = assemble(model)
    lam, phi = scipy.linalg.eigh(K, M)
    return model, lam, phi, M, dm


def _grid_shapes(model, phi, dm) -> np.ndarray:
    """(n_modes, n_grids, 6): beam grids then payload grids (translations only)."""
    n = phi.shape[1]
    beam = phi[dm["beam"].ravel()].T.reshape(n, model.n_nodes, 6)
    pay = np.zeros((n, model.n_payloads, 6))
    pay[..., :3] = phi[dm["payload"].ravel()].T.reshape(n, model.n_payloads, 3)
    return np.concatenate([beam, pay], axis=1)


def _mix_degenerate_pairs(lam: np.ndarray, phi: np.ndarray, first: int = 6) -> None:
    """Mix each degenerate pair of elastic modes (from ``first`` on) by 30 degrees, in place:
    the arbitrary basis an FE code's eigensolver gives a pair of equal frequencies."""
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    j = first
    while j < lam.size - 1:
        if abs(lam[j + 1] - lam[j]) < 1e-8 * lam[j]:
            a, b = phi[:, j].copy(), phi[:, j + 1].copy()
            phi[:, j], phi[:, j + 1] = c * a + s * b, -s * a + c * b
            j += 2
        else:
            j += 1


def make_free_beam() -> None:
    model, lam, phi, M, dm = _modes(free_beam_structure())
    n = 16
    lam, phi = lam[:n].copy(), phi[:, :n].copy()
    lam[:6] = np.round(lam[:6], 6)  # rigid-body round-off, as printed by an FE code
    _mix_degenerate_pairs(lam, phi)
    # NORM = MAX: the largest component of each mode is 1
    big = phi[np.argmax(np.abs(phi), axis=0), np.arange(n)]
    phi /= big[None, :]
    gm = np.sum(phi * (M @ phi), axis=0)
    shapes = _grid_shapes(model, phi, dm)
    write_punch(HERE / "free_beam_5node.pch", np.arange(1, 6), shapes, lam, title="FREE BEAM")
    g = E / (2 * (1 + NU))
    bulk = [
        "$ 5-node free-free aluminium tube, four CBAR along x (units: m, kg, s, N)",
        "SOL 103",
        "CEND",
        "TITLE = FREE BEAM",
        "METHOD = 1",
        "DISPLACEMENT(PUNCH) = ALL",
        "BEGIN BULK",
        "PARAM   COUPMASS1",
        f"{'EIGRL':<8}{1:>8d}{'':>8}{'':>8}{n:>8d}{'':>8}{'':>8}{'':>8}{'MAX':>8}",
        *[_grid(i + 1, float(x)) for i, x in enumerate(model.node_x_m)],
        *[
            f"{'CBAR':<8}{e + 1:>8d}{1:>8d}{e + 1:>8d}{e + 2:>8d}{'0.':>8}{'0.':>8}{'1.':>8}"
            for e in range(4)
        ],
        f"{'PBAR':<8}{1:>8d}{1:>8d}{_real(A):>8}{_real(I_AREA):>8}{_real(I_AREA):>8}"
        f"{_real(2 * I_AREA):>8}",
        f"{'MAT1':<8}{1:>8d}{_real(E):>8}{_real(g):>8}{_real(NU):>8}{_real(RHO):>8}",
        "ENDDATA",
    ]
    (HERE / "free_beam_5node.bdf").write_text("\n".join(bulk) + "\n")
    rad = np.sqrt(np.abs(lam))
    rows = [
        "1    FREE BEAM                                                                PAGE     7",
        "0",
        "                                              R E A L   E I G E N V A L U E S",
        "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES"
        "            GENERALIZED         GENERALIZED",
        "    NO.       ORDER                                                         "
        "              MASS              STIFFNESS",
    ]
    for k in range(n):
        rows.append(
            f"{k + 1:>9d}{k + 1:>10d}{lam[k]:>20.6E}{rad[k]:>20.6E}{rad[k] / (2 * np.pi):>20.6E}"
            f"{gm[k]:>20.6E}{gm[k] * lam[k]:>20.6E}"
        )
    rows.append(
        "1    FREE BEAM                                                                PAGE     8"
    )
    (HERE / "free_beam_5node.f06").write_text("\n".join(rows) + "\n")


def _large(name: str, fields: list[str]) -> list[str]:
    """A large-field card: 4 fields of 16 columns a line, ``*`` continuations."""
    out = []
    for k in range(0, len(fields), 4):
        head = f"{name + '*':<8}" if k == 0 else f"{'*':<8}"
        out.append(head + "".join(f"{v:>16}" for v in fields[k : k + 4]))
    return out


# the local systems of free_beam_5node_local, in the basic system (explicit, for the formulas
# below): CORD2R 10 has e1 = +z, e2 = +x, e3 = +y, origin (0.5, 0, 0), so that
# basic = (0.5 + b, c, a) for local (a, b, c); CORD2C 20 (RID 10) has its origin at basic
# (0.5, -1, -0.5), e1 = +y, e2 = +z, e3 = +x; CORD2S 30 has its origin at (2, 0.3, -0.4),
# e1 = (1, 0, -1)/sqrt 2, e2 = +y, e3 = (1, 0, 1)/sqrt 2.
_S30_O = np.array([2.0, 0.3, -0.4])
_S30_E = np.array([[1.0, 0.0, -1.0], [0.0, np.sqrt(2.0), 0.0], [1.0, 0.0, 1.0]]) / np.sqrt(2.0)
LOCAL_CP = {1: 0, 2: 10, 3: 20, 4: 30, 5: 20}
LOCAL_CD = {1: 10, 2: 20, 3: 30, 4: 0, 5: 20}


def _local_position(cp: int, x: float) -> np.ndarray:
    """Coordinates in system ``cp`` of the basic point (x, 0, 0)."""
    if cp == 0:
        return np.array([x, 0.0, 0.0])
    if cp == 10:
        return np.array([0.0, x - 0.5, 0.0])
    if cp == 20:
        rel = np.array([x - 0.5, 1.0, 0.5])  # basic, from the origin
        l1, l2, l3 = rel[1], rel[2], rel[0]  # along e1 = y, e2 = z, e3 = x
        return np.array([np.hypot(l1, l2), np.degrees(np.arctan2(l2, l1)), l3])
    rel = np.array([x, 0.0, 0.0]) - _S30_O
    loc = _S30_E @ rel
    r = np.linalg.norm(loc)
    return np.array([r, np.degrees(np.arccos(loc[2] / r)), np.degrees(np.arctan2(loc[1], loc[0]))])


def _local_components(cd: int, x: float, v: np.ndarray) -> np.ndarray:
    """Components in system ``cd``, at the basic point (x, 0, 0), of the basic vector ``v``."""
    if cd == 0:
        return v
    if cd == 10:
        return np.array([v[2], v[0], v[1]])
    if cd == 20:
        th = np.arctan2(0.5, 1.0)  # the grids' theta in system 20 (all at y = z = 0)
        l1, l2, l3 = v[1], v[2], v[0]
        return np.array([l1 * np.cos(th) + l2 * np.sin(th), -l1 * np.sin(th) + l2 * np.cos(th), l3])
    loc = _S30_E @ v
    p = _S30_E @ (np.array([x, 0.0, 0.0]) - _S30_O)
    th = np.arccos(p[2] / np.linalg.norm(p))
    ph = np.arctan2(p[1], p[0])
    er = np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
    et = np.array([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), -np.sin(th)])
    ep = np.array([-np.sin(ph), np.cos(ph), 0.0])
    return np.array([loc @ er, loc @ et, loc @ ep])


def make_free_beam_local() -> None:
    """free_beam_5node in local systems (see the module docstring)."""
    from scripts.structure.nastran_files import read_punch

    basic = read_punch(HERE / "free_beam_5node.pch")
    x = np.arange(5.0)
    shapes = basic.shapes.copy()
    for g in range(5):
        cd = LOCAL_CD[g + 1]
        for m in range(shapes.shape[0]):
            shapes[m, g, :3] = _local_components(cd, x[g], basic.shapes[m, g, :3])
            shapes[m, g, 3:] = _local_components(cd, x[g], basic.shapes[m, g, 3:])
    write_punch(
        HERE / "free_beam_5node_local.pch",
        basic.grid_id,
        shapes,
        basic.eigenvalue,
        basic.mode_number,
        title="FREE BEAM, LOCAL SYSTEMS",
    )
    lines = [
        "$ free_beam_5node in local coordinate systems (units: m); written by",
        "$ tests/data/make_fe_files.py, not by Nastran. CP and CD in CORD2R 10, CORD2C 20",
        "$ (defined in system 10) and CORD2S 30.",
        "$ CORD2R 10 in small field: origin (0.5, 0, 0), z along +y, x along +z",
        f"{'CORD2R':<8}{10:>8d}{0:>8d}{'0.5':>8}{'0.':>8}{'0.':>8}{'0.5':>8}{'1.':>8}{'0.':>8}+C10",
        f"{'+C10':<8}{'0.5':>8}{'0.':>8}{'1.':>8}",
        "$ CORD2C 20 in free field, A B C in system 10 coordinates",
        "CORD2C,20,10,-0.5,0.,-1.,-0.5,1.,-1.,+C20",
        "+C20,-0.5,0.,0.",
        "$ CORD2S 30 in large field",
        *_large(
            "CORD2S",
            ["30", "0", "2.", "0.3", "-0.4", "3.", "0.3", "0.6", "3.", "0.3", "-1.4"],
        ),
    ]
    for g in range(5):
        cp = LOCAL_CP[g + 1]
        loc = _local_position(cp, x[g])
        lines += _large(
            "GRID", [str(g + 1), str(cp), *(f"{v:.9E}" for v in loc), str(LOCAL_CD[g + 1])]
        )
    (HERE / "free_beam_5node_local.bdf").write_text("\n".join(lines) + "\n")


def vega_structure() -> dict:
    s = copy.deepcopy(yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text()))
    st = s["structure"]
    st.pop("thrust", None)
    st["elements_per_metre"] = 1
    return st


def make_vega() -> None:
    model, lam, phi, M, dm = _modes(vega_structure())
    f = np.sqrt(np.abs(lam)) / (2 * np.pi)
    n = int(np.count_nonzero(f < 60.0))
    lam, phi = lam[:n].copy(), phi[:, :n]
    lam[:6] = np.round(lam[:6], 6)
    shapes = _grid_shapes(model, phi, dm)
    ids = np.r_[np.arange(1, model.n_nodes + 1), 1001 + np.arange(model.n_payloads)]
    write_punch(HERE / "vega_like_stick.pch", ids, shapes, lam, title="VEGA-LIKE STICK MODEL")
    lines = [
        "$ Grids of the Vega-like stick model (m, basic system, x from the nose).",
        "$ Beam grids 1..n on the x axis; grid 1001 is the payload (CONM2 1070 kg), tied by",
        "$ CELAS2 springs of 1.179e7 N/m in x, y, z to the beam grid at x = 7.5 m.",
        *[_grid(i + 1, float(x)) for i, x in enumerate(model.node_x_m)],
        *[_grid(1001 + p, float(x)) for p, x in enumerate(model.payload_x_m)],
    ]
    (HERE / "vega_like_stick.bdf").write_text("\n".join(lines) + "\n")
    write_ese_f06(HERE / "vega_like_stick_ese.f06", model, lam, phi, dm)


def element_strain_energies(model, phi, dm) -> tuple[np.ndarray, np.ndarray]:
    """0.5 phi^T K_e phi of every beam element (CBAR 1..n-1: bending in both planes, axial,
    torsion, the matrices of scripts.structure.beam_model) and of every payload spring (CELAS2
    2001-2003 for x, y, z of payload 1), per mode: (n_modes, n_elements), (n_modes, 3
    n_payloads)."""
    from scripts.structure.beam_model import BAR_K, PITCH_SIGN, hermite_matrices

    beam = dm["beam"]
    le_all = np.diff(model.node_x_m)
    bars = np.zeros((phi.shape[1], le_all.size))
    for e, le in enumerate(le_all):
        a, b = beam[e], beam[e + 1]
        kb, _ = hermite_matrices(le, model.element_EI_Nm2[e], 1.0)
        parts = [
            (np.array([a[1], a[5], b[1], b[5]]), kb),
            (np.array([a[2], a[4], b[2], b[4]]), kb * np.outer(PITCH_SIGN, PITCH_SIGN)),
            (np.array([a[0], b[0]]), model.element_EA_N[e] / le * BAR_K),
            (np.array([a[3], b[3]]), model.element_GJ_Nm2[e] / le * BAR_K),
        ]
        for dofs, k in parts:
            v = phi[dofs]
            bars[:, e] += 0.5 * np.einsum("im,ij,jm->m", v, k, v)
    springs = []
    for p in range(model.n_payloads):
        du = phi[dm["payload"][p]] - phi[beam[model.payload_node[p], :3]]  # (3, n_modes)
        k3 = np.array(
            [model.payload_axial_N_m[p], model.payload_lateral_N_m[p], model.payload_lateral_N_m[p]]
        )
        springs.append(0.5 * k3[:, None] * du**2)
    return bars, np.concatenate(springs).T


def write_ese_f06(path: Path, model, lam, phi, dm) -> None:
    """The ELEMENT STRAIN ENERGIES tables of a SOL 103 .f06 (ESE = ALL), one per mode and
    element type (BAR, ELAS2), in the layout scripts.structure.nastran_files.read_f06_strain_energy
    reads. Rigid-body modes (zero energy) are left out, as their percentages are undefined."""
    bars, springs = element_strain_energies(model, phi, dm)
    rows = []
    page = 20
    for m in range(6, lam.size):
        total = bars[m].sum() + springs[m].sum()
        for kind, ids, e in (
            ("BAR", np.arange(1, bars.shape[1] + 1), bars[m]),
            ("ELAS2", 2001 + np.arange(springs.shape[1]), springs[m]),
        ):
            page += 1
            rows += [
                f"1    VEGA-LIKE STICK MODEL{'':>52}PAGE {page:>5d}",
                "0",
                f"{'':>43}E L E M E N T   S T R A I N   E N E R G I E S",
                " ",
                f"    ELEMENT-TYPE = {kind:<12}* TOTAL ENERGY OF ALL ELEMENTS IN PROBLEM     ="
                f"{total:>14.6E}",
                f"    MODE{m + 1:>16d}   * TOTAL ENERGY OF ALL ELEMENTS IN SET      -1 ="
                f"{total:>14.6E}",
                " ",
                "       ELEMENT-ID   STRAIN-ENERGY  PERCENT OF TOTAL  STRAIN-ENERGY-DENSITY",
            ]
            rows += [
                f"{int(i):>17d}{v:>16.6E}{100 * v / total:>15.4f}{v:>20.6E}"
                for i, v in zip(ids, e, strict=True)
            ]
            rows.append(
                f"{'':>10}TYPE = {kind:<8}SUBTOTAL{e.sum():>16.6E}{100 * e.sum() / total:>15.4f}"
            )
    path.write_text("\n".join(rows) + "\n")


# --------------------------------------------------------------------------------------------
# stick models with skin grids (structure.surface_grids, docs/fe_import.md)
# --------------------------------------------------------------------------------------------

SHELL_L, SHELL_R, SHELL_T, SHELL_RING, SHELL_EPM, SHELL_MODES = 3.0, 0.3, 0.004, 8, 4, 13
SHELL_CORD = 100  # the CORD2C of the skin grids: z along basic x, theta = 0 along basic +y


def shell_tube_structure() -> dict:
    area, inertia = 2 * np.pi * SHELL_R * SHELL_T, np.pi * SHELL_R**3 * SHELL_T
    return {
        "elements_per_metre": SHELL_EPM,
        "sections": [
            {
                "name": "tube",
                "x_start_m": 0.0,
                "x_end_m": SHELL_L,
                "mass_kg": RHO * area * SHELL_L,
                "EI_Nm2": E * inertia,
                "radius_m": SHELL_R,
            }
        ],
    }


def skin_rings(x_nodes: np.ndarray, radius: np.ndarray, stations: np.ndarray, n_ring: int):
    """Rings of ``n_ring`` skin grids at the beam grids ``stations`` (indices), at the radii
    ``radius`` (one per station): ids ``100 (k + 1) + j + 1`` (k the beam grid's index), the
    beam grid each is tied to, basic positions (n, 3) and azimuths (rad, from +y to +z)."""
    az = 2 * np.pi * np.arange(n_ring) / n_ring
    k = np.repeat(np.asarray(stations), n_ring)
    phi = np.tile(az, len(stations))
    r = np.repeat(np.asarray(radius, dtype=float), n_ring)
    ids = 100 * (k + 1) + np.tile(np.arange(n_ring), len(stations)) + 1
    xyz = np.column_stack([x_nodes[k], r * np.cos(phi), r * np.sin(phi)])
    return ids, k, xyz, phi


def rigid_skin_shapes(beam: np.ndarray, node: np.ndarray, xyz: np.ndarray, x_nodes) -> np.ndarray:
    """(n_modes, n_skin, 6): the motion of skin grids tied by an RBE2 to beam grid ``node``:
    translation ``u + theta x (p - p_node)``, rotation ``theta`` (basic components)."""
    arm = xyz - np.column_stack([x_nodes[node], np.zeros((len(node), 2))])
    u, th = beam[:, node, :3], beam[:, node, 3:]
    out = np.empty((beam.shape[0], len(node), 6))
    out[..., :3] = u + np.cross(th, arm[None])
    out[..., 3:] = th
    return out


def cylindrical_components(v: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Basic vectors (..., n, 3) at azimuths ``phi`` (n,) in the components of CORD2C 100:
    (v_r, v_theta, v_z) = (vy cos + vz sin, -vy sin + vz cos, vx)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack(
        [v[..., 1] * c + v[..., 2] * s, -v[..., 1] * s + v[..., 2] * c, v[..., 0]], axis=-1
    )


def _eigen_f06(path: Path, title: str, lam: np.ndarray, gm: np.ndarray) -> None:
    """A REAL EIGENVALUES table of a .f06 (the layout read_f06_eigenvalues reads)."""
    rad = np.sqrt(np.abs(lam))
    rows = [
        f"1    {title:<71}PAGE     7",
        "0",
        "                                              R E A L   E I G E N V A L U E S",
        "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES"
        "            GENERALIZED         GENERALIZED",
        "    NO.       ORDER                                                         "
        "              MASS              STIFFNESS",
    ]
    for k in range(lam.size):
        rows.append(
            f"{k + 1:>9d}{k + 1:>10d}{lam[k]:>20.6E}{rad[k]:>20.6E}{rad[k] / (2 * np.pi):>20.6E}"
            f"{gm[k]:>20.6E}{gm[k] * lam[k]:>20.6E}"
        )
    path.write_text("\n".join(rows) + "\n")


def shell_tube_modes() -> dict:
    """The shell_tube modes as punched (NORM = MAX, pairs mixed by 30 degrees): ``lam``,
    ``beam`` (n_modes, 13, 6), ``skin`` (n_modes, 104, 6) in basic components, ``gm``,
    ``x_nodes``, the skin ``ids``, ``node``, ``xyz``, ``phi``, and ``torsion`` (the index
    of the torsion mode)."""
    model, lam, phi, M, dm = _modes(shell_tube_structure())
    n = SHELL_MODES
    lam, phi = lam[:n].copy(), phi[:, :n].copy()
    lam[:6] = np.round(lam[:6], 3)
    _mix_degenerate_pairs(lam, phi)
    x = model.node_x_m
    beam = phi[dm["beam"].ravel()].T.reshape(n, model.n_nodes, 6)
    ids, node, xyz, az = skin_rings(x, np.full(x.size, SHELL_R), np.arange(x.size), SHELL_RING)
    skin = rigid_skin_shapes(beam, node, xyz, x)
    # NORM = MAX over every punched component
    big = np.abs(np.concatenate([beam, skin], axis=1)).max(axis=(1, 2))
    beam, skin = beam / big[:, None, None], skin / big[:, None, None]
    gm = np.sum(phi * (M @ phi), axis=0) / big**2
    torsion = int(np.argmax(np.abs(beam[6:, :, 3]).max(axis=1) / np.abs(beam[6:]).max(axis=(1, 2))))
    return {
        "lam": lam,
        "beam": beam,
        "skin": skin,
        "gm": gm,
        "x_nodes": x,
        "ids": ids,
        "node": node,
        "xyz": xyz,
        "phi": az,
        "torsion": 6 + torsion,
    }


def ovalling_field(xyz: np.ndarray, phi: np.ndarray, amplitude_m: float) -> np.ndarray:
    """An inextensional n = 2 ovalling of the tube's skin, (n, 3) basic: radial
    ``A(x) cos 2 phi``, tangential ``-A(x) / 2 sin 2 phi``, ``A(x) = amplitude sin(pi x / L)``."""
    a = amplitude_m * np.sin(np.pi * xyz[:, 0] / SHELL_L)
    w, v = a * np.cos(2 * phi), -0.5 * a * np.sin(2 * phi)
    c, s = np.cos(phi), np.sin(phi)
    return np.column_stack([np.zeros_like(a), w * c - v * s, w * s + v * c])


def write_shell_tube_punch(path: Path, ovalling_m: float = 0.0) -> dict:
    """The shell_tube punch (skin grids in their CD: CORD2C 100 on odd rings, basic on even
    ones); with ``ovalling_m`` the torsion mode's skin also carries :func:`ovalling_field` of
    that amplitude (in the punch's NORM = MAX scale). Returns :func:`shell_tube_modes`."""
    m = shell_tube_modes()
    skin = m["skin"].copy()
    if ovalling_m:
        skin[m["torsion"], :, :3] += ovalling_field(m["xyz"], m["phi"], ovalling_m)
    out = skin.copy()
    odd = (m["node"] % 2) == 0  # rings of beam grids 1, 3, 5, ... (odd ids)
    for sl in (slice(0, 3), slice(3, 6)):
        out[:, odd, sl] = cylindrical_components(skin[:, odd, sl], m["phi"][odd])
    ids = np.r_[np.arange(1, m["x_nodes"].size + 1), m["ids"]]
    write_punch(
        path,
        ids,
        np.concatenate([m["beam"], out], axis=1),
        m["lam"],
        title="SHELL TUBE: STICK WITH SKIN GRIDS ON RBE2" + (", OVALLING" if ovalling_m else ""),
    )
    return m


def make_shell_tube() -> None:
    m = write_shell_tube_punch(HERE / "shell_tube.pch")
    x = m["x_nodes"]
    st = shell_tube_structure()["sections"][0]
    area, inertia = 2 * np.pi * SHELL_R * SHELL_T, np.pi * SHELL_R**3 * SHELL_T
    g = E / (2 * (1 + NU))
    lines = [
        "$ shell_tube: an aluminium tube (m, kg, s, N) as a stick of 12 CBAR with a ring of 8",
        "$ skin grids at every beam grid, tied to it by an RBE2. Written by",
        "$ tests/data/make_fe_files.py (not by Nastran): the eigenvectors are those of this",
        "$ project's stick-model solver, the skin grids' motion that of the RBE2s.",
        "SOL 103",
        "CEND",
        "TITLE = SHELL TUBE",
        "METHOD = 1",
        "DISPLACEMENT(PUNCH) = ALL",
        "BEGIN BULK",
        f"{'EIGRL':<8}{1:>8d}{'':>8}{'':>8}{SHELL_MODES:>8d}{'':>8}{'':>8}{'':>8}{'MAX':>8}",
        "$ CORD2C 100: origin 0, z axis along basic x, theta = 0 along basic y",
        f"{'CORD2C':<8}{SHELL_CORD:>8d}{0:>8d}{'0.':>8}{'0.':>8}{'0.':>8}{'1.':>8}{'0.':>8}"
        f"{'0.':>8}+C100",
        f"{'+C100':<8}{'0.':>8}{'1.':>8}{'0.':>8}",
        *[_grid(i + 1, float(v)) for i, v in enumerate(x)],
    ]
    for gid, k, ph in zip(m["ids"], m["node"], m["phi"], strict=True):
        cd = SHELL_CORD if k % 2 == 0 else 0
        lines.append(
            f"{'GRID':<8}{int(gid):>8d}{SHELL_CORD:>8d}{_real(SHELL_R):>8}"
            f"{_real(round(float(np.degrees(ph)), 6)):>8}{_real(float(x[k])):>8}{cd:>8d}"
        )
    lines += [
        f"{'CBAR':<8}{e + 1:>8d}{1:>8d}{e + 1:>8d}{e + 2:>8d}{'0.':>8}{'0.':>8}{'1.':>8}"
        for e in range(x.size - 1)
    ]
    for k in range(x.size):
        dep = [int(i) for i in m["ids"][m["node"] == k]]
        lines.append(
            f"{'RBE2':<8}{3001 + k:>8d}{k + 1:>8d}{123456:>8d}"
            + "".join(f"{d:>8d}" for d in dep[:5])
            + f"+R{k + 1}"
        )
        lines.append(f"{'+R' + str(k + 1):<8}" + "".join(f"{d:>8d}" for d in dep[5:]))
    lines += [
        f"{'PBAR':<8}{1:>8d}{1:>8d}{_real(area):>8}{_real(inertia):>8}{_real(inertia):>8}"
        f"{_real(2 * inertia):>8}",
        f"{'MAT1':<8}{1:>8d}{_real(E):>8}{_real(g):>8}{_real(NU):>8}{_real(RHO):>8}",
        "ENDDATA",
    ]
    assert st["x_end_m"] == SHELL_L
    (HERE / "shell_tube.bdf").write_text("\n".join(lines) + "\n")
    _eigen_f06(HERE / "shell_tube.f06", "SHELL TUBE", m["lam"], m["gm"])


def write_vega_shell(dest: Path, ring: int = 16, every: int = 2, max_hz: float = 40.0) -> dict:
    """The Vega-like stick (config/vehicles/vega_like.yaml, thrust left out) with a ring of
    ``ring`` skin grids on the aerodynamic surface at every ``every``-th beam grid aft of the
    nose tip, tied by RBE2s, NORM = MASS, modes up to ``max_hz``, written to ``dest``
    (vega_shell.pch / .bdf, all grids in basic). Returns the vehicle's ``structure:`` for it."""
    from scripts.mesh.surface_mesh import body_radius, parse_geometry

    vehicle = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    st = copy.deepcopy(vehicle["structure"])
    st.pop("thrust", None)
    model, lam, phi, M, dm = _modes(st)
    f = np.sqrt(np.abs(lam)) / (2 * np.pi)
    n = int(np.count_nonzero(f < max_hz))
    lam, phi = lam[:n].copy(), phi[:, :n]
    lam[:6] = np.round(lam[:6], 6)
    x = model.node_x_m
    stations = np.arange(every, x.size, every)
    radius = body_radius(parse_geometry(vehicle["geometry"]), x[stations])
    ids, node, xyz, _ = skin_rings(x, radius, stations, ring)
    ids = ids + 100000  # apart from the beam (1..) and payload (1001) grids
    shapes = _grid_shapes(model, phi, dm)
    skin = rigid_skin_shapes(shapes[:, : model.n_nodes], node, xyz, x)
    pay_ids = 1001 + np.arange(model.n_payloads)
    all_ids = np.r_[np.arange(1, model.n_nodes + 1), pay_ids, ids]
    dest = Path(dest)
    write_punch(
        dest / "vega_shell.pch",
        all_ids,
        np.concatenate([shapes, skin], axis=1),
        lam,
        title="VEGA-LIKE STICK WITH SKIN GRIDS",
    )
    pos = np.concatenate(
        [
            np.column_stack([x, np.zeros((x.size, 2))]),
            np.column_stack([model.payload_x_m, np.zeros((model.n_payloads, 2))]),
            xyz,
        ]
    )
    lines = ["$ Vega-like stick with skin grids (m, basic); make_fe_files.write_vega_shell"]
    for gid, p in zip(all_ids, pos, strict=True):
        lines += _large("GRID", [str(int(gid)), "0", *(f"{v:.9E}" for v in p), "0"])
    (dest / "vega_shell.bdf").write_text("\n".join(lines) + "\n")
    k_lat = float(model.payload_lateral_N_m[0])
    return {
        "source": "nastran_punch",
        "path": str(dest / "vega_shell.pch"),
        "grids": str(dest / "vega_shell.bdf"),
        "units": {"length": "m", "mass": "kg"},
        "generalized_mass": "mass",
        "internal_grids": [int(g) for g in pay_ids],
        "internal_springs": [
            {
                "grid": int(pay_ids[0]),
                "to_grid": int(model.payload_node[0]) + 1,
                "stiffness_N_m": [float(model.payload_axial_N_m[0]), k_lat, k_lat],
            }
        ],
        "surface_grids": [f"{int(ids.min())} THRU {int(ids.max())}"],
    }


if __name__ == "__main__":
    make_free_beam()
    make_free_beam_local()
    make_vega()
    make_shell_tube()
