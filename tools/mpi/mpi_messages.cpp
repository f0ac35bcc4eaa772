#include "tools/mpi/mpi_messages.hpp"

#ifdef QUADPLAN_HAVE_MPI

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "planners/registry.hpp"

namespace quadplan::mpi {

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int size() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

void send(const std::vector<char>& bytes, int to, int tag) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

void send_to_helpers(const std::vector<char>& bytes, int tag) {
  for (int r = 1; r < size(); ++r) send(bytes, r, tag);
}

std::vector<char> receive(int from, MPI_Status& status) {
  // MPI_Probe polls without pause: the waiting thread would take a core from the ones flying.
  // Messages here are seconds apart or arrive in bursts, so a 100 us nap costs nothing.
  for (int arrived = 0;;) {
    MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status);
    if (arrived) break;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  std::vector<char> bytes(count);
  MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return bytes;
}

void BlockCoordinator::start(std::atomic<int>& next, int end, int takers,
                             const std::atomic<bool>* stop,
                             std::function<void(const std::vector<char>&)> deliver) {
  failure_ = nullptr;
  finished_ = false;
  thread_ = std::thread([this, &next, end, stop, takers, deliver = std::move(deliver)] {
    int running = size() - 1;
    bool failed = false;
    while (running > 0) {
      MPI_Status status;
      const std::vector<char> bytes = receive(MPI_ANY_SOURCE, status);
      const int from = status.MPI_SOURCE;
      if (status.MPI_TAG == kRequest) {
        int block[2] = {end, end};
        if (!failed && !(stop != nullptr && *stop)) {
          const int size = std::clamp((end - next.load()) / (4 * takers), 1, 16);
          block[0] = std::min(next.fetch_add(size), end);
          block[1] = std::min(block[0] + size, end);
        }
        MPI_Send(block, 2, MPI_INT, from, kBlock, MPI_COMM_WORLD);
      } else if (status.MPI_TAG == kResult) {
        if (failed) continue;
        try {
          deliver(bytes);
        } catch (...) {
          failure_ = std::current_exception();
          failed = true;
          next = end;
        }
      } else if (status.MPI_TAG == kError) {
        if (!failed) {
          failure_ = std::make_exception_ptr(std::runtime_error(
              "MPI rank " + std::to_string(from) + ": " + std::string(bytes.begin(), bytes.end())));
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

bool BlockCoordinator::wait(const std::atomic<bool>* stop) {
  // Stopped by a signal (mpirun sends SIGTERM when a rank dies): a dead rank never says it is
  // done, so wait a little, then leave with what is written.
  for (int i = 0; stop != nullptr && *stop && !finished_ && i < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!finished_ && stop != nullptr && *stop) {
    thread_.detach();
    return false;
  }
  if (thread_.joinable()) thread_.join();
  if (failure_) std::rethrow_exception(failure_);
  return true;
}

void serve_blocks(int threads, const std::function<std::vector<char>(int thread, int k)>& fly) {
  std::mutex mpi_mutex;  // MPI_THREAD_SERIALIZED: one call at a time
  std::string error;
  auto work = [&](int t) {
    try {
      for (;;) {
        int block[2] = {0, 0};
        {
          std::lock_guard<std::mutex> lock(mpi_mutex);
          MPI_Send(nullptr, 0, MPI_BYTE, 0, kRequest, MPI_COMM_WORLD);
          MPI_Recv(block, 2, MPI_INT, 0, kBlock, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        }
        if (block[0] >= block[1]) return;
        for (int k = block[0]; k < block[1]; ++k) {
          const std::vector<char> bytes = fly(t, k);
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
  if (!error.empty()) send(std::vector<char>(error.begin(), error.end()), 0, kError);
  send({}, 0, kDone);
}

Fliers make_fliers(const std::string& yaml, int threads) {
  namespace fs = std::filesystem;
  const fs::path file =
      fs::temp_directory_path() / ("quadplan-mpi-" + std::to_string(::getpid()) + "-scenario.yaml");
  {
    std::ofstream out(file, std::ios::binary);
    out << yaml;
  }
  Fliers fliers;
  try {
    fliers.scenario = std::make_unique<Scenario>(load_scenario(file.string()));
    fs::remove(file);
  } catch (...) {
    fs::remove(file);
    throw;
  }
  const Scenario& scenario = *fliers.scenario;
  for (int t = 0; t < threads; ++t) {
    fliers.planners.push_back(make_planner(scenario.planner, scenario, threads));  // trees in all
    fliers.envs.push_back(std::make_unique<Environment>(scenario));
    fliers.envs.back()->set_clearance_source(fliers.planners.back()->clearance_source());
  }
  return fliers;
}

void send_failure(const std::string& what) {
  send(std::vector<char>(what.begin(), what.end()), 0, kError);
  send({}, 0, kDone);
}

}  // namespace quadplan::mpi

#endif
