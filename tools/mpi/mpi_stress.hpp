// quadplan stress over MPI ranks: rank 0 runs the search, and each batch (one iteration of the
// method) is flown by every rank's threads from one counter; rank 0 waits for the whole batch
// before the method sees it, so the search is the one a single process makes. Only with MPI.
#pragma once
#ifdef QUADPLAN_HAVE_MPI

#include <vector>

#include "tools/stress/stress.hpp"

namespace quadplan::mpi {

// Rank 0's side, registered with set_stress_helpers when there are other ranks.
StressHelpers& rank_stress_helpers();
// A helper rank's side of one search (the kStressJob message): flies batches until it ends.
void serve_stress_job(const std::vector<char>& job);

}  // namespace quadplan::mpi

#endif
