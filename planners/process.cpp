// `process`: a planner of the user's own that runs as another program (any language, or a
// wrapper around a ROS node), one process per worker, spoken to in JSON lines on its stdin and
// stdout (protocol 1, docs/your-planner.md). A process that exits, hangs past timeout_ms or
// answers garbage ends the episode with Outcome::kPlannerError and is started again for the next.
//
// Why JSON lines rather than a binary framing: every language reads them with its standard
// library, a user can drive their planner by hand with `echo` and read a session in a log, and
// the pipe's round trip (two context switches, tens of microseconds) costs more than the text.
#include <charconv>
#include <filesystem>

#include "agents/yaml_json.hpp"
#include "planners/child_process.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace {

namespace fs = std::filesystem;
constexpr int kProtocol = 1;

struct ProcessLimits {
  std::int64_t timeout_ms = 1000;         // ms, for each answer
  std::int64_t start_timeout_ms = 10000;  // ms, for the answer to hello

  void visit(FieldVisitor& v) {
    v.integer("timeout_ms", timeout_ms, "ms", closed(1, 600000),
              "the longest wait for one answer (a decision); past it the episode ends with "
              "planner_error and the process is started again");
    v.integer("start_timeout_ms", start_timeout_ms, "ms", closed(1, 600000),
              "the longest wait for the answer to hello, after the process starts");
  }
};

struct ProcessParams {
  std::vector<std::string> command;  // argv; argv[0] searched in PATH when it has no '/'
  std::string cwd;                   // absolute: the folder the process runs in
  YAML::Node params;                 // handed over in hello
  ProcessLimits limits;
  std::optional<ConfigNode> field;               // `command`, for messages
  ActionSpace actions = ActionSpace::kDiscrete;  // the scenario's, said in hello
};

ProcessParams read_process_params(const ConfigNode& section) {
  if (!section.has("command")) {
    section.fail("missing field `command` (the planner program and its arguments, a list)");
  }
  ProcessParams p;
  p.field = section.child("command");
  if (!p.field->is_sequence() || p.field->size() == 0) {
    p.field->fail("expected a non-empty list (the program, then its arguments), got " +
                  p.field->describe());
  }
  for (std::size_t i = 0; i < p.field->size(); ++i) {
    const ConfigNode item = p.field->element(i);
    if (!item.is_scalar()) item.fail("expected a text, got " + item.describe());
    p.command.push_back(item.as_string());
    if (p.command.back().find('\0') != std::string::npos) item.fail("a NUL byte in the text");
  }
  if (p.command[0].empty()) p.field->element(0).fail("the program's name is empty");
  // Relative paths (the program's, its arguments', cwd's) are relative to the scenario file's
  // folder, or to the working folder for a command given with --set.
  fs::path base =
      p.field->from_command_line() ? fs::path() : fs::path(section.file()).parent_path();
  if (const auto cwd = section.optional_child("cwd")) {
    const fs::path given(cwd->as_string());
    base = given.is_absolute() || cwd->from_command_line() ? given : base / given;
  }
  p.cwd = fs::absolute(base.empty() ? fs::current_path() : base).lexically_normal().string();
  if (p.cwd.size() > 1 && p.cwd.back() == '/') p.cwd.pop_back();
  p.params = foreign_params(section, "handed to the process in hello");
  p.limits = read_params<ProcessLimits>(section);
  return p;
}

std::string command_text(const std::vector<std::string>& command) {
  std::string text;
  for (const std::string& word : command) text += (text.empty() ? "" : " ") + word;
  return text.size() > 80 ? text.substr(0, 77) + "..." : text;
}

// Appends numbers in JSON without allocating once the line's capacity is reached: the shortest
// text that reads back as the same double (or float), so the planner sees the values exactly.
template <class T>
void append_number(std::string& line, T value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  line.append(buffer, end);
}

void append_vector(std::string& line, const char* key, const Eigen::Vector3d& v) {
  line += ",\"";
  line += key;
  line += "\":[";
  for (int a = 0; a < 3; ++a) {
    if (a > 0) line += ',';
    append_number(line, v[a]);
  }
  line += ']';
}

class ProcessPlanner final : public Planner {
 public:
  explicit ProcessPlanner(ProcessParams p)
      : p_(std::move(p)), continuous_(p_.actions == ActionSpace::kContinuous) {
    std::string why;
    if (!start(why)) p_.field->fail(why);
  }

  void reset(std::uint64_t seed) override {
    std::string why;
    if (!process_.running() && !start(why)) throw PlannerError(why);
    line_ = "{\"reset\":{\"seed\":";
    append_number(line_, seed);
    line_ += "}}\n";
    if (!process_.write(line_, deadline(p_.limits.timeout_ms), why)) fail(why);
  }

  int decide(const Observation& o) override {
    const nlohmann::json action = ask(o);
    if (action.is_number_integer() && action.get<long long>() >= 0 &&
        action.get<long long>() < kActionCount) {
      return action.get<int>();
    }
    fail("answered " + quoted_answer() + ", not {\"action\": 0.." +
             std::to_string(kActionCount - 1) + "}",
         o.step);
  }

  Eigen::Vector3d decide_direction(const Observation& o) override {
    const nlohmann::json action = ask(o);
    if (action.is_array() && action.size() == 3) {
      Eigen::Vector3d a;
      bool numbers = true;
      for (int i = 0; i < 3; ++i) {
        numbers = numbers && action[i].is_number();
        if (numbers) a[i] = action[i].get<double>();
      }
      if (numbers) return a;
    }
    fail("answered " + quoted_answer() + ", not {\"action\": [ax, ay, az]}", o.step);
  }

 private:
  static ChildProcess::Clock::time_point deadline(std::int64_t ms) {
    return ChildProcess::Clock::now() + std::chrono::milliseconds(ms);
  }
  std::string prefix() const { return "the planner process `" + command_text(p_.command) + "` "; }
  std::string timeout_text() const {
    return "did not answer within timeout_ms = " + std::to_string(p_.limits.timeout_ms) + " ms";
  }
  std::string quoted_answer() const {
    std::string shown;
    for (char c : answer_.substr(0, 80)) shown += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
    return "'" + shown + (answer_.size() > 80 ? "...'" : "'");
  }

  // Sends the observation; the answer's `action` (null when it has none), or fail()s.
  nlohmann::json ask(const Observation& o) {
    if (!process_.running()) throw PlannerError(prefix() + "is not running");
    write_observation(o);
    std::string why;
    const auto until = deadline(p_.limits.timeout_ms);
    if (!process_.write(line_, until, why) || !process_.read_line(answer_, until, why)) {
      fail(why == "did not answer in time" ? timeout_text() : why, o.step);
    }
    nlohmann::json reply = nlohmann::json::parse(answer_, nullptr, false);
    if (!reply.is_object()) return nullptr;
    const auto error = reply.find("error");
    if (error != reply.end() && error->is_string() && !reply.contains("action")) {
      fail("reported an error: " + error->get<std::string>(), o.step);
    }
    const auto action = reply.find("action");
    return action == reply.end() ? nlohmann::json() : std::move(*action);
  }

  // Starts the process and says hello; false with the whole reason in `why`.
  bool start(std::string& why) {
    if (!process_.start(p_.command, p_.cwd, why)) {
      why = "cannot start `" + command_text(p_.command) + "` in " + p_.cwd + ": " + why;
      return false;
    }
    nlohmann::json hello = {{"hello",
                             {{"protocol", kProtocol},
                              {"params", to_json(p_.params)},
                              {"actions", continuous_ ? "continuous" : "discrete"},
                              {"action_count", kActionCount}}}};
    const auto until = deadline(p_.limits.start_timeout_ms);
    if (process_.write(hello.dump() + "\n", until, why) &&
        process_.read_line(answer_, until, why)) {
      const nlohmann::json reply = nlohmann::json::parse(answer_, nullptr, false);
      if (reply.is_object() && reply.contains("ready")) return true;
      why = reply.is_object() && reply.contains("error") && reply["error"].is_string()
                ? "refused its params: " + reply["error"].get<std::string>()
                : "answered hello with " + quoted_answer() + ", not {\"ready\": true}";
    } else if (why == "did not answer in time") {
      why = "did not answer hello within start_timeout_ms = " +
            std::to_string(p_.limits.start_timeout_ms) + " ms";
    }
    why = prefix() + why + stderr_text();
    process_.stop();
    return false;
  }

  std::string stderr_text() const {
    const std::string tail = process_.stderr_tail();
    return tail.empty() ? "" : "; its stderr ended: " + tail;
  }

  // Ends the episode: the process is stopped, to be started again at the next reset.
  [[noreturn]] void fail(const std::string& why, int step = -1) {
    std::string text = prefix() + why;
    if (step >= 0) text += " (decision " + std::to_string(step) + ")";
    const std::string ended = process_.stop();
    if (!ended.empty() && why.find(ended) == std::string::npos) text += "; it " + ended;
    throw PlannerError(text + stderr_text());
  }

  void write_observation(const Observation& o) {
    line_ = "{\"observation\":{\"step\":";  // capacity kept: no allocation after the first
    append_number(line_, o.step);
    line_ += ",\"time\":";
    append_number(line_, o.time);
    append_vector(line_, "position", o.vehicle.position);
    append_vector(line_, "velocity", o.vehicle.velocity);
    append_vector(line_, "goal", o.goal);
    line_ += ",\"spheres\":[";
    for (std::size_t i = 0; i < o.obstacles.size(); ++i) {
      const ObstacleView& s = o.obstacles[i];
      line_ += i == 0 ? "[" : ",[";
      for (int a = 0; a < 3; ++a) append_number(line_, s.center[a]), line_ += ',';
      for (int a = 0; a < 3; ++a) append_number(line_, s.velocity[a]), line_ += ',';
      append_number(line_, s.radius);
      line_ += ']';
    }
    line_ += "],\"features\":[";
    for (std::size_t i = 0; i < o.features.size(); ++i) {
      if (i > 0) line_ += ',';
      append_number(line_, o.features[i]);
    }
    line_ += "]}}\n";
  }

  ProcessParams p_;
  const bool continuous_;
  ChildProcess process_;
  std::string line_, answer_;
};

}  // namespace

PlannerKind process_planner() {
  PlannerKind row;
  row.kind = "process";
  row.doc = "a planner of your own as another program, in JSON lines on its stdin and stdout";
  row.make = [](const ConfigNode& section, ActionSpace actions) -> std::unique_ptr<Planner> {
    ProcessParams p = read_process_params(section);
    p.actions = actions;
    return std::make_unique<ProcessPlanner>(std::move(p));
  };
  row.continuous_actions = true;
  row.resolve = [](const ConfigNode& section) {
    const ProcessParams p = read_process_params(section);
    YAML::Node map(YAML::NodeType::Map);
    map["command"] = p.command;
    map["command"].SetStyle(YAML::EmitterStyle::Flow);
    map["cwd"] = p.cwd;  // absolute, so that a run folder's copy runs it in the same place
    for (const auto& field : written_params(p.limits)) map[field.first] = field.second;
    map["params"] = p.params;
    map["params"].SetStyle(YAML::EmitterStyle::Flow);
    return map;
  };
  row.cost = [](const ConfigNode& section) {
    read_process_params(section);
    return PlannerCost{};  // unknown: the process's own business
  };
  row.parameters = [] {
    std::vector<FieldDoc> rows{
        {"", "command", "(required)", "", "a list of texts",
         "the program and its arguments, run without a shell; the program is searched in PATH "
         "when it has no '/'"},
        {"", "cwd", "(the scenario's folder)", "", "a folder path",
         "where the process runs, relative to the scenario file's folder (to the working folder "
         "when given with --set)"}};
    for (const FieldDoc& doc : documented_params<ProcessLimits>()) rows.push_back(doc);
    rows.push_back({"", "params", "{}", "", "a map",
                    "handed to the process in its hello message, unchecked by quadplan"});
    return rows;
  };
  return row;
}

}  // namespace quadplan
