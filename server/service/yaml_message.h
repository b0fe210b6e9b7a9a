#pragma once

#include <google/protobuf/message.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace ipp::service {

// Merges a YAML mapping into a protobuf message by field name, through
// reflection: scalars, enums (full value name, or its suffix after the enum's
// prefix in any case, with '-' for '_'), nested messages and repeated fields.
// Keys present in the YAML overwrite the message's fields; others are kept.
// Throws RequestError(INVALID_ARGUMENT) naming `path` + the key on unknown
// keys and mistyped values; the message is then left partly merged, so merge
// into a copy.
void merge_yaml_into_message(const YAML::Node& node, google::protobuf::Message& message,
                             const std::string& path);

// Parses YAML text; throws RequestError(INVALID_ARGUMENT) naming `path` with
// the parser's line and column on malformed text.
YAML::Node parse_yaml_text(const std::string& text, const std::string& path);

}  // namespace ipp::service
