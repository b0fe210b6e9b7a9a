#include "session.h"

namespace ipp::service {

Session::Session(ipp::v1::Session description)
    : id_(description.session_id()),
      vehicle_id_(description.vehicle_id()),
      description_(std::move(description)) {}

ipp::v1::Session Session::describe() const {
  std::lock_guard lock(mutex_);
  return description_;
}

}  // namespace ipp::service
