#pragma once

#include <google/protobuf/descriptor.h>

#include <string>
#include <string_view>

namespace ipp::proto {

// Why protobuf refuses `bytes` as a message of `type`: the dotted path of the
// first string field that is not UTF-8 (e.g. "config.planner.preset",
// repeated fields with their index), or where the encoding breaks off, as
// "FIELD: PROBLEM" the way validation names fields. Empty if the walk finds
// nothing wrong.
std::string why_unparsable(const google::protobuf::Descriptor& type, std::string_view bytes);

}  // namespace ipp::proto
