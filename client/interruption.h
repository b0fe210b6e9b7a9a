#pragma once

namespace ipp::client {

// While one exists, SIGINT and SIGTERM ask the command to stop rather than
// end the process, so that a mission can write what it flew and measured
// and a link being waited for is given up; a second signal ends the process
// as usual. Restores the previous handlers when it goes.
class InterruptionGuard {
 public:
  InterruptionGuard();
  ~InterruptionGuard();
  InterruptionGuard(const InterruptionGuard&) = delete;
  InterruptionGuard& operator=(const InterruptionGuard&) = delete;

  // "SIGINT" or "SIGTERM" once one arrived; null before, and when no guard
  // exists.
  static const char* received();
};

}  // namespace ipp::client
