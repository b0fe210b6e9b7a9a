#pragma once

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

namespace ipp::client {

// A flag's number, finite and in [min, max]: CLI11's range checks let NaN
// through, since every comparison with it is false.
inline CLI::Validator number_in(double min, double max) {
  const std::string range = fmt::format("[{}, {}]", min, max);
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value) || value < min ||
            value > max) {
          return "must be a number in " + range + ", got " + text;
        }
        return {};
      },
      "NUMBER in " + range);
}

// A flag's whole number in [min, max], written in decimal digits alone:
// CLI11 reads an unsigned flag's "-1" as 2^64 - 1 and "010" as octal 8.
inline CLI::Validator whole_number_in(uint64_t min, uint64_t max) {
  const std::string range = fmt::format("[{}, {}]", min, max);
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        uint64_t value = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        const bool decimal = error == std::errc() && end == text.data() + text.size() &&
                             (text.size() == 1 || text[0] != '0');
        if (!decimal || value < min || value > max) {
          return "must be a whole number in " + range + " in decimal digits, got " + text;
        }
        return {};
      },
      "WHOLE NUMBER in " + range);
}

}  // namespace ipp::client
