#pragma once

#include <cstdint>
#include <map>

namespace ipp::service {

// The set of sequence numbers seen, as disjoint closed intervals: memory
// grows with the number of gaps, not of frames.
class SequenceTracker {
 public:
  bool contains(uint64_t number) const;
  // Returns false when `number` was already present.
  bool insert(uint64_t number);
  std::size_t interval_count() const { return intervals_.size(); }

 private:
  std::map<uint64_t, uint64_t> intervals_;  // first -> last
};

}  // namespace ipp::service
