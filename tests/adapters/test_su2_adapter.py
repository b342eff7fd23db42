"""The whole SU2 adapter (steady, unsteady, MPI worker, faults) against a stand-in pysu2.

``fake_pysu2.py`` mimics the documented API of SU2 8.x and its quirks (see its docstring); a
fixture installs it as ``pysu2`` in ``sys.modules`` for one test at a time. The stand-in's flow
is an analytic wall-pressure law, so the adapter's Cp per panel is checked exactly.
"""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from cfd_adapters import adapter_class
from cfd_adapters.contract import FlightCondition, PrescribedMotion, SteadySolution
from cfd_adapters.su2 import SU2Adapter
from cfd_adapters.su2_io import SU2Error
from cfd_adapters.su2_mesh import VolumeMesh, icosphere, wall_triangles, write_su2
from scripts.cfd.cfd_steady import run_steady
from scripts.cfd.cfd_unsteady import run_unsteady
from scripts.cfd.motion import MotionLaw
from scripts.mesh.surface_mesh import build_surface_mesh

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FLIGHT = FlightCondition(
    mach=0.855, alpha_deg=1.0, speed_m_s=287.03, density_kg_m3=0.842, reference_length_m=2.526
)


# a short, wide pulse: a few stand-in steps instead of a real record
SHORT_PULSE = dict(
    law="gaussian", amplitude=0.325, window_s=2e-3, kappa=0.18, time_step_s=1.6e-5, record_s=2e-3
)


def _load_fake():
    spec = importlib.util.spec_from_file_location("pysu2", HERE / "fake_pysu2.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def fake(monkeypatch):
    """The stand-in installed as ``pysu2`` (fresh module: no state between tests)."""
    mod = _load_fake()
    monkeypatch.setitem(sys.modules, "pysu2", mod)
    return mod


@pytest.fixture(scope="module")
def surface():
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    return build_surface_mesh(veh["geometry"], 1.0, 8, 4)


def _mesh_file(surface, path, wall="wall", far="farfield", extra=None):
    """A .su2 file with the surface as wall and a sphere as far field (the stand-in never
    reads volume cells, so one tetrahedron stands for them)."""
    n0 = surface.n_nodes
    sv, sf = icosphere(1)
    pts = np.vstack([surface.nodes_m, 15.0 + 100.0 * sv])
    markers = {wall: {5: wall_triangles(surface)}, far: {5: sf + n0}}
    if extra:
        markers[extra] = {5: sf[:2] + n0}
    write_su2(VolumeMesh(pts, {10: np.array([[0, 1, 2, n0]])}, markers), path)
    return path


@pytest.fixture
def options(surface, tmp_path):
    return {
        "mesh_file": str(_mesh_file(surface, tmp_path / "volume.su2")),
        "work_dir": str(tmp_path / "su2"),
        "steady": {"max_iter": 200},
        "launcher": "none",  # in this process, where the stand-in is installed
    }


def _motion(surface, n=12, dt=1e-3):
    x = surface.nodes_m[:, 0]
    field = np.zeros((surface.n_nodes, 3))
    field[:, 2] = 0.01 * np.cos(np.pi * x / 30.0)  # a bending-like lateral shape, m per unit q
    t = dt * np.arange(n)
    q = np.exp(-(((t - 0.5 * t[-1]) / (0.2 * t[-1])) ** 2))
    return PrescribedMotion(field_m=field, time_s=t, q=q)


def _expected_cp(fake, surface, motion):
    """The stand-in's law at the nodes, averaged over each panel's vertices."""
    from cfd_adapters.su2_io import WallMap

    er = fake._radial(surface.nodes_m)
    fn = (motion.field_m * er).sum(1)
    q = motion.q
    qd = np.diff(np.r_[0.0, q]) / motion.dt_s  # backward difference from the steady state
    nodal = fake.cp0(surface.nodes_m)[None] + np.outer(fake.A_DISP * q + fake.B_VEL * qd, fn)
    return WallMap(surface, surface.nodes_m).panels(nodal)


def _complete_dirs(work: Path, prefix: str):
    return [p for p in work.glob(f"{prefix}-*") if p.is_dir() and "." not in p.name]


def test_registered():
    assert adapter_class("su2") is SU2Adapter


def test_steady(fake, surface, options, tmp_path):
    sol = SU2Adapter(**options).steady(surface, FLIGHT)
    assert sol.converged and sol.cp.shape == (surface.n_panels,)
    np.testing.assert_allclose(sol.cp, _panel_cp0(fake, surface), atol=1e-12)
    assert sol.history["rms_Rho"][-1] <= -10 and "Inner_Iter" in sol.history
    (run,) = _complete_dirs(tmp_path / "su2", "steady")
    cfg = (run / "steady.cfg").read_text()
    assert "MARKER_EULER= ( wall )" in cfg and "MARKER_FAR= ( farfield )" in cfg
    assert f"FREESTREAM_PRESSURE= {FLIGHT.pressure_pa!r}" in cfg
    assert (run / "restart_flow.dat").is_file()
    assert fake.DRIVERS[-1].finalized


def _panel_cp0(fake, surface):
    from cfd_adapters.su2_io import WallMap

    return WallMap(surface, surface.nodes_m).panels(fake.cp0(surface.nodes_m))


@pytest.mark.parametrize("mode", ["source", "readme"])
def test_unsteady_restart_quirk_and_layout(fake, surface, options, tmp_path, mode):
    """SU2's source sets GetTimeIter() in Preprocess(it) (0 before); the README saw it stay at
    RESTART_ITER. The adapter must not depend on either: it counts from RESTART_ITER itself."""
    fake.TIME_ITER_MODE = mode
    adapter = SU2Adapter(**options)
    steady = adapter.steady(surface, FLIGHT)
    motion = _motion(surface)
    sol = adapter.unsteady(surface, FLIGHT, motion, steady)
    assert sol.converged
    assert sol.cp.shape == (motion.time_s.size, surface.n_panels)  # the surrogate's layout
    np.testing.assert_array_equal(sol.time_s, motion.time_s)
    assert sol.inner_residual.shape == (motion.time_s.size,)
    drv = fake.DRIVERS[-1]
    n = motion.time_s.size
    assert drv.GetTimeIter() == (2 if mode == "readme" else 2 + n - 1)
    assert drv.iters == list(range(2, 2 + n))  # the adapter counted itself
    assert drv.c["TIME_ITER"] == str(2 + n)
    assert float(drv.c["MAX_TIME"]) > (n + 2) * motion.dt_s  # never the stopping criterion
    assert float(drv.c["TIME_STEP"]) == motion.dt_s  # exact, no rounding in the .cfg
    assert drv.comm_calls == 0  # serial: no halo communication needed
    np.testing.assert_allclose(sol.cp, _expected_cp(fake, surface, motion), atol=1e-12)
    (run,) = _complete_dirs(tmp_path / "su2", "unsteady")
    assert (run / "solution_flow_00000.dat").is_file() and (
        run / "solution_flow_00001.dat"
    ).is_file()
    assert sorted(p.name for p in run.glob("solution_flow_*.dat")) == [
        "solution_flow_00000.dat",
        "solution_flow_00001.dat",
    ]


def test_unsteady_resolves_missing_steady(fake, surface, options):
    sol = SU2Adapter(**options).unsteady(
        surface, FLIGHT, _motion(surface), SteadySolution(cp=np.zeros(surface.n_panels))
    )
    assert sol.converged and len(fake.DRIVERS) == 2  # steady first, then the motion


def test_through_the_workflow_steps(fake, surface, options):
    """scripts.cfd.cfd_steady / cfd_unsteady drive the adapter exactly as the rules do."""
    _, st = run_steady(surface, FLIGHT, "su2", options)
    law = MotionLaw.from_params(SHORT_PULSE)
    field = _motion(surface).field_m
    _, motion, sol = run_unsteady(surface, FLIGHT, field, law, st.cp, "su2", options)
    assert sol.cp.shape == (motion.time_s.size, surface.n_panels)


def test_mpi_worker_path(fake, surface, options, tmp_path):
    """mpi_tasks > 1: the adapter launches ``python -m cfd_adapters.su2_worker`` under a
    launcher; here a shim stands for mpirun and installs the stand-in in the worker."""
    shim = tmp_path / "mpirun_shim.py"
    shim.write_text(
        "import importlib.util, runpy, sys\n"
        f"spec = importlib.util.spec_from_file_location('pysu2', {str(HERE / 'fake_pysu2.py')!r})\n"
        "mod = importlib.util.module_from_spec(spec); spec.loader.exec_module(mod)\n"
        "sys.modules['pysu2'] = mod\n"
        "args = sys.argv[1:]; i = args.index('-m')\n"
        "sys.argv = [args[i + 1], *args[i + 2:]]\n"
        "runpy.run_module(args[i + 1], run_name='__main__')\n"
    )
    opts = {
        **options,
        "launcher": "auto",
        "mpi_tasks": 2,
        "mpi_command": [sys.executable, str(shim), "-n", "{tasks}"],
    }
    adapter = SU2Adapter(**opts)
    steady = adapter.steady(surface, FLIGHT)
    np.testing.assert_allclose(steady.cp, _panel_cp0(fake, surface), atol=1e-12)
    motion = _motion(surface)
    sol = adapter.unsteady(surface, FLIGHT, motion, steady)
    np.testing.assert_allclose(sol.cp, _expected_cp(fake, surface, motion), atol=1e-12)


def test_serial_child_process_path(surface, options, tmp_path, monkeypatch, capfd):
    """One task, launcher auto: the worker runs as a plain child process (here with the
    stand-in as its pysu2); its console, progress lines included, reaches this process's
    standard output, and the run folder links the mesh relatively."""
    shim = tmp_path / "shim"
    shim.mkdir()
    (shim / "pysu2.py").write_text(f"exec(open({str(HERE / 'fake_pysu2.py')!r}).read())\n")
    monkeypatch.setenv("PYTHONPATH", f"{shim}:{ROOT}")
    fake = _load_fake()
    adapter = SU2Adapter(**{**options, "launcher": "auto"})
    steady = adapter.steady(surface, FLIGHT)
    np.testing.assert_allclose(steady.cp, _panel_cp0(fake, surface), atol=1e-12)
    motion = _motion(surface)
    sol = adapter.unsteady(surface, FLIGHT, motion, steady)
    np.testing.assert_allclose(sol.cp, _expected_cp(fake, surface, motion), atol=1e-12)
    out = capfd.readouterr().out
    n = motion.time_s.size
    assert f"[su2_worker] step {n} of {n}:" in out and "s/step" in out and "left" in out
    run = next((tmp_path / "su2").glob("unsteady-*"))
    link = run / "mesh.su2"
    assert link.is_symlink() and not Path(link.readlink()).is_absolute()
    assert "unsteady.cfg" == json.loads((run / "job.json").read_text())["cfg"]


def test_user_mesh_with_named_markers(fake, surface, tmp_path):
    mesh = _mesh_file(surface, tmp_path / "user.su2", wall="body", far="outer")
    sol = SU2Adapter(
        mesh_file=str(mesh),
        wall_marker="body",
        farfield_marker="outer",
        work_dir=str(tmp_path / "w"),
        launcher="none",
    ).steady(surface, FLIGHT)
    assert sol.converged and sol.cp.shape == (surface.n_panels,)


def test_resources():
    r = SU2Adapter.resources("unsteady", mpi_tasks=8, expected_cells=200000)
    assert r["mpi_tasks"] == 8 and set(r) == {"threads", "mpi_tasks", "mem_mb", "runtime_min"}
    small = SU2Adapter.resources("unsteady", mpi_tasks=8, expected_cells=50000)
    assert r["runtime_min"] > small["runtime_min"] and r["mem_mb"] > small["mem_mb"]
    assert SU2Adapter.resources("steady", runtime_min={"steady": 7})["runtime_min"] == 7
    assert SU2Adapter.resources("steady")["mpi_tasks"] == 1


def test_unknown_option():
    with pytest.raises(ValueError, match="unknown keys"):
        SU2Adapter(mesh="x.su2")


# ----------------------------------------------------------------------------- faults
def _one_line(exc) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def _nothing_complete(work: Path):
    assert not _complete_dirs(work, "steady") and not _complete_dirs(work, "unsteady")
    for failed in work.glob("*.failed"):
        assert not list(failed.glob("*.dat")) and not list(failed.glob("*.npz"))


def test_su2_not_found(monkeypatch, surface, options, tmp_path):
    monkeypatch.setitem(sys.modules, "pysu2", None)  # import pysu2 -> ImportError
    with pytest.raises(SU2Error) as exc:
        SU2Adapter(**options).steady(surface, FLIGHT)
    msg = _one_line(exc)
    assert "SU2 not found" in msg and "PYTHONPATH" in msg and "docs/su2.md" in msg
    assert not (tmp_path / "su2").exists()


def test_missing_marker(fake, surface, options, tmp_path):
    with pytest.raises(SU2Error) as exc:
        SU2Adapter(**{**options, "wall_marker": "body"}).steady(surface, FLIGHT)
    assert "no marker 'body'" in _one_line(exc) and "wall_marker" in str(exc.value)
    stray = _mesh_file(surface, tmp_path / "stray.su2", extra="symmetry")
    with pytest.raises(SU2Error, match="no boundary condition"):
        SU2Adapter(**{**options, "mesh_file": str(stray)}).steady(surface, FLIGHT)
    _nothing_complete(tmp_path / "su2")


@pytest.mark.parametrize("fault", ["nan", "grow"])
def test_steady_diverged(fake, surface, options, tmp_path, fault):
    fake.FAULT = fault
    with pytest.raises(SU2Error) as exc:
        SU2Adapter(**options).steady(surface, FLIGHT)
    assert "diverged" in _one_line(exc)
    _nothing_complete(tmp_path / "su2")


def test_steady_not_converged_fails_the_step(fake, surface, options, tmp_path):
    fake.FAULT = "stall"
    with pytest.raises(RuntimeError, match="did not reach its convergence criterion"):
        run_steady(surface, FLIGHT, "su2", options)
    _nothing_complete(tmp_path / "su2")


@pytest.mark.parametrize(
    ("fault", "words"), [("nan", "diverged"), ("grow", "diverged"), ("invert", "inverted cell")]
)
def test_unsteady_faults(fake, surface, options, tmp_path, fault, words):
    adapter = SU2Adapter(**options)
    steady = adapter.steady(surface, FLIGHT)
    fake.FAULT = fault
    with pytest.raises(SU2Error) as exc:
        adapter.unsteady(surface, FLIGHT, _motion(surface), steady)
    msg = _one_line(exc)
    assert words in msg and "step" in msg
    assert not _complete_dirs(tmp_path / "su2", "unsteady")
    for failed in (tmp_path / "su2").glob("unsteady-*.failed"):
        assert not list(failed.glob("*.dat")) and not list(failed.glob("*.npz"))


def test_unsteady_not_converged_fails_the_step(fake, surface, options, tmp_path):
    adapter = SU2Adapter(**options)
    steady = adapter.steady(surface, FLIGHT)
    fake.FAULT = "stall"
    law = MotionLaw.from_params(SHORT_PULSE)
    with pytest.raises(RuntimeError, match="did not converge; no cp.h5 written"):
        run_unsteady(surface, FLIGHT, _motion(surface).field_m, law, steady.cp, "su2", options)
    assert not _complete_dirs(tmp_path / "su2", "unsteady")


def test_a_failed_launch_says_what_was_launched_and_what_came_back(surface, options):
    """A launcher that exits at once with no output (as mpirun does when the job's MPI
    environment leaks into it): the one-line error names the command and its exit status."""
    opts = {**options, "launcher": "auto", "mpi_tasks": 2, "mpi_command": ["false", "{tasks}"]}
    with pytest.raises(SU2Error) as err:
        SU2Adapter(**opts).steady(surface, FLIGHT)
    msg = str(err.value)
    assert "`false 2 " in msg and "cfd_adapters.su2_worker steady steady.cfg`" in msg
    assert "ended with exit status 1; its last output: no output at all" in msg
    assert "\n" not in msg


def test_su2_fatal_error_text_is_the_message(surface, options, tmp_path):
    """SU2_MPI::Error prints a banner and exits 1: the message is SU2's own line (the
    launcher here prints the banner as SU2 8.1 does)."""
    banner = (
        'Error in "void CSolver::SetResidual_RMS(const CGeometry*, const CConfig*)": \n'
        + "-" * 73
        + "\nSU2 has diverged (Residual > 10^20 detected).\n"
        + "-" * 30
        + " Error Exit "
        + "-" * 31
        + "\n"
    )
    fake_su2 = tmp_path / "fake_su2.py"
    fake_su2.write_text(f"import sys\nsys.stdout.write({banner!r})\nsys.exit(1)\n")
    opts = {
        **options,
        "launcher": "auto",
        "mpi_tasks": 2,
        "mpi_command": [sys.executable, str(fake_su2)],
    }
    with pytest.raises(SU2Error, match=r"SU2 stopped with an error: SU2 has diverged \(Residual"):
        SU2Adapter(**opts).steady(surface, FLIGHT)


def test_workflow_options_leave_out_what_changes_no_result():
    from cfd_adapters.su2 import workflow_adapter_options

    opts = {"unsteady": {"inner_iter": 30}, "steady": {"max_iter": 9}, "expected_cells": 5}
    opts["runtime_min"] = {"steady": 20}
    steady = workflow_adapter_options("su2", opts, "steady")
    unsteady = workflow_adapter_options("su2", opts)
    assert steady == {"steady": {"max_iter": 9}, "mesh_file": "results/mesh/volume.su2"}
    assert unsteady == {**steady, "unsteady": {"inner_iter": 30}}
    assert workflow_adapter_options("surrogate", {"crossflow_eta": 0.5}) == {"crossflow_eta": 0.5}
