// What rank 0 and the helper ranks say to each other (tools/mpi/mpi_runner.cpp,
// tools/mpi/mpi_stress.cpp): tags, bytes in and out of a message, and the one pattern both commands
// use: helpers ask rank 0 for blocks of episodes, fly them, and send each result back. Only in a
// build with MPI.
#pragma once
#ifdef QUADPLAN_HAVE_MPI

#include <mpi.h>

#include <Eigen/Core>
#include <atomic>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "agents/environment.hpp"
#include "agents/scenario.hpp"
#include "planners/planner.hpp"

namespace quadplan::mpi {

enum Tag : int {
  kJob = 1,    // 0 -> helper: a run starts (threads, then the resolved scenario's YAML)
  kStressJob,  // 0 -> helper: a stress search starts (threads, failure kinds, the YAML)
  kBatch,      // 0 -> helper: a batch of the search (its first episode and proposal)
  kStressEnd,  // 0 -> helper: the search is over
  kRequest,    // helper -> 0: one of its threads wants episodes
  kBlock,      // 0 -> helper: episodes [first, end); empty: no more in this run or batch
  kResult,     // helper -> 0: one finished episode
  kError,      // helper -> 0: what failed there (the run fails with it)
  kDone,       // helper -> 0: all its threads are done with this run or batch
  kQuit,       // 0 -> helper: the command is over
};

int rank();
int size();

class Writer {
 public:
  // Grown then copied into: GCC 12 takes insert(end, p, p + n) into an empty vector<char> for an
  // overflow (-Wstringop-overflow; a known false positive, GCC PR106199).
  template <class T>
  void put(const T& x) {
    const std::size_t at = bytes.size();
    bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, &x, sizeof(T));
  }
  void put(const Eigen::Vector3d& v) {
    for (int a = 0; a < 3; ++a) put(v[a]);
  }
  void put_text(const std::string& text) {
    put(text.size());
    bytes.insert(bytes.end(), text.begin(), text.end());
  }
  std::vector<char> bytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<char>& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    if (at_ + sizeof(T) > bytes_.size()) throw std::runtime_error("MPI: a message was cut short");
    T x;
    std::memcpy(&x, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return x;
  }
  Eigen::Vector3d vector() {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) v[a] = get<double>();
    return v;
  }
  std::string text() {
    const auto n = get<std::size_t>();
    if (n > bytes_.size() - at_) throw std::runtime_error("MPI: a message was cut short");
    std::string text(bytes_.data() + at_, n);
    at_ += n;
    return text;
  }

 private:
  const std::vector<char>& bytes_;
  std::size_t at_ = 0;
};

void send(const std::vector<char>& bytes, int to, int tag);
void send_to_helpers(const std::vector<char>& bytes, int tag);
// The next message from `from` (any rank: MPI_ANY_SOURCE); its tag and sender in `status`.
std::vector<char> receive(int from, MPI_Status& status);

// Rank 0's side of a run or batch: a thread answers the helpers' requests with blocks taken from
// `next` (below `end`) and hands each result to `deliver`, until every helper is done.
class BlockCoordinator {
 public:
  // `takers`: threads over all ranks, so blocks shrink as the end nears and ranks finish together.
  void start(std::atomic<int>& next, int end, int takers, const std::atomic<bool>* stop,
             std::function<void(const std::vector<char>&)> deliver);
  // Joins; throws what failed on a helper or in `deliver`. With `stop` set, a helper that does
  // not answer within 3 s is given up on: returns false and MPI must not be shut down cleanly.
  bool wait(const std::atomic<bool>* stop = nullptr);

 private:
  std::thread thread_;
  std::exception_ptr failure_;
  std::atomic<bool> finished_{false};
};

// A helper rank's side: `threads` threads ask rank 0 for blocks and send fly(thread, k)'s bytes
// for each k of them; then the rank says it is done (after the first error, if any).
void serve_blocks(int threads, const std::function<std::vector<char>(int thread, int k)>& fly);
// On a helper: the scenario rank 0 sent as its resolved YAML (loaded as a file is), and a
// planner and an environment for each thread, built on this thread.
struct Fliers {
  std::unique_ptr<Scenario> scenario;
  std::vector<std::unique_ptr<Planner> > planners;
  std::vector<std::unique_ptr<Environment> > envs;
};
Fliers make_fliers(const std::string& yaml, int threads);
// Tells rank 0 this rank failed before flying anything, and is done.
void send_failure(const std::string& what);

}  // namespace quadplan::mpi

#endif
