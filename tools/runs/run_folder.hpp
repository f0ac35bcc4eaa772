// The run folder: what `quadplan run` (and each planner of `quadplan bench`) writes, and what
// `render --from`, `extract` and `merge` read back. Its file names, CSV headers and JSON keys are
// declared here once; the writer (run_folder.cpp) and the reader (run_folder_reader.cpp) both use
// them, so the two cannot drift apart.
//
//   scenario.yaml                           the scenario as run, every default filled in
//   summary.json                            the run's counts and times, and its record
//   episodes.jsonl                          one JSON object per episode, in index order
//   trajectories/GGGG/episode-NNNNNNN.csv   one row per decision, the last the final state
//   trajectories/GGGG/episode-NNNNNNN-obstacles.csv  every obstacle at every decision
//                                           (GGGG = NNNNNNN / 1000; --trajectories chooses which)
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/scenario.hpp"
#include "tools/runs/runner.hpp"

namespace quadplan {
namespace run_folder {

inline constexpr char kScenarioFile[] = "scenario.yaml";
inline constexpr char kSummaryFile[] = "summary.json";
inline constexpr char kEpisodesFile[] = "episodes.jsonl";
inline constexpr char kTrajectoriesFolder[] = "trajectories";

// Relative to the run folder, a subfolder per thousand episodes (so no folder holds millions):
// trajectories/0012/episode-0012345.csv and trajectories/0012/episode-0012345-obstacles.csv for
// episode 12345.
std::filesystem::path trajectory_file(int index);
std::filesystem::path obstacles_file(int index);

// The CSV headers, hence the columns' order. The last trajectory row (the final state) leaves
// action, reward and clearance empty. With task.actions: continuous the action is the direction
// flown, ax, ay, az, written exactly (shortest round-trip text) so that it replays.
inline constexpr char kTrajectoryHeader[] = "step,time,x,y,z,vx,vy,vz,action,reward,clearance";
inline constexpr char kContinuousTrajectoryHeader[] =
    "step,time,x,y,z,vx,vy,vz,ax,ay,az,reward,clearance";
const char* trajectory_header(ActionSpace actions);
inline constexpr char kObstaclesHeader[] = "step,time,obstacle,x,y,z,radius";

// The keys of an episodes.jsonl line.
namespace episode_key {
inline constexpr char kIndex[] = "index";
inline constexpr char kSeed[] = "seed";
inline constexpr char kOutcome[] = "outcome";  // outcome_name(): reached, collision, ...
inline constexpr char kSteps[] = "steps";
inline constexpr char kReturn[] = "return";
inline constexpr char kPathLength[] = "path_length";      // m
inline constexpr char kMinClearance[] = "min_clearance";  // m
inline constexpr char kMeanDecisionTime[] = "mean_decision_time_s";
inline constexpr char kMaxDecisionTime[] = "max_decision_time_s";
inline constexpr char kStart[] = "start";                     // [x, y, z]
inline constexpr char kGoal[] = "goal";                       // [x, y, z]
inline constexpr char kTrajectoryHash[] = "trajectory_hash";  // 16 hex digits
inline constexpr char kDecisionTimes[] = "decision_times_s";  // one per step, 4 digits
inline constexpr char kPlannerError[] = "planner_error";      // only with that outcome: why
}  // namespace episode_key

}  // namespace run_folder

// --- Writing ---------------------------------------------------------------------------------

// The files' contents, as written. bench.json's entries extend summary_json.
nlohmann::json summary_json(const Scenario& scenario, const Summary& summary, int threads);
nlohmann::json episode_json(const EpisodeResult& episode);  // one episodes.jsonl line
std::string trajectory_csv(const EpisodeResult& episode, ActionSpace actions);
std::string obstacles_csv(const EpisodeResult& episode);

// One run's files into `folder`, which is created (its parent must exist). Throws
// std::runtime_error naming the file and the reason when one cannot be written.
void write_run_contents(const std::filesystem::path& folder, const Scenario& scenario,
                        const std::vector<EpisodeResult>& episodes, double wall_time_s,
                        int threads);

// The whole run's files, written at once: RunWriter (tools/runs/run_writer.hpp) streams them.
// --- Reading ---------------------------------------------------------------------------------
// Every file is input: what is read stays bounded by what the folder's scenario.yaml says it
// holds (episodes, task.max_steps, obstacles). Anything missing, malformed or too large throws
// InputError naming the file, line and field.

// The folder's scenario.yaml.
Scenario load_run_scenario(const std::filesystem::path& dir);

// The episodes listed by `indices` (an index not in episodes.jsonl: "--episode I: not in ..."),
// or all of them in the file's order when empty. Each holds every field the files record;
// decision_times_s stays empty (episodes.jsonl keeps only their mean and maximum).
std::vector<EpisodeResult> load_run_episodes(const std::filesystem::path& dir,
                                             const std::vector<int>& indices = {});

// Episode `e`'s two trajectory files in `dir` (what its episodes.jsonl line `line` says: index,
// steps), read and checked against it: steps + 1 trajectory rows, a row for each obstacle of
// scenario.yaml at each of them, regular files inside `dir` only (tools/runs/run_folder_input.hpp).
// Fills e.trajectory and the obstacles; `texts`, when given, gets the two files' bytes as read.
// Every reader of a run folder's episodes (render --from, merge, --resume) checks them here.
struct EpisodeFileTexts {
  std::string trajectory, obstacles;
};
void read_episode_files(const std::filesystem::path& dir, const Scenario& scenario,
                        EpisodeResult& e, int line, EpisodeFileTexts* texts = nullptr);

// One line of episodes.jsonl as read by for_each_episode_line.
struct EpisodeLine {
  std::string text;       // as in the file, without the newline
  EpisodeResult episode;  // what the line says: no trajectory, decision times included
  int line = 0;
  std::uintmax_t end_offset = 0;  // bytes from the file's start to the end of this line
};
// Reads `jsonl` one line at a time, bounded by `scenario` as load_run_episodes is, calling
// `visit` for each episode line: memory does not grow with the file. With `drop_cut_line`, a
// last line without its newline (a kill while it was written) is skipped rather than read.
void for_each_episode_line(const std::filesystem::path& jsonl, const Scenario& scenario,
                           const std::function<void(const EpisodeLine&)>& visit,
                           bool drop_cut_line = false);

}  // namespace quadplan
