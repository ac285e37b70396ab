#!/usr/bin/env bash
# Installs the build into a scratch prefix and builds + runs examples/consumer against it with
# find_package(neuromod): the install rules and the CMake package config work for users, with
# neuromod::neuromod and with the torch-free neuromod::core alone. Optional third argument: compiler
# and linker flags for the consumer (a sanitizer build's -fsanitize=..., so that the instrumented
# library finds its runtime in the consumer).
set -euo pipefail
build_dir=$1
source_dir=$2
consumer_flags=${3:-}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
cmake -S "$source_dir/examples/consumer" -B "$scratch/build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$consumer_flags" -DCMAKE_EXE_LINKER_FLAGS="$consumer_flags" > /dev/null
cmake --build "$scratch/build" > /dev/null
LD_LIBRARY_PATH="$scratch/prefix/lib:${LD_LIBRARY_PATH:-}" "$scratch/build/consumer"
# The torch-free consumer must not pull in LibTorch.
if ldd "$scratch/build/consumer_core" | grep -q libtorch; then
  echo "consumer_core links LibTorch; neuromod::core must be torch-free" >&2
  exit 1
fi
LD_LIBRARY_PATH="$scratch/prefix/lib:${LD_LIBRARY_PATH:-}" "$scratch/build/consumer_core"
