#pragma once

#include <grpcpp/client_context.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace ipp::client {

// What a SIGINT or SIGTERM that an InterruptionGuard takes does to a call
// under way: a mission saving its results, after an interruption too, lets
// them finish; a command waiting on a long call (a map download) cancels it,
// so that it ends at once and cleans up after itself.
enum class OnSignal { kFinish, kCancel };

// With OnSignal::kCancel, while it exists, a signal taken (before it was
// made too) cancels the call of `context`. Watched from a thread, as a
// signal handler may not touch a call.
class CallInterruption {
 public:
  CallInterruption(grpc::ClientContext& context, OnSignal on_signal);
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
