"""A real SU2 run, where ``import pysu2`` works (skipped otherwise): a very coarse steady solve
and a few forced-motion steps on a gmsh volume mesh of the Vega-like body."""

from pathlib import Path

import numpy as np
import pytest
import yaml

pysu2 = pytest.importorskip(
    "pysu2", reason="no real SU2: neither $SU2_RUN nor ../shared/su2/bin holds an importable pysu2"
)
pytest.importorskip("gmsh")

from cfd_adapters.contract import FlightCondition, PrescribedMotion  # noqa: E402
from cfd_adapters.su2 import SU2Adapter  # noqa: E402
from scripts.surface_mesh import build_surface_mesh  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_real_su2_steady_and_few_steps(tmp_path):
    veh = yaml.safe_load((ROOT / "config/vehicles/vega_like.yaml").read_text())
    surface = build_surface_mesh(veh["geometry"], 1.0, 12, 6)
    flight = FlightCondition(0.855, 1.0, 287.03, 0.842, 2.526)
    adapter = SU2Adapter(
        work_dir=str(tmp_path),
        steady={"max_iter": 300, "residual_minval": -5},
        unsteady={"inner_iter": 20, "residual_minval": -5, "residual_tolerance": 3.0},
    )
    steady = adapter.steady(surface, flight)
    assert steady.converged and np.all(np.isfinite(steady.cp))
    field = np.zeros((surface.n_nodes, 3))
    field[:, 2] = 1e-3
    t = 2.5e-4 * np.arange(4)
    sol = adapter.unsteady(surface, flight, PrescribedMotion(field, t, np.ones(4)), steady)
    assert sol.cp.shape == (4, surface.n_panels) and np.all(np.isfinite(sol.cp))
