# Test files (*_test.cc side by side with the code they test, or here for cross-cutting suites
# such as the environment conformance suite and the CLI tests) compile into a few executables:
# one per area (the folder under src/neuromod/, the system under systems/, or "cli" for tests/),
# the files that use LibTorch apart from those that do not, each in unity batches (issue 21 §4:
# 91 test executables had been half of a first build's compiler time). Each file is still its own
# CTest test, named after it, in its own process: `<executable> --test_file=<name>.cc` runs only
# that file's tests (tests/testing/test_main.cc). In the source, each file's helpers live in a
# namespace named after the file, so that files batched together cannot collide.
file(GLOB_RECURSE _test_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/neuromod/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(NEUROMOD_EXCLUDE_SOURCES_REGEX)
  list(FILTER _test_sources EXCLUDE REGEX "${NEUROMOD_EXCLUDE_SOURCES_REGEX}")
endif()
neuromod_filter_mujoco_sources(_test_sources)
# Files that stay alone in their executable: ctgraph_test replaces the global operator new (to
# count allocations), which would apply to every test linked with it.
set(_standalone_tests ctgraph_test)
set(NEUROMOD_TEST_BATCH_SIZE 6 CACHE STRING "Test files per unity batch (NEUROMOD_UNITY_BUILD)")

# Test files that include LibTorch share one precompiled header.
add_library(neuromod_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/pch_anchor.cc)
target_link_libraries(neuromod_test_pch PUBLIC neuromod GTest::gtest GTest::gmock)
target_precompile_headers(neuromod_test_pch PUBLIC
                          ${PROJECT_SOURCE_DIR}/src/neuromod/nn/libtorch.h <gtest/gtest.h>)
# The PCH is only usable with the flags the test executables compile with (-fPIE, warnings).
set_target_properties(neuromod_test_pch PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_compile_options(neuromod_test_pch PRIVATE -fPIE)
neuromod_target_options(neuromod_test_pch)
# The grouped executables' main(): runs the tests of the file given by --test_file.
add_library(neuromod_test_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/testing/test_main.cc)
target_link_libraries(neuromod_test_main PUBLIC GTest::gtest)
neuromod_target_options(neuromod_test_main)

set(_test_groups "")
foreach(src IN LISTS _test_sources)
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
  if(rel MATCHES "^src/neuromod/systems/([a-z_]+)/")
    set(group ${CMAKE_MATCH_1})
  elseif(rel MATCHES "^src/neuromod/([a-z_]+)/")
    set(group ${CMAKE_MATCH_1})
  else()
    set(group cli)
  endif()
  neuromod_needs_torch(${src} _uses_torch)
  if(name IN_LIST _standalone_tests)
    set(group ${name}_alone)
  elseif(NOT _uses_torch)
    set(group ${group}_notorch)
  endif()
  list(APPEND _test_group_sources_${group} ${src})
  list(APPEND _test_group_files_${group} ${name})
  set(_test_group_torch_${group} ${_uses_torch})
  if(NOT group IN_LIST _test_groups)
    list(APPEND _test_groups ${group})
  endif()
endforeach()

foreach(group IN LISTS _test_groups)
  set(exe tests_${group})
  add_executable(${exe} ${_test_group_sources_${group}})
  target_link_libraries(${exe} PRIVATE neuromod neuromod_test_main GTest::gtest GTest::gmock)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE
    NEUROMOD_CLI_PATH="$<TARGET_FILE:neuromod_cli>"
    NEUROMOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(_test_group_torch_${group})
    target_precompile_headers(${exe} REUSE_FROM neuromod_test_pch)
  endif()
  if(NEUROMOD_UNITY_BUILD)
    set_target_properties(${exe} PROPERTIES UNITY_BUILD ON
                                            UNITY_BUILD_BATCH_SIZE ${NEUROMOD_TEST_BATCH_SIZE})
  endif()
  add_dependencies(${exe} neuromod_cli)
  neuromod_target_options(${exe})
  foreach(name IN LISTS _test_group_files_${group})
    add_test(NAME ${name} COMMAND ${exe} --test_file=${name}.cc)
    set_tests_properties(${name} PROPERTIES TIMEOUT 600)
    if(NEUROMOD_SANITIZE)
      # Instrumented code runs several times slower (penna_cli_test took 448 s here under ASan).
      set_tests_properties(${name} PROPERTIES TIMEOUT 1800)
      # Leak reports would list LibTorch's and the registries' process-lifetime allocations; a
      # sanitizer error fails the test (and the CLI the test runs) with a report on stderr.
      set_tests_properties(${name} PROPERTIES ENVIRONMENT
        "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
    endif()
    set(_test_executable_${name} ${exe})
  endforeach()
endforeach()

# Tests that run the Python analysis tools use Debian's interpreter, which has the numpy and
# scipy of scripts/install_deps.sh (a python3 earlier on PATH may lack them).
if(DEFINED _test_executable_penna_tmaze_controller_test)
  if(EXISTS /usr/bin/python3)
    set(_neuromod_tools_python /usr/bin/python3)
  else()
    find_program(_neuromod_tools_python python3 REQUIRED)
  endif()
  target_compile_definitions(${_test_executable_penna_tmaze_controller_test} PRIVATE
                             NEUROMOD_TOOLS_PYTHON="${_neuromod_tools_python}")
endif()
# Tests that hash reference datasets (SHA-256 from OpenSSL libcrypto).
if(DEFINED _test_executable_ctgraph_images_test)
  target_link_libraries(${_test_executable_ctgraph_images_test} PRIVATE OpenSSL::Crypto)
endif()

# The installed package works for a user project.
# A sanitizer build's consumer is instrumented too (the library needs the sanitizer runtime).
if(NEUROMOD_SANITIZE)
  list(JOIN _neuromod_sanitize " " _consumer_flags)
else()
  set(_consumer_flags "")
endif()
add_test(NAME install_consumer_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} "${_consumer_flags}")
set_tests_properties(install_consumer_test PROPERTIES TIMEOUT 600)
if(NEUROMOD_SANITIZE)
  set_tests_properties(install_consumer_test PROPERTIES ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

# Code, configs, docs and tools cite upstream sources and docs/reference/, never paths users do
# not have (the rule cannot regress).
add_test(NAME source_citations_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/source_citations_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(source_citations_test PROPERTIES TIMEOUT 60)

# docs/results.md: every checked table is what `neuromod report` computes from the committed
# results/ folders, and an edited number is caught (tools/check_results_page.py).
add_test(NAME results_page_test
         COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/check_results_page.py
                 --neuromod $<TARGET_FILE:neuromod_cli> --root ${PROJECT_SOURCE_DIR} --self-test)
set_tests_properties(results_page_test PROPERTIES TIMEOUT 300)

# The grouped executables' main refuses a file it has no tests from (a misrouted CTest entry
# fails instead of passing with zero tests).
if(TARGET tests_core_notorch)
  add_test(NAME test_main_refuses_unknown_file
           COMMAND tests_core_notorch --test_file=no_such_test.cc)
  set_tests_properties(test_main_refuses_unknown_file PROPERTIES WILL_FAIL TRUE TIMEOUT 60)
endif()
