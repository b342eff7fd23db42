#!/usr/bin/env bash
# Open MPI (Debian's openmpi-bin) and mpi4py in the venv, for the tests on an MPI build of SU2
# (tests/adapters/test_su2_mpi.py). Run by .ci/run only where such a build is present; installs
# only what is missing. The project ships no SU2 (docs/su2.md).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v mpirun >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openmpi-bin >/dev/null
  else
    echo "install_mpi: no mpirun, and no root apt-get to install openmpi-bin: MPI tests will skip"
    exit 0
  fi
fi
.venv/bin/pip install -q -e '.[mpi]'
