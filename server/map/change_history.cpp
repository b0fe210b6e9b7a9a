#include "change_history.h"

namespace ipp::map {

void ChangeHistory::record(const Eigen::AlignedBox3d& changed) {
  ++latest_;
  boxes_.push_back(changed);
  if (boxes_.size() > kKept) boxes_.pop_front();
}

std::optional<Eigen::AlignedBox3d> ChangeHistory::since(uint64_t seen) const {
  Eigen::AlignedBox3d changed;  // empty
  if (seen >= latest_) return changed;
  const uint64_t count = latest_ - seen;
  if (count > boxes_.size()) return std::nullopt;
  for (auto box = boxes_.end() - static_cast<std::ptrdiff_t>(count); box != boxes_.end(); ++box) {
    changed.extend(*box);
  }
  return changed;
}

}  // namespace ipp::map
