#include "tools/cli/usage.hpp"

#include <algorithm>
#include <cctype>
#include <vector>

#include "agents/message_text.hpp"
#include "tools/runs/run_record.hpp"

namespace quadplan {
namespace {

// The commands --help lists: CLI11 hides a subcommand whose group is empty.
std::vector<const CLI::App*> listed_commands(const CLI::App& app) {
  std::vector<const CLI::App*> commands;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (!sub->get_group().empty()) commands.push_back(sub);
  }
  return commands;
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace

std::string version_line() {
  // The record's own fields, so that --version and summary.json cannot disagree.
  const nlohmann::json record = run_record();
  return "quadplan " + record["quadplan_version"].get<std::string>() + " (revision " +
         record["git_revision"].get<std::string>() + ")";
}

std::string command_list(const CLI::App& app) {
  const std::vector<const CLI::App*> commands = listed_commands(app);
  std::size_t width = 0;
  for (const CLI::App* sub : commands) width = std::max(width, sub->get_name().size());
  std::string text =
      "usage: quadplan [--version] [--help] COMMAND [ARGS]; 'quadplan COMMAND --help' gives a "
      "command's options\n";
  for (const CLI::App* sub : commands) {
    text += "  " + sub->get_name() + std::string(width - sub->get_name().size() + 3, ' ') +
            sub->get_description() + "\n";
  }
  return text;
}

bool names_command(const CLI::App& app, const std::string& word) {
  const std::vector<const CLI::App*> commands = app.get_subcommands({});
  return std::any_of(commands.begin(), commands.end(),
                     [&](const CLI::App* sub) { return sub->check_name(word); });
}

int edit_distance(std::string_view a, std::string_view b) {
  // d[i][j]: the distance between the first i letters of a and the first j of b.
  std::vector<std::vector<int>> d(a.size() + 1, std::vector<int>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int substitution = d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string nearest_command(const CLI::App& app, const std::string& word) {
  // Case does not count ("Run" is "run"). A word needs fewer edits than it has letters, or
  // every word of one or two letters ("x", "xy") would be 2 from "db" and a typo of it.
  const std::string typed = lower(word);
  std::string best;
  int best_distance = 0;
  for (const CLI::App* sub : listed_commands(app)) {
    const std::string& name = sub->get_name();
    const int distance = edit_distance(typed, name);
    const bool near = distance <= 2 && distance < static_cast<int>(typed.size());
    const bool start = typed.size() >= 2 && name.rfind(typed, 0) == 0;
    if (!near && !start) continue;
    // The fewest edits wins; a tie goes to the command listed first.
    if (best.empty() || distance < best_distance) {
      best = name;
      best_distance = distance;
    }
  }
  return best;
}

std::string unknown_command_message(const CLI::App& app, const std::string& word) {
  const std::string nearest = nearest_command(app, word);
  // The word as typed, but a control character or invalid UTF-8 as \xNN: the message stays
  // one line whatever the shell passed.
  const std::string shown = printable(word);
  if (nearest.empty()) {
    return "quadplan: unknown command '" + shown + "'; 'quadplan --help' lists the commands";
  }
  return "quadplan: unknown command '" + shown + "', did you mean '" + nearest + "'?";
}

}  // namespace quadplan
