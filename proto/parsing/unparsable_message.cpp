#include "parsing/unparsable_message.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/stubs/common.h>
#include <google/protobuf/wire_format_lite.h>

#include <map>

namespace ipp::proto {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::internal::WireFormatLite;
using google::protobuf::io::CodedInputStream;

class MessageWalk {
 public:
  explicit MessageWalk(std::string_view bytes)
      : input_(reinterpret_cast<const uint8_t*>(bytes.data()), static_cast<int>(bytes.size())),
        size_(bytes.size()) {
    // So that the end of the bytes reads as the end of a message.
    input_.PushLimit(static_cast<int>(bytes.size()));
  }

  // The first problem among the fields of a message of `type` up to the
  // input's current limit. (Every ipp.v1 file is proto3: no groups, whose
  // fields would end at a tag instead.)
  std::string walk(const Descriptor& type, const std::string& path) {
    std::map<int, int> occurrences;
    while (true) {
      const int field_start = input_.CurrentPosition();
      const uint32_t tag = input_.ReadTag();
      if (tag == 0) {
        // The end, unless a tag could not be read before it (or was cut short).
        return input_.ConsumedEntireMessage() ? std::string() : broken(path, field_start);
      }
      const int number = WireFormatLite::GetTagFieldNumber(tag);
      if (number == 0) return broken(path, field_start);
      const FieldDescriptor* field = type.FindFieldByNumber(number);
      // Protobuf skips a field sent with another wire type than its own, as
      // an unknown one.
      if (field == nullptr || WireFormatLite::GetTagWireType(tag) !=
                                  WireFormatLite::WireTypeForFieldType(
                                      static_cast<WireFormatLite::FieldType>(field->type()))) {
        if (!WireFormatLite::SkipField(&input_, tag)) return broken(path, field_start);
        continue;
      }
      std::string field_path = (path.empty() ? "" : path + ".") + field->name();
      if (field->is_repeated()) {
        field_path.append("[").append(std::to_string(occurrences[number]++)).append("]");
      }
      const std::string problem = walk_field(*field, field_path, tag, field_start);
      if (!problem.empty()) return problem;
    }
  }

 private:
  std::string broken(const std::string& path, int field_start) const {
    return path + ": the protobuf encoding is broken or cut short in the field at byte offset " +
           std::to_string(field_start) + " of " + std::to_string(size_);
  }

  std::string walk_field(const FieldDescriptor& field, const std::string& path, uint32_t tag,
                         int field_start) {
    switch (field.type()) {
      case FieldDescriptor::TYPE_STRING: {
        std::string text;
        uint32_t length = 0;
        if (!input_.ReadVarint32(&length) || !input_.ReadString(&text, static_cast<int>(length))) {
          return broken(path, field_start);
        }
        if (!google::protobuf::internal::IsStructurallyValidUTF8(text.data(),
                                                                 static_cast<int>(text.size()))) {
          return path + ": not valid UTF-8";
        }
        return {};
      }
      case FieldDescriptor::TYPE_MESSAGE: {
        uint32_t length = 0;
        // A message longer than the bytes left would be cut at their end.
        if (!input_.ReadVarint32(&length) ||
            length > static_cast<uint32_t>(input_.BytesUntilLimit())) {
          return broken(path, field_start);
        }
        const auto [limit, depth_left] =
            input_.IncrementRecursionDepthAndPushLimit(static_cast<int>(length));
        if (depth_left < 0) return path + ": nested too deep";
        std::string problem = walk(*field.message_type(), path);
        input_.DecrementRecursionDepthAndPopLimit(limit);
        return problem;
      }
      default:
        return WireFormatLite::SkipField(&input_, tag) ? std::string() : broken(path, field_start);
    }
  }

  CodedInputStream input_;
  std::size_t size_;
};

}  // namespace

std::string why_unparsable(const Descriptor& type, std::string_view bytes) {
  MessageWalk walk(bytes);
  std::string problem = walk.walk(type, "");
  // A field's problem names the field; the message's own, its type.
  if (!problem.empty() && problem.front() == ':') problem = type.full_name() + problem;
  return problem;
}

}  // namespace ipp::proto
