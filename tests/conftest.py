"""Shared fixtures: the Vega-like vehicle, its selected modes on a test surface mesh, and the
GAF identified through the same functions the workflow steps call."""

import os
import sys
from pathlib import Path

# one BLAS thread in each test process (before numpy is imported): the lanes share two cores,
# and OpenBLAS's threads spinning against the other processes slow every step that solves
# (benchmarks/parse_time.py); Snakemake gives each step job its own threads the same way
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# the MPI ranks of the SU2 tests give up their core while they wait for each other (Open MPI
# polls by default): the other lanes' processes share the same two cores
os.environ.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")

import pytest
import yaml

from cfd_adapters.contract import FlightCondition
from scripts.mesh.rigid_sections import expand_rigid_sections
from scripts.mesh.surface_mesh import build_surface_mesh
from scripts.structure.structure import build_beam_model, free_free_modes, select_modes

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def _find_su2() -> Path | None:
    """The folder of a real SU2 (``SU2_CFD``, ``pysu2.py``): ``$SU2_RUN``, else the shared
    build beside the project (``../shared/su2/bin``); None where there is neither."""
    for cand in (os.environ.get("SU2_RUN"), ROOT.parent / "shared" / "su2" / "bin"):
        if cand and (Path(cand) / "pysu2.py").is_file():
            return Path(cand).resolve()
    return None


def _find_su2_mpi() -> Path | None:
    """An MPI build of SU2: ``$SU2_MPI_RUN``, else ``../shared/su2-mpi/bin``; None without."""
    for cand in (os.environ.get("SU2_MPI_RUN"), ROOT.parent / "shared" / "su2-mpi" / "bin"):
        if cand and (Path(cand) / "pysu2.py").is_file():
            return Path(cand).resolve()
    return None


SU2_BIN = _find_su2()
SU2_MPI_BIN = _find_su2_mpi()
if SU2_BIN is not None:
    # importable here and in every child process the tests start (Snakemake, SU2 workers)
    os.environ["SU2_RUN"] = str(SU2_BIN)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(SU2_BIN), os.environ.get("PYTHONPATH")) if p
    )
    sys.path.insert(0, str(SU2_BIN))
if SU2_MPI_BIN is not None:
    os.environ["SU2_MPI_RUN"] = str(SU2_MPI_BIN)  # for the tests that run it in child processes

from surrogate_chain import identify_surrogate_gaf  # noqa: E402

REFERENCE_FLIGHT = dict(
    mach=0.855, alpha_deg=1.0, speed_m_s=287.03, density_kg_m3=0.842, reference_length_m=2.526
)
DEFAULT_MOTION = dict(
    law="gaussian", amplitude=0.325, window_s=0.05, kappa=0.1, time_step_s=2.5e-4, record_s=0.2
)


@pytest.fixture(scope="session")
def vehicle() -> dict:
    return yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())


@pytest.fixture(scope="session")
def flight() -> FlightCondition:
    return FlightCondition(**REFERENCE_FLIGHT)


@pytest.fixture(scope="session")
def modes(vehicle):
    fe = free_free_modes(build_beam_model(vehicle["structure"]))
    return select_modes(fe, n_modes=8, strain_energy_threshold=0.2)


@pytest.fixture(scope="session")
def surface(vehicle):
    return build_surface_mesh(vehicle["geometry"], 0.15, 32, 12)


@pytest.fixture(scope="session")
def psi(modes, surface):
    nodes = expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.nodes_m)
    cents = expand_rigid_sections(modes.beam_x_m, modes.shapes, surface.panel_geometry().centroid_m)
    return nodes, cents


@pytest.fixture(scope="session")
def identified(modes, surface, psi, flight):
    """(GAF, adapter): the identification chain of the workflow on the surrogate."""
    return identify_surrogate_gaf(modes, surface, psi, flight)


#: the lanes beside the SLURM tests, which mostly wait for the scheduler: the tests of the real
#: SU2 (on one core and on two MPI ranks) beside the one that waits for SLURM's time limit, the
#: SU2 campaign and the bad-input dry runs beside the other SLURM tests; none of them uses the
#: small campaign's session fixtures, which stay in the main lane (built once)
BESIDE_SLURM = {
    "test_su2_real.py": "slurm_time_limit",
    "test_su2_mpi.py": "slurm_time_limit",
    "test_su2_workflow.py": "slurm",
    "test_bad_input.py": "slurm",
}


def pytest_collection_modifyitems(config, items):
    """Three lanes under pytest-xdist (``-n 3 --dist loadgroup``, pyproject's addopts): the SLURM
    tests in one worker, the one that waits for SLURM's time limit in a second, each with the
    CPU-bound tests of BESIDE_SLURM that need no session fixture of the small campaign; all
    others in the third, so that every session fixture is built once. Measured in CI: the
    main lane's tests took 852 s and the two SLURM lanes' 310 s and 199 s before the move."""
    for item in items:
        if item.path.name in BESIDE_SLURM:
            lane = BESIDE_SLURM[item.path.name]
        elif item.path.name != "test_slurm.py":
            lane = "main"
        elif item.originalname.startswith("test_a_job_over_its_time_limit"):
            lane = "slurm_time_limit"
        else:
            lane = "slurm"
        item.add_marker(pytest.mark.xdist_group(lane))
