// What `quadplan` says when no command runs: the command list (`quadplan` alone), the version
// line (`--version`), and the nearest command to a mistyped one. The commands are read from the
// CLI11 app itself, so a new command shows up here without a second list to keep.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

namespace quadplan {

// "quadplan 0.1 (revision 9c16ca9abcde)": the version and revision of the run record.
std::string version_line();

// A usage line, then one line per command: its name and its one-line description.
std::string command_list(const CLI::App& app);

// Whether `word` names one of the app's commands (or an alias of one).
bool names_command(const CLI::App& app, const std::string& word);

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbouring letters, each counting 1 ("rnu" is 1 from "run").
int edit_distance(std::string_view a, std::string_view b);

// The command nearest to `word` (at most 2 edits, fewer than its length, or `word` is the start
// of it); "" when none is near enough to be worth naming.
std::string nearest_command(const CLI::App& app, const std::string& word);

// "quadplan: unknown command 'rnu', did you mean 'run'?", or, with none near, the pointer to
// --help. One line, no newline.
std::string unknown_command_message(const CLI::App& app, const std::string& word);

}  // namespace quadplan
