#!/usr/bin/env bash
# Install jamlab's build and test dependencies from Debian 12 packages.
# Idempotent: apt-get skips what is already installed.
#   scripts/install-deps.sh          build + test dependencies
#   scripts/install-deps.sh --bench  also the peers used by tests/bench (LAMMPS)
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev            # Eigen 3.4: small vector algebra
  libhdf5-dev              # HDF5 1.10 C API: the ledger
  nlohmann-json3-dev       # configs and provenance
  libspdlog-dev            # logging (experiments/ only)
  libgtest-dev libgmock-dev
  libbenchmark-dev         # Google Benchmark micro-benchmarks
  libcli11-dev             # the jamlab command line
  libxxhash-dev            # XXH3-128 state hashes
  librandom123-dev         # Philox counter-based RNG
  python3-h5py             # tests/ledger: h5py reads a ledger
  python3-matplotlib       # examples/analyse.py draws Fig. 3-5
  voro++-dev               # analysis/: Voronoi cells for the local packing fraction
  gnuplot-nox              # jamlab report: PNG/SVG figures (cairo terminals)
  povray                   # jamlab render: the picture of the packing (Fig. 1)
  openmpi-bin libopenmpi-dev   # jamlab sweep run --mpi (-DJAMLAB_MPI=ON) and its test
  slurmctld slurmd slurm-client munge  # tests/cluster/slurm_sweep.sh: a one-node Slurm
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(lammps)
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
