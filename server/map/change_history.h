#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>

namespace ipp::map {

// The box each update of a layer changed, numbered, so that a reader asks
// what changed since the update it saw last without the layer knowing its
// readers. Keeps the latest kKept.
class ChangeHistory {
 public:
  static constexpr std::size_t kKept = 256;

  // The number of the latest update (0 before any).
  uint64_t latest() const { return latest_; }
  // An update that changed what lies in `changed` (empty: nothing).
  void record(const Eigen::AlignedBox3d& changed);
  // What the updates after `seen` changed together (empty when nothing), or
  // nullopt when some of them are no longer kept.
  std::optional<Eigen::AlignedBox3d> since(uint64_t seen) const;

 private:
  uint64_t latest_ = 0;
  // Of the updates latest_ - size + 1 to latest_.
  std::deque<Eigen::AlignedBox3d> boxes_;
};

}  // namespace ipp::map
