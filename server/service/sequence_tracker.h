#pragma once

#include <cstdint>
#include <map>

namespace ipp::service {

// The set of sequence numbers seen, as disjoint closed intervals: memory
// grows with the number of gaps, not of frames, up to `max_intervals`
// intervals; beyond, the gap between the two lowest is forgotten (taken as
// seen): frames that late are the least likely to come.
class SequenceTracker {
 public:
  explicit SequenceTracker(std::size_t max_intervals) : max_intervals_(max_intervals) {}

  bool contains(uint64_t number) const;
  // Returns false when `number` was already present.
  bool insert(uint64_t number);
  std::size_t interval_count() const { return intervals_.size(); }
  uint64_t gaps_forgotten() const { return gaps_forgotten_; }

 private:
  void add(uint64_t number);

  std::size_t max_intervals_;
  std::map<uint64_t, uint64_t> intervals_;  // first -> last
  uint64_t gaps_forgotten_ = 0;
};

}  // namespace ipp::service
