"""The SU2 adapter on a real MPI build of SU2 (``$SU2_MPI_RUN`` or ``../shared/su2-mpi/bin``,
with ``mpirun`` and mpi4py; skipped, saying so, where any is missing): two ranks give the
serial Cp to the precision of a partitioned solve, one of them holding no wall vertex; a job
that initialised MPI itself still launches; SIGTERM to one rank stops every rank at the same
step. Mesh: the coarse one of test_su2_real.py (about 9,500 tetrahedra)."""

import importlib.util
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from test_su2_real import (
    COARSE,
    FLIGHT,
    ROOT,
    STEADY,
    UNSTEADY,
    _folders,
    _motion,
    _start_job,
    job_command,
)

from cfd_adapters.contract import FlightCondition
from cfd_adapters.su2 import SU2Adapter

# found by tests/conftest.py, which exports it (importing that conftest by name would find
# tests/workflow/conftest.py instead where those tests are collected first)
SU2_MPI_BIN = Path(os.environ["SU2_MPI_RUN"]) if os.environ.get("SU2_MPI_RUN") else None

pytestmark = [
    pytest.mark.skipif(SU2_MPI_BIN is None, reason="no MPI build of SU2 (../shared/su2-mpi)"),
    pytest.mark.skipif(shutil.which("mpirun") is None, reason="no mpirun (openmpi-bin)"),
    pytest.mark.skipif(importlib.util.find_spec("mpi4py") is None, reason="no mpi4py"),
]


@pytest.fixture
def mpi_env(monkeypatch):
    """Children import the MPI build; Open MPI runs as root only when told (CI runs as root)."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(SU2_MPI_BIN), str(ROOT)]))
    monkeypatch.setenv("OMPI_ALLOW_RUN_AS_ROOT", "1")
    monkeypatch.setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")


def _run(work, tasks, n_steps=20):
    import yaml  # noqa: PLC0415

    from scripts.mesh.surface_mesh import build_surface_mesh  # noqa: PLC0415

    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    surface = build_surface_mesh(veh["geometry"], 1.0, 12, 4)
    adapter = SU2Adapter(
        work_dir=str(work), steady=STEADY, unsteady=UNSTEADY, mpi_tasks=tasks, **COARSE
    )
    flight = FlightCondition(**FLIGHT)
    steady = adapter.steady(surface, flight)
    return steady, adapter.unsteady(surface, flight, _motion(surface, n_steps), steady)


def test_two_ranks_give_the_serial_cp(tmp_path, mpi_env, capfd):
    serial_steady, serial = _run(tmp_path / "serial", 1)  # the MPI build on one rank
    steady, sol = _run(tmp_path / "mpi", 2)
    out = capfd.readouterr().out
    # the partition of this mesh leaves one rank without a wall vertex
    assert "[su2_worker] rank 0 of 2: 0 wall vertices" in out or (
        "[su2_worker] rank 1 of 2: 0 wall vertices" in out
    )
    np.testing.assert_allclose(steady.cp, serial_steady.cp, rtol=0, atol=1e-9)
    dcp, dcp_serial = sol.cp - steady.cp, serial.cp - serial_steady.cp
    assert np.abs(dcp_serial).max() > 1e-4
    assert np.abs(dcp - dcp_serial).max() <= 1e-6 * np.abs(dcp_serial).max()


def test_a_job_that_initialised_mpi_still_launches(tmp_path, mpi_env):
    """The job process imports mpi4py (MPI initialised, Open MPI's variables in its C
    environment) and then launches mpirun for two ranks."""
    cmd = job_command(
        tmp_path, 6, {"mpi_tasks": 2}, "from mpi4py import MPI; assert MPI.Is_initialized()\n"
    )
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and "JOB DONE True" in res.stdout, res.stdout[-3000:]


def test_sigterm_to_one_rank_stops_every_rank(tmp_path, mpi_env):
    """SIGTERM reaches one rank only: the ranks agree on the stop flag at the end of the step
    (no rank is left waiting in a collective), the job fails with one line, nothing complete
    is left."""
    proc = _start_job(tmp_path, 200, options={"mpi_tasks": 2})
    seen = []
    for line in proc.stdout:
        seen.append(line)
        if "[su2_worker] step 5 of 200" in line:
            break
    ranks = _worker_ranks(tmp_path)
    assert len(ranks) == 2, "".join(seen[-20:])
    os.kill(ranks[-1], signal.SIGTERM)
    t0 = time.monotonic()
    rest = proc.communicate(timeout=120)[0]
    assert time.monotonic() - t0 < 60
    assert proc.returncode != 0
    assert "unsteady SU2 run stopped by SIGTERM at step" in rest, rest[-3000:]
    f = _folders(tmp_path, "unsteady")
    assert f["done"] == [] and f["tmp"] == [] and len(f["failed"]) == 1


def _worker_ranks(work):
    pids = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cmd = (p / "cmdline").read_bytes().decode(errors="replace")
            cwd = os.readlink(p / "cwd")
        except OSError:
            continue
        if "cfd_adapters.su2_worker" in cmd and "mpirun" not in cmd and str(work) in cwd:
            pids.append(int(p.name))
    return sorted(pids)
