#pragma once

#include <cstddef>
#include <vector>

namespace ipp::map {

// A first-in first-out queue that keeps its storage between uses: the
// distance field's wavefronts push and pop millions of voxels per frame, and
// a std::deque would allocate and free a chunk every few dozen of them.
template <typename T>
class ReusableQueue {
 public:
  bool empty() const { return head_ == items_.size(); }
  void push(const T& item) { items_.push_back(item); }
  T pop() {
    T item = items_[head_++];
    if (empty()) {
      items_.clear();
      head_ = 0;
    }
    return item;
  }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
};

}  // namespace ipp::map
