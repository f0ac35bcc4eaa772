// `plugin`: the example plugins (examples/) loaded through the C ABI, and every way a library can
// be wrong ending in one clear InputError naming the field.
#include <gtest/gtest.h>

#include <filesystem>

#include "planners/registry.hpp"
#include "tests/planners/moving_spheres.hpp"

namespace quadplan {
namespace {

using testing::section;

std::string plugin(const std::string& library, const std::string& params = "") {
  return "{kind: plugin, library: " + library + (params.empty() ? "" : ", params: " + params) + "}";
}

Scenario with_spheres() {
  return testing::moving_spheres(80);
}

// One episode: every position and the outcome.
std::pair<Outcome, std::vector<Eigen::Vector3d>> fly(const Scenario& scenario, Planner& planner,
                                                     std::uint64_t seed) {
  Environment env(scenario);
  planner.reset(seed);
  const Observation* obs = &env.reset(seed);
  std::vector<Eigen::Vector3d> path{obs->vehicle.position};
  for (;;) {
    const StepResult r = env.step(planner.decide(*obs));
    obs = &env.observation();
    path.push_back(obs->vehicle.position);
    if (r.terminated || r.truncated) return {r.outcome, path};
  }
}

std::string message_of(const std::string& yaml) {
  try {
    make_planner(section(yaml));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Plugin, HoverFliesWhatHoverFlies) {
  const Scenario s = with_spheres();
  auto mine = make_planner(section(plugin(QUADPLAN_PLUGIN_HOVER)));
  auto builtin = make_planner(section("{kind: hover}"));
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto a = fly(s, *mine, seed);
    const auto b = fly(s, *builtin, seed);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.second, b.second);  // bit for bit
  }
}

TEST(Plugin, GreedyReachesTheGoalAndTakesItsParams) {
  Scenario s = with_spheres();
  s.world.obstacles.count = 0;
  auto planner = make_planner(section(plugin(QUADPLAN_PLUGIN_GREEDY, "{brake: 1.5}")));
  EXPECT_EQ(fly(s, *planner, 1).first, Outcome::kReached);
  // The params reach it: without braking it flies into the goal sooner (it passes within
  // task.goal_tolerance at speed).
  auto reckless = make_planner(section(plugin(QUADPLAN_PLUGIN_GREEDY, "{brake: 0}")));
  EXPECT_LT(fly(s, *reckless, 1).second.size(), fly(s, *planner, 1).second.size());
}

TEST(Plugin, SeveralPlannersShareOneLibrary) {
  auto a = make_planner(section(plugin(QUADPLAN_PLUGIN_GREEDY)));
  auto b = make_planner(section(plugin(QUADPLAN_PLUGIN_GREEDY, "{brake: 0.5}")));
  a.reset();  // b's library stays loaded
  EXPECT_EQ(fly(with_spheres(), *b, 4).second.size() > 1, true);
}

TEST(Plugin, ResolvedSectionNamesTheLibraryAbsolutely) {
  const YAML::Node resolved =
      resolved_planner_section(section(plugin("lib/x.so", "{brake: 2, mode: fast}")));
  EXPECT_EQ(resolved["kind"].as<std::string>(), "plugin");
  EXPECT_TRUE(std::filesystem::path(resolved["library"].as<std::string>()).is_absolute());
  EXPECT_EQ(resolved["params"]["mode"].as<std::string>(), "fast");
}

TEST(Plugin, AFailedDecisionIsAPlannerErrorNotAnInputError) {
  auto planner = make_planner(section(plugin(QUADPLAN_PLUGIN_FAILING)));
  Environment env(with_spheres());
  planner->reset(1);
  const Observation* obs = &env.reset(1);
  for (int step = 0; step < 3; ++step) {
    EXPECT_EQ(planner->decide(*obs), 0);
    env.step(0);
    obs = &env.observation();
  }
  try {
    planner->decide(*obs);
    ADD_FAILURE() << "no PlannerError";
  } catch (const PlannerError& e) {
    EXPECT_STREQ(e.what(), "the plugin's decide failed: lost my map");
  }
}

TEST(Plugin, BadLibrariesAreClearErrors) {
  EXPECT_EQ(message_of("{kind: plugin}"),
            "test.yaml:1: missing field `library` (path of the planner's shared library)");
  EXPECT_NE(message_of(plugin("/no/such/lib.so"))
                .find("test.yaml:1: library: cannot load the plugin: /no/such/lib.so"),
            std::string::npos)
      << message_of(plugin("/no/such/lib.so"));
  EXPECT_NE(message_of(plugin("/lib/x86_64-linux-gnu/libm.so.6"))
                .find("exports no quadplan_planner_plugin()"),
            std::string::npos);
  EXPECT_NE(message_of(plugin(QUADPLAN_PLUGIN_BAD_ABI))
                .find("the plugin speaks planner ABI version 99, this quadplan versions 1 and 2"),
            std::string::npos);
  EXPECT_EQ(message_of(plugin(QUADPLAN_PLUGIN_GREEDY, "{brake: -1}")),
            "test.yaml:1: params: the plugin refused its params: brake: must be a number >= 0 "
            "(s)");
  EXPECT_EQ(message_of(plugin(QUADPLAN_PLUGIN_GREEDY, "[1, 2]")),
            "test.yaml:1: params: expected a map (handed to the plugin as JSON)");
  EXPECT_THROW(resolved_planner_section(section("{kind: plugin, library: x.so, gain: 2}")),
               InputError);  // an unknown key
}

}  // namespace
}  // namespace quadplan
