#pragma once

#include <grpcpp/client_context.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace ipp::client {

// While it exists, a SIGINT or SIGTERM that an InterruptionGuard takes
// cancels the call of `context`, so that a command waiting on a long call
// (a map download) ends at once and cleans up after itself. Not when the
// signal came before the call began: a mission saving its results after an
// interruption still saves them. Watched from a thread, as a signal handler
// may not touch a call.
class CallInterruption {
 public:
  explicit CallInterruption(grpc::ClientContext& context);
  ~CallInterruption();
  CallInterruption(const CallInterruption&) = delete;
  CallInterruption& operator=(const CallInterruption&) = delete;

  // "SIGINT" or "SIGTERM" once it cancelled the call; null before.
  const char* cancelled_by() const { return cancelled_by_.load(); }

 private:
  std::atomic<const char*> cancelled_by_{nullptr};
  std::mutex mutex_;
  std::condition_variable ended_;
  bool ending_ = false;
  std::thread watcher_;
};

}  // namespace ipp::client
