# Optional MPI (OpenMPI from Debian: libopenmpi-dev, openmpi-bin) for distributing evolutionary
# populations over ranks (src/neuromod/evolution/communicator.h). On by default when found;
# without it the same code runs single-process. The C API is used from C++ (the CXX component's
# target carries the C library).
option(NEUROMOD_WITH_MPI "Distribute PENN-A populations over MPI ranks when MPI is found" ON)
set(NEUROMOD_MPI_FOUND FALSE)
if(NEUROMOD_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(NEUROMOD_MPI_FOUND TRUE)
    message(STATUS "neuromod: MPI found; PENN-A populations can be distributed with mpirun")
  else()
    message(STATUS "neuromod: MPI not found; PENN-A runs single-process")
  endif()
endif()

# Only the communicator's source sees mpi.h and NEUROMOD_HAVE_MPI (the other sources keep their
# compile commands, and their ccache entries); `link_target` links the MPI library.
function(neuromod_use_mpi source link_target)
  if(NEUROMOD_MPI_FOUND)
    set_source_files_properties(${source} PROPERTIES
      INCLUDE_DIRECTORIES "${MPI_CXX_INCLUDE_DIRS}" COMPILE_DEFINITIONS NEUROMOD_HAVE_MPI=1)
    target_link_libraries(${link_target} PRIVATE MPI::MPI_CXX)
  endif()
endfunction()
