#include "interruption.h"

#include <signal.h>

#include <array>

namespace ipp::client {
namespace {

constexpr std::array kSignals = {SIGINT, SIGTERM};

volatile sig_atomic_t received_signal = 0;
std::array<struct sigaction, kSignals.size()> previous_actions;

void note_signal(int signal_number) {
  received_signal = signal_number;
}

}  // namespace

InterruptionGuard::InterruptionGuard() {
  received_signal = 0;
  struct sigaction action {};
  action.sa_handler = note_signal;
  sigemptyset(&action.sa_mask);
  // Once: the next signal finds the default action again.
  action.sa_flags = SA_RESETHAND;
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    sigaction(kSignals[i], &action, &previous_actions[i]);
  }
}

InterruptionGuard::~InterruptionGuard() {
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    sigaction(kSignals[i], &previous_actions[i], nullptr);
  }
}

const char* InterruptionGuard::received() {
  switch (received_signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return nullptr;
  }
}

}  // namespace ipp::client
