"""The pysu2 loop of ``su2_worker`` on one rank of an MPI run, against the stand-in pysu2.

A scripted communicator stands for ``MPI.COMM_WORLD`` (mpi4py is not needed): it answers the
collective calls as if the other ranks held the rest of the wall.
"""

import dataclasses
import importlib.util
import itertools
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from cfd_adapters.su2_config import FreeStream, unsteady_config, write_cfg
from cfd_adapters.su2_io import SU2Error
from cfd_adapters.su2_mesh import VolumeMesh, icosphere, wall_triangles, write_su2
from cfd_adapters.su2_worker import UnsteadyJob, open_driver, run_unsteady_solver
from scripts.mesh.surface_mesh import build_surface_mesh

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FS = FreeStream(mach=0.855, alpha_deg=1.0, pressure_pa=70000.0, temperature_k=280.0)


class ScriptedComm:
    """``MPI.Comm`` look-alike of one rank: ``allreduce`` adds the other ranks' scripted share
    (first call: their wall vertex count, then 0 for every fault flag); ``gather`` gives None
    off the root."""

    def __init__(self, rank: int, size: int, peer_vertices: int = 57):
        self.rank, self.size = rank, size
        self._peer = itertools.chain([peer_vertices], itertools.repeat(0))
        self.allreduces = 0

    def Get_rank(self):  # noqa: N802 - mpi4py's name
        return self.rank

    def Get_size(self):  # noqa: N802 - mpi4py's name
        return self.size

    def allreduce(self, value):
        self.allreduces += 1
        return value + next(self._peer)

    def gather(self, obj, root=0):
        return [obj] if self.rank == root else None


@pytest.fixture
def fake(monkeypatch):
    spec = importlib.util.spec_from_file_location("pysu2", HERE / "fake_pysu2.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setitem(__import__("sys").modules, "pysu2", mod)
    return mod


@pytest.fixture(scope="module")
def surface():
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    return build_surface_mesh(veh["geometry"], 1.0, 8, 4)


@pytest.fixture
def run_dir(surface, tmp_path, monkeypatch):
    """A run folder as the adapter prepares it: mesh, configuration, the two restart levels."""
    n0 = surface.n_nodes
    sv, sf = icosphere(1)
    pts = np.vstack([surface.nodes_m, 15.0 + 100.0 * sv])
    markers = {"wall": {5: wall_triangles(surface)}, "farfield": {5: sf + n0}}
    write_su2(VolumeMesh(pts, {10: np.array([[0, 1, 2, n0]])}, markers), tmp_path / "mesh.su2")
    cfg = unsteady_config(
        FS,
        wall_marker="wall",
        farfield_marker="farfield",
        reference_length_m=2.5,
        reference_area_m2=7.0,
        time_step_s=1e-3,
        n_steps=5,
    )
    write_cfg(cfg, tmp_path / "unsteady.cfg")
    (tmp_path / "solution_flow_00000.dat").write_text("restart\n")
    shutil.copyfile(tmp_path / "solution_flow_00000.dat", tmp_path / "solution_flow_00001.dat")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _job(surface, run_dir, restart_iter=2):
    field = np.zeros((surface.n_nodes, 3))
    field[:, 2] = 0.01
    return UnsteadyJob(
        cfg=str(run_dir / "unsteady.cfg"),
        wall_marker="wall",
        restart_iter=restart_iter,
        pressure_inf_pa=FS.pressure_pa,
        dynamic_pressure_pa=0.5 * 1.4 * FS.pressure_pa * FS.mach**2,
        divergence_orders=3.0,
        residual_minval=-7.0,
        q=np.linspace(0.0, 1.0, 5),
        field_m=field,
        nodes_m=surface.nodes_m,
        blocks=surface.blocks,
    )


def test_rank_without_wall_vertices(fake, surface, run_dir):
    """A partition holding no wall vertex: no marker index to ask for pressures (SWIG refuses
    -1 as an unsigned short), but it takes part in every collective and returns None."""
    fake.MPI_BUILD, fake.EMPTY_WALL = True, True
    comm = ScriptedComm(rank=1, size=2)
    assert run_unsteady_solver(fake, _job(surface, run_dir), comm) is None
    drv = fake.DRIVERS[-1]
    assert drv.iters == [2, 3, 4, 5, 6] and drv.finalized
    assert drv.comm_calls == 5  # CommunicateMeshDisplacements before every Preprocess
    assert comm.allreduces == 1 + 2 * 5  # wall count, then SIGTERM and pressure flags per step


def test_root_rank_of_an_mpi_run(fake, surface, run_dir):
    fake.MPI_BUILD = True
    out = run_unsteady_solver(fake, _job(surface, run_dir), ScriptedComm(rank=0, size=2))
    assert out["cp"].shape == (5, surface.n_panels) and np.all(np.isfinite(out["cp"]))
    np.testing.assert_array_equal(out["time_iter"], [2, 3, 4, 5, 6])
    assert fake.DRIVERS[-1].comm_calls == 5


def test_serial_build_under_several_ranks_is_refused(fake, surface, run_dir):
    with pytest.raises(SU2Error, match="serial build of SU2 but 4 MPI ranks"):
        open_driver(fake, run_dir / "unsteady.cfg", ScriptedComm(rank=0, size=4))
    driver, comm = open_driver(fake, run_dir / "unsteady.cfg", ScriptedComm(rank=0, size=1))
    assert comm == 0 and driver.GetTimeIter() == 0  # the constructor's TimeIter


def test_restart_iter_below_two_is_refused(fake, surface, run_dir):
    with pytest.raises(SU2Error, match="at least 2"):
        run_unsteady_solver(fake, _job(surface, run_dir, restart_iter=1), 0)
    assert not fake.DRIVERS


def test_stand_in_rejects_unknown_options(fake, run_dir):
    """SU2 stops on an option it does not know; the stand-in too (so the writer is checked)."""
    text = (run_dir / "unsteady.cfg").read_text()
    (run_dir / "bad.cfg").write_text(text + "SURFACE_MOVEMENT_KIND= DEFORMING\n")
    with pytest.raises(RuntimeError, match="Unrecognized option"):
        fake.CSinglezoneDriver(str(run_dir / "bad.cfg"), 1, 0)
    assert fake.CSinglezoneDriver(str(run_dir / "unsteady.cfg"), 1, 0).GetTimeIter() == 0


def test_several_fields_move_the_wall_by_their_sum(fake, surface, run_dir):
    """x = x0 + sum_m field_m q_m(t): the wall displacement of every step is the sum, so the
    stand-in's pressure (linear in the displacement and its velocity) is that of F1 + F2 / 2
    when q2 = q1 / 2, and the last step's displacement is q1 F1 + q2 F2."""
    one = _job(surface, run_dir)
    f1, f2 = np.zeros((2, surface.n_nodes, 3))
    f1[:, 2], f2[:, 1] = 0.01, 0.02
    q = np.stack([np.linspace(0.0, 1.0, 5), np.linspace(0.0, 0.5, 5)], axis=1)
    two = dataclasses.replace(one, field_m=np.stack([f1, f2]), q=q)
    out = run_unsteady_solver(fake, two, 0)
    drv = fake.DRIVERS[-1]
    assert np.allclose(drv.disp, [0.0, 0.01, 0.01])  # 1.0 * F1 + 0.5 * F2, every wall vertex
    same = dataclasses.replace(one, field_m=f1 + 0.5 * f2, q=q[:, 0])
    ref = run_unsteady_solver(fake, same, 0)
    np.testing.assert_allclose(out["cp"], ref["cp"], rtol=0, atol=1e-14)
