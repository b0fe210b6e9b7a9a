#pragma once

#include <cstddef>
#include <functional>

namespace ipp::map {

// Asked by long map work (an export of a large map takes seconds) between
// batches of blocks: true when its caller no longer wants the result, so
// that the work stops rather than holding a thread and its memory to the
// end. Empty: never stop.
using StopRequest = std::function<bool()>;

// Blocks worked between two questions: a few milliseconds of meshing or
// conversion, short against a client's patience and long against the
// question.
inline constexpr std::size_t kBlocksBetweenStopChecks = 64;

inline bool stop_requested(const StopRequest& request) {
  return request && request();
}

}  // namespace ipp::map
