#!/usr/bin/env bash
# Installs every build and test dependency of neuromod from Debian 12 packages (run as root).
# Skips apt entirely when everything is already installed.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libtorch-dev            # LibTorch 1.13 C++ API (CPU)
  libopenblas0-pthread    # fast BLAS for LibTorch (reference BLAS is ~10x slower)
  libblas-dev             # link name of the CBLAS calls in nn/blas.cc (runs on OpenBLAS)
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  libpng-dev libcairo2-dev fonts-dejavu-core   # PNG figures with text
  libssl-dev              # SHA-256 in the dataset tests
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin   # optional: PENN-A populations over MPI ranks (mpirun)
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python package (docs/python.md)
  python3-scipy           # analysis tools (tools/penna_tmaze_controller.py's linear programmes)
  libmujoco-dev           # MuJoCo 2.2.2 C API: the Half-Cheetah environments (optional in CMake)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
