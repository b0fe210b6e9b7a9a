#include "integration/child_process.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>
#include <thread>

namespace ipp::testing {
namespace {

using Clock = std::chrono::steady_clock;

pid_t spawn(const std::vector<std::string>& argv, int stdout_fd, int stderr_fd) {
  std::vector<char*> args;
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(stdout_fd, STDOUT_FILENO);
    dup2(stderr_fd, STDERR_FILENO);
    // As a shell starts a job: signal_group() then reaches it and its own
    // children as a terminal's Ctrl-C would.
    setpgid(0, 0);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

std::optional<int> wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (Clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// Reads whatever `fd` has within `wait`; false at end of output.
bool read_some(int fd, std::string& into, std::chrono::milliseconds wait) {
  pollfd entry{fd, POLLIN, 0};
  if (poll(&entry, 1, static_cast<int>(wait.count())) <= 0) return true;
  char buffer[4096];
  const ssize_t n = read(fd, buffer, sizeof buffer);
  if (n <= 0) return false;
  into.append(buffer, static_cast<std::size_t>(n));
  return true;
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv) {
  int err[2];
  if (pipe(err) != 0) throw std::runtime_error("pipe failed");
  pid_ = spawn(argv, STDOUT_FILENO, err[1]);
  close(err[1]);
  stderr_fd_ = err[0];
}

ChildProcess::~ChildProcess() {
  if (!exited_) {
    kill(pid_, SIGKILL);
    wait_exit(pid_, std::chrono::seconds(5));
  }
  close(stderr_fd_);
}

std::optional<std::string> ChildProcess::wait_for_stderr_line(const std::string& needle,
                                                              std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    for (auto end = stderr_buffer_.find('\n'); end != std::string::npos;
         end = stderr_buffer_.find('\n')) {
      std::string line = stderr_buffer_.substr(0, end);
      stderr_buffer_.erase(0, end + 1);
      if (line.find(needle) != std::string::npos) return line;
    }
    if (Clock::now() > deadline) return std::nullopt;
    if (!read_some(stderr_fd_, stderr_buffer_, std::chrono::milliseconds(50))) return std::nullopt;
  }
}

void ChildProcess::send_signal(int signal_number) {
  kill(pid_, signal_number);
}

void ChildProcess::signal_group(int signal_number) {
  kill(-pid_, signal_number);
}

std::optional<int> ChildProcess::wait_for_exit(std::chrono::milliseconds timeout) {
  const auto code = wait_exit(pid_, timeout);
  exited_ = code.has_value();
  return code;
}

CommandResult run_command(const std::vector<std::string>& argv, std::chrono::milliseconds timeout) {
  int out[2];
  int err[2];
  if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = spawn(argv, out[1], err[1]);
  close(out[1]);
  close(err[1]);
  CommandResult result;
  const auto deadline = Clock::now() + timeout;
  bool out_open = true;
  bool err_open = true;
  while ((out_open || err_open) && Clock::now() < deadline) {
    if (out_open) out_open = read_some(out[0], result.out, std::chrono::milliseconds(10));
    if (err_open) err_open = read_some(err[0], result.err, std::chrono::milliseconds(10));
  }
  close(out[0]);
  close(err[0]);
  if (out_open || err_open) kill(pid, SIGKILL);
  result.exit_code = wait_exit(pid, std::chrono::seconds(5)).value_or(-1);
  return result;
}

}  // namespace ipp::testing
