#include "budget_clock.h"

#include <time.h>

namespace ipp::planning {

BudgetStopwatch::BudgetStopwatch(BudgetClock clock) : clock_(clock), start_(now(clock)) {}

std::chrono::nanoseconds BudgetStopwatch::elapsed() const {
  return now(clock_) - start_;
}

std::chrono::nanoseconds BudgetStopwatch::now(BudgetClock clock) {
  if (clock == BudgetClock::kWall) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::steady_clock::now().time_since_epoch());
  }
  timespec spent{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &spent);
  return std::chrono::seconds(spent.tv_sec) + std::chrono::nanoseconds(spent.tv_nsec);
}

}  // namespace ipp::planning
