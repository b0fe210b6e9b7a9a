#pragma once

#include <chrono>

namespace ipp::planning {

// What a planning budget's time is measured in. Lock-step budgets count the
// CPU time of the thread that spends them, so that other work on a shared
// machine neither cuts nor stretches them (the "CPU milliseconds",
// and the same run from the same seed); real-time work counts the wall
// clock the vehicle flies by.
enum class BudgetClock { kWall, kThreadCpu };

// Time spent since construction, on the chosen clock.
class BudgetStopwatch {
 public:
  explicit BudgetStopwatch(BudgetClock clock);
  std::chrono::nanoseconds elapsed() const;

 private:
  static std::chrono::nanoseconds now(BudgetClock clock);

  BudgetClock clock_;
  std::chrono::nanoseconds start_;
};

}  // namespace ipp::planning
