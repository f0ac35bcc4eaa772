#include "tools/runs/run_folder_input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>

#include "agents/config_node.hpp"
#include "agents/message_text.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void bad_file(const fs::path& file, const std::string& what) {
  throw InputError(file.string() + ": " + what);
}

[[noreturn]] void open_failed(const fs::path& file, int error, bool folder) {
  if (error == ENOENT) bad_file(file, "missing (is this a quadplan run folder?)");
  if (error == ELOOP) {
    bad_file(file,
             "is a symbolic link; quadplan reads back only the regular files inside the "
             "folder it wrote");
  }
  std::error_code ec;
  // O_DIRECTORY | O_NOFOLLOW on a link to a folder is ENOTDIR, not ELOOP.
  if (error == ENOTDIR && folder && fs::is_symlink(fs::symlink_status(file, ec))) {
    open_failed(file, ELOOP, folder);
  }
  if (error == ENOTDIR && folder) bad_file(file, "is not a folder");
  bad_file(file, std::string("cannot read: ") + std::strerror(error));
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a plain file";
}

}  // namespace

void bad_input(const fs::path& file, int line, const std::string& what) {
  throw InputError(file.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

InputFile::InputFile(const fs::path& dir, const fs::path& relative) : path_(dir / relative) {
  int at = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (at < 0) open_failed(dir, errno, true);
  const std::vector<fs::path> parts(relative.begin(), relative.end());
  fs::path walked = dir;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    walked /= parts[i];
    if (parts[i] == ".." || parts[i] == "." || parts[i].empty() || parts[i].has_root_path()) {
      ::close(at);
      bad_file(path_, "not a path inside " + dir.string());
    }
    const bool last = i + 1 == parts.size();
    // O_NONBLOCK: opening a FIFO must not wait for a writer (fstat then refuses it).
    const int flags = last ? O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC
                           : O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;
    const int next = ::openat(at, parts[i].c_str(), flags);
    const int error = errno;
    ::close(at);
    if (next < 0) open_failed(walked, error, !last);
    at = next;
  }
  fd_ = at;
  struct stat info;
  if (::fstat(fd_, &info) != 0) {
    const int error = errno;
    ::close(fd_);
    open_failed(path_, error, false);
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd_);
    bad_file(path_, std::string("is ") + kind_of(info.st_mode) + ", not a regular file");
  }
  size_ = static_cast<std::uintmax_t>(info.st_size);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read(char* buffer, std::size_t n) {
  for (;;) {
    const ssize_t got = ::read(fd_, buffer, n);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno != EINTR) bad_file(path_, std::string("cannot read: ") + std::strerror(errno));
  }
}

std::string InputFile::text(std::uintmax_t max_bytes, const std::string& holds) {
  const auto too_large = [&](const std::string& size) {
    bad_file(path_, "too large: " + size + "; it should hold " + holds + " (at most " +
                        std::to_string(max_bytes) + " bytes)");
  };
  if (size_ > max_bytes) too_large(std::to_string(size_) + " bytes");
  std::string text;
  text.reserve(static_cast<std::size_t>(size_));
  char buffer[1 << 16];
  while (const std::size_t got = read(buffer, sizeof buffer)) {
    if (text.size() + got > max_bytes) too_large("it grew while being read");
    text.append(buffer, got);
  }
  return text;
}

std::string read_input_file(const fs::path& dir, const fs::path& relative, std::uintmax_t max_bytes,
                            const std::string& holds) {
  return InputFile(dir, relative).text(max_bytes, holds);
}

// ---- JSON fields ----------------------------------------------------------------------------

JsonFields::JsonFields(const nlohmann::json& object, std::string where, std::string prefix)
    : object_(&object), where_(std::move(where)), prefix_(std::move(prefix)) {}

nlohmann::json JsonFields::parse_object(const std::string& text, const std::string& where) {
  nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
  if (json.is_discarded() || !json.is_object()) throw InputError(where + ": not a JSON object");
  return json;
}

void JsonFields::bad(const char* key, const std::string& what) const {
  throw InputError(where_ + ": " + prefix_ + key + ": " + what);
}

bool JsonFields::has(const char* key) const {
  return object_->contains(key);
}

const nlohmann::json& JsonFields::get(const char* key) const {
  const auto it = object_->find(key);
  if (it == object_->end()) bad(key, "missing");
  return *it;
}

std::string checked_text(std::string value, const std::string& where, const std::string& name) {
  for (const char c : value) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw InputError(where + ": " + name + ": holds a control character: '" + printable(value) +
                       "'");
    }
  }
  if (invalid_utf8_at(value) != std::string::npos) {
    throw InputError(where + ": " + name + ": not UTF-8: '" + printable(value) + "'");
  }
  return value;
}

std::string JsonFields::text(const char* key) const {
  const nlohmann::json& v = get(key);
  if (!v.is_string()) bad(key, "expected a string, got " + v.dump());
  return checked_text(v.get<std::string>(), where_, prefix_ + key);
}

std::string JsonFields::text_or(const char* key, const std::string& absent) const {
  return has(key) ? text(key) : absent;
}

long long JsonFields::whole(const char* key, long long lo, long long hi,
                            const std::string& hi_is) const {
  const nlohmann::json& v = get(key);
  if (!v.is_number_integer()) bad(key, "expected a whole number, got " + v.dump());
  // Compared before converting: 2^63 and above do not fit a long long.
  const bool above =
      v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX);
  const long long x = above ? LLONG_MAX : v.get<long long>();
  if (x < lo) bad(key, "must be >= " + std::to_string(lo) + ", got " + v.dump());
  if (above || x > hi) {
    bad(key, "must be at most " + std::to_string(hi) + (hi_is.empty() ? "" : " (" + hi_is + ")") +
                 ", got " + v.dump());
  }
  return x;
}

std::uint64_t JsonFields::unsigned_whole(const char* key) const {
  const nlohmann::json& v = get(key);
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0)) {
    bad(key, "expected a whole number >= 0, got " + v.dump());
  }
  return v.get<std::uint64_t>();
}

double JsonFields::number(const char* key, double lo, double hi) const {
  const nlohmann::json& v = get(key);
  if (!v.is_number()) bad(key, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    bad(key, (std::isfinite(lo) || std::isfinite(hi)
                  ? "expected a number from " + std::to_string(lo) + " to " + std::to_string(hi)
                  : std::string("expected a finite number")) +
                 ", got " + v.dump());
  }
  return x;
}

std::vector<double> JsonFields::numbers(const char* key, std::size_t size, double lo,
                                        double hi) const {
  const nlohmann::json& v = get(key);
  const auto expected = [&] {
    bad(key, "expected " + std::to_string(size) + " numbers" +
                 (std::isfinite(lo) ? " >= " + std::to_string(lo) : std::string()) +
                 (std::isfinite(hi) ? " <= " + std::to_string(hi) : std::string()) + ", got " +
                 (v.is_array() && v.size() == size ? v.dump() : std::string(v.type_name())) +
                 (v.is_array() && v.size() != size ? " of " + std::to_string(v.size()) : ""));
  };
  if (!v.is_array() || v.size() != size) expected();
  std::vector<double> out;
  out.reserve(size);
  for (const nlohmann::json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()) || x.get<double>() < lo ||
        x.get<double>() > hi) {
      expected();
    }
    out.push_back(x.get<double>());
  }
  return out;
}

const nlohmann::json& JsonFields::object_value(const char* key) const {
  const nlohmann::json& v = get(key);
  if (!v.is_object()) bad(key, "expected an object, got " + v.dump());
  return v;
}

JsonFields JsonFields::object(const char* key) const {
  return JsonFields(object_value(key), where_, prefix_ + key + ".");
}

// ---- summary.json ---------------------------------------------------------------------------

std::string SummaryFile::revision() const {
  const auto text = [&](const char* key) {
    const auto it = record.find(key);
    return it != record.end() && it->is_string() ? it->get<std::string>() : std::string("?");
  };
  return text("quadplan_version") + " " + text("git_revision");
}

SummaryFile read_summary_json(const std::string& text, const std::string& file) {
  const nlohmann::json json = JsonFields::parse_object(text, file);
  const JsonFields f(json, file);
  SummaryFile s;
  s.scenario = f.text("scenario");
  s.scenario_file = f.text("scenario_file");
  s.planner = f.text("planner");
  s.planner_config = f.object_value("planner_config");
  s.seed = f.unsigned_whole("seed");
  s.threads = static_cast<int>(f.whole("threads", 1, INT_MAX));
  s.episodes = static_cast<int>(f.whole("episodes", 0, INT_MAX));
  // Only what the readers use is read: the other counts are recomputed from episodes.jsonl.
  const std::vector<double> ci = f.numbers("success_ci95", 2, 0.0, 1.0);
  s.ci_low = ci[0];
  s.ci_high = ci[1];
  s.wall_time_s = f.number("wall_time_s", 0.0);
  s.end_episode = s.episodes;
  if (f.has("shard")) {
    const JsonFields k = f.object("shard");
    s.sharded = true;
    s.shard.count = static_cast<int>(k.whole("count", 1, INT_MAX));
    s.shard.index = static_cast<int>(
        k.whole("index", 0, s.shard.count - 1, "shard.count is " + std::to_string(s.shard.count)));
    s.first_episode = static_cast<int>(k.whole("first_episode", 0, INT_MAX));
    s.end_episode = static_cast<int>(k.whole("end_episode", s.first_episode, INT_MAX,
                                             "first_episode + the episodes of the shard"));
    if (s.end_episode - s.first_episode != s.episodes) {
      k.bad("end_episode", "the block [" + std::to_string(s.first_episode) + ", " +
                               std::to_string(s.end_episode) + ") does not hold the " +
                               std::to_string(s.episodes) + " episodes the file counts");
    }
  }
  if (f.has("trajectories")) {
    const std::string kept = f.text("trajectories");
    try {
      s.trajectories = parse_kept_trajectories(kept);
    } catch (const InputError&) {
      f.bad("trajectories", "expected all, failures or none, got \"" + kept + "\"");
    }
  }
  if (f.has("record")) {
    s.record = f.object_value("record");
    const JsonFields r = f.object("record");
    for (const char* key : {"quadplan_version", "git_revision", "hostname", "date", "cpu"}) {
      if (r.has(key)) r.text(key);
    }
    if (r.has("cores")) r.whole("cores", 0, 1 << 20);
  }
  return s;
}

SummaryFile read_summary_file(const fs::path& dir) {
  constexpr std::uintmax_t kMaxSummaryBytes = 1u << 20;  // a summary takes about 2 kB
  const fs::path file = dir / "summary.json";
  return read_summary_json(
      read_input_file(dir, "summary.json", kMaxSummaryBytes, "one run's summary"), file.string());
}

}  // namespace quadplan
