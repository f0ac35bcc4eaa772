// `quadplan merge --out DIR SHARD_DIR...`: the folders of `run|bench --shard K/N` joined into the
// folder the whole run or bench writes (wall-clock fields aside), streaming: memory does not grow
// with the number of episodes. The shards must come from the same resolved scenario and the same
// quadplan revision and together hold every episode exactly once; otherwise nothing is written
// and the message names the shard folder.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace quadplan {

struct MergeArgs {
  std::string out;
  std::vector<std::string> shards;
  bool force = false;
};

CLI::App* add_merge_command(CLI::App& app, MergeArgs& args);
int command_merge(const MergeArgs& args);

}  // namespace quadplan
