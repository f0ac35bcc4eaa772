#include "tools/mpi_runner.hpp"

#ifndef QUADPLAN_HAVE_MPI

namespace quadplan::mpi {

bool start(int, char**) {
  return false;
}
int serve() {
  return 0;
}
int finish(int status) {
  return status;
}
bool spreading() {
  return false;
}
int ranks() {
  return 1;
}

}  // namespace quadplan::mpi

#else

#include <mpi.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "agents/environment.hpp"
#include "planners/registry.hpp"
#include "tools/outputs.hpp"
#include "tools/runner.hpp"

namespace quadplan::mpi {
namespace fs = std::filesystem;
namespace {

// The messages between rank 0 and a helper.
enum Tag : int {
  kJob = 1,  // 0 -> helper: a run starts (threads, then the resolved scenario's YAML)
  kRequest,  // helper -> 0: one of its threads wants episodes
  kBlock,    // 0 -> helper: episodes [first, end); empty: no more in this run
  kResult,   // helper -> 0: one finished episode
  kError,    // helper -> 0: what failed there (the run fails with it)
  kDone,     // helper -> 0: all its threads are done with this run
  kQuit,     // 0 -> helper: the command is over
};

int world_rank = 0, world_size = 1;
bool initialised = false;

// ---- an episode as bytes -----------------------------------------------------------------------

class Writer {
 public:
  template <class T>
  void put(const T& x) {
    const auto* p = reinterpret_cast<const char*>(&x);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put(const Eigen::Vector3d& v) {
    for (int a = 0; a < 3; ++a) put(v[a]);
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

 private:
  const std::vector<char>& bytes_;
  std::size_t at_ = 0;
};

std::vector<char> encode(const EpisodeResult& e) {
  Writer w;
  w.put(e.index);
  w.put(e.seed);
  w.put(static_cast<int>(e.outcome));
  w.put(e.steps);
  w.put(e.episode_return);
  w.put(e.path_length);
  w.put(e.min_clearance);
  w.put(e.start);
  w.put(e.goal);
  w.put(e.trajectory_hash);
  w.put(e.decision_times_s.size());
  for (const double t : e.decision_times_s) w.put(t);
  w.put(e.trajectory.size());
  for (const TrajectoryRow& r : e.trajectory) {
    w.put(r.time);
    w.put(r.position);
    w.put(r.velocity);
    w.put(r.action);
    w.put(r.reward);
    w.put(r.clearance);
  }
  w.put(e.obstacle_radii.size());
  for (const double r : e.obstacle_radii) w.put(r);
  w.put(e.obstacle_centers.size());
  for (const Eigen::Vector3d& c : e.obstacle_centers) w.put(c);
  return std::move(w.bytes);
}

EpisodeResult decode(const std::vector<char>& bytes) {
  Reader r(bytes);
  EpisodeResult e;
  e.index = r.get<int>();
  e.seed = r.get<std::uint64_t>();
  e.outcome = static_cast<Outcome>(r.get<int>());
  e.steps = r.get<int>();
  e.episode_return = r.get<double>();
  e.path_length = r.get<double>();
  e.min_clearance = r.get<double>();
  e.start = r.vector();
  e.goal = r.vector();
  e.trajectory_hash = r.get<std::uint64_t>();
  e.decision_times_s.resize(r.get<std::size_t>());
  for (double& t : e.decision_times_s) t = r.get<double>();
  e.trajectory.resize(r.get<std::size_t>());
  for (TrajectoryRow& row : e.trajectory) {
    row.time = r.get<double>();
    row.position = r.vector();
    row.velocity = r.vector();
    row.action = r.get<int>();
    row.reward = r.get<double>();
    row.clearance = r.get<double>();
  }
  e.obstacle_radii.resize(r.get<std::size_t>());
  for (double& x : e.obstacle_radii) x = r.get<double>();
  e.obstacle_centers.resize(r.get<std::size_t>());
  for (Eigen::Vector3d& c : e.obstacle_centers) c = r.vector();
  return e;
}

// ---- messages ----------------------------------------------------------------------------------

void send(const std::vector<char>& bytes, int to, int tag) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

// The next message from `from` (any rank: MPI_ANY_SOURCE); its tag and sender in `status`.
std::vector<char> receive(int from, MPI_Status& status) {
  MPI_Probe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  std::vector<char> bytes(count);
  MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return bytes;
}

std::vector<char> text_bytes(const std::string& text) {
  return std::vector<char>(text.begin(), text.end());
}

// ---- rank 0: handing out episodes --------------------------------------------------------------

class RankHelpers final : public EpisodeHelpers {
 public:
  void begin(const Scenario& scenario, int threads, std::atomic<int>& next, int end,
             const std::atomic<bool>* stop, std::function<void(EpisodeResult&&)> deliver) override {
    Writer job;
    job.put(threads);
    const std::string yaml = resolved_yaml(with_resolved_planners(scenario));
    job.bytes.insert(job.bytes.end(), yaml.begin(), yaml.end());
    for (int r = 1; r < world_size; ++r) send(job.bytes, r, kJob);
    failure_ = nullptr;
    finished_ = false;
    stop_ = stop;
    // Blocks shrink as the run nears its end, so the ranks finish together.
    const int takers = world_size * std::max(1, threads);
    coordinator_ = std::thread([this, &next, end, stop, takers, deliver = std::move(deliver)] {
      int running = world_size - 1;
      bool failed = false;
      while (running > 0) {
        MPI_Status status;
        const std::vector<char> bytes = receive(MPI_ANY_SOURCE, status);
        const int from = status.MPI_SOURCE;
        if (status.MPI_TAG == kRequest) {
          int block[2] = {0, 0};
          if (!failed && !(stop != nullptr && *stop)) {
            const int size = std::clamp((end - next.load()) / (4 * takers), 1, 16);
            block[0] = next.fetch_add(size);
            block[1] = std::min(block[0] + size, end);
            if (block[0] >= end) block[0] = block[1] = end;
          }
          MPI_Send(block, 2, MPI_INT, from, kBlock, MPI_COMM_WORLD);
        } else if (status.MPI_TAG == kResult) {
          if (failed) continue;
          try {
            deliver(decode(bytes));
          } catch (...) {
            failure_ = std::current_exception();
            failed = true;
            next = end;
          }
        } else if (status.MPI_TAG == kError) {
          if (!failed) {
            failure_ = std::make_exception_ptr(
                std::runtime_error("MPI rank " + std::to_string(from) + ": " +
                                   std::string(bytes.begin(), bytes.end())));
          }
          failed = true;
          next = end;
        } else if (status.MPI_TAG == kDone) {
          --running;
        }
      }
      finished_ = true;
    });
  }

  void end() override {
    // Stopped by a signal (mpirun sends SIGTERM when a rank dies): a dead rank never says it is
    // done, so wait a little, then leave with what is written.
    for (int i = 0; stop_ != nullptr && *stop_ && !finished_ && i < 300; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!finished_ && stop_ != nullptr && *stop_) {
      coordinator_.detach();
      abandoned = true;
      return;
    }
    if (coordinator_.joinable()) coordinator_.join();
    if (failure_) std::rethrow_exception(failure_);
  }

  bool abandoned = false;  // a rank never answered: MPI cannot be shut down cleanly

 private:
  std::thread coordinator_;
  std::exception_ptr failure_;
  std::atomic<bool> finished_{false};
  const std::atomic<bool>* stop_ = nullptr;
};

RankHelpers& rank_helpers() {
  static RankHelpers* helpers = new RankHelpers;
  return *helpers;
}

// ---- a helper rank: flying what rank 0 hands out -----------------------------------------------

// The scenario rank 0 sent, loaded as a file is (the loader reads files).
Scenario load_sent_scenario(const std::string& yaml) {
  const fs::path file =
      fs::temp_directory_path() / ("quadplan-mpi-" + std::to_string(::getpid()) + "-scenario.yaml");
  {
    std::ofstream out(file, std::ios::binary);
    out << yaml;
  }
  try {
    Scenario scenario = load_scenario(file.string());
    fs::remove(file);
    return scenario;
  } catch (...) {
    fs::remove(file);
    throw;
  }
}

void fly_job(const std::vector<char>& job) {
  Reader header(job);
  const int threads = std::max(1, header.get<int>());
  const std::string yaml(job.begin() + sizeof(int), job.end());
  std::mutex mpi_mutex;  // MPI_THREAD_SERIALIZED: one call at a time
  std::string error;
  try {
    const Scenario scenario = load_sent_scenario(yaml);
    std::vector<std::unique_ptr<Planner> > planners;
    for (int t = 0; t < threads; ++t) planners.push_back(make_planner(scenario.planner, scenario));
    auto work = [&](int t) {
      try {
        Environment env(scenario);
        env.set_clearance_source(planners[t]->clearance_source());
        for (;;) {
          int block[2] = {0, 0};
          {
            std::lock_guard<std::mutex> lock(mpi_mutex);
            MPI_Send(nullptr, 0, MPI_BYTE, 0, kRequest, MPI_COMM_WORLD);
            MPI_Recv(block, 2, MPI_INT, 0, kBlock, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          }
          if (block[0] >= block[1]) return;
          for (int i = block[0]; i < block[1]; ++i) {
            const std::vector<char> bytes =
                encode(fly_seeded_episode(scenario, i, env, *planners[t]));
            std::lock_guard<std::mutex> lock(mpi_mutex);
            send(bytes, 0, kResult);
          }
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mpi_mutex);
        if (error.empty()) error = e.what();
      }
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
    work(0);
    for (auto& w : workers) w.join();
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!error.empty()) send(text_bytes(error), 0, kError);
  send({}, 0, kDone);
}

}  // namespace

bool start(int argc, char** argv) {
  // Only under mpirun: a plain start stays free of MPI (its start-up and its messages).
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMIX_RANK") == nullptr) {
    return false;
  }
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_size);
  if (provided < MPI_THREAD_SERIALIZED) {
    if (world_rank == 0) {
      std::fprintf(stderr, "quadplan: this MPI library gives no MPI_THREAD_SERIALIZED\n");
    }
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  if (world_size > 1 && world_rank == 0) set_episode_helpers(&rank_helpers());
  return world_rank != 0;
}

int serve() {
  for (;;) {
    MPI_Status status;
    const std::vector<char> bytes = receive(0, status);
    if (status.MPI_TAG == kQuit) break;
    if (status.MPI_TAG == kJob) fly_job(bytes);
  }
  MPI_Finalize();
  return 0;
}

int finish(int status) {
  if (!initialised) return status;
  if (rank_helpers().abandoned) {
    std::fflush(nullptr);
    std::_Exit(status);
  }
  set_episode_helpers(nullptr);
  for (int r = 1; r < world_size; ++r) send({}, r, kQuit);
  MPI_Finalize();
  return status;
}

bool spreading() {
  return initialised && world_size > 1 && world_rank == 0;
}

int ranks() {
  return world_size;
}

}  // namespace quadplan::mpi

#endif
