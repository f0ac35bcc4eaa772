// What ran and where: the record that summary.json and bench.json carry, so that a result can
// be traced to a build, a machine and a command (OMPL's CompleteExperiment is the model).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace quadplan {

// Bumped whenever a key of summary.json, episodes.jsonl or bench.json changes meaning.
inline constexpr int kResultsFormatVersion = 2;

// Once, from main: the command as typed, quoted where a shell would need it.
void record_command_line(int argc, char** argv);
const std::string& recorded_command_line();

// The CPU's model name from /proc/cpuinfo ("unknown" when it has none).
std::string cpu_model();

// quadplan_version, git_revision and build_type (taken when CMake configured the build),
// compiler, cpu, cores, peak_rss_bytes of this process so far, command.
nlohmann::json run_record();

}  // namespace quadplan
