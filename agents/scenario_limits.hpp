// The values a scenario may hold, and the budgets one run must fit, with the reasons: a value
// inside these never makes a run crash, hang, run out of memory or write NaN, and no sensible
// scenario comes near them (the shipped ones are 10-1000 times inside each). Documented in
// scenarios/README.md (field tables) and README.md (## Limits).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "agents/config_node.hpp"

namespace quadplan::limits {

// ---- fields ---------------------------------------------------------------------------------

// 10 km from the origin: metre-scale flights keep Bullet's and FCL's arithmetic exact to well
// under a micrometre; OctoMap's 16-bit keys reach only 32768 voxels each way (checked below).
inline constexpr Limits kCoordinate{-1e4, 1e4, "m"};
// Below 1 Hz the explicit friction step is meaningless; above 10 kHz a run crawls.
inline constexpr Limits kPhysicsRate{1, 1e4, "Hz"};
// 1 cm to 10 m voxels; the voxel budgets below decide whether a fine one fits.
inline constexpr Limits kMapResolution{0.01, 10, "m"};
inline constexpr Limits kMapMaxDistance{0.01, 100, "m"};
// Random spheres (and placed ones, in all): Bullet and FCL hold every sphere and move it every
// physics step.
inline constexpr Limits kObstacleCount{0, 10000};
inline constexpr Limits kRadius{0.001, 1000, "m"};  // obstacles
inline constexpr Limits kClearance{0, 10000, "m"};
inline constexpr Limits kSpeed{0, 100, "m/s"};  // obstacles, about 4 times a racing drone
inline constexpr Limits kOrbitRadius{0.001, 10000, "m"};
inline constexpr Limits kWalkTimeConstant{0.001, 10000, "s"};
inline constexpr Limits kPlacementTries{1, 100000};
inline constexpr Limits kMinGoalDistance{0, 100000, "m"};
inline constexpr Limits kVehicleRadius{0.001, 100, "m"};
// Below a gram or above a tonne Bullet's inverse mass loses the force (1/denormal is inf).
inline constexpr Limits kMass{0.001, 1000, "kg"};
inline constexpr Limits kFriction{0, 100, "1/s"};
inline constexpr Limits kBeta{0.001, 100, "m/s^2"};  // up to 10 g
inline constexpr Limits kDecisionRate{0.01, 1000, "Hz"};
// Decisions per episode: each keeps a trajectory row (and one row per obstacle) in memory.
inline constexpr Limits kMaxSteps{1, 100000};
inline constexpr Limits kGoalTolerance{0.001, 10000, "m"};
inline constexpr Limits kSafetyDistance{0, 100, "m"};
inline constexpr Limits kEpisodes{1, 1e9};  // a campaign over shards or MPI ranks
// Episode numbers stay exact in a double (2^53) and in the files' integers.
inline constexpr Limits kFirstEpisode{0, 1e15};
// Every ray is cast at every decision.
inline constexpr Limits kRays{1, 4096};
inline constexpr Limits kSensorRange{0.01, 10000, "m"};

// ---- whole-scenario budgets (checked by check_resources) ------------------------------------

// Physics steps per decision (physics_rate / decision_rate): one decision's work.
inline constexpr double kStepsPerDecision = 10000;
// Physics steps per episode (max_steps * steps per decision): ~10 s of Bullet with no spheres.
inline constexpr double kEpisodePhysicsSteps = 1e7;
// Obstacle moves per episode (spheres * physics steps): ~1e6 per second with Bullet and FCL.
inline constexpr double kEpisodeObstacleSteps = 1e9;
// The explicit friction step v += dt (beta u - theta v) oscillates past theta dt = 1 and
// diverges past 2: theta / physics_rate must stay at most this.
inline constexpr double kFrictionStep = 1.0;
// The distance field (world/distance_field.hpp): a 6-byte offset and a 1-byte occupancy per voxel
// over the whole box, ~7 bytes a voxel: 4e7 voxels ~ 300 MB, cleared and rebuilt once an
// episode. Counted only where a planner asks for the map (clearance: map).
inline constexpr double kMapVoxels = 4e7;
// The occupancy tree holds the spheres' voxels (~40 bytes each, leaves and inner nodes) and
// rewrites a moving sphere's voxels at every decision: 1e7 ~ 400 MB.
inline constexpr double kSphereVoxels = 1e7;
// Voxels one range scan steps through (rays * range / resolution), at every decision.
inline constexpr double kScanVoxels = 1e7;
// Search trees (planners/opd_tree.hpp, mcts_tree.hpp): nodes * sizeof(node), the model's state
// included (on the planning model 112 bytes an OPD node, 128 an MCTS one; 160 an OPD node on
// robust's interval model), over every worker thread of a run, each flying its own planner: OPD's
// budget up to ~9.6e6 alone, 37000 with 256 threads (the shipped ones use 700-21000). Checked by
// the planner registry (make_planner), with --threads where a command knows it.
inline constexpr double kTreeBytes = 1024.0 * 1024.0 * 1024.0;
// Planning-model steps per episode (task.max_steps * a decision's steps: opd and mcts their
// budget, uniform 7 + 49 + ... + 7^depth): 15-30 M steps/s, so about a minute per episode.
inline constexpr double kEpisodeModelSteps = 1e9;
// Spheres laid out before the first episode: check_layouts builds the layouts of the first
// episodes up front (at ~25 us a random sphere), at most this many spheres and 1000 episodes;
// a later episode whose layout cannot be built stops the run with its message then.
inline constexpr double kLayoutSpheres = 1e6;
inline constexpr int kLayoutCheckEpisodes = 1000;
// Obstacle rows one episode keeps in memory until its files are written (episodes stream to disk
// as they finish), 24 bytes each: ~100 MB at most. Its trajectory rows are at most
// task.max_steps + 1 (~90 bytes each).
inline constexpr double kObstacleRows = 4e6;
// OctoMap keys are 16 bits: coordinates within 32767 voxels of the origin.
inline constexpr double kMapKeyReach = 32767;

// ---- files ----------------------------------------------------------------------------------

// Scenario files are small (the shipped ones are under 5 KiB).
inline constexpr std::size_t kFileBytes = 1 << 20;
// Scenarios nest a few levels (planner sections five or so).
inline constexpr int kNesting = 32;
// The document with every alias (*name) written out, in nodes plus scalar characters: a file
// without aliases holds at most about twice its bytes, so only aliases come near this. It bounds
// every walk over the document (unknown keys, --set, the YAML of the run record); without it 600
// bytes of nested aliases expand to 10^12 nodes.
inline constexpr std::uint64_t kExpandedSize = 4 * kFileBytes;
// A name (and a compare label) names folders and files with quadplan's suffixes after it; the
// longest, a sharded bench's staging folder set aside, must fit NAME_MAX (255 bytes).
inline constexpr std::string_view kLongestNameSuffix =
    "-bench-shard-2147483647-of-2147483647.partial-old";
inline constexpr std::size_t kNameBytes = 255 - kLongestNameSuffix.size();

}  // namespace quadplan::limits
