#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace ipp::testing {

// A program started by a test, with its stdout and stderr captured. Killed
// on destruction if still running.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Reads stderr until a line contains `needle`; returns that line, or
  // nothing on timeout or end of output.
  std::optional<std::string> wait_for_stderr_line(const std::string& needle,
                                                  std::chrono::milliseconds timeout);
  void send_signal(int signal_number);
  // To the process group the program leads (what it started itself stays in
  // it unless it moved it out).
  void signal_group(int signal_number);
  // The exit code, or nothing if the process did not exit in time.
  std::optional<int> wait_for_exit(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  int stderr_fd_ = -1;
  std::string stderr_buffer_;
  bool exited_ = false;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs a program to completion (killed after `timeout`).
CommandResult run_command(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::seconds(30));

}  // namespace ipp::testing
