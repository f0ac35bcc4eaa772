#include "tools/stress/stress_shrink.hpp"

#include <cmath>
#include <variant>

#include "tools/runs/runner.hpp"
#include "world/obstacles.hpp"

namespace quadplan {
namespace {

// `value` rounded to a whole number of 1 / `per_unit` steps, as the double nearest that decimal:
// n / 10 is correctly rounded where n * 0.1 is not (97 * 0.1 = 9.700000000000001), so the scenario
// file shows 9.7.
double round_to(double value, double per_unit) {
  return std::round(value * per_unit) / per_unit;
}

Eigen::Vector3d round_to(const Eigen::Vector3d& v, double per_unit) {
  return {round_to(v.x(), per_unit), round_to(v.y(), per_unit), round_to(v.z(), per_unit)};
}

// The sphere with its numbers rounded (0.1 m, radii 0.05 m, 0.1 m/s); radii never to 0.
PlacedObstacle rounded(PlacedObstacle o) {
  o.center = round_to(o.center, 10);
  o.radius = std::max(0.05, round_to(o.radius, 20));
  std::visit(
      [](auto& m) {
        if constexpr (requires { m.speed; }) m.speed = round_to(m.speed, 10);
        if constexpr (requires { m.velocity; }) {
          if (m.velocity) m.velocity = round_to(*m.velocity, 10);
        }
      },
      o.motion);
  return o;
}

class Shrinker {
 public:
  Shrinker(Outcome outcome, int max_episodes, Environment& env, Planner& planner,
           const std::function<bool(const Scenario&)>& loadable)
      : outcome_(outcome),
        max_episodes_(max_episodes),
        env_(env),
        planner_(planner),
        loadable_(loadable) {}

  // Whether `candidate` is a scenario and still ends in the outcome; the last one that did is
  // best().
  bool fails(const Scenario& candidate) {
    if (episodes_ >= max_episodes_) return false;
    if (!loadable_(candidate)) return false;
    ++episodes_;
    EpisodeLayout layout;
    try {
      layout = make_layout(candidate.world, candidate.vehicle, candidate.seed_of_episode(0));
    } catch (const LayoutError&) {
      return false;
    }
    const EpisodeResult r = fly_episode(candidate, 0, layout, env_, planner_);
    if (r.outcome != outcome_) return false;
    best_ = {candidate, 0, r.trajectory_hash, static_cast<int>(layout.obstacles.size())};
    return true;
  }

  ShrinkResult result() {
    best_.episodes = episodes_;
    return best_;
  }
  void start(const Scenario& failing, std::uint64_t hash) {
    best_ = {failing, 0, hash, static_cast<int>(failing.world.obstacles.placed.size())};
  }

 private:
  Outcome outcome_;
  int max_episodes_;
  Environment& env_;
  Planner& planner_;
  const std::function<bool(const Scenario&)>& loadable_;
  int episodes_ = 0;
  ShrinkResult best_;
};

Scenario with_spheres(const Scenario& s, const std::vector<PlacedObstacle>& spheres) {
  Scenario c = s;
  c.world.obstacles.placed = spheres;
  return c;
}

// Delta debugging over the spheres: remove a chunk where the failure survives; chunks halve when
// none can go.
Scenario drop_spheres(Scenario s, Shrinker& shrinker) {
  std::vector<PlacedObstacle> spheres = s.world.obstacles.placed;
  if (spheres.empty()) return s;
  if (shrinker.fails(with_spheres(s, {}))) return with_spheres(s, {});
  std::size_t chunks = 2;
  while (spheres.size() >= 2) {
    chunks = std::min(chunks, spheres.size());
    const std::size_t size = (spheres.size() + chunks - 1) / chunks;
    bool removed = false;
    for (std::size_t start = 0; start < spheres.size(); start += size) {
      std::vector<PlacedObstacle> rest(spheres.begin(), spheres.begin() + start);
      rest.insert(rest.end(), spheres.begin() + std::min(spheres.size(), start + size),
                  spheres.end());
      if (shrinker.fails(with_spheres(s, rest))) {
        spheres = std::move(rest);
        chunks = std::max<std::size_t>(chunks - 1, 2);
        removed = true;
        break;
      }
    }
    if (removed) continue;
    if (size == 1) break;  // no single sphere can go
    chunks *= 2;
  }
  return with_spheres(s, spheres);
}

}  // namespace

ShrinkResult shrink_failure(const Scenario& failing, Outcome outcome, int max_episodes,
                            Environment& env, Planner& planner,
                            const std::function<bool(const Scenario&)>& loadable) {
  Shrinker shrinker(outcome, max_episodes, env, planner, loadable);
  shrinker.start(failing, 0);
  if (!shrinker.fails(failing)) return shrinker.result();  // does not replay: nothing to shrink
  Scenario s = drop_spheres(failing, shrinker);

  // Still spheres where the failure survives (at their position at t = 0).
  for (std::size_t i = 0; i < s.world.obstacles.placed.size(); ++i) {
    PlacedObstacle& o = s.world.obstacles.placed[i];
    if (std::holds_alternative<StaticMotion>(o.motion)) continue;
    Scenario c = s;
    c.world.obstacles.placed[i].motion = StaticMotion{};
    if (shrinker.fails(c)) s = c;
  }

  // Round numbers: all at once, else sphere by sphere, and the goal.
  Scenario all = s;
  for (PlacedObstacle& o : all.world.obstacles.placed) o = rounded(o);
  if (all.vehicle.goal) all.vehicle.goal = round_to(*all.vehicle.goal, 10);
  if (shrinker.fails(all)) {
    s = all;
  } else {
    for (std::size_t i = 0; i < s.world.obstacles.placed.size(); ++i) {
      Scenario c = s;
      c.world.obstacles.placed[i] = rounded(c.world.obstacles.placed[i]);
      if (shrinker.fails(c)) s = c;
    }
    Scenario c = s;
    if (c.vehicle.goal) c.vehicle.goal = round_to(*c.vehicle.goal, 10);
    if (shrinker.fails(c)) s = c;
  }
  return shrinker.result();
}

}  // namespace quadplan
