#include "sequence_tracker.h"

namespace ipp::service {

bool SequenceTracker::contains(uint64_t number) const {
  auto it = intervals_.upper_bound(number);
  if (it == intervals_.begin()) return false;
  --it;
  return number <= it->second;
}

bool SequenceTracker::insert(uint64_t number) {
  if (contains(number)) return false;
  auto next = intervals_.upper_bound(number);
  const bool joins_next = next != intervals_.end() && next->first == number + 1;
  if (next != intervals_.begin()) {
    auto previous = std::prev(next);
    if (previous->second + 1 == number) {
      previous->second = joins_next ? next->second : number;
      if (joins_next) intervals_.erase(next);
      return true;
    }
  }
  if (joins_next) {
    const uint64_t last = next->second;
    intervals_.erase(next);
    intervals_.emplace(number, last);
    return true;
  }
  intervals_.emplace(number, number);
  return true;
}

}  // namespace ipp::service
