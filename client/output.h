#pragma once

#include <google/protobuf/message.h>

#include <string>

#include "ipp/v1/session.pb.h"

namespace ipp::client {

// JSON with the proto field names and every field printed, for scripts.
std::string to_json(const google::protobuf::Message& message);

// A few lines a person reads at a glance.
std::string describe_session(const ipp::v1::Session& session);

// One line per session, for `ipp session list`.
std::string session_table(const ipp::v1::ListSessionsResponse& sessions);

}  // namespace ipp::client
