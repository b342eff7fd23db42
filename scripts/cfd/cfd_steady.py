"""Step: steady reference CFD solve at the flight point, through the configured adapter."""

import logging

import numpy as np

from cfd_adapters import FlightCondition, SurfaceMesh, make_adapter
from scripts.common.artefacts import SteadyCp

log = logging.getLogger(__name__)


def run_steady(surface: SurfaceMesh, flight: FlightCondition, adapter_name: str, options: dict):
    """Run the adapter's steady solve; fail loudly when it did not converge."""
    adapter = make_adapter(adapter_name, options)
    sol = adapter.steady(surface, flight)
    if not sol.converged:
        raise RuntimeError(
            f"steady {adapter_name} solve did not reach its convergence criterion; raise the "
            "iteration limit or check the mesh (no steady.h5 written)"
        )
    if sol.cp.shape != (surface.n_panels,) or not np.all(np.isfinite(sol.cp)):
        raise RuntimeError(f"steady {adapter_name} solve returned a bad Cp field (NaN or shape)")
    return adapter, sol


def main(snakemake) -> None:
    from scripts.common.logs import setup_logging

    setup_logging(snakemake, capture_console=True)
    p = snakemake.params
    flight = FlightCondition(**p.flight)
    surface = SurfaceMesh.read(snakemake.input.surface)
    adapter, sol = run_steady(surface, flight, p.adapter, p.adapter_options)
    log.info(
        "steady %s: Cp in [%.4f, %.4f] on %d panels",
        adapter.name,
        sol.cp.min(),
        sol.cp.max(),
        surface.n_panels,
    )
    steady = SteadyCp(
        sol.cp, flight.as_dict(), (adapter.name, adapter.version), sol.history, sol.fields
    )
    steady.to_h5(
        snakemake.output[0], params={"flight": p.flight, "adapter_options": p.adapter_options}
    )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
