#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace ipp::client {

// Starts `argv` (argv[0] a path or a name on PATH) with stdout and stderr
// appended to `log_path`, in a process group of its own; the child gets
// SIGTERM when its parent dies. SIGCHLD is set to its default first, so
// that the exit can be waited for.
// Throws std::runtime_error when it cannot fork; a program that cannot be
// executed exits with 127, and one whose log cannot be opened with 126.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log_path);

// The exit code (128 + signal when killed), or nothing if `pid` is still
// running after `timeout`.
std::optional<int> wait_for_exit(pid_t pid, std::chrono::milliseconds timeout);

// Sends each of `pids` SIGTERM, waits up to `grace` in all for them to exit,
// and kills (SIGKILL) and reaps those still running then.
void stop_processes(const std::vector<pid_t>& pids, std::chrono::milliseconds grace);

// The path of the running executable.
std::string own_executable();

}  // namespace ipp::client
