# Two libraries, so that LibTorch's heavy headers (and their precompiled header) are only seen
# by the folders that need them, and torch-free users can link neuromod_core alone.
set(NEUROMOD_TORCH_DIRS nn rl agents systems)

file(GLOB_RECURSE _all_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/*.cc)
list(FILTER _all_sources EXCLUDE REGEX "_(test|benchmark)\\.cc$")
list(FILTER _all_sources EXCLUDE REGEX "/neuromod/cli/")
# Developer option: leave folders out of a private build (e.g. "/rl/|/nn/") while they are
# being rewritten; never set in CI.
set(NEUROMOD_EXCLUDE_SOURCES_REGEX "" CACHE STRING "Regex of library sources to leave out")
if(NEUROMOD_EXCLUDE_SOURCES_REGEX)
  list(FILTER _all_sources EXCLUDE REGEX "${NEUROMOD_EXCLUDE_SOURCES_REGEX}")
endif()
neuromod_filter_mujoco_sources(_all_sources)
set(_torch_sources "")
set(_plain_sources "")
foreach(src IN LISTS _all_sources)
  set(_is_torch FALSE)
  foreach(dir IN LISTS NEUROMOD_TORCH_DIRS)
    if(src MATCHES "/neuromod/${dir}/")
      set(_is_torch TRUE)
    endif()
  endforeach()
  if(_is_torch)
    list(APPEND _torch_sources ${src})
  else()
    list(APPEND _plain_sources ${src})
  endif()
endforeach()

set(_public_deps nlohmann_json::nlohmann_json Threads::Threads)
set(_core_private_deps yaml-cpp PNG::PNG PkgConfig::CAIRO OpenSSL::Crypto)

# neuromod_core: the torch-free layer (core, env, envs, metrics, report, lifelong protocol,
# experiment layer, evolution) — what a user needs for the environments, the protocol and the
# reports without LibTorch.
add_library(neuromod_core SHARED ${_plain_sources})
add_library(neuromod::core ALIAS neuromod_core)
target_include_directories(neuromod_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(neuromod_core PUBLIC ${_public_deps} PRIVATE ${_core_private_deps})
target_compile_definitions(neuromod_core PUBLIC NEUROMOD_VERSION="${PROJECT_VERSION}")
set_target_properties(neuromod_core PROPERTIES VERSION ${PROJECT_VERSION}
                                               SOVERSION ${PROJECT_VERSION_MAJOR}
                                               EXPORT_NAME core)
neuromod_target_options(neuromod_core)
# evolution/ (PENN-A) is torch-free; only its communicator sees MPI.
neuromod_use_mpi(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/evolution/communicator.cc neuromod_core)
# MuJoCo lives in envs/mujoco/, i.e. in the torch-free layer.
neuromod_link_mujoco(neuromod_core)

# neuromod: the LibTorch layer (nn, rl, agents, systems) over neuromod_core. `neuromod::neuromod`
# is everything.
add_library(neuromod SHARED ${_torch_sources})
add_library(neuromod::neuromod ALIAS neuromod)
target_include_directories(neuromod PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(neuromod PUBLIC neuromod_core ${TORCH_LIBRARIES}
                               PRIVATE ${NEUROMOD_BLAS_LIBRARY})
if(NEUROMOD_MVEC_LIBRARY AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_link_libraries(neuromod PRIVATE ${NEUROMOD_MVEC_LIBRARY})
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/nn/kernels.cc PROPERTIES
                              COMPILE_DEFINITIONS NEUROMOD_HAVE_MVEC=1)
endif()
target_precompile_headers(neuromod PRIVATE
                          ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/nn/libtorch.h)
# Sources of these folders that do not use LibTorch (configs, reports, run plumbing) compile
# without it: the PCH alone costs ≈ 9 s of compiler time per unit (cmake/NeuromodTorchScan.cmake).
neuromod_skip_pch_unless_torch(${_torch_sources})
# Unity build of the torch layer: its torch units compile in batches of 8, so that each batch pays
# the PCH's fixed cost (≈ 6 s) and the shared template instantiations once instead of per file
# (issue 21 §4). Turn it off while editing these folders (-DNEUROMOD_UNITY_BUILD=OFF): a change
# then recompiles one file instead of its batch.
option(NEUROMOD_UNITY_BUILD "Compile the torch layer's sources in batches (faster first build)" ON)
if(NEUROMOD_UNITY_BUILD)
  set_target_properties(neuromod PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
set_target_properties(neuromod PROPERTIES VERSION ${PROJECT_VERSION}
                                          SOVERSION ${PROJECT_VERSION_MAJOR})
neuromod_target_options(neuromod)
# nn/small_matmul's AVX2 + FMA kernels (dispatched at run time; torch-free, so no PCH).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/nn/small_matmul_avx2.cc
                            PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma" SKIP_PRECOMPILE_HEADERS ON
                                       SKIP_UNITY_BUILD_INCLUSION ON)
# ... and its AVX-512 forward.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/nn/small_matmul_avx512.cc
                            PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mfma"
                                       SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)

# The run flow (`neuromod run`, cli/run_command.cc and its helpers) is shared by the CLI and the
# Python module's neuromod.run: compiled once, position-independent for the module.
set(_run_flow_sources ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/cli/run_command.cc
                      ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/cli/cli_util.cc)
add_library(neuromod_run_flow OBJECT ${_run_flow_sources})
set_target_properties(neuromod_run_flow PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(neuromod_run_flow PUBLIC neuromod CLI11::CLI11 yaml-cpp)
target_compile_definitions(neuromod_run_flow PRIVATE
  NEUROMOD_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  NEUROMOD_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/neuromod/configs")
neuromod_target_options(neuromod_run_flow)

file(GLOB_RECURSE _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/cli/*.cc)
list(FILTER _cli_sources EXCLUDE REGEX "_(test|benchmark)\\.cc$")
list(REMOVE_ITEM _cli_sources ${_run_flow_sources})
add_executable(neuromod_cli ${_cli_sources})
set_target_properties(neuromod_cli PROPERTIES OUTPUT_NAME neuromod)
target_link_libraries(neuromod_cli PRIVATE neuromod_run_flow neuromod CLI11::CLI11 yaml-cpp)
# CLI11 and nlohmann-json cost ≈ 15–20 s of compiler time per unit: the commands compile together.
if(NEUROMOD_UNITY_BUILD)
  set_target_properties(neuromod_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)
endif()
neuromod_target_options(neuromod_cli)
