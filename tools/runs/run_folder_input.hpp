// Reading back what quadplan wrote (run folders, shards, summary.json, episodes.jsonl, the
// trajectory CSVs, a run's .quadplan-run): it is input like any other, trusted no further than
// the run's own files. So
// - a file is read only when it is a regular file inside the folder: no component of its path
//   below the folder is a symbolic link, and a FIFO or a device is refused before a byte is read
//   (opened with O_NOFOLLOW | O_NONBLOCK, then fstat), so nothing blocks or leaves the folder;
// - every JSON field is checked for its type and range before it is used (JsonFields), and
//   anything else is an InputError "FILE: field: what is wrong" ("FILE:LINE: ..." for a line of
//   a .jsonl file): one reader for every file, not a check per caller.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/runs/run_writer.hpp"

namespace quadplan {

// A regular file inside `dir`, opened for reading (see above), or InputError naming `dir /
// relative`: "missing (...)", "is a symbolic link", "is not a regular file", "cannot read".
class InputFile {
 public:
  InputFile(const std::filesystem::path& dir, const std::filesystem::path& relative);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::uintmax_t size() const { return size_; }  // bytes when opened
  // Up to `n` bytes into `buffer`; 0 at the end. InputError when the file cannot be read.
  std::size_t read(char* buffer, std::size_t n);
  // The whole file, at most `max_bytes` (else InputError "too large: ..."; `holds` says what
  // the file should hold, for that message).
  std::string text(std::uintmax_t max_bytes, const std::string& holds);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uintmax_t size_ = 0;
};

// Throws InputError "FILE:LINE: what", or "FILE: what" where `line` is 0: how every file read
// back names the place of a problem.
[[noreturn]] void bad_input(const std::filesystem::path& file, int line, const std::string& what);

// InputFile(dir, relative).text(max_bytes, holds).
std::string read_input_file(const std::filesystem::path& dir, const std::filesystem::path& relative,
                            std::uintmax_t max_bytes, const std::string& holds);

// `value`, unless it holds a control character or a byte of invalid UTF-8: text read back
// reaches gnuplot, HTML, OMPL's logs and SQL as data, and no text quadplan writes holds one.
// Throws InputError "WHERE: NAME: holds a control character: '...'".
std::string checked_text(std::string value, const std::string& where, const std::string& name);

// The fields of one JSON object read back, each checked before use (strings by checked_text).
// `where` names the file (and line) in messages, `prefix` the enclosing object ("shard.").
class JsonFields {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  JsonFields(const nlohmann::json& object, std::string where, std::string prefix = "");
  // `text` parsed: it must be one JSON object, else InputError "WHERE: not a JSON object".
  static nlohmann::json parse_object(const std::string& text, const std::string& where);

  bool has(const char* key) const;
  const nlohmann::json& get(const char* key) const;  // present, of any type
  std::string text(const char* key) const;
  std::string text_or(const char* key, const std::string& absent) const;
  // A whole number in [lo, hi]; `hi_is` says where the upper bound comes from.
  long long whole(const char* key, long long lo, long long hi, const std::string& hi_is = "") const;
  std::uint64_t unsigned_whole(const char* key) const;                        // 0 to 2^64 - 1
  double number(const char* key, double lo = -kInf, double hi = kInf) const;  // finite
  // `size` finite numbers in [lo, hi].
  std::vector<double> numbers(const char* key, std::size_t size, double lo = -kInf,
                              double hi = kInf) const;
  JsonFields object(const char* key) const;  // an object; its fields are named "key.field"
  const nlohmann::json& object_value(const char* key) const;  // an object, unchecked inside

  // Throws InputError "WHERE: PREFIXkey: what".
  [[noreturn]] void bad(const char* key, const std::string& what) const;

 private:
  const nlohmann::json* object_;
  std::string where_;
  std::string prefix_;
};

// What summary.json says (run_summary_file writes it), as merge, db and resume read it.
struct SummaryFile {
  std::string scenario, scenario_file, planner;
  nlohmann::json planner_config = nlohmann::json::object();
  std::uint64_t seed = 0;
  int threads = 1;
  int episodes = 0;
  double wall_time_s = 0.0;  // s
  double ci_low = 0.0, ci_high = 0.0;
  bool sharded = false;  // the file has a "shard": then shard and its block
  Shard shard;
  int first_episode = 0, end_episode = 0;  // the block [first, end) this folder holds
  KeptTrajectories trajectories = KeptTrajectories::kAll;
  nlohmann::json record = nlohmann::json::object();  // its strings and cores checked
  std::string revision() const;  // "QUADPLAN_VERSION GIT_REVISION" from the record ("?" if none)
};

// summary.json's text checked field by field (`file` names it in messages): the fuzz harness's
// entry point. Throws InputError.
SummaryFile read_summary_json(const std::string& text, const std::string& file);
// The run folder `dir`'s summary.json, read as an InputFile and checked.
SummaryFile read_summary_file(const std::filesystem::path& dir);

}  // namespace quadplan
