// Episodes over MPI ranks: under `mpirun -np N quadplan run|bench ...` rank 0 runs the command as
// one process would, and the other ranks are helpers that fly the episodes rank 0 hands them, in
// blocks, as they ask (episodes differ in length). Rank 0 writes everything, in index order, so
// the folder is the one a single process writes. Each rank flies with --threads threads. Without
// mpirun (or in a build without MPI) none of this is active and quadplan runs alone.
#pragma once

namespace quadplan::mpi {

// At the start of main: initialises MPI when mpirun started this process. Returns true on a
// helper rank, which then calls serve() instead of running the command.
bool start(int argc, char** argv);
// A helper rank's life: flies episodes for rank 0 until it says the command is over; returns
// the exit status for the process.
int serve();
// On rank 0, once the command is over (its exit status): releases the helpers and shuts MPI
// down. Returns `status`.
int finish(int status);

// This process is rank 0 of several (the episodes are spread).
bool spreading();
int ranks();  // 1 without mpirun

}  // namespace quadplan::mpi
