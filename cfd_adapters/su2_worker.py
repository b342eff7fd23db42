"""SU2 driven through pysu2: the steady solve and the forced-motion loop, serial or under MPI.

The same functions run in the adapter's own process (serial) and, for MPI, in every rank of

    mpirun -n N python -m cfd_adapters.su2_worker RUN_DIR/job.json    (or: srun -n N ...)

which the adapter launches with an argument list. Rank 0 gathers the wall values of the vertices
each rank owns (halo vertices, ``GetNodeDomain() == False``, are skipped), maps them to panels and
writes ``result.npz`` atomically, or ``error.txt`` with a one-line message.

Facts of SU2 8.x this relies on (``su2-reference/README.md``, SU2's ``CSinglezoneDriver.cpp`` and
``CDriverBase.hpp``): per physical step the wall displacement (total, from the undeformed mesh) is
set before ``Preprocess(it)``; then ``Run()``, ``Postprocess()``, ``Update()``, ``Monitor(it)``,
``Output(it)``. A restart's first physical step is ``it = RESTART_ITER`` (what ``StartSolver``
does). ``GetTimeIter()`` is no step counter: on SU2 8.1 it stays at ``RESTART_ITER`` whatever
``Preprocess(it)`` is given (tests/adapters/test_su2_real.py), so the loop counts its own steps and
only logs it for the first two. Under MPI every rank sets the displacement of all the wall vertices
it holds (halos included), then ``CommunicateMeshDisplacements()``; decisions that depend on rank-
local data (a non-finite wall pressure, SIGTERM) are agreed over all ranks before anyone stops, so
no rank is left waiting in a collective. SU2 does not stop on inverted cells
(``DEFORM_MIN_VOLUME``) and, on SIGTERM, only marks the run converged: the loop checks the first
after every step and stops itself on the second, keeping nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import json
import os
import signal
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from cfd_adapters.contract import SurfaceMesh
from cfd_adapters.su2_io import SU2Error, WallMap, field_at_points, unsteady_divergence

SU2_MISSING = (
    "SU2 not found: 'import pysu2' failed ({err}). Install SU2 >= 8 built with the Python "
    "wrapper and put its lib directory (the one holding pysu2.py and _pysu2*.so, usually "
    "$SU2_RUN) on PYTHONPATH; see docs/su2.md"
)


def import_pysu2():
    """The pysu2 module, or :class:`SU2Error` saying how to make it importable."""
    try:
        return importlib.import_module("pysu2")
    except Exception as exc:  # ImportError, or a broken shared library (OSError)
        raise SU2Error(SU2_MISSING.format(err=f"{type(exc).__name__}: {exc}")) from None


def _flush_c_streams() -> None:
    """Flush the C stdio buffers SU2 writes through, so that its lines come before ours."""
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


def say(text: str) -> None:
    """One line of the worker to the console (the job log), after SU2's pending output."""
    _flush_c_streams()
    print(f"[su2_worker] {text}", flush=True)


def _hms(seconds: float) -> str:
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """Progress lines of a forced run: step n of N, inner iterations, time per step, time left
    (about 40 lines a run, and every step after a slow one of more than 30 s)."""

    def __init__(self, n_steps: int, every: int | None = None):
        self.n_steps = n_steps
        self.every = every or max(1, n_steps // 40)
        self.t0 = self.last = time.perf_counter()

    def step(self, n: int, inner: int, residual: float) -> None:
        now = time.perf_counter()
        slow = now - self.last > 30.0
        self.last = now
        done = n + 1
        if not (done == 1 or done % self.every == 0 or done == self.n_steps or slow):
            return
        per = (now - self.t0) / done
        say(
            f"step {done} of {self.n_steps}: {inner} inner iterations, residual {residual:.2f}, "
            f"{per:.2f} s/step, elapsed {_hms(now - self.t0)}, "
            f"left {_hms(per * (self.n_steps - done))}"
        )


def inner_iterations(driver) -> int:
    """Inner iterations of the step just run (SU2's history output ``INNER_ITER`` is the index
    of the last one), or -1 when this SU2 does not report it."""
    try:
        return int(driver.GetOutputValue("INNER_ITER")) + 1
    except Exception:  # an SU2 without that output field
        return -1


def default_comm():
    """``MPI.COMM_WORLD`` when mpi4py imports (an MPI build of SU2 needs an ``MPI.Comm`` even on
    one rank), else 0 (what a serial build takes)."""
    try:
        from mpi4py import MPI
    except ImportError:
        return 0
    return MPI.COMM_WORLD


def _rank_size(comm) -> tuple[int, int]:
    if isinstance(comm, int) or comm is None:
        return 0, 1
    return comm.Get_rank(), comm.Get_size()


def open_driver(pysu2, cfg: str | Path, comm=None):
    """``(CSinglezoneDriver(cfg, 1, comm), comm in effect)``; retries with the other comm kind on
    TypeError (a serial build takes 0, an MPI build an ``MPI.Comm``).

    A serial build under an MPI launch of several ranks is refused: every rank would run the
    whole problem and write the same files.
    """
    first = default_comm() if comm is None else comm
    try:
        return pysu2.CSinglezoneDriver(str(cfg), 1, first), first
    except TypeError:
        other = 0 if not isinstance(first, int) else default_comm()
        if isinstance(other, int) and isinstance(first, int):
            raise SU2Error(
                "pysu2 rejected the communicator: an MPI build of SU2 needs mpi4py "
                "(pip install mpi4py) and an MPI launch"
            ) from None
        if isinstance(other, int) and _rank_size(first)[1] > 1:
            raise SU2Error(
                f"pysu2 is a serial build of SU2 but {_rank_size(first)[1]} MPI ranks were "
                "launched: build SU2 with MPI (-Dwith-mpi=enabled) or set "
                "cfd.options.su2.mpi_tasks: 1"
            ) from None
        return pysu2.CSinglezoneDriver(str(cfg), 1, other), other


def _any_rank(comm, size: int, flag: bool) -> bool:
    """True when ``flag`` is True on any rank (a collective call under MPI)."""
    return bool(flag) if size == 1 else comm.allreduce(int(bool(flag))) > 0


@contextlib.contextmanager
def _stop_on_sigterm():
    """Turn SIGTERM into a flag the loop checks (SU2's own handler only fakes convergence)."""
    state = {"term": False}

    def handler(signum, frame):
        state["term"] = True

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: nothing to install
        yield state
        return
    try:
        yield state
    finally:
        signal.signal(signal.SIGTERM, old)


def missing_marker(marker: str, known) -> SU2Error:
    return SU2Error(
        f"SU2 has no marker {marker!r} (markers: {sorted(known)}); set "
        "cfd.options.su2.wall_marker to the wall's MARKER_TAG"
    )


def wall_vertices(driver, marker: str):
    """(marker index, initial coordinates (n, 3), owned mask, global point ids) on this rank.

    A rank whose partition holds no wall vertex may not list the marker: it gets index -1 and
    empty arrays (the caller checks the total over the ranks).
    """
    im = int(driver.GetMarkerIndices().get(marker, -1))
    n = driver.GetNumberMarkerNodes(im) if im >= 0 else 0
    coords = driver.MarkerInitialCoordinates(im) if n else None
    xyz = np.array([coords.Get(i) for i in range(n)], dtype=float).reshape(n, 3)
    nodes = [driver.GetMarkerNode(im, i) for i in range(n)]
    owned = np.array([bool(driver.GetNodeDomain(p)) for p in nodes], dtype=bool)
    gid = np.array([driver.GetNodeGlobalIndex(p) for p in nodes], dtype=np.int64)
    return im, xyz, owned, gid


def run_steady_solver(pysu2, cfg: str | Path, comm=None) -> None:
    """One steady solve (SU2 iterates to ``ITER`` or ``CONV_RESIDUAL_MINVAL`` inside ``Run``)."""
    driver, comm = open_driver(pysu2, cfg, comm)
    rank, size = _rank_size(comm)
    if size > 1:
        say(f"rank {rank} of {size}: steady solve")
    try:
        with _stop_on_sigterm() as sig:
            driver.Preprocess(0)
            driver.Run()
            driver.Postprocess()
            driver.Update()
            driver.Monitor(0)
            driver.Output(0)
            if sig["term"]:
                raise SU2Error("steady SU2 run stopped by SIGTERM; its output is discarded")
    finally:
        driver.Finalize()


@dataclass
class UnsteadyJob:
    """Everything a rank needs for the forced-motion loop (saved as ``job.json`` + ``job.npz``)."""

    cfg: str
    wall_marker: str
    restart_iter: int
    pressure_inf_pa: float
    dynamic_pressure_pa: float
    divergence_orders: float
    residual_minval: float
    q: np.ndarray  # (n_steps,), or (n_steps, n_inputs) with several fields
    field_m: np.ndarray  # (n_nodes, 3), or (n_inputs, n_nodes, 3): x = x0 + sum_m field_m q_m
    nodes_m: np.ndarray  # (n_nodes, 3)
    blocks: tuple[tuple[str, np.ndarray], ...]

    @property
    def surface(self) -> SurfaceMesh:
        return SurfaceMesh(self.nodes_m, self.blocks)

    def save(self, run_dir: Path) -> Path:
        arrays = {"q": self.q, "field_m": self.field_m, "nodes_m": self.nodes_m}
        arrays |= {f"block_{i}_{k}": c for i, (k, c) in enumerate(self.blocks)}
        np.savez(run_dir / "job.npz", **arrays)
        meta = {
            k: v for k, v in asdict(self).items() if k not in ("q", "field_m", "nodes_m", "blocks")
        }
        path = run_dir / "job.json"
        path.write_text(json.dumps(meta, indent=1))
        return path

    @classmethod
    def load(cls, path: Path) -> UnsteadyJob:
        meta = json.loads(path.read_text())
        with np.load(path.with_suffix(".npz")) as z:
            keys = sorted(
                (k for k in z.files if k.startswith("block_")), key=lambda k: int(k.split("_")[1])
            )
            blocks = tuple((k.split("_", 2)[2], z[k]) for k in keys)
            return cls(**meta, q=z["q"], field_m=z["field_m"], nodes_m=z["nodes_m"], blocks=blocks)


def _wall_displacement(driver, job: UnsteadyJob, comm, rank: int, size: int):
    """The wall marker's vertices on this rank (index, coordinates, owned flags, global ids)
    and the prescribed field(s) at them: (n_vertices, 3), or (n_inputs, n_vertices, 3)."""
    im, xyz, owned, gid = wall_vertices(driver, job.wall_marker)
    total = xyz.shape[0] if size == 1 else comm.allreduce(xyz.shape[0])
    if size > 1:
        say(f"rank {rank} of {size}: {xyz.shape[0]} wall vertices, {int(owned.sum())} owned")
    if total == 0:
        raise missing_marker(job.wall_marker, driver.GetMarkerIndices())
    if np.ndim(job.field_m) == 3:  # several inputs: (n_inputs, n_vertices, 3)
        disp = np.stack([field_at_points(job.nodes_m, f, xyz) for f in job.field_m])
    else:
        disp = field_at_points(job.nodes_m, job.field_m, xyz)
    return im, xyz, owned, gid, disp


def _time_step(driver, im: int, disp: np.ndarray, q_n, it: int, size: int) -> bool:
    """One physical time step at TIME_ITER ``it`` with the wall at ``disp`` times ``q_n``;
    returns SU2's own stop flag."""
    d = np.tensordot(q_n, disp, axes=1).tolist() if disp.ndim == 3 else (disp * q_n).tolist()
    for i, di in enumerate(d):
        driver.SetMarkerCustomDisplacement(im, i, di)
    if size > 1:
        driver.CommunicateMeshDisplacements()
    driver.Preprocess(it)
    driver.Run()
    driver.Postprocess()
    driver.Update()
    stop = driver.Monitor(it)
    driver.Output(it)
    return stop


def _check_step(job: UnsteadyJob, n: int, n_steps: int, it: int, records: dict, flags) -> None:
    """Stop the run with an SU2Error on SIGTERM, an inverted cell, a diverged residual or wall
    pressure, or SU2 stopping itself before the last step (``flags``: term, bad pressure, stop,
    already reduced over the ranks)."""
    term, bad_p, stop = flags
    where = f"step {n + 1} of {n_steps} (TIME_ITER {it})"
    if term:
        raise SU2Error(f"unsteady SU2 run stopped by SIGTERM at {where}; output discarded")
    min_volume = records["min_volume"][n]
    if not min_volume > 0:
        raise SU2Error(
            f"inverted cell in the mesh deformation at {where}: DEFORM_MIN_VOLUME = "
            f"{min_volume:.3g}; lower motion.amplitude or use a finer mesh"
        )
    why = unsteady_divergence(
        records["residual"][: n + 1], job.residual_minval, job.divergence_orders
    )
    if why or bad_p:
        raise SU2Error(
            f"SU2 diverged at {where}: {why or 'non-finite wall pressure'}; lower "
            "the time step or CFL, or check the mesh"
        )
    if stop and n < n_steps - 1:
        raise SU2Error(
            f"SU2 stopped itself at {where} (MAX_TIME reached or a signal); output discarded"
        )


def _wall_cp_on_panels(job: UnsteadyJob, comm, rank: int, size: int, xyz, gid, owned, p_wall):
    """Cp history (n_steps, n_panels) of the surface mesh's panels from the wall pressure of
    the owned vertices of every rank (gathered on rank 0; None on the others)."""
    parts = [(xyz[owned], gid[owned], p_wall)]
    if size > 1:
        parts = comm.gather(parts[0], root=0)
        if rank != 0:
            return None
    xyz_all = np.concatenate([p[0] for p in parts])
    gid_all = np.concatenate([p[1] for p in parts])
    p_all = np.concatenate([p[2] for p in parts], axis=1)
    _, first = np.unique(gid_all, return_index=True)  # one value per global point
    wall_map = WallMap(job.surface, xyz_all[first])
    cp_vert = (p_all[:, first] - job.pressure_inf_pa) / job.dynamic_pressure_pa
    return wall_map.panels(cp_vert)


def run_unsteady_solver(pysu2, job: UnsteadyJob, comm=None) -> dict[str, np.ndarray] | None:
    """The dual-time loop with the wall at ``field_m * q[n]`` in step ``n`` (several fields:
    ``sum_m field_m[m] * q[n, m]``).

    Returns
    -------
    dict or None
        On rank 0: ``cp`` (n_steps, n_panels), ``residual`` (n_steps,) log10 of the final inner
        ``RMS_DENSITY``, ``min_volume`` (n_steps,), ``time_iter`` (n_steps,) the iteration
        numbers passed to SU2, ``inner_iter`` (n_steps,) the inner iterations of each step (-1
        when SU2 does not say), ``seconds`` (n_steps,) wall time of each step. None on the other
        ranks.

    Raises
    ------
    SU2Error
        On an inverted cell, a diverged residual or pressure, an early stop or SIGTERM.
    """
    if job.restart_iter < 2:
        raise SU2Error(
            f"RESTART_ITER = {job.restart_iter}: a 2nd-order dual-time restart needs "
            "at least 2 (two time levels)"
        )
    driver, comm = open_driver(pysu2, job.cfg, comm)
    rank, size = _rank_size(comm)
    try:
        im, xyz, owned, gid, disp = _wall_displacement(driver, job, comm, rank, size)
        ip = driver.GetPrimitiveIndices()["PRESSURE"]
        own_idx = np.flatnonzero(owned).tolist()
        n_steps = int(np.shape(job.q)[0])
        p_wall = np.empty((n_steps, len(own_idx)))
        records = {
            "residual": np.empty(n_steps),
            "min_volume": np.empty(n_steps),
            "time_iter": np.empty(n_steps, dtype=np.int64),
            "inner_iter": np.full(n_steps, -1, dtype=np.int64),
            "seconds": np.empty(n_steps),
        }
        progress = Progress(n_steps) if rank == 0 else None
        with _stop_on_sigterm() as sig:
            for n in range(n_steps):
                it = job.restart_iter + n  # the time iteration of this step: counted here
                t_step = time.perf_counter()
                stop = _time_step(driver, im, disp, job.q[n], it, size)
                records["time_iter"][n] = it
                records["min_volume"][n] = driver.GetOutputValue("DEFORM_MIN_VOLUME")
                records["residual"][n] = driver.GetOutputValue("RMS_DENSITY")
                records["inner_iter"][n] = inner_iterations(driver)
                if n < 2 and rank == 0:  # SU2 versions differ here: say what this one does
                    say(f"GetTimeIter() = {driver.GetTimeIter()} after Preprocess({it})")
                if own_idx:  # a rank without wall vertices has no marker index to ask
                    prim = driver.MarkerPrimitives(im)
                    p_wall[n] = [prim.Get(i, ip) for i in own_idx]
                records["seconds"][n] = time.perf_counter() - t_step
                if progress:
                    progress.step(n, int(records["inner_iter"][n]), float(records["residual"][n]))
                flags = (
                    _any_rank(comm, size, sig["term"]),
                    _any_rank(comm, size, not np.all(np.isfinite(p_wall[n]))),
                    stop,
                )
                _check_step(job, n, n_steps, it, records, flags)
    finally:
        driver.Finalize()
    cp = _wall_cp_on_panels(job, comm, rank, size, xyz, gid, owned, p_wall)
    return None if cp is None else {"cp": cp, **records}


def _write_atomic_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}.npz")
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def main(argv: list[str] | None = None) -> int:
    """Worker entry point: ``python -m cfd_adapters.su2_worker {steady,unsteady} RUN_DIR/FILE``.

    For ``steady`` FILE is the configuration; for ``unsteady`` it is ``job.json``. The working
    directory must be the run directory (SU2 writes its files there).
    """
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in ("steady", "unsteady"):
        print("usage: python -m cfd_adapters.su2_worker {steady|unsteady} FILE", file=sys.stderr)
        return 2
    kind, path = argv[0], Path(argv[1]).resolve()
    run_dir = path.parent
    comm = default_comm()
    rank, _ = _rank_size(comm)
    try:
        pysu2 = import_pysu2()
        if kind == "steady":
            run_steady_solver(pysu2, path, comm)
            if rank == 0:
                (run_dir / "done.txt").write_text("steady\n")
        else:
            out = run_unsteady_solver(pysu2, UnsteadyJob.load(path), comm)
            if rank == 0 and out is not None:
                _write_atomic_npz(run_dir / "result.npz", out)
    except Exception as exc:  # report one line to the adapter, exit non-zero
        if rank == 0:
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            (run_dir / "error.txt").write_text(msg + "\n")
        print(f"su2_worker: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
