#pragma once

#include <mutex>
#include <string>

#include "ipp/v1/session.pb.h"

namespace ipp::service {

// One vehicle's planning session. Holds what the session was created with;
// the map and planner join it as they land.
class Session {
 public:
  explicit Session(ipp::v1::Session description);

  const std::string& id() const { return id_; }
  const std::string& vehicle_id() const { return vehicle_id_; }
  ipp::v1::Session describe() const;

 private:
  const std::string id_;
  const std::string vehicle_id_;
  mutable std::mutex mutex_;
  ipp::v1::Session description_;
};

}  // namespace ipp::service
