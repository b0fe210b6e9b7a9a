#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace ipp::testing {

// Random edits of a protobuf message through its reflection, to feed a
// service requests that parse but whose content is wrong in the ways that
// break validation: each edit picks a field anywhere in the message (nested
// messages and repeated fields included) and sets it to zero, an extreme,
// NaN or infinity, an enum number the schema lacks, an empty, over-long or
// non-printable string (always valid UTF-8, which protobuf requires before
// a service sees it), truncated or random bytes; or clears it; or grows or
// shrinks a repeated field. The same seed gives the same edits.
class MessageMutator {
 public:
  // `strings` are offered besides the built-in ones: ids the server knows,
  // text a string field is parsed as. A repeated field grows by up to
  // `most_added` elements at once: beyond the bound under test.
  MessageMutator(uint64_t seed, std::vector<std::string> strings, std::size_t most_added);

  // One to `most_edits` edits.
  void mutate(google::protobuf::Message& message, int most_edits);

 private:
  void edit(google::protobuf::Message& message, int depth);
  void edit_repeated(google::protobuf::Message& message,
                     const google::protobuf::FieldDescriptor* field, int depth);
  // Sets the singular field, or element `index` of the repeated one (-1:
  // appends an element).
  void set_scalar(google::protobuf::Message& message,
                  const google::protobuf::FieldDescriptor* field, int index);

  template <typename T>
  T integer();
  double real(double current);
  std::string text(const std::string& current);
  std::string bytes(const std::string& current);
  std::size_t below(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  bool chance(double p) { return std::bernoulli_distribution(p)(rng_); }

  std::mt19937_64 rng_;
  std::vector<std::string> strings_;
  std::size_t most_added_;
};

}  // namespace ipp::testing
