"""A stand-in for SU2 8.x's ``pysu2`` module, for the adapter's tests where SU2 is absent.

It mimics the documented API and quirks of ``su2-reference/README.md`` and of SU2's own
sources (``CDriverBase.hpp``, ``CSinglezoneDriver.cpp``, ``CConfig.cpp``), never SU2 itself:
``CSinglezoneDriver(cfg, 1, comm)`` takes ``comm=0`` (a serial build; ``MPI_BUILD`` True: an
``MPI.Comm``-like object) and raises TypeError otherwise; a configuration option SU2 does not know
is an error (``KNOWN_OPTIONS``: the options of the configurations that ran, plus
``RESTART_STEADY_STATE`` of ``CConfig.cpp``). ``GetTimeIter()`` is the driver's ``TimeIter``: 0
from the constructor, then what ``Preprocess(it)`` was given (SU2's source); with
``TIME_ITER_MODE = "readme"`` it stays at ``RESTART_ITER`` (what the README saw). Either way the
adapter must count steps itself; ``Preprocess(it)`` rejects an iteration that does not advance and
a restart whose first step is not ``RESTART_ITER`` (SU2's ``StartSolver``).
``MarkerInitialCoordinates`` needs ``DEFORM_MESH= YES``; a restart (``RESTART_SOL= YES``) needs
``<SOLUTION_FILENAME>_<RESTART_ITER-2>.dat`` and ``<RESTART_ITER-1>``; marker indices are
``unsigned short`` (a negative one is an OverflowError, as SWIG raises);
``SetMarkerCustomDisplacement`` takes ``nDim`` values; the wall marker carries a few halo vertices
(``GetNodeDomain`` False, garbage pressure) as in an MPI partition; ``EMPTY_WALL`` True: this
rank's partition holds no wall vertex (the marker is not listed). ``DEFORM_MIN_VOLUME``,
``RMS_DENSITY`` and ``CUR_TIME`` are history outputs, set by ``Monitor``, which stops at
``TIME_ITER`` or when ``CUR_TIME`` (time since the start of this run) reaches ``MAX_TIME``.

The "flow" is an analytic pressure law on the wall vertices,

    Cp = cp0(x0) + A (d . e_r) + B (v . e_r),   cp0 = 0.1 cos(x0) + 0.02 z0,

with d the vertex displacement, v its backward-difference velocity and e_r the radial unit
vector, so the tests know the exact answer. ``FAULT`` injects faults: ``"nan"``, ``"grow"``,
``"stall"`` (residual floor above the criterion), ``"invert"`` (negative DEFORM_MIN_VOLUME).
Files are written in SU2's CSV layout (quoted, padded header).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfd_adapters.su2_mesh import read_su2

A_DISP = 0.5
B_VEL = 0.01
N_HALO = 3
FAULT: str | None = None
DRIVERS: list = []
TIME_ITER_MODE = "source"  # or "readme"
MPI_BUILD = False
EMPTY_WALL = False

#: options SU2 8.1 accepted: those of su2-reference/steady.cfg and unsteady.cfg, plus
#: RESTART_STEADY_STATE (CConfig.cpp: addBoolOption("RESTART_STEADY_STATE", SteadyRestart, false))
KNOWN_OPTIONS = frozenset(
    """
SOLVER MATH_PROBLEM RESTART_SOL MACH_NUMBER AOA SIDESLIP_ANGLE FREESTREAM_OPTION
FREESTREAM_PRESSURE FREESTREAM_TEMPERATURE GAMMA_VALUE GAS_CONSTANT REF_DIMENSIONALIZATION
REF_ORIGIN_MOMENT_X REF_ORIGIN_MOMENT_Y REF_ORIGIN_MOMENT_Z REF_LENGTH REF_AREA MARKER_EULER
MARKER_FAR MARKER_PLOTTING MARKER_MONITORING NUM_METHOD_GRAD CONV_NUM_METHOD_FLOW JST_SENSOR_COEFF
TIME_DISCRE_FLOW CFL_NUMBER CFL_ADAPT LINEAR_SOLVER LINEAR_SOLVER_PREC LINEAR_SOLVER_ERROR
LINEAR_SOLVER_ITER MGLEVEL MGCYCLE ITER CONV_FIELD CONV_RESIDUAL_MINVAL CONV_STARTITER
SCREEN_OUTPUT HISTORY_OUTPUT MESH_FILENAME MESH_FORMAT TABULAR_FORMAT CONV_FILENAME
RESTART_FILENAME VOLUME_FILENAME SURFACE_FILENAME OUTPUT_FILES OUTPUT_WRT_FREQ TIME_DOMAIN
TIME_MARCHING TIME_STEP MAX_TIME TIME_ITER INNER_ITER RESTART_ITER DEFORM_MESH MARKER_DEFORM_MESH
DEFORM_STIFFNESS_TYPE DEFORM_LINEAR_SOLVER DEFORM_LINEAR_SOLVER_PREC DEFORM_LINEAR_SOLVER_ITER
DEFORM_LINEAR_SOLVER_ERROR SOLUTION_FILENAME RESTART_STEADY_STATE
""".split()
)


def cp0(xyz: np.ndarray) -> np.ndarray:
    return 0.1 * np.cos(xyz[:, 0]) + 0.02 * xyz[:, 2]


def _radial(xyz: np.ndarray) -> np.ndarray:
    r = np.hypot(xyz[:, 1], xyz[:, 2])
    out = np.zeros_like(xyz)
    ok = r > 1e-12
    out[ok, 1] = xyz[ok, 1] / r[ok]
    out[ok, 2] = xyz[ok, 2] / r[ok]
    return out


def _cfg(path: str) -> dict[str, str]:
    out = {}
    for ln in Path(path).read_text().splitlines():
        ln = ln.split("%", 1)[0].strip()
        if ln:
            k, _, v = ln.partition("=")
            out[k.strip()] = v.strip()
    return out


def _names(v: str) -> list[str]:
    return [x.strip() for x in v.strip("() ").split(",") if x.strip()]


def _csv(path: str, names: list[str], rows: np.ndarray) -> None:
    head = ",".join(f'"{n}"' for n in names)
    body = "\n".join(", ".join(f"{v:.15e}" for v in r) for r in np.atleast_2d(rows))
    Path(path).write_text(head + "\n" + body + "\n")


class _View:
    """CPyWrapperMatrixView: ``Get(i)`` a row tuple, ``Get(i, j)`` a value."""

    def __init__(self, data: np.ndarray):
        self._d = data

    def Get(self, i, j=None):  # noqa: N802 - SU2's name
        return tuple(float(v) for v in self._d[i]) if j is None else float(self._d[i, j])


def _is_comm(comm) -> bool:
    return all(hasattr(comm, a) for a in ("Get_rank", "Get_size", "allreduce"))


class CSinglezoneDriver:
    def __init__(self, cfg: str, n_zone: int, comm):
        serial_ok = isinstance(comm, int) and not isinstance(comm, bool) and comm == 0
        if serial_ok == MPI_BUILD or (MPI_BUILD and not _is_comm(comm)):
            raise TypeError("in method 'new_CSinglezoneDriver', argument 3 of type 'MPI_Comm'")
        if n_zone != 1:
            raise RuntimeError("nZone must be 1")
        self.c = _cfg(cfg)
        unknown = sorted(set(self.c) - KNOWN_OPTIONS)
        if unknown:
            raise RuntimeError(f"Unrecognized option(s) in the config file: {unknown}")
        mesh = read_su2(self.c["MESH_FILENAME"])
        self.wall, self.far = _names(self.c["MARKER_EULER"])[0], _names(self.c["MARKER_FAR"])[0]
        for name in mesh.markers:
            if name not in (self.wall, self.far):
                raise RuntimeError(f"Marker {name} has no boundary condition")
        if self.wall not in mesh.markers:
            raise RuntimeError(f"marker {self.wall} not in mesh")
        # a partition without wall vertices does not list the wall marker
        self.markers = {self.far: 0} if EMPTY_WALL else {self.wall: 0, self.far: 1}
        self.n_far = mesh.marker_nodes(self.far).size
        nodes = mesh.marker_nodes(self.wall)[: 0 if EMPTY_WALL else None]
        n_halo = 0 if EMPTY_WALL else N_HALO
        n_pts = mesh.points.shape[0]
        # halo copies: extra local points whose global index repeats an owned point
        self.point = np.concatenate([nodes, n_pts + np.arange(n_halo)])
        self.gid = np.concatenate([nodes, nodes[:n_halo]])
        self.domain = np.r_[np.ones(nodes.size, bool), np.zeros(n_halo, bool)]
        self.x0 = mesh.points[np.r_[nodes, nodes[:n_halo]].astype(np.int64)]
        self.n = self.x0.shape[0]
        self.ndim = mesh.ndime
        self.unsteady = self.c.get("TIME_DOMAIN", "NO") == "YES"
        restart = self.c.get("RESTART_SOL", "NO") == "YES"
        self.restart_iter = int(self.c.get("RESTART_ITER", 0)) if self.unsteady and restart else 0
        self.time_iter = 0  # CSinglezoneDriver's constructor: TimeIter = 0
        self.comm_calls = 0
        if self.unsteady:
            stem = self.c.get("SOLUTION_FILENAME", "solution.dat").removesuffix(".dat")
            levels = 2 if self.c["TIME_MARCHING"] == "DUAL_TIME_STEPPING-2ND_ORDER" else 1
            for lvl in range(self.restart_iter - levels, self.restart_iter) if restart else ():
                if lvl < 0:
                    raise RuntimeError(f"RESTART_ITER= {self.restart_iter}: no time level {lvl}")
                if not Path(f"{stem}_{lvl:05d}.dat").is_file():
                    raise RuntimeError(f"restart file {stem}_{lvl:05d}.dat not found")
            self.dt = float(self.c["TIME_STEP"])
        fs_p = float(self.c["FREESTREAM_PRESSURE"])
        t, g, r = (
            float(self.c[k]) for k in ("FREESTREAM_TEMPERATURE", "GAMMA_VALUE", "GAS_CONSTANT")
        )
        v = float(self.c["MACH_NUMBER"]) * np.sqrt(g * r * t)
        self.p_inf, self.q_inf = fs_p, 0.5 * fs_p / (r * t) * v**2
        self.pending = np.zeros((self.n, 3))
        self.disp = np.zeros((self.n, 3))
        self.prev = np.zeros((self.n, 3))
        self.iters: list[int] = []
        self.outputs: dict[str, float] = {}
        self.prim = np.zeros((self.n, 8))
        self.finalized = False
        self.step_res: list[float] = []
        DRIVERS.append(self)

    # --- markers and geometry
    def _marker(self, im) -> str:
        """SWIG's unsigned short argument, then SU2's "Marker index exceeds size"."""
        if not isinstance(im, int) or not 0 <= im <= 65535:
            raise OverflowError("in method 'CDriverBase_...', argument 2 of type 'unsigned short'")
        names = {v: k for k, v in self.markers.items()}
        if im not in names:
            raise RuntimeError("Marker index exceeds size.")
        return names[im]

    def _is_wall(self, im) -> bool:
        return self._marker(im) == self.wall

    def GetMarkerIndices(self):  # noqa: N802
        return dict(self.markers)

    def GetNumberMarkerNodes(self, im):  # noqa: N802
        return self.n if self._is_wall(im) else self.n_far

    def GetMarkerNode(self, im, i):  # noqa: N802
        self._only_wall(im)
        if not 0 <= i < self.n:
            raise RuntimeError("Vertex index exceeds marker size.")
        return int(self.point[i])

    def GetNodeDomain(self, ip):  # noqa: N802
        return bool(self.domain[np.flatnonzero(self.point == ip)[0]])

    def GetNodeGlobalIndex(self, ip):  # noqa: N802
        return int(self.gid[np.flatnonzero(self.point == ip)[0]])

    def MarkerInitialCoordinates(self, im):  # noqa: N802
        if self.c.get("DEFORM_MESH", "NO") != "YES":
            raise RuntimeError("Initial coordinates are only available with DEFORM_MESH= YES")
        self._only_wall(im)
        return _View(self.x0)

    def MarkerCoordinates(self, im):  # noqa: N802
        self._only_wall(im)
        return _View(self.x0 + self.disp)

    def _only_wall(self, im):
        if not self._is_wall(im):
            raise NotImplementedError("the stand-in only models the wall vertices")

    def SetMarkerCustomDisplacement(self, im, i, d):  # noqa: N802
        # SU2 stores any marker's value but moves only MARKER_DEFORM_MESH markers: the
        # stand-in makes the silent no-op an error
        if not self._is_wall(im) or self.wall not in _names(self.c.get("MARKER_DEFORM_MESH", "()")):
            raise RuntimeError("displacement set on a marker not in MARKER_DEFORM_MESH")
        if len(d) != self.ndim:
            raise ValueError(f"SetMarkerCustomDisplacement: {len(d)} values, nDim = {self.ndim}")
        if not 0 <= i < self.n:
            raise RuntimeError("Vertex index exceeds marker size.")
        self.pending[i] = d

    def CommunicateMeshDisplacements(self):  # noqa: N802
        self.comm_calls += 1

    def GetPrimitiveIndices(self):  # noqa: N802 - compressible, 3-D (PrimitiveNameToIndexMap)
        return {
            "TEMPERATURE": 0,
            "VELOCITY_X": 1,
            "VELOCITY_Y": 2,
            "VELOCITY_Z": 3,
            "PRESSURE": 4,
            "DENSITY": 5,
            "ENTHALPY": 6,
            "SOUND_SPEED": 7,
        }

    def MarkerPrimitives(self, im):  # noqa: N802
        self._only_wall(im)
        return _View(self.prim)

    def GetTimeIter(self):  # noqa: N802
        return self.restart_iter if TIME_ITER_MODE == "readme" else self.time_iter

    def GetOutputValue(self, name):  # noqa: N802
        return self.outputs[name]

    # --- the loop
    def Preprocess(self, it):  # noqa: N802
        if self.iters and it <= self.iters[-1]:
            raise RuntimeError(
                f"Preprocess({it}) after Preprocess({self.iters[-1]}): "
                "the time iteration did not advance"
            )
        if self.unsteady and not self.iters and it != self.restart_iter:
            raise RuntimeError(f"first Preprocess({it}) of a restart at {self.restart_iter}")
        self.iters.append(it)
        self.time_iter = it  # CSinglezoneDriver::Preprocess: this->TimeIter = TimeIter
        self.prev, self.disp = self.disp, self.pending.copy()

    def Run(self):  # noqa: N802
        if not self.unsteady:
            self._steady_history()
        vel = (self.disp - self.prev) / self.dt if self.unsteady else 0.0 * self.disp
        er = _radial(self.x0)
        cp = cp0(self.x0) + A_DISP * (self.disp * er).sum(1) + B_VEL * (vel * er).sum(1)
        n = len(self.iters)
        if FAULT == "nan" and self.unsteady and n >= 3:
            cp[:] = np.nan
        self.prim[:, 4] = self.p_inf + self.q_inf * cp
        self.prim[~self.domain, 4] = 1e30  # halo: never read it
        self.cp = cp

    def Postprocess(self):  # noqa: N802
        pass

    def Update(self):  # noqa: N802
        pass

    def Monitor(self, it):  # noqa: N802
        if not self.unsteady:
            self.outputs["RMS_DENSITY"] = float(self.res[-1])
            return True
        n = len(self.iters)
        res = {"grow": -8.0 + 1.5 * n, "stall": -5.0, "nan": -8.0}.get(FAULT, -8.0 - 0.01 * n)
        if FAULT == "nan" and n >= 3:
            res = float("nan")
        self.outputs["RMS_DENSITY"] = res
        self.step_res.append(res)
        vol = -2.5e-4 if FAULT == "invert" and n >= 2 else 1e-3
        self.outputs["DEFORM_MIN_VOLUME"] = vol
        self.outputs["CUR_TIME"] = n * self.dt  # from the start of this run (history files)
        return it + 1 >= int(self.c["TIME_ITER"]) or n * self.dt >= float(self.c["MAX_TIME"])

    def Output(self, it):  # noqa: N802
        if not self.unsteady:
            own = self.domain
            x = self.x0[own]
            _csv(
                self.c["SURFACE_FILENAME"] + ".csv",
                ["PointID", "x", "y", "z", "Pressure", "Pressure_Coefficient"],
                np.column_stack([self.gid[own], x, self.prim[own, 4], self.cp[own]]),
            )
            Path(self.c["RESTART_FILENAME"]).write_text("fake restart\n")
        else:
            stem = self.c.get("RESTART_FILENAME", "restart.dat").removesuffix(".dat")
            Path(f"{stem}_{it:05d}.dat").write_text("fake restart\n")

    def Finalize(self):  # noqa: N802
        self.finalized = True

    def _steady_history(self):
        n_max = int(self.c["ITER"])
        minval = float(self.c["CONV_RESIDUAL_MINVAL"])
        k = np.arange(n_max)
        res = -1.5 - 0.1 * k
        if FAULT == "stall":
            res = np.maximum(res, minval + 2.0)
        elif FAULT == "grow":
            res = -1.5 - 0.1 * k + 0.2 * np.maximum(k - 20, 0)
        elif FAULT == "nan":
            res = np.where(k > 8, np.nan, res)
        done = np.flatnonzero(res <= minval)
        self.res = res[: done[0] + 1] if done.size else res
        m = self.res.size
        rows = np.column_stack(
            [
                np.zeros(m),
                np.zeros(m),
                np.arange(m),
                self.res,
                self.res + 3,
                self.res + 3,
                self.res + 3,
                self.res + 6,
                np.full(m, 0.01),
                np.full(m, 0.1),
            ]
        )
        _csv(
            self.c["CONV_FILENAME"] + ".csv",
            [
                "Time_Iter",
                "Outer_Iter",
                "Inner_Iter",
                "rms[Rho]",
                "rms[RhoU]",
                "rms[RhoV]",
                "rms[RhoW]",
                "rms[RhoE]",
                "CD",
                "CL",
            ],
            rows,
        )
