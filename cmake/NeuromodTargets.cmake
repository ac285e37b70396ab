# Compile options for neuromod's own code: warnings are errors; third-party headers are SYSTEM.
function(neuromod_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  # Nothing reads errno or floating-point exception flags; without these GCC vectorises neither
  # loops with sqrt (the RMSprop step) nor loops with float comparisons (mask thresholds, ReLU).
  # Computed values are unchanged. No FMA contraction, so that the AVX2 clones of
  # core/vector_math.cc give the baseline's results bit for bit.
  target_compile_options(${target} PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O2/-O3
  # (GCC bug 105329); they are not about our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
    # GCC documents that -fsanitize=address can cause spurious -Wmaybe-uninitialized; GCC 12
    # reports them inside libstdc++'s std::regex (the config reader's), not in our code.
    if(NEUROMOD_SANITIZE)
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
  if(NEUROMOD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo" OR CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -fno-omit-frame-pointer)
  endif()
endfunction()
