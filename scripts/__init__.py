"""Workflow steps of the launch-vehicle aeroelastic stability workflow.

Each ``scripts/<step>.py`` holds pure functions on top and a small ``main(snakemake)`` at the
bottom; shared pieces (HDF5 layer, units, logging) live in their own modules.
"""

__version__ = "0.1.0"
