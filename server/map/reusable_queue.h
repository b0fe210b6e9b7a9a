#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace ipp::map {

// A first-in first-out ring buffer that keeps its storage between uses. The
// distance field's wavefronts push and pop millions of voxels per frame while
// only their front is waiting: a ring the size of the front stays in cache,
// where a std::deque would allocate a chunk every few dozen voxels and a
// growing vector would write every push to fresh memory.
template <typename T>
class ReusableQueue {
 public:
  bool empty() const { return size_ == 0; }
  void push(const T& item) {
    if (size_ == items_.size()) grow();
    items_[(head_ + size_) & (items_.size() - 1)] = item;
    ++size_;
  }
  T pop() {
    const T item = items_[head_];
    head_ = (head_ + 1) & (items_.size() - 1);
    --size_;
    return item;
  }

 private:
  void grow() {
    // Capacities are powers of two, so that wrapping is a mask.
    std::vector<T> larger(std::max<std::size_t>(256, 2 * items_.size()));
    for (std::size_t i = 0; i < size_; ++i) {
      larger[i] = items_[(head_ + i) & (items_.size() - 1)];
    }
    items_.swap(larger);
    head_ = 0;
  }

  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ipp::map
