#include "interruption.h"

#include <signal.h>

#include <array>
#include <atomic>

namespace ipp::client {
namespace {

constexpr std::array kSignals = {SIGINT, SIGTERM};

// Atomic, not volatile: any thread may take the signal.
std::atomic<int> received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "written in a signal handler");
std::array<struct sigaction, kSignals.size()> previous_actions;

// Once: after either signal, the next of either ends the process.
void note_signal(int signal_number) {
  received_signal = signal_number;
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  for (const int s : kSignals) sigaction(s, &default_action, nullptr);
}

}  // namespace

InterruptionGuard::InterruptionGuard() {
  received_signal = 0;
  struct sigaction action {};
  action.sa_handler = note_signal;
  sigemptyset(&action.sa_mask);
  for (const int s : kSignals) sigaddset(&action.sa_mask, s);
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    sigaction(kSignals[i], &action, &previous_actions[i]);
  }
}

InterruptionGuard::~InterruptionGuard() {
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    sigaction(kSignals[i], &previous_actions[i], nullptr);
  }
  received_signal = 0;
}

const char* InterruptionGuard::received() {
  switch (received_signal.load()) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return nullptr;
  }
}

}  // namespace ipp::client
