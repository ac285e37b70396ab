# The Python package `neuromod`: the C++ module `neuromod._neuromod` (pybind11) and the pure-Python
# layer around it. Built when pybind11 (pybind11-dev) and the Python headers (python3-dev) are
# found; skipped otherwise. In the build tree, `PYTHONPATH=build/python` makes it importable;
# `cmake --install` puts it into the interpreter's site-packages for the install prefix.
set(PYBIND11_FINDPYTHON ON)
# Debian's interpreter (with python3-numpy and python3-pytest) unless told otherwise, so that a
# pyenv/conda `python3` earlier on PATH does not get a module it cannot import numpy into.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "neuromod Python bindings: skipped (need python3-dev and pybind11-dev)")
  return()
endif()
message(STATUS "neuromod Python bindings: Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION}")

set(_package_dir ${CMAKE_CURRENT_BINARY_DIR}/neuromod)
file(GLOB _module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
pybind11_add_module(neuromod_python MODULE NO_EXTRAS ${_module_sources})
set_target_properties(neuromod_python PROPERTIES OUTPUT_NAME _neuromod
                                                 LIBRARY_OUTPUT_DIRECTORY ${_package_dir}
                                                 # The registries are function-local statics of
                                                 # header templates: shared with libneuromod only
                                                 # when the module exports them too.
                                                 CXX_VISIBILITY_PRESET default
                                                 VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(neuromod_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# `neuromod.run` is the CLI's run flow itself (same options, outputs and run-directory rules).
target_link_libraries(neuromod_python PRIVATE neuromod_run_flow neuromod CLI11::CLI11 yaml-cpp)
# pybind11 costs ≈ 15–20 s of compiler time per unit: the bindings compile in two batches.
if(NEUROMOD_UNITY_BUILD)
  set_target_properties(neuromod_python PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
endif()
neuromod_target_options(neuromod_python)

# The pure-Python files, copied next to the module (re-copied when they change).
file(GLOB _python_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/neuromod CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/*.py ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/py.typed)
foreach(f IN LISTS _python_files)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/neuromod/${f} ${_package_dir}/${f} COPYONLY)
endforeach()

# Install into the interpreter's site-packages under the install prefix (Debian:
# <prefix>/lib/python3.X/dist-packages, on sys.path for /usr/local), as a path relative to the
# prefix so that `cmake --install --prefix P` relocates it; overridable.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import site; print(site.getsitepackages(['${CMAKE_INSTALL_PREFIX}'])[-1])"
  OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
file(RELATIVE_PATH _site_relative ${CMAKE_INSTALL_PREFIX} ${_site})
set(NEUROMOD_PYTHON_INSTALL_DIR "${_site_relative}" CACHE PATH
    "Where `cmake --install` puts the neuromod package (relative to the prefix, or absolute)")
# The module finds libneuromod relative to itself (both move with the prefix).
if(IS_ABSOLUTE "${NEUROMOD_PYTHON_INSTALL_DIR}")
  set(_module_dir "${NEUROMOD_PYTHON_INSTALL_DIR}/neuromod")
else()
  set(_module_dir "${CMAKE_INSTALL_PREFIX}/${NEUROMOD_PYTHON_INSTALL_DIR}/neuromod")
endif()
file(RELATIVE_PATH _to_libdir ${_module_dir} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(neuromod_python PROPERTIES
  INSTALL_RPATH "$ORIGIN/${_to_libdir};${CMAKE_INSTALL_FULL_LIBDIR}")
install(TARGETS neuromod_python LIBRARY DESTINATION ${NEUROMOD_PYTHON_INSTALL_DIR}/neuromod)
foreach(f IN LISTS _python_files)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/neuromod/${f}
          DESTINATION ${NEUROMOD_PYTHON_INSTALL_DIR}/neuromod)
endforeach()

if(NEUROMOD_BUILD_TESTS)
  # pytest over python/tests with the build-tree package; NEUROMOD_CLI for the cross-checks
  # against the C++ side as the CLI prints it.
  add_test(NAME python_tests
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}
                   NEUROMOD_CLI=$<TARGET_FILE:neuromod_cli>
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 300)
endif()
