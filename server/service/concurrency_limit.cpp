#include "concurrency_limit.h"

#include <utility>

#include "request_error.h"

namespace ipp::service {

ConcurrencyLimit::ConcurrencyLimit(uint32_t limit, std::string calls, std::string setting)
    : limit_(limit), calls_(std::move(calls)), setting_(std::move(setting)) {}

ConcurrencyLimit::Slot::~Slot() {
  if (owner_ != nullptr) owner_->release();
}

ConcurrencyLimit::Slot ConcurrencyLimit::acquire(const char* rpc) {
  const std::lock_guard lock(mutex_);
  if (in_use_ >= limit_) {
    throw RequestError(grpc::StatusCode::UNAVAILABLE,
                       std::string(rpc) + ": " + calls_ + " under way already reach " + setting_ +
                           " (" + std::to_string(limit_) + "); retry once one has ended");
  }
  ++in_use_;
  return Slot(*this);
}

uint32_t ConcurrencyLimit::in_use() const {
  const std::lock_guard lock(mutex_);
  return in_use_;
}

void ConcurrencyLimit::release() {
  const std::lock_guard lock(mutex_);
  --in_use_;
}

}  // namespace ipp::service
