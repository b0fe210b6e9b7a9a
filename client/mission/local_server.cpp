#include "local_server.h"

#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "subprocess.h"

namespace ipp::client {
namespace {

using namespace std::chrono_literals;

constexpr auto kStartTimeout = 20s;
constexpr auto kStopTimeout = 15s;
constexpr std::string_view kListeningMarker = "listening on ";

// The address in the log's "listening on HOST:PORT" line, once written.
std::string listening_address(const std::string& log_path) {
  std::ifstream log(log_path);
  std::string line;
  while (std::getline(log, line)) {
    const auto at = line.find(kListeningMarker);
    if (at != std::string::npos) return line.substr(at + kListeningMarker.size());
  }
  return "";
}

// Why a server that exited before it listened did, as far as its exit
// code tells.
std::string early_exit(const std::string& binary, int code, const std::string& log_path) {
  if (code == 127) {
    return binary +
           " could not be run (exit 127: not found, or not executable; build it with "
           "cmake --build build --target ipp-server, or put it on PATH)";
  }
  if (code == 126) return binary + " could not be started: cannot write its log " + log_path;
  return binary + " exited at start with status " + std::to_string(code) + "; see " + log_path;
}

}  // namespace

std::string find_server_binary() {
  const std::filesystem::path self = own_executable();
  const auto beside = self.parent_path() / "ipp-server";
  return !self.empty() && std::filesystem::exists(beside) ? beside.string() : "ipp-server";
}

LocalServer::LocalServer(const std::string& binary, const std::string& log_path) {
  std::filesystem::remove(log_path);
  pid_ = spawn_logged({binary, "--listen", "127.0.0.1:0", "--log-level", "info"}, log_path);
  const auto deadline = std::chrono::steady_clock::now() + kStartTimeout;
  while ((address_ = listening_address(log_path)).empty()) {
    if (const auto code = wait_for_exit(pid_, 20ms)) {
      pid_ = -1;
      throw std::runtime_error(early_exit(binary, *code, log_path));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
      throw std::runtime_error(binary + " did not start listening; see " + log_path);
    }
  }
}

LocalServer::~LocalServer() {
  if (pid_ < 0) return;
  stop_processes({pid_}, kStopTimeout);
}

}  // namespace ipp::client
