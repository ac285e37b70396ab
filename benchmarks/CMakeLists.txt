file(GLOB_RECURSE _bench_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/neuromod/*_benchmark.cc ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
neuromod_filter_mujoco_sources(_bench_sources)
if(_bench_sources)
  add_executable(neuromod_benchmarks ${_bench_sources})
  target_link_libraries(neuromod_benchmarks PRIVATE neuromod benchmark::benchmark benchmark::benchmark_main)
  neuromod_target_options(neuromod_benchmarks)
  # One PCH for the benchmark files that use LibTorch (the others compile without it).
  target_precompile_headers(neuromod_benchmarks PRIVATE
                            ${PROJECT_SOURCE_DIR}/src/neuromod/nn/libtorch.h)
  neuromod_skip_pch_unless_torch(${_bench_sources})
endif()
