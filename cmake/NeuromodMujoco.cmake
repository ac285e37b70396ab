# MuJoCo (Debian's libmujoco-dev, MuJoCo 2.2.2, C API) for the physics environments under
# src/neuromod/envs/mujoco/ (Half-Cheetah). Optional: NEUROMOD_WITH_MUJOCO is on when the library
# is found; without it those environments and their tests are left out of the build.
#
# The header and library are looked up directly rather than through mujocoConfig.cmake, whose
# find_dependency(OpenGL) would require GL development files the simulation never uses (the
# environments only step the physics; nothing is rendered with OpenGL).
find_path(NEUROMOD_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(NEUROMOD_MUJOCO_LIBRARY NAMES mujoco)
if(NEUROMOD_MUJOCO_INCLUDE_DIR AND NEUROMOD_MUJOCO_LIBRARY)
  set(_neuromod_mujoco_found ON)
else()
  set(_neuromod_mujoco_found OFF)
endif()
option(NEUROMOD_WITH_MUJOCO "Build the MuJoCo physics environments (Half-Cheetah)"
       ${_neuromod_mujoco_found})
if(NEUROMOD_WITH_MUJOCO AND NOT _neuromod_mujoco_found)
  message(FATAL_ERROR "NEUROMOD_WITH_MUJOCO is ON but MuJoCo was not found "
                      "(install libmujoco-dev: scripts/install_deps.sh)")
endif()
if(NEUROMOD_WITH_MUJOCO)
  message(STATUS "neuromod: MuJoCo found (${NEUROMOD_MUJOCO_LIBRARY}); building the physics "
                 "environments cheetah-dir and cheetah-vel")
  add_library(neuromod_mujoco INTERFACE IMPORTED)
  target_include_directories(neuromod_mujoco SYSTEM INTERFACE ${NEUROMOD_MUJOCO_INCLUDE_DIR})
  target_link_libraries(neuromod_mujoco INTERFACE ${NEUROMOD_MUJOCO_LIBRARY})
elseif(_neuromod_mujoco_found)
  message(STATUS "neuromod: MuJoCo found but NEUROMOD_WITH_MUJOCO=OFF; the physics environments "
                 "cheetah-dir and cheetah-vel and their tests are left out")
else()
  message(WARNING "neuromod: MuJoCo NOT found (Debian package libmujoco-dev); the physics "
                  "environments cheetah-dir and cheetah-vel and their tests are left out")
endif()

# Sources and tests of the physics environments (filtered out of `list_var` without MuJoCo).
set(NEUROMOD_MUJOCO_SOURCES_REGEX "/neuromod/envs/mujoco/")
function(neuromod_filter_mujoco_sources list_var)
  if(NOT NEUROMOD_WITH_MUJOCO)
    set(_list ${${list_var}})
    list(FILTER _list EXCLUDE REGEX "${NEUROMOD_MUJOCO_SOURCES_REGEX}")
    set(${list_var} ${_list} PARENT_SCOPE)
  endif()
endfunction()

# Links MuJoCo privately into the library targets and tells the model lookup
# (envs/mujoco/model_file.cc) where the configs live: the MJCF file is installed with them.
# Called from src/CMakeLists.txt, where the source file properties are visible.
function(neuromod_link_mujoco)
  if(NEUROMOD_WITH_MUJOCO)
    foreach(target IN LISTS ARGN)
      target_link_libraries(${target} PRIVATE neuromod_mujoco)
    endforeach()
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/envs/mujoco/model_file.cc
      PROPERTIES COMPILE_DEFINITIONS
      "NEUROMOD_SOURCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/configs\";NEUROMOD_INSTALL_CONFIG_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/neuromod/configs\"")
    # The meta-RL task families (systems/metarl/tasks.cc) know the Half-Cheetah tasks only when
    # the environment is built; a per-file definition keeps every other compile line unchanged.
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/systems/metarl/tasks.cc
      PROPERTIES COMPILE_DEFINITIONS "NEUROMOD_WITH_MUJOCO=1")
  endif()
endfunction()
