#include "subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace ipp::client {

pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<std::string> args = argv;
  std::vector<char*> pointers;
  for (auto& arg : args) pointers.push_back(arg.data());
  pointers.push_back(nullptr);
  // Ignored SIGCHLD, as a caller may leave it, has the kernel reap children
  // unasked: their exit could never be waited for.
  signal(SIGCHLD, SIG_DFL);
  // A SIGTERM or SIGINT sent to the child before it runs its program would
  // reach the parent's handler, copied with the rest of it, and be lost
  // (the child then running on, unstopped): they wait, blocked, until the
  // child has the default actions back.
  sigset_t stops;
  sigemptyset(&stops);
  sigaddset(&stops, SIGTERM);
  sigaddset(&stops, SIGINT);
  sigset_t before;
  sigprocmask(SIG_BLOCK, &stops, &before);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) sigprocmask(SIG_SETMASK, &before, nullptr);
  if (pid < 0) throw std::runtime_error("cannot start " + argv[0] + ": fork failed");
  if (pid == 0) {
    // A file, never a pipe: a pipe nobody reads stalls the child once full.
    const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (log < 0) _exit(126);
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    close(log);
    // Out of the terminal's group, a read of the terminal would stop it.
    const int nothing = open("/dev/null", O_RDONLY);
    if (nothing >= 0) {
      dup2(nothing, STDIN_FILENO);
      close(nothing);
    }
    // Dies with its parent, however the parent ends (SIGKILL included).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(125);
    // Out of the terminal's process group: a Ctrl-C reaches the parent
    // alone, which may still need the child while it stops in order.
    setpgid(0, 0);
    // Caught signals get their default action back, as exec would give
    // them; ignored ones stay ignored.
    for (const int stop : {SIGTERM, SIGINT}) {
      struct sigaction action {};
      sigaction(stop, nullptr, &action);
      if (action.sa_handler != SIG_IGN) signal(stop, SIG_DFL);
    }
    sigprocmask(SIG_SETMASK, &before, nullptr);
    execvp(pointers[0], pointers.data());
    _exit(127);
  }
  return pid;
}

std::optional<int> wait_for_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void stop_processes(const std::vector<pid_t>& pids, std::chrono::milliseconds grace) {
  for (const pid_t pid : pids) kill(pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  for (const pid_t pid : pids) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (!wait_for_exit(pid, std::max(left, std::chrono::milliseconds(0)))) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
}

std::string own_executable() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string() : self.string();
}

}  // namespace ipp::client
