#pragma once

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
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

}  // namespace ipp::client
