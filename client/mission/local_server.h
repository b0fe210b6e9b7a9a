#pragma once

#include <sys/types.h>

#include <string>

namespace ipp::client {

// An ipp-server started for one mission on a free loopback port, its log
// written to a file; stopped (SIGTERM, then waited for) on destruction.
class LocalServer {
 public:
  // `binary` is the ipp-server executable; throws std::runtime_error when it
  // does not start listening within a few seconds.
  LocalServer(const std::string& binary, const std::string& log_path);
  ~LocalServer();
  LocalServer(const LocalServer&) = delete;
  LocalServer& operator=(const LocalServer&) = delete;

  // HOST:PORT it listens on.
  const std::string& address() const { return address_; }

 private:
  pid_t pid_ = -1;
  std::string address_;
};

// The ipp-server beside the running executable, else the one on PATH.
std::string find_server_binary();

}  // namespace ipp::client
