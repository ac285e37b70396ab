# Which translation units need LibTorch's headers (issue 21 §4: a first build in half the time).
#
# LibTorch's <torch/torch.h> costs ≈ 20 s of compiler time per translation unit, and even through
# the precompiled header ≈ 9 s (GCC instantiates the header's pending templates at the end of every
# unit that uses the PCH, whether or not the unit calls torch). So the PCH is given to exactly the
# units that include a LibTorch header, directly or through neuromod's own headers, and to no other.
#
# neuromod_needs_torch(<source> <out-var>) sets <out-var> to TRUE when <source> includes
# <torch/...>, <ATen/...> or <c10/...>, or a quoted header of the project that does (followed
# recursively). The answer is a build-speed hint only: a unit classified wrongly still compiles,
# because every file includes what it uses (the PCH is forced in on top).
function(neuromod_needs_torch source out_var)
  get_property(_known GLOBAL PROPERTY "NEUROMOD_TORCH_SCAN:${source}" SET)
  if(_known)
    get_property(_answer GLOBAL PROPERTY "NEUROMOD_TORCH_SCAN:${source}")
    set(${out_var} ${_answer} PARENT_SCOPE)
    return()
  endif()
  # Provisional answer, so that include cycles terminate.
  set_property(GLOBAL PROPERTY "NEUROMOD_TORCH_SCAN:${source}" FALSE)
  set(_answer FALSE)
  if(EXISTS "${source}")
    file(STRINGS "${source}" _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS _includes)
      if(line MATCHES "#[ \t]*include[ \t]*<(torch|ATen|c10)/")
        set(_answer TRUE)
        break()
      endif()
      if(line MATCHES "#[ \t]*include[ \t]*\"([^\"]+)\"")
        # Quoted includes: neuromod's headers (src/), the tests' helpers (tests/) or a neighbour.
        set(_header "${CMAKE_MATCH_1}")
        get_filename_component(_dir "${source}" DIRECTORY)
        foreach(_base "${PROJECT_SOURCE_DIR}/src" "${PROJECT_SOURCE_DIR}/tests" "${_dir}")
          if(EXISTS "${_base}/${_header}")
            neuromod_needs_torch("${_base}/${_header}" _child)
            if(_child)
              set(_answer TRUE)
            endif()
            break()
          endif()
        endforeach()
        if(_answer)
          break()
        endif()
      endif()
    endforeach()
  endif()
  set_property(GLOBAL PROPERTY "NEUROMOD_TORCH_SCAN:${source}" ${_answer})
  set(${out_var} ${_answer} PARENT_SCOPE)
endfunction()

# neuromod_skip_pch_unless_torch(<source>...): the torch-free sources among them compile without
# their target's precompiled header.
function(neuromod_skip_pch_unless_torch)
  foreach(src IN LISTS ARGN)
    neuromod_needs_torch("${src}" _torch)
    if(NOT _torch)
      # ... and alone: a unity batch would compile them with the PCH.
      set_source_files_properties("${src}" PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                                                      SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
  endforeach()
endfunction()
