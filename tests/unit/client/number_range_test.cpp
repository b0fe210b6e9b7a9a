#include "number_range.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ipp::client {
namespace {

// The value `--x TEXT` leaves, or none when the flag is refused.
template <typename T>
std::optional<T> parse(const CLI::Validator& check, const std::string& text) {
  CLI::App app;
  T value{};
  app.add_option("--x", value)->check(check);
  std::vector<std::string> args = {text, "--x"};  // reversed, as CLI11 reads them
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    return std::nullopt;
  }
  return value;
}

TEST(NumberRange, NumbersOutsideTheRangeOrNotFiniteAreRefused) {
  const auto check = number_in(1.0, 170.0);
  EXPECT_EQ(parse<double>(check, "90"), 90.0);
  EXPECT_EQ(parse<double>(check, "1"), 1.0);
  EXPECT_EQ(parse<double>(check, "170"), 170.0);
  for (const char* refused : {"0.5", "171", "nan", "inf", "-inf", "ninety", ""}) {
    EXPECT_FALSE(parse<double>(check, refused).has_value()) << refused;
  }
}

TEST(NumberRange, WholeNumbersAreDecimalDigitsWithinTheRange) {
  constexpr uint64_t kMost = std::numeric_limits<uint64_t>::max();
  EXPECT_EQ(parse<uint64_t>(whole_number_in(0, kMost), "0"), 0u);
  EXPECT_EQ(parse<uint64_t>(whole_number_in(0, kMost), "18446744073709551615"), kMost);
  EXPECT_EQ(parse<uint64_t>(whole_number_in(8, 4096), "640"), 640u);
  // What CLI11 alone would read as 2^64 - 1, octal 8, hexadecimal 16 or a
  // wrapped 2^64.
  for (const char* refused :
       {"-1", "010", "0x10", "18446744073709551616", "+5", "1e3", "2.5", " 7", ""}) {
    EXPECT_FALSE(parse<uint64_t>(whole_number_in(0, kMost), refused).has_value()) << refused;
  }
  EXPECT_FALSE(parse<uint64_t>(whole_number_in(8, 4096), "7").has_value());
  EXPECT_FALSE(parse<uint64_t>(whole_number_in(8, 4096), "4097").has_value());
}

}  // namespace
}  // namespace ipp::client
