// Output folders (`--out`) that appear complete or not at all and never replace what quadplan
// did not write. A command claims the sibling DIR.partial (an atomic mkdir, held with flock for
// as long as the process lives, so a second writer is refused), writes into it, marks it as
// quadplan's (a .quadplan-output file listing what it holds) and moves it onto DIR. An error or
// a signal removes the claim (and the parents of DIR the command created, when empty); a claim
// left by a killed process is taken over by the next one.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace quadplan {

// The file in every folder quadplan wrote; --force replaces only folders that hold one and
// nothing it does not list.
inline constexpr const char* kOutputMarker = ".quadplan-output";
// In a temporary folder that holds the start of a run (tools/runs/run_writer.hpp): --resume
// continues it, and a command without --resume refuses to empty it.
inline constexpr const char* kResumeFile = ".quadplan-run";

// `given` made absolute and normal ("a/b/", "a/./b" and "a/c/../b" are all a/b).
std::filesystem::path normalized_output_path(const std::filesystem::path& given);

// `path` relative to the working folder when it lies inside it, for messages.
std::string display_path(const std::filesystem::path& path);

// Throws InputError (exit 2) when `dir` is no place for quadplan's output: the root, the home
// folder, the working folder or a parent of it, a symbolic link, or a file. `dir` is normalized.
void check_output_place(const std::filesystem::path& dir);
// check_output_place, and a non-empty folder is refused too unless `force`, and then unless
// quadplan wrote it.
void check_output_target(const std::filesystem::path& dir, bool force);

// Does `dir` hold quadplan's marker and exactly what it lists? Commands that add files to a
// folder quadplan wrote (`plot`) ask first, and then record the new listing with
// update_output_marker, so --force still replaces the folder.
bool written_by_quadplan(const std::filesystem::path& dir);
void update_output_marker(const std::filesystem::path& dir);

// Files a command adds in place to a folder quadplan wrote (plot into a bench folder), recorded as
// quadplan's whatever happens: commit() lists them in the folder's marker; without it (an error,
// a full disk) what appeared since construction is removed and the marker rewritten for what
// is left, so --force still replaces the folder. Throws InputError (exit 2) unless the folder
// is exactly as quadplan wrote it.
class FolderAdditions {
 public:
  explicit FolderAdditions(const std::filesystem::path& dir);
  ~FolderAdditions();
  FolderAdditions(const FolderAdditions&) = delete;
  FolderAdditions& operator=(const FolderAdditions&) = delete;
  void commit();

 private:
  std::filesystem::path dir_;
  std::set<std::string> before_;  // the entries (relative) at construction
  bool committed_ = false;
};

class OutputFolder {
 public:
  // Checks `given` (check_output_target) and claims its temporary sibling. Throws InputError for
  // a bad target, std::runtime_error (exit 1) when another process is writing it ("DIR is being
  // written by PID N") or a folder cannot be created (with the reason).
  // With `resume`, a temporary folder left by a stopped or killed command is kept as it is
  // (resumed() then says so); without, one that holds a run's start is refused (InputError).
  OutputFolder(const std::filesystem::path& given, bool force, bool resume = false);
  // Removes the temporary folder unless commit() ran.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& path() const { return dir_; }         // where results end up
  const std::filesystem::path& staging() const { return staging_; }  // where to write them
  bool resumed() const { return resumed_; }  // staging() holds what a stopped command wrote

  // Leaves the temporary folder in place at destruction, for --resume.
  void keep() { keep_ = true; }

  // Marks the temporary folder and moves it onto path(), replacing what is there (checked again
  // now: an empty folder, or one quadplan wrote when `force`).
  void commit();

 private:
  void claim_or_release();        // writes the owner file; on failure gives the claim up
  void release();                 // gives the claim up, removing what it holds
  void remove_created_parents();  // the parents of path() this object created, where empty

  std::filesystem::path dir_;
  std::filesystem::path staging_;
  std::vector<std::filesystem::path> created_parents_;
  bool force_ = false;
  int lock_fd_ = -1;  // holds the flock on staging_
  bool committed_ = false;
  bool keep_ = false;  // commit() found dir_ taken, or keep(): the results stay in staging_
  bool resumed_ = false;
};

// An exclusive claim on a folder that is written in place (train's, which a later run resumes),
// held until destruction. Throws std::runtime_error "DIR is being written by PID N" when another
// process holds it.
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// The PID of the process holding an flock on `path`, from /proc/locks; 0 when unknown.
int flock_holder(const std::filesystem::path& path);

}  // namespace quadplan
