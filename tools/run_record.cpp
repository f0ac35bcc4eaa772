#include "tools/run_record.hpp"

#include <sys/resource.h>

#include <fstream>
#include <thread>

namespace quadplan {
namespace {

std::string& command_line_storage() {
  static std::string line;
  return line;
}

}  // namespace

void record_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_not_of(
                                           "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                           "0123456789_-+=.,:/@%") == std::string::npos;
    std::string quoted = "'";
    for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += (i == 0 ? "" : " ") + (plain ? arg : quoted + "'");
  }
  command_line_storage() = line;
}

const std::string& recorded_command_line() {
  return command_line_storage();
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto value = line.find_first_not_of(" \t", line.find(':') + 1);
    if (line.find(':') != std::string::npos && value != std::string::npos)
      return line.substr(value);
  }
  return "unknown";
}

nlohmann::json run_record() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return {
      {"format_version", kResultsFormatVersion},
      {"quadplan_version", QUADPLAN_VERSION},
      {"git_revision", QUADPLAN_GIT_REVISION},
      {"build_type", QUADPLAN_BUILD_TYPE},
      {"compiler", QUADPLAN_COMPILER},
      {"cpu", cpu_model()},
      {"cores", std::thread::hardware_concurrency()},
      {"peak_rss_bytes", static_cast<long long>(usage.ru_maxrss) * 1024},
      {"command", recorded_command_line()},
  };
}

}  // namespace quadplan
