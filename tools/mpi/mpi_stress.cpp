#include "tools/mpi/mpi_stress.hpp"

#ifdef QUADPLAN_HAVE_MPI

#include <algorithm>
#include <memory>
#include <string>

#include "agents/environment.hpp"
#include "planners/registry.hpp"
#include "tools/mpi/mpi_messages.hpp"
#include "tools/runs/outputs.hpp"

namespace quadplan::mpi {
namespace {

// ---- a search's pieces as bytes -----------------------------------------------------------------

void put(Writer& w, const SiteGaussian& g) {
  w.put(g.mean);
  w.put(g.sd);
}

SiteGaussian get_gaussian(Reader& r) {
  SiteGaussian g;
  g.mean = r.get<double>();
  g.sd = r.get<double>();
  return g;
}

// What the episodes' draws need of a proposal (its site names are for reports only).
void put(Writer& w, const Proposal& p) {
  w.put(p.sites.size());
  for (const auto& [key, g] : p.sites) {
    w.put(key);
    put(w, g);
  }
  w.put(p.culprit.slots);
  w.put(p.culprit.by_quantity.size());
  for (const SiteGaussian& g : p.culprit.by_quantity) put(w, g);
  w.put(p.defensive);
  w.put(p.point.size());
  for (const auto& [key, x] : p.point) {
    w.put(key);
    w.put(x);
  }
  w.put(p.noise_seeds.size());
  for (const std::uint64_t seed : p.noise_seeds) w.put(seed);
  w.put(p.layout_episode);
}

Proposal get_proposal(Reader& r) {
  Proposal p;
  const auto sites = r.get<std::size_t>();
  for (std::size_t i = 0; i < sites; ++i) {
    const auto key = r.get<std::uint64_t>();
    p.sites[key] = get_gaussian(r);
  }
  p.culprit.slots = r.get<int>();
  p.culprit.by_quantity.resize(r.get<std::size_t>());
  for (SiteGaussian& g : p.culprit.by_quantity) g = get_gaussian(r);
  p.defensive = r.get<double>();
  const auto points = r.get<std::size_t>();
  for (std::size_t i = 0; i < points; ++i) {
    const auto key = r.get<std::uint64_t>();
    p.point[key] = r.get<double>();
  }
  p.noise_seeds.resize(r.get<std::size_t>());
  for (std::uint64_t& seed : p.noise_seeds) seed = r.get<std::uint64_t>();
  p.layout_episode = r.get<int>();
  return p;
}

// An episode of the search without its layout, which rank 0 draws again for a failure.
std::vector<char> encode(const StressEpisode& e) {
  Writer w;
  w.put(e.index);
  w.put(static_cast<int>(e.outcome));
  w.put(e.robustness);
  w.put(e.log_weight);
  w.put(e.log_likelihood);
  w.put(e.noise_log_likelihood);
  w.put(e.failed);
  w.put(e.layout_refused);
  w.put(e.trajectory_hash);
  w.put(e.obstacles);
  w.put(e.culprit);
  w.put(e.steps);
  w.put(e.directions.size());
  for (const Eigen::Vector3d& d : e.directions) w.put(d);
  w.put(e.draws.size());
  for (const SiteDraw& d : e.draws) {
    w.put(d.site.stream);
    w.put(d.site.slot);
    w.put(static_cast<int>(d.site.quantity));
    w.put(d.x);
    w.put(d.first);
  }
  return std::move(w.bytes);
}

StressEpisode decode_stress_episode(const std::vector<char>& bytes) {
  Reader r(bytes);
  StressEpisode e;
  e.index = r.get<int>();
  e.outcome = static_cast<Outcome>(r.get<int>());
  e.robustness = r.get<double>();
  e.log_weight = r.get<double>();
  e.log_likelihood = r.get<double>();
  e.noise_log_likelihood = r.get<double>();
  e.failed = r.get<bool>();
  e.layout_refused = r.get<bool>();
  e.trajectory_hash = r.get<std::uint64_t>();
  e.obstacles = r.get<int>();
  e.culprit = r.get<int>();
  e.steps = r.get<int>();
  e.directions.resize(r.get<std::size_t>());
  for (Eigen::Vector3d& d : e.directions) d = r.vector();
  e.draws.resize(r.get<std::size_t>());
  for (SiteDraw& d : e.draws) {
    d.site.stream = r.get<std::uint64_t>();
    d.site.slot = r.get<int>();
    d.site.quantity = static_cast<DrawQuantity>(r.get<int>());
    d.x = r.get<double>();
    d.first = r.get<double>();
  }
  return e;
}

// ---- rank 0 -------------------------------------------------------------------------------------

class RankStressHelpers final : public StressHelpers {
 public:
  void begin(const Scenario& scenario, const FailureKinds& failure, int threads) override {
    Writer job;
    job.put(threads);
    job.put(failure.collision);
    job.put(failure.out_of_bounds);
    job.put(failure.time_limit);
    job.put_text(resolved_yaml(with_resolved_planners(scenario)));
    send_to_helpers(job.bytes, kStressJob);
    takers_ = size() * std::max(1, threads);
  }

  void fly(const std::vector<Proposal>& proposals, int first, int count, std::atomic<int>& next,
           std::function<void(StressEpisode&&)> deliver) override {
    Writer batch;
    batch.put(first);
    batch.put(proposals.size());
    for (const Proposal& p : proposals) put(batch, p);
    send_to_helpers(batch.bytes, kBatch);
    coordinator_.start(next, count, takers_, nullptr,
                       [deliver = std::move(deliver)](const std::vector<char>& bytes) {
                         deliver(decode_stress_episode(bytes));
                       });
  }

  void wait() override { coordinator_.wait(); }

  void end() override { send_to_helpers({}, kStressEnd); }

 private:
  BlockCoordinator coordinator_;
  int takers_ = 1;
};

}  // namespace

StressHelpers& rank_stress_helpers() {
  static RankStressHelpers* helpers = new RankStressHelpers;
  return *helpers;
}

// ---- a helper rank ------------------------------------------------------------------------------

void serve_stress_job(const std::vector<char>& job) {
  Reader header(job);
  const int threads = std::max(1, header.get<int>());
  FailureKinds failure;
  failure.collision = header.get<bool>();
  failure.out_of_bounds = header.get<bool>();
  failure.time_limit = header.get<bool>();
  const std::string yaml = header.text();
  // A scenario this rank cannot load fails every batch it is sent, with the reason.
  std::string error;
  Fliers fliers;
  try {
    fliers = make_fliers(yaml, threads);
  } catch (const std::exception& e) {
    error = e.what();
  }
  for (;;) {
    MPI_Status status;
    const std::vector<char> bytes = receive(0, status);
    if (status.MPI_TAG == kStressEnd) return;
    if (status.MPI_TAG != kBatch) continue;
    if (!error.empty()) {
      send_failure(error);
      continue;
    }
    Reader batch(bytes);
    const int first = batch.get<int>();
    std::vector<Proposal> proposals(batch.get<std::size_t>());
    for (Proposal& p : proposals) p = get_proposal(batch);
    serve_blocks(threads, [&](int t, int k) {
      const Proposal& proposal = proposals.size() == 1 ? proposals[0] : proposals.at(k);
      return encode(fly_stress_episode(*fliers.scenario, failure, first + k, proposal,
                                       *fliers.envs[t], *fliers.planners[t]));
    });
  }
}

}  // namespace quadplan::mpi

#endif
