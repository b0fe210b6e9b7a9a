#include "planning/budget_clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace ipp::planning {
namespace {

using std::chrono::milliseconds;

TEST(BudgetClock, ThreadCpuTimeStandsStillWhileTheThreadWaits) {
  const BudgetStopwatch wall(BudgetClock::kWall);
  const BudgetStopwatch cpu(BudgetClock::kThreadCpu);
  std::this_thread::sleep_for(milliseconds(40));
  EXPECT_GE(wall.elapsed(), milliseconds(40));
  EXPECT_LT(cpu.elapsed(), milliseconds(20));
}

TEST(BudgetClock, ThreadCpuTimeRunsWhileTheThreadWorks) {
  const BudgetStopwatch wall(BudgetClock::kWall);
  const BudgetStopwatch cpu(BudgetClock::kThreadCpu);
  volatile double sink = 0.0;
  // Bounded by the wall clock: a CPU clock that stood still would fail the
  // test rather than hang it.
  while (cpu.elapsed() < milliseconds(5) && wall.elapsed() < std::chrono::seconds(10)) {
    sink = sink + 1.0;
  }
  EXPECT_GE(cpu.elapsed(), milliseconds(5));
  EXPECT_GE(wall.elapsed(), cpu.elapsed());
}

// The process's CPU time would run on: two budgets spent at once on a
// server would cut each other short.
TEST(BudgetClock, ThreadCpuTimeStandsStillWhileAnotherThreadWorks) {
  const BudgetStopwatch cpu(BudgetClock::kThreadCpu);
  std::jthread busy([] {
    const BudgetStopwatch own(BudgetClock::kThreadCpu);
    volatile double sink = 0.0;
    while (own.elapsed() < milliseconds(60)) sink = sink + 1.0;
  });
  busy.join();
  EXPECT_LT(cpu.elapsed(), milliseconds(20));
}

}  // namespace
}  // namespace ipp::planning
