add_library(quadplan_tools_mpi
  mpi_messages.cpp
  mpi_runner.cpp
  mpi_stress.cpp)
target_link_libraries(quadplan_tools_mpi PUBLIC quadplan_tools_runs quadplan_tools_stress)

# MPI (OpenMPI from Debian) spreads episodes over mpirun's ranks; without it quadplan runs alone.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(quadplan_tools_mpi PUBLIC MPI::MPI_CXX)
  target_compile_definitions(quadplan_tools_mpi PRIVATE QUADPLAN_HAVE_MPI)
  set(QUADPLAN_HAVE_MPI ON PARENT_SCOPE)
else()
  message(STATUS "MPI not found: quadplan builds without mpirun support (install libopenmpi-dev)")
endif()

