// What the fuzz harnesses (tests/fuzz/) and their regression test
// (tests/tools/cli/fuzz_regression_test.cpp) share: how one input is split into files and lines,
// and the per-process scratch folder those files are written to.
//
// A multi-file input is text in the format `head` prints for several files: a line
// `==> NAME <==` starts the section for file NAME, up to the next such line. Only the names a
// harness knows start a section; any other line is content. Bytes before the first header form
// the unnamed section "".
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace quadplan::fuzz {

struct Section {
  std::string name;  // "" for the bytes before the first header
  std::string text;  // the lines after the header, each with its '\n' (the last maybe without)
};

inline std::string section_header(const std::string& name) {
  return "==> " + name + " <==";
}

// The sections of `input` in order; the first is always the unnamed one (maybe empty).
inline std::vector<Section> split_sections(std::string_view input,
                                           const std::vector<std::string>& names) {
  std::vector<Section> sections(1);
  std::size_t begin = 0;
  while (begin < input.size()) {
    std::size_t end = input.find('\n', begin);
    end = end == std::string_view::npos ? input.size() : end + 1;
    std::string_view line = input.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
    bool header = false;
    for (const std::string& name : names) {
      if (line == section_header(name)) {
        sections.push_back({name, ""});
        header = true;
        break;
      }
    }
    if (!header) sections.back().text.append(input.substr(begin, end - begin));
    begin = end;
  }
  return sections;
}

// The lines of `text` without their '\n'; a final '\n' ends the last line, it does not start an
// empty one.
inline std::vector<std::string> split_lines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    lines.emplace_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return lines;
}

// A folder of this process's own (in /dev/shm when there is one, so fuzzing does not wear the
// disk), emptied for each input and removed when the process ends normally.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::error_code ec;
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base =
        std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
    path_ = base / ("quadplan-fuzz-" + tag + "-" + std::to_string(::getpid()));
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }

  const std::filesystem::path& path() const { return path_; }
  // The folder, emptied.
  const std::filesystem::path& reset() const {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
    return path_;
  }
  // Writes `text` to `relative` inside the folder (creating its parent folders); the path.
  std::filesystem::path write(const std::string& relative, std::string_view text) const {
    const std::filesystem::path file = path_ / relative;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    return file;
  }

 private:
  std::filesystem::path path_;
};

// How an input ended; every other exception is a finding.
enum class Outcome { accepted, input_error };

}  // namespace quadplan::fuzz
