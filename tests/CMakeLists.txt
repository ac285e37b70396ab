# One test binary per *_test.cc file (side by side with the code it tests, or here for
# cross-cutting suites such as the environment conformance suite and the CLI tests).
file(GLOB_RECURSE _test_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/neuromod/*_test.cc ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
# Test files that include LibTorch share one precompiled header.
add_library(neuromod_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/pch_anchor.cc)
target_link_libraries(neuromod_test_pch PUBLIC neuromod GTest::gtest GTest::gmock)
target_precompile_headers(neuromod_test_pch PUBLIC
                          ${PROJECT_SOURCE_DIR}/src/neuromod/nn/libtorch.h <gtest/gtest.h>)
# The PCH is only usable with the flags the test executables compile with (-fPIE, warnings).
set_target_properties(neuromod_test_pch PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_compile_options(neuromod_test_pch PRIVATE -fPIE)
neuromod_target_options(neuromod_test_pch)
if(NEUROMOD_EXCLUDE_SOURCES_REGEX)
  list(FILTER _test_sources EXCLUDE REGEX "${NEUROMOD_EXCLUDE_SOURCES_REGEX}")
endif()
neuromod_filter_mujoco_sources(_test_sources)
foreach(src IN LISTS _test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE neuromod GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    NEUROMOD_CLI_PATH="$<TARGET_FILE:neuromod_cli>"
    NEUROMOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Tests that include LibTorch, directly or through neuromod's headers, share the PCH.
  neuromod_needs_torch(${src} _uses_torch)
  if(_uses_torch)
    target_precompile_headers(${name} REUSE_FROM neuromod_test_pch)
  endif()
  add_dependencies(${name} neuromod_cli)
  neuromod_target_options(${name})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
  if(NEUROMOD_SANITIZE)
    # Instrumented code runs several times slower (penna_cli_test took 448 s here under ASan).
    set_tests_properties(${name} PROPERTIES TIMEOUT 1800)
    # Leak reports would list LibTorch's and the registries' process-lifetime allocations; a
    # sanitizer error fails the test (and the CLI the test runs) with a report on stderr.
    set_tests_properties(${name} PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endif()
endforeach()
# Tests that run the Python analysis tools use Debian's interpreter, which has the numpy and
# scipy of scripts/install_deps.sh (a python3 earlier on PATH may lack them).
if(TARGET penna_tmaze_controller_test)
  if(EXISTS /usr/bin/python3)
    set(_neuromod_tools_python /usr/bin/python3)
  else()
    find_program(_neuromod_tools_python python3 REQUIRED)
  endif()
  target_compile_definitions(penna_tmaze_controller_test PRIVATE
                             NEUROMOD_TOOLS_PYTHON="${_neuromod_tools_python}")
endif()
# Tests that hash reference datasets (SHA-256 from OpenSSL libcrypto).
if(TARGET ctgraph_images_test)
  target_link_libraries(ctgraph_images_test PRIVATE OpenSSL::Crypto)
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
