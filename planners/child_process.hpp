// A program run as a child process, spoken to in lines on its stdin and stdout, every wait
// bounded by a deadline; its stderr is drained as it comes and its last lines kept for messages.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace quadplan {

class ChildProcess {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts argv[0] (searched in PATH when it has no '/') with argv in the folder `cwd` (empty:
  // this one). On failure returns false with the reason in `error`.
  bool start(const std::vector<std::string>& argv, const std::string& cwd, std::string& error);
  ~ChildProcess() { stop(); }
  ChildProcess() = default;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running() const { return pid_ > 0; }
  // Writes `text` (whole lines) to its stdin. False, with the reason, if it exited or the
  // deadline passed first.
  bool write(const std::string& text, Clock::time_point deadline, std::string& error);
  // The next line of its stdout, without the newline, into `line`. False, with the reason, if it
  // exited, the deadline passed or the line is longer than kMaxLine.
  bool read_line(std::string& line, Clock::time_point deadline, std::string& error);
  // Kills it (if still running) and reaps it. Returns how it ended ("exited with status 3",
  // "killed by signal 9"), empty if it was not running.
  std::string stop();
  // The last `count` lines it wrote to stderr, joined with " | "; empty if none.
  std::string stderr_tail(int count = 5) const;

  static constexpr std::size_t kMaxLine = 1 << 16;     // bytes of one answer
  static constexpr std::size_t kStderrKept = 1 << 12;  // bytes of stderr kept for messages

 private:
  // Waits for `fd` to be ready for `events` (POLLIN, POLLOUT), draining stderr meanwhile.
  // False, with the reason, at the deadline or if the child closed its end.
  bool wait_for(int fd, short events, Clock::time_point deadline, std::string& error);
  void drain_stderr();
  std::string ended_reason();  // after its stdout closed: how it ended

  pid_t pid_ = -1;
  int in_ = -1, out_ = -1, err_ = -1;  // our ends of its stdin, stdout, stderr
  std::string pending_;                // read from stdout, past the lines handed out
  std::string stderr_;                 // the last kStderrKept bytes of its stderr
  std::string exit_;                   // how it ended, once reaped
};

}  // namespace quadplan
