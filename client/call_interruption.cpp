#include "call_interruption.h"

#include <chrono>

#include "interruption.h"

namespace ipp::client {
namespace {

// How soon a signal cancels the call; a thread waking this often costs
// nothing next to a download.
constexpr std::chrono::milliseconds kWatchPeriod{50};

}  // namespace

CallInterruption::CallInterruption(grpc::ClientContext& context, OnSignal on_signal) {
  if (on_signal == OnSignal::kFinish) return;
  watcher_ = std::thread([this, &context] {
    std::unique_lock lock(mutex_);
    do {
      if (const char* signal_name = InterruptionGuard::received()) {
        cancelled_by_ = signal_name;
        context.TryCancel();
        return;
      }
    } while (!ended_.wait_for(lock, kWatchPeriod, [this] { return ending_; }));
  });
}

CallInterruption::~CallInterruption() {
  {
    std::lock_guard lock(mutex_);
    ending_ = true;
  }
  ended_.notify_one();
  if (watcher_.joinable()) watcher_.join();
}

}  // namespace ipp::client
