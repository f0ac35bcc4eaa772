#include "tools/runs/output_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/message_text.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/runner.hpp"
#include "tools/runs/signal_cleanup.hpp"

namespace quadplan {
namespace fs = std::filesystem;
namespace {

// In the temporary folder while a process writes it: tells a claim quadplan made (and a
// killed process left) from a user's folder that happens to carry the name.
constexpr const char* kOwnerFile = ".quadplan-owner";
constexpr const char* kMarkerFormat = "quadplan-output";
// The next marker while it is written: renamed over the old one, so a full disk keeps the old.
constexpr const char* kNextMarker = ".quadplan-output.new";

bool is_within(const fs::path& inner, const fs::path& outer) {
  const auto mismatch = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  return mismatch.first == outer.end();
}

// Every entry under `dir` but the marker, as sorted relative paths, hashed (FNV-1a): what the
// marker records and --force compares.
struct Listing {
  std::size_t entries = 0;
  std::uint64_t hash = 0;
};

Listing listing_of(const fs::path& dir) {
  std::vector<std::string> names;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().lexically_relative(dir).string();
    if (name != kOutputMarker && name != kNextMarker) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  Listing listing;
  listing.entries = names.size();
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::string& name : names) {
    for (const char c : name + "\n") {
      hash ^= static_cast<unsigned char>(c);
      hash *= 0x100000001b3ULL;
    }
  }
  listing.hash = hash;
  return listing;
}

// Throws InputError unless `dir` holds quadplan's marker and exactly what it lists.
void check_written_by_quadplan(const fs::path& dir) {
  const fs::path marker = dir / kOutputMarker;
  const std::string refuse =
      display_path(dir) + ": --force replaces only a folder quadplan wrote, ";
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(marker, ec))) {
    throw InputError(refuse + "and it has no " + kOutputMarker +
                     " (move it away or pick another --out)");
  }
  nlohmann::json json;
  if (fs::file_size(marker, ec) < (1 << 16)) {
    std::ifstream in(marker);
    json = nlohmann::json::parse(in, nullptr, false);
  }
  if (!json.is_object() || json.value("format", "") != kMarkerFormat ||
      !json["entries"].is_number_unsigned() || !json["listing"].is_string()) {
    throw InputError(refuse + "and its " + kOutputMarker + " is not quadplan's");
  }
  const Listing now = listing_of(dir);
  const std::size_t written = json["entries"].get<std::size_t>();
  if (now.entries != written || hash_hex(now.hash) != json["listing"].get<std::string>()) {
    throw InputError(refuse + "exactly as it wrote it; it held " + std::to_string(written) +
                     " files and folders, now " + std::to_string(now.entries) +
                     " with other names (move what you added away, or pick another --out)");
  }
}

std::string errno_text(int error) {
  return std::strerror(error);
}

// The parents of `dir` that do not exist yet, outermost first.
std::vector<fs::path> missing_parents(const fs::path& dir) {
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = dir.parent_path(); !p.empty() && !fs::exists(fs::symlink_status(p, ec));
       p = p.parent_path()) {
    missing.insert(missing.begin(), p);
    if (p == p.root_path()) break;
  }
  return missing;
}

// Written beside and renamed over the old one: a full disk leaves the old claim's file as it was
// (a resumable folder that lost it could never be resumed).
void write_owner(const fs::path& staging) {
  const fs::path next = staging / (std::string(kOwnerFile) + ".new");
  std::error_code ec;
  fs::remove(next, ec);  // a killed claim's
  write_file(next, std::to_string(::getpid()) + "\n");
  if (::rename(next.c_str(), (staging / kOwnerFile).c_str()) != 0) {
    const int error = errno;
    fs::remove(next, ec);
    throw std::runtime_error((staging / kOwnerFile).string() +
                             ": cannot write: " + std::strerror(error));
  }
}

}  // namespace

std::string display_path(const fs::path& path) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec && path.is_absolute() && path != cwd && is_within(path, cwd)) {
    return path.lexically_relative(cwd).string();
  }
  return path.string();
}

fs::path normalized_output_path(const fs::path& given) {
  fs::path path = fs::absolute(given).lexically_normal();
  while (path.filename().empty() && path != path.root_path()) path = path.parent_path();
  return path;
}

void check_output_place(const fs::path& given) {
  // A line break in a path would end a line of every text format that names it (logs, scripts,
  // messages); names are refused for the same reason (agents/scenario.cpp's label check).
  for (const char c : given.native()) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw InputError("--out " + printable(given.native()) +
                       ": holds a control character; give a path without one");
    }
  }
  const fs::path dir = normalized_output_path(given);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir, ec);
  if (fs::is_symlink(status)) {
    throw InputError(display_path(dir) + ": --out is a symbolic link (to " +
                     fs::read_symlink(dir, ec).string() +
                     "); quadplan writes a folder of its own, so give a path that is no link");
  }
  const fs::path real = fs::weakly_canonical(dir, ec);
  const fs::path cwd = fs::current_path(ec);
  const char* home = std::getenv("HOME");
  const auto refuse = [&](const std::string& what) {
    throw InputError(display_path(dir) + ": --out is " + what +
                     "; quadplan writes (and with --force replaces) a folder of its own there");
  };
  if (real == real.root_path()) refuse("the root folder");
  if (home != nullptr && *home != '\0' && real == fs::weakly_canonical(home, ec)) {
    refuse("your home folder");
  }
  if (real == cwd) refuse("the working folder");
  if (is_within(cwd, real)) refuse("a parent of the working folder");
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw InputError(display_path(dir) + ": --out exists and is not a folder");
  }
}

void check_output_target(const fs::path& given, bool force) {
  check_output_place(given);
  const fs::path dir = normalized_output_path(given);
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec)) || fs::is_empty(dir, ec)) return;
  if (!force) {
    throw InputError(display_path(dir) +
                     ": --out folder is not empty (use --force to replace a folder quadplan "
                     "wrote)");
  }
  check_written_by_quadplan(dir);
}

OutputFolder::OutputFolder(const fs::path& given, bool force, bool resume)
    : dir_(normalized_output_path(given)), force_(force) {
  check_output_target(dir_, force);
  const fs::path parent = dir_.parent_path();
  created_parents_ = missing_parents(dir_);
  std::error_code ec;
  for (const fs::path& p : created_parents_) remove_on_signal_if_empty(p);
  fs::create_directories(parent, ec);
  if (ec) {
    remove_created_parents();
    if (ec == std::errc::not_a_directory || ec == std::errc::file_exists) {
      throw InputError(display_path(dir_) + ": --out: a part of the path is a file, not a folder");
    }
    throw std::runtime_error(display_path(parent) + ": cannot create: " + ec.message());
  }
  staging_ = parent / (dir_.filename().string() + ".partial");

  if (::mkdir(staging_.c_str(), 0777) == 0) {
    remove_on_signal(staging_);
    lock_fd_ = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      release();
      throw std::runtime_error(display_path(staging_) + ": cannot lock: " + errno_text(error));
    }
    claim_or_release();
    return;
  }
  const int error = errno;
  if (error != EEXIST) {
    remove_created_parents();
    throw std::runtime_error(display_path(staging_) + ": cannot create: " + errno_text(error));
  }
  // Taken: by a live quadplan (its lock), by a killed one (no lock), or by someone else.
  const int fd = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(display_path(staging_) +
                     ": exists and is not quadplan's temporary folder; move it away");
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int pid = flock_holder(staging_);
    ::close(fd);
    throw std::runtime_error(display_path(dir_) + " is being written by " +
                             (pid > 0 ? "PID " + std::to_string(pid) : "another process") +
                             " (its temporary folder " + display_path(staging_) + " exists)");
  }
  if (!fs::is_regular_file(fs::symlink_status(staging_ / kOwnerFile, ec))) {
    ::close(fd);
    throw InputError(display_path(staging_) + ": exists and was not made by quadplan (no " +
                     kOwnerFile + "); move it away");
  }
  // Left by a quadplan that was stopped or killed: ours to continue, or to empty and reuse.
  const bool has_start = fs::exists(fs::symlink_status(staging_ / kResumeFile, ec));
  if (resume && has_start) {
    lock_fd_ = fd;
    resumed_ = true;
    keep_ = true;  // a refused or failed resume loses nothing of what is there
    write_owner(staging_);
    return;
  }
  if (has_start) {
    ::close(fd);
    throw InputError(display_path(staging_) +
                     ": holds the episodes of an interrupted run: continue it with the same "
                     "command and --resume, or remove " +
                     display_path(staging_) + " to start over");
  }
  // No run's start in it (a command killed before writing one, --resume or not): emptied and
  // claimed afresh, lock and .quadplan-owner included, as a new command claims it.
  lock_fd_ = fd;
  remove_on_signal(staging_);
  for (const auto& entry : fs::directory_iterator(staging_)) fs::remove_all(entry.path());
  claim_or_release();
}

void OutputFolder::claim_or_release() {
  try {
    write_owner(staging_);
  } catch (...) {
    release();  // all or nothing: no empty claim left to block the next command
    throw;
  }
}

OutputFolder::~OutputFolder() {
  if (!committed_) release();
}

void OutputFolder::release() {
  if (lock_fd_ >= 0 && !keep_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  forget_on_signal(staging_);
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  if (!keep_) remove_created_parents();
}

void OutputFolder::remove_created_parents() {
  for (const fs::path& p : created_parents_) forget_on_signal_if_empty(p);
  std::error_code ec;
  for (auto it = created_parents_.rbegin(); it != created_parents_.rend(); ++it) {
    if (!fs::remove(*it, ec)) break;  // not empty (someone else's now), or gone
  }
  created_parents_.clear();
}

namespace {
void write_marker(const fs::path& dir) {
  const Listing listing = listing_of(dir);
  const fs::path next = dir / kNextMarker;
  std::error_code ec;
  fs::remove(next, ec);  // a killed command's
  write_file(next, nlohmann::json{{"format", kMarkerFormat},
                                  {"version", 1},
                                  {"entries", listing.entries},
                                  {"listing", hash_hex(listing.hash)}}
                           .dump() +
                       "\n");
  if (::rename(next.c_str(), (dir / kOutputMarker).c_str()) != 0) {
    const int error = errno;
    fs::remove(next, ec);
    throw std::runtime_error((dir / kOutputMarker).string() +
                             ": cannot write: " + errno_text(error));
  }
}

// Every entry under `dir` (relative), the marker excepted.
std::vector<fs::path> entries_of(const fs::path& dir) {
  std::vector<fs::path> entries;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    entries.push_back(it->path().lexically_relative(dir));
  }
  return entries;
}
}  // namespace

FolderAdditions::FolderAdditions(const fs::path& dir) : dir_(dir) {
  check_written_by_quadplan(dir_);
  for (const fs::path& entry : entries_of(dir_)) before_.insert(entry.string());
}

FolderAdditions::~FolderAdditions() {
  if (committed_) return;
  try {
    // What appeared since the start is this command's (the folder was exactly quadplan's then):
    // removed, outermost first, which also frees the space a full disk needs for the marker.
    for (const fs::path& entry : entries_of(dir_)) {
      const std::string name = entry.string();
      if (before_.count(name) || name == kOutputMarker || name == kNextMarker) continue;
      if (!before_.count(entry.parent_path().string()) && !entry.parent_path().empty()) continue;
      std::error_code ec;
      fs::remove_all(dir_ / entry, ec);
    }
    // Files the command rewrote or removed (a redrawn stills/) keep the folder quadplan's.
    write_marker(dir_);
  } catch (const std::exception&) {
    // Nothing more to do: an error is on its way out already.
  }
}

void FolderAdditions::commit() {
  write_marker(dir_);
  committed_ = true;
}

bool written_by_quadplan(const fs::path& dir) {
  try {
    check_written_by_quadplan(dir);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

void update_output_marker(const fs::path& dir) {
  write_marker(dir);
}

void OutputFolder::commit() {
  fs::remove(staging_ / kOwnerFile);
  write_marker(staging_);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir_, ec);
  const bool replace = fs::exists(status) && !(fs::is_directory(status) && fs::is_empty(dir_, ec));
  if (replace) {
    try {
      if (!force_ || !fs::is_directory(status)) {
        throw InputError(display_path(dir_) + ": was created by someone else during this run");
      }
      check_written_by_quadplan(dir_);
    } catch (const InputError& e) {
      keep_ = true;  // the results are not lost, and what is at dir_ is left alone
      throw std::runtime_error(std::string(e.what()) + "; the results are in " +
                               display_path(staging_));
    }
    // Swap the two folders in one step; the old one then goes away under the staging name.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0) {
      const int error = errno;
      if (error != EINVAL && error != ENOSYS) {
        throw std::runtime_error(display_path(dir_) + ": cannot replace: " + errno_text(error));
      }
      // A file system without the exchange: move the old folder aside under our claim.
      const fs::path aside = staging_.string() + "-old";
      fs::rename(dir_, aside);
      fs::rename(staging_, dir_);
      fs::rename(aside, staging_);
    }
    fs::remove_all(staging_);
  } else if (::rename(staging_.c_str(), dir_.c_str()) != 0) {
    throw std::runtime_error(display_path(dir_) +
                             ": cannot move the results into place: " + errno_text(errno));
  }
  committed_ = true;
  for (const fs::path& p : created_parents_) forget_on_signal_if_empty(p);
  created_parents_.clear();
  forget_on_signal(staging_);
  ::close(lock_fd_);
  lock_fd_ = -1;
}

FolderLock::FolderLock(const fs::path& dir) {
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(display_path(dir) + ": cannot open: " + errno_text(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int pid = flock_holder(dir);
    ::close(fd_);
    throw std::runtime_error(display_path(dir) + " is being written by " +
                             (pid > 0 ? "PID " + std::to_string(pid) : "another process"));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

int flock_holder(const fs::path& path) {
  struct stat info;
  if (::stat(path.c_str(), &info) != 0) return 0;
  std::ifstream locks("/proc/locks");
  std::string line;
  // "1: FLOCK  ADVISORY  WRITE 1234 fd:01:5678 0 EOF"; "->" marks a waiting request.
  while (std::getline(locks, line)) {
    if (line.find("->") != std::string::npos || line.find("FLOCK") == std::string::npos) continue;
    std::istringstream fields(line);
    std::string number, kind, mode, access, pid, device;
    fields >> number >> kind >> mode >> access >> pid >> device;
    const auto colon = device.rfind(':');
    if (colon == std::string::npos) continue;
    if (device.substr(colon + 1) == std::to_string(info.st_ino)) return std::atoi(pid.c_str());
  }
  return 0;
}

}  // namespace quadplan
