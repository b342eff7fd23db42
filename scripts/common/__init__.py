"""Shared layers: HDF5 files, artefact records, logging, configuration checks, code hashes,
figure files, the reuse map and the results inspector."""
