#pragma once

namespace ipp::client {

// While one exists, SIGINT and SIGTERM ask the mission to stop rather than
// end the process, so that it can write what it flew and measured; a second
// signal ends the process as usual. Restores the previous handlers when it
// goes.
class InterruptionGuard {
 public:
  InterruptionGuard();
  ~InterruptionGuard();
  InterruptionGuard(const InterruptionGuard&) = delete;
  InterruptionGuard& operator=(const InterruptionGuard&) = delete;

  // "SIGINT" or "SIGTERM" once one arrived; null before.
  static const char* received();
};

}  // namespace ipp::client
