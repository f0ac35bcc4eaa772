#include "tools/runs/run_record.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <ctime>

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

namespace {
std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}
}  // namespace

nlohmann::json run_record() {
  // When the record is written (the end of the run), UTC: what OMPL's `date` holds.
  char date[32] = {};
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return {
      {"format_version", kResultsFormatVersion},
      {"quadplan_version", QUADPLAN_VERSION},
      {"git_revision", QUADPLAN_GIT_REVISION},
      {"build_type", QUADPLAN_BUILD_TYPE},
      {"compiler", QUADPLAN_COMPILER},
      {"hostname", host_name()},
      {"date", date},
      {"cpu", cpu_model()},
      {"cores", std::thread::hardware_concurrency()},
      {"peak_rss_bytes", static_cast<long long>(usage.ru_maxrss) * 1024},
      {"command", recorded_command_line()},
  };
}

}  // namespace quadplan
