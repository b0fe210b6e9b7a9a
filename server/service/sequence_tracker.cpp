#include "sequence_tracker.h"

#include <iterator>

namespace ipp::service {

bool SequenceTracker::contains(uint64_t number) const {
  auto it = intervals_.upper_bound(number);
  if (it == intervals_.begin()) return false;
  --it;
  return number <= it->second;
}

bool SequenceTracker::insert(uint64_t number) {
  if (contains(number)) return false;
  add(number);
  if (intervals_.size() > max_intervals_ && intervals_.size() > 1) {
    const auto lowest = intervals_.begin();
    const auto above = std::next(lowest);
    lowest->second = above->second;
    intervals_.erase(above);
    ++gaps_forgotten_;
  }
  return true;
}

void SequenceTracker::add(uint64_t number) {
  auto next = intervals_.upper_bound(number);
  const bool joins_next = next != intervals_.end() && next->first == number + 1;
  if (next != intervals_.begin()) {
    auto previous = std::prev(next);
    if (previous->second + 1 == number) {
      previous->second = joins_next ? next->second : number;
      if (joins_next) intervals_.erase(next);
      return;
    }
  }
  if (joins_next) {
    const uint64_t last = next->second;
    intervals_.erase(next);
    intervals_.emplace(number, last);
    return;
  }
  intervals_.emplace(number, number);
}

}  // namespace ipp::service
