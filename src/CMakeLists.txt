# The library is built from two object libraries so that LibTorch's heavy headers (and their
# precompiled header) are only seen by the folders that need them.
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
set(_private_deps yaml-cpp PNG::PNG PkgConfig::CAIRO ${NEUROMOD_BLAS_LIBRARY})

add_library(neuromod_plain OBJECT ${_plain_sources})
target_include_directories(neuromod_plain PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(neuromod_plain PUBLIC ${_public_deps} PRIVATE ${_private_deps})
neuromod_target_options(neuromod_plain)

add_library(neuromod_torch OBJECT ${_torch_sources})
target_include_directories(neuromod_torch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(neuromod_torch PUBLIC ${_public_deps} ${TORCH_LIBRARIES} PRIVATE ${_private_deps})
target_precompile_headers(neuromod_torch PRIVATE <torch/torch.h>)
neuromod_target_options(neuromod_torch)

add_library(neuromod SHARED)
add_library(neuromod::neuromod ALIAS neuromod)
target_link_libraries(neuromod PRIVATE neuromod_plain neuromod_torch ${_private_deps}
                      PUBLIC ${_public_deps} ${TORCH_LIBRARIES})
target_include_directories(neuromod PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(neuromod PUBLIC NEUROMOD_VERSION="${PROJECT_VERSION}")
neuromod_link_mujoco(neuromod_plain neuromod)
set_target_properties(neuromod PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

file(GLOB_RECURSE _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/cli/*.cc)
list(FILTER _cli_sources EXCLUDE REGEX "_(test|benchmark)\\.cc$")
add_executable(neuromod_cli ${_cli_sources})
set_target_properties(neuromod_cli PROPERTIES OUTPUT_NAME neuromod)
target_link_libraries(neuromod_cli PRIVATE neuromod CLI11::CLI11 yaml-cpp)
target_compile_definitions(neuromod_cli PRIVATE NEUROMOD_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  NEUROMOD_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/neuromod/configs")
neuromod_target_options(neuromod_cli)
