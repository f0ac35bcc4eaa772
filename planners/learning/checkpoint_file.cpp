#include "planners/learning/checkpoint_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "agents/config_node.hpp"

namespace quadplan::learning {
namespace fs = std::filesystem;
namespace {

constexpr std::uintmax_t kMaxCheckpointJsonBytes = 64u << 10;

// The line of `text` on which `"key"` first appears (1 when it does not).
int line_of_key(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\"");
  if (at == std::string::npos) return 1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// A whole number in [lo, hi] from checkpoint.json; `hi_is` says where the bound comes from.
long long counter(const nlohmann::json& json, const std::string& text, const fs::path& file,
                  const char* key, long long lo, long long hi, const std::string& hi_is) {
  const std::string where =
      file.string() + ":" + std::to_string(line_of_key(text, key)) + ": " + key + ": ";
  if (!json.contains(key)) throw InputError(file.string() + ": " + key + ": missing");
  const nlohmann::json& v = json[key];
  if (!v.is_number_integer()) throw InputError(where + "expected a whole number, got " + v.dump());
  if (v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() < lo) {
    throw InputError(where + "must be >= " + std::to_string(lo) + ", got " + v.dump());
  }
  const bool above = v.is_number_unsigned()
                         ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)
                         : v.get<long long>() > hi;
  if (above) {
    throw InputError(where + "must be at most " + std::to_string(hi) + " (" + hi_is + "), got " +
                     v.dump());
  }
  return v.get<long long>();
}

}  // namespace

// The size of a file quadplan wrote and reads back, refused when larger than `max_bytes`.
std::uintmax_t input_size(const fs::path& file, std::uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": missing");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file.string() + ": cannot read: " + ec.message());
  if (size > max_bytes) {
    throw InputError(file.string() + ": too large: " + std::to_string(size) + " bytes (" + what +
                     " takes at most " + std::to_string(max_bytes) + ")");
  }
  return size;
}

// Its bytes.
std::string read_input(const fs::path& file, std::uintmax_t max_bytes, const std::string& what) {
  const std::uintmax_t size = input_size(file, max_bytes, what);
  std::ifstream in(file, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (!in || in.gcount() != static_cast<std::streamsize>(size)) {
    throw InputError(file.string() + ": cannot read: " + std::strerror(errno));
  }
  return text;
}

CheckpointCounters read_checkpoint_counters(const fs::path& file, long long total_steps,
                                            long long max_episodes) {
  const std::string text = read_input(file, kMaxCheckpointJsonBytes, "a checkpoint.json");
  const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
  if (json.is_discarded() || !json.is_object()) {
    throw InputError(file.string() + ": not a JSON object");
  }
  CheckpointCounters counters;
  counters.steps = counter(json, text, file, "steps", 0, total_steps,
                           "the run's total steps; more with --steps");
  counters.episodes =
      counter(json, text, file, "episodes", 0, max_episodes, "at most one per step");
  return counters;
}

}  // namespace quadplan::learning
