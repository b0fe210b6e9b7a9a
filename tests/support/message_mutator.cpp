#include "support/message_mutator.h"

#include <cmath>
#include <limits>

namespace ipp::testing {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Deeper than any request nests: below it, message fields are set or
// cleared but not edited within.
constexpr int kMaxDepth = 8;

// The length of `text`'s first `n` bytes less any character they cut.
std::size_t whole_characters(const std::string& text, std::size_t n) {
  while (n > 0 && n < text.size() && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
  return n;
}

}  // namespace

MessageMutator::MessageMutator(uint64_t seed, std::vector<std::string> strings,
                               std::size_t most_added)
    : rng_(seed), strings_(std::move(strings)), most_added_(most_added) {
  for (std::string s :
       {"", "a", "s-", "s-0000000000000000", "with space", "tab\there", "\x01\x7f", "\xc3\xa9",
        "../../etc/passwd", "{", "a: [", "[1, 2, 3]", "planner: {max_velocity_mps: -1}",
        "&a [*a, *a]", "*a", "~", "null: null"}) {
    strings_.push_back(std::move(s));
  }
  strings_.push_back(std::string(129, 'v'));
  strings_.push_back(std::string(70'000, 'l'));
}

void MessageMutator::mutate(Message& message, int most_edits) {
  const std::size_t edits = 1 + below(static_cast<std::size_t>(most_edits));
  for (std::size_t i = 0; i < edits; ++i) edit(message, 0);
}

void MessageMutator::edit(Message& message, int depth) {
  const auto* descriptor = message.GetDescriptor();
  if (descriptor->field_count() == 0) return;
  const Reflection* reflection = message.GetReflection();
  const FieldDescriptor* field =
      descriptor->field(static_cast<int>(below(descriptor->field_count())));
  if (field->is_map()) return;
  if (field->is_repeated()) {
    edit_repeated(message, field, depth);
    return;
  }
  if (chance(0.15)) {
    reflection->ClearField(&message, field);
    return;
  }
  if (field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
    set_scalar(message, field, -1);
    return;
  }
  // Made present (empty if it was not), and mostly edited within.
  Message* inner = reflection->MutableMessage(&message, field);
  if (depth < kMaxDepth && chance(0.85)) edit(*inner, depth + 1);
}

void MessageMutator::edit_repeated(Message& message, const FieldDescriptor* field, int depth) {
  const Reflection* reflection = message.GetReflection();
  const int size = reflection->FieldSize(message, field);
  const bool is_message = field->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
  switch (below(5)) {
    case 0:
      reflection->ClearField(&message, field);
      return;
    case 1:
      if (size > 0) reflection->RemoveLast(&message, field);
      return;
    case 2: {
      // Many elements (copies of one, for messages): what a bound on the
      // count must catch.
      const int copies = static_cast<int>(1 + below(most_added_));
      if (is_message) {
        Message* first = reflection->AddMessage(&message, field);
        if (depth < kMaxDepth) edit(*first, depth + 1);
        for (int i = 1; i < copies; ++i) reflection->AddMessage(&message, field)->CopyFrom(*first);
      } else {
        set_scalar(message, field, -1);
        for (int i = 1; i < copies; ++i) set_scalar(message, field, -1);
      }
      return;
    }
    default:
      if (size == 0 || chance(0.3)) {
        if (is_message) {
          Message* added = reflection->AddMessage(&message, field);
          if (depth < kMaxDepth) edit(*added, depth + 1);
        } else {
          set_scalar(message, field, -1);
        }
        return;
      }
      const int index = static_cast<int>(below(static_cast<std::size_t>(size)));
      if (!is_message) {
        set_scalar(message, field, index);
      } else if (depth < kMaxDepth) {
        edit(*reflection->MutableRepeatedMessage(&message, field, index), depth + 1);
      }
  }
}

void MessageMutator::set_scalar(Message& message, const FieldDescriptor* field, int index) {
  const Reflection* r = message.GetReflection();
  const bool repeated = field->is_repeated();
  const bool append = index < 0 && repeated;
  // Each type's setter for the three cases: singular, an element, appended.
  const auto set = [&](auto singular, auto element, auto add, auto value) {
    if (!repeated) {
      (r->*singular)(&message, field, value);
    } else if (append) {
      (r->*add)(&message, field, value);
    } else {
      (r->*element)(&message, field, index, value);
    }
  };
  // The value there now (`fallback` for an element to append).
  const auto current = [&](auto singular, auto element, auto fallback) {
    if (!repeated) return (r->*singular)(message, field);
    return append ? fallback : (r->*element)(message, field, index);
  };
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      set(&Reflection::SetInt32, &Reflection::SetRepeatedInt32, &Reflection::AddInt32,
          integer<int32_t>());
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      set(&Reflection::SetInt64, &Reflection::SetRepeatedInt64, &Reflection::AddInt64,
          integer<int64_t>());
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      set(&Reflection::SetUInt32, &Reflection::SetRepeatedUInt32, &Reflection::AddUInt32,
          integer<uint32_t>());
      break;
    case FieldDescriptor::CPPTYPE_UINT64:
      set(&Reflection::SetUInt64, &Reflection::SetRepeatedUInt64, &Reflection::AddUInt64,
          integer<uint64_t>());
      break;
    case FieldDescriptor::CPPTYPE_DOUBLE:
      set(&Reflection::SetDouble, &Reflection::SetRepeatedDouble, &Reflection::AddDouble,
          real(current(&Reflection::GetDouble, &Reflection::GetRepeatedDouble, 1.0)));
      break;
    case FieldDescriptor::CPPTYPE_FLOAT: {
      // Beyond float's range a conversion is undefined: infinity instead.
      const double value =
          real(current(&Reflection::GetFloat, &Reflection::GetRepeatedFloat, 1.0f));
      const double bounded = std::abs(value) > std::numeric_limits<float>::max()
                                 ? std::copysign(std::numeric_limits<double>::infinity(), value)
                                 : value;
      set(&Reflection::SetFloat, &Reflection::SetRepeatedFloat, &Reflection::AddFloat,
          static_cast<float>(bounded));
      break;
    }
    case FieldDescriptor::CPPTYPE_BOOL:
      set(&Reflection::SetBool, &Reflection::SetRepeatedBool, &Reflection::AddBool, chance(0.5));
      break;
    case FieldDescriptor::CPPTYPE_ENUM: {
      // A number of the schema, or one it lacks (proto3 keeps those).
      const auto* values = field->enum_type();
      const int number =
          chance(0.6) ? values->value(static_cast<int>(below(values->value_count())))->number()
                      : static_cast<int>(integer<int32_t>() % 1000);
      set(&Reflection::SetEnumValue, &Reflection::SetRepeatedEnumValue, &Reflection::AddEnumValue,
          number);
      break;
    }
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string was =
          current(&Reflection::GetString, &Reflection::GetRepeatedString, std::string());
      set(&Reflection::SetString, &Reflection::SetRepeatedString, &Reflection::AddString,
          field->type() == FieldDescriptor::TYPE_BYTES ? bytes(was) : text(was));
      break;
    }
    case FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
}

template <typename T>
T MessageMutator::integer() {
  using Limits = std::numeric_limits<T>;
  const T values[] = {0,
                      1,
                      2,
                      3,
                      7,
                      100,
                      255,
                      1000,
                      65535,
                      static_cast<T>(65536),
                      static_cast<T>(1 << 20),
                      Limits::max(),
                      static_cast<T>(Limits::max() - 1),
                      Limits::min(),
                      static_cast<T>(Limits::is_signed ? -1 : Limits::max() / 2)};
  if (chance(0.2)) return std::uniform_int_distribution<T>(Limits::min(), Limits::max())(rng_);
  return values[below(std::size(values))];
}

double MessageMutator::real(double current) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.5,
                           1e-9,
                           std::numeric_limits<double>::denorm_min(),
                           1e6,
                           -1e6,
                           1e7,
                           1e12,
                           1e300,
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::lowest(),
                           std::numeric_limits<double>::quiet_NaN(),
                           kInf,
                           -kInf,
                           -current,
                           10.0 * current,
                           current + 1e-6,
                           std::nextafter(current, kInf)};
  if (chance(0.2)) return std::uniform_real_distribution<double>(-1000.0, 1000.0)(rng_);
  return values[below(std::size(values))];
}

std::string MessageMutator::text(const std::string& current) {
  // Every case keeps valid UTF-8 valid.
  switch (below(4)) {
    case 0:
      return current + "x";
    case 1:
      return current.substr(0, whole_characters(current, current.size() / 2));
    case 2: {
      std::string out = current;
      const std::size_t at = below(out.size() + 1);
      if (at < out.size() && static_cast<unsigned char>(out[at]) < 0x80) {
        out[at] = '\0';
      } else {
        out.push_back('\0');
      }
      return out;
    }
    default:
      return strings_[below(strings_.size())];
  }
}

std::string MessageMutator::bytes(const std::string& current) {
  std::uniform_int_distribution<int> byte(0, 255);
  switch (below(5)) {
    case 0:
      return {};
    case 1:
      return current.substr(0, below(current.size() + 1));
    case 2: {
      std::string out = current;
      const std::size_t extra = 1 + below(64);
      for (std::size_t i = 0; i < extra; ++i) out.push_back(static_cast<char>(byte(rng_)));
      return out;
    }
    case 3:
      if (!current.empty()) {
        std::string out = current;
        out[below(out.size())] ^= static_cast<char>(1 + below(255));
        return out;
      }
      [[fallthrough]];
    default: {
      std::string out(below(2 * current.size() + 16), '\0');
      for (char& c : out) c = static_cast<char>(byte(rng_));
      return out;
    }
  }
}

}  // namespace ipp::testing
