#include "tools/mpi/mpi_runner.hpp"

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

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "agents/environment.hpp"
#include "planners/registry.hpp"
#include "tools/mpi/mpi_messages.hpp"
#include "tools/mpi/mpi_stress.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan::mpi {
namespace {

int world_rank = 0, world_size = 1;
bool initialised = false;

// ---- an episode as bytes ------------------------------------------------------------------------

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
  w.put_text(e.planner_error);
  w.put(e.decision_times_s.size());
  for (const double t : e.decision_times_s) w.put(t);
  w.put(e.trajectory.size());
  for (const TrajectoryRow& r : e.trajectory) {
    w.put(r.time);
    w.put(r.position);
    w.put(r.velocity);
    w.put(r.action);
    w.put(r.direction);
    w.put(r.reward);
    w.put(r.clearance);
  }
  w.put(e.obstacle_radii.size());
  for (const double r : e.obstacle_radii) w.put(r);
  w.put(e.obstacle_centers.size());
  for (const Eigen::Vector3d& c : e.obstacle_centers) w.put(c);
  return std::move(w.bytes);
}

EpisodeResult decode_episode(const std::vector<char>& bytes) {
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
  e.planner_error = r.text();
  e.decision_times_s.resize(r.get<std::size_t>());
  for (double& t : e.decision_times_s) t = r.get<double>();
  e.trajectory.resize(r.get<std::size_t>());
  for (TrajectoryRow& row : e.trajectory) {
    row.time = r.get<double>();
    row.position = r.vector();
    row.velocity = r.vector();
    row.action = r.get<int>();
    row.direction = r.vector();
    row.reward = r.get<double>();
    row.clearance = r.get<double>();
  }
  e.obstacle_radii.resize(r.get<std::size_t>());
  for (double& x : e.obstacle_radii) x = r.get<double>();
  e.obstacle_centers.resize(r.get<std::size_t>());
  for (Eigen::Vector3d& c : e.obstacle_centers) c = r.vector();
  return e;
}

// ---- rank 0: handing out episodes ---------------------------------------------------------------

class RankHelpers final : public EpisodeHelpers {
 public:
  void begin(const Scenario& scenario, int threads, std::atomic<int>& next, int end,
             const std::atomic<bool>* stop, std::function<void(EpisodeResult&&)> deliver) override {
    Writer job;
    job.put(threads);
    job.put_text(resolved_yaml(with_resolved_planners(scenario)));
    send_to_helpers(job.bytes, kJob);
    stop_ = stop;
    coordinator_.start(next, end, world_size * std::max(1, threads), stop,
                       [deliver = std::move(deliver)](const std::vector<char>& bytes) {
                         deliver(decode_episode(bytes));
                       });
  }

  void end() override {
    if (!coordinator_.wait(stop_)) abandoned = true;
  }

  bool abandoned = false;  // a rank never answered: MPI cannot be shut down cleanly

 private:
  BlockCoordinator coordinator_;
  const std::atomic<bool>* stop_ = nullptr;
};

RankHelpers& rank_helpers() {
  static RankHelpers* helpers = new RankHelpers;
  return *helpers;
}

// ---- a helper rank: flying what rank 0 hands out ------------------------------------------------

void fly_job(const std::vector<char>& job) {
  Reader header(job);
  const int threads = std::max(1, header.get<int>());
  const std::string yaml = header.text();
  Fliers fliers;
  try {
    fliers = make_fliers(yaml, threads);
  } catch (const std::exception& e) {
    send_failure(e.what());
    return;
  }
  serve_blocks(threads, [&](int t, int index) {
    return encode(
        fly_seeded_episode(*fliers.scenario, index, *fliers.envs[t], *fliers.planners[t]));
  });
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
  if (world_size > 1 && world_rank == 0) {
    set_episode_helpers(&rank_helpers());
    set_stress_helpers(&rank_stress_helpers());
  }
  return world_rank != 0;
}

int serve() {
  for (;;) {
    MPI_Status status;
    const std::vector<char> bytes = receive(0, status);
    if (status.MPI_TAG == kQuit) break;
    if (status.MPI_TAG == kJob) fly_job(bytes);
    if (status.MPI_TAG == kStressJob) serve_stress_job(bytes);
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
  set_stress_helpers(nullptr);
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
