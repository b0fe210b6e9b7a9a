#pragma once

#include <algorithm>
#include <chrono>
#include <map>
#include <string>

namespace ipp::map {

// Wall-clock statistics of named processing stages.
class StageTimings {
 public:
  struct Stage {
    std::size_t count = 0;
    double total_s = 0.0;
    double max_s = 0.0;
  };

  void record(const std::string& stage, double seconds) {
    auto& s = stages_[stage];
    ++s.count;
    s.total_s += seconds;
    s.max_s = std::max(s.max_s, seconds);
  }
  const std::map<std::string, Stage>& stages() const { return stages_; }

 private:
  std::map<std::string, Stage> stages_;
};

// Records the time from construction to destruction as one run of a stage.
class ScopedStageTimer {
 public:
  ScopedStageTimer(StageTimings& timings, std::string stage)
      : timings_(timings), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ~ScopedStageTimer() {
    timings_.record(
        stage_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

 private:
  StageTimings& timings_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ipp::map
