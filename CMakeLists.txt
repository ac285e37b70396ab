cmake_minimum_required(VERSION 3.25)
project(neuromod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NEUROMOD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NEUROMOD_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(NEUROMOD_WERROR "Treat warnings in neuromod's own code as errors" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer over neuromod's own code, the tests and the CLI
# (LibTorch and the other system libraries stay uninstrumented). A separate build directory:
#   cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNEUROMOD_SANITIZE=ON
# The Python bindings are left out (the interpreter would need the ASan runtime preloaded).
option(NEUROMOD_SANITIZE "Build with -fsanitize=address,undefined (see README)" OFF)
if(NEUROMOD_SANITIZE)
  # vptr checks are off: they need type information of LibTorch's uninstrumented classes.
  set(_neuromod_sanitize -fsanitize=address,undefined -fno-sanitize=vptr
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${_neuromod_sanitize})
  add_link_options(${_neuromod_sanitize})
  set(NEUROMOD_BUILD_PYTHON OFF CACHE BOOL "" FORCE)
endif()

# The linker: GNU gold when the compiler accepts it (binutils ships it), ≈ 6× faster than the
# default ld.bfd on the ~100 executables that link LibTorch (0.2 s against 1.3 s per test binary
# here). -DNEUROMOD_LINKER=bfd|lld|mold picks another; an empty value keeps the compiler's default.
set(NEUROMOD_LINKER "gold" CACHE STRING "Linker passed as -fuse-ld= (empty: compiler default)")
if(NEUROMOD_LINKER)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=${NEUROMOD_LINKER}" NEUROMOD_LINKER_WORKS_${NEUROMOD_LINKER})
  if(NEUROMOD_LINKER_WORKS_${NEUROMOD_LINKER})
    add_link_options("-fuse-ld=${NEUROMOD_LINKER}")
  else()
    message(STATUS "neuromod: -fuse-ld=${NEUROMOD_LINKER} not supported; the default linker is used")
  endif()
endif()

include(GNUInstallDirs)
include(cmake/NeuromodDependencies.cmake)
include(cmake/NeuromodMpi.cmake)
include(cmake/NeuromodMujoco.cmake)
include(cmake/NeuromodTargets.cmake)
include(cmake/NeuromodTorchScan.cmake)

add_subdirectory(src)
if(NEUROMOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NEUROMOD_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# The Python package (when pybind11-dev and python3-dev are installed; docs/python.md).
option(NEUROMOD_BUILD_PYTHON "Build the Python bindings when pybind11 and Python are found" ON)
if(NEUROMOD_BUILD_PYTHON)
  add_subdirectory(python)
endif()

include(cmake/NeuromodInstall.cmake)
