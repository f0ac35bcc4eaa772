# The tools every command is made of, one room (and CMake library) per concern. Each room may use
# only the rooms before it here; README.md's layout section draws the graph.
add_subdirectory(runs)    # episodes, run folders, output folders, run records
add_subdirectory(frames)  # stills and videos of a run folder's episodes
add_subdirectory(plots)   # gnuplot, started without a shell
add_subdirectory(stress)  # the failure search
add_subdirectory(bench)   # sweeps, their reports, OMPL's formats, merge
add_subdirectory(mpi)     # mpirun's ranks for run and stress
add_subdirectory(cli)     # the quadplan binary: one dispatcher over the rooms' commands
if(QUADPLAN_BENCHMARKS)
  add_subdirectory(perf)  # Google Benchmark programs
endif()
set(QUADPLAN_HAVE_MPI ${QUADPLAN_HAVE_MPI} PARENT_SCOPE)
