file(GLOB_RECURSE _bench_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/neuromod/*_benchmark.cc ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
neuromod_filter_mujoco_sources(_bench_sources)
if(_bench_sources)
  add_executable(neuromod_benchmarks ${_bench_sources})
  target_link_libraries(neuromod_benchmarks PRIVATE neuromod benchmark::benchmark benchmark::benchmark_main)
  neuromod_target_options(neuromod_benchmarks)
  # One PCH for the benchmark files that use LibTorch (the others compile without it): the tests'
  # when they are built (LibTorch's subset and gtest.h; one PCH build of ≈ 50–65 s, not two).
  if(TARGET neuromod_test_pch)
    target_precompile_headers(neuromod_benchmarks REUSE_FROM neuromod_test_pch)
    # A PCH is used only with the flags it was built with (gtest adds -DGTEST_HAS_PTHREAD=1).
    target_compile_options(neuromod_benchmarks PRIVATE
                           $<TARGET_PROPERTY:GTest::gtest,INTERFACE_COMPILE_OPTIONS>)
  else()
    target_precompile_headers(neuromod_benchmarks PRIVATE
                              ${PROJECT_SOURCE_DIR}/src/neuromod/nn/libtorch.h)
  endif()
  neuromod_skip_pch_unless_torch(${_bench_sources})
endif()
