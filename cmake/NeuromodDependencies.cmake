# Every dependency comes from a Debian 12 package (see README "Setup").
find_package(Torch REQUIRED)            # libtorch-dev (LibTorch 1.13, CPU)
# TorchConfig.cmake sets TORCH_CUDA_LIBRARIES only for a LibTorch built with CUDA (an upstream
# CUDA LibTorch through CMAKE_PREFIX_PATH; docs/pearl.md, "GPU"): PEARL's `device: cuda` needs it.
if(TORCH_CUDA_LIBRARIES)
  message(STATUS "neuromod: LibTorch ${Torch_VERSION} with CUDA (${Torch_DIR}): PEARL's device: cuda is available")
else()
  message(STATUS "neuromod: LibTorch ${Torch_VERSION} without CUDA (${Torch_DIR}): CPU only; PEARL's device: cuda is refused")
endif()
find_package(CLI11 REQUIRED)            # libcli11-dev
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev
find_package(yaml-cpp REQUIRED)         # libyaml-cpp-dev
find_package(PNG REQUIRED)              # libpng-dev
find_package(Threads REQUIRED)
# CBLAS entry points for the hand-differentiated masked layers (libblas-dev's link name; at run
# time libblas.so.3 resolves to OpenBLAS through Debian's alternatives, as for LibTorch).
find_library(NEUROMOD_BLAS_LIBRARY NAMES blas REQUIRED)
# glibc's vector math library (libc6-dev, glibc ≥ 2.35 for tanhf): the vectorised tanh of the
# element-wise kernels (nn/kernels.h TanhInPlace); without it they fall back to std::tanh.
find_library(NEUROMOD_MVEC_LIBRARY NAMES mvec)
find_package(PkgConfig REQUIRED)        # pkg-config
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # libcairo2-dev (PNG figures)
find_package(OpenSSL REQUIRED)          # libssl-dev (SHA-256 of checkpoint files and datasets)
if(NEUROMOD_BUILD_TESTS)
  find_package(GTest REQUIRED)          # libgtest-dev, libgmock-dev
endif()
if(NEUROMOD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)      # libbenchmark-dev
endif()
