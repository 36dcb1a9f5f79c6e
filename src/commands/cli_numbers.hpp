#pragma once
/// \file cli_numbers.hpp
/// The range checks of command-line numbers: every numeric option of every subcommand
/// goes through one of these CLI11 validators, as every numeric case-file key goes through
/// its schema range. A value that is not a number, not finite (nan, inf) or outside the
/// range is refused before the command runs; CLI11 prefixes the message with the
/// option's name and main() exits 2 (docs/reliability.md "Command-line numbers").

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "util/range.hpp"

namespace piezoflag::cli {


/// A validator that accepts a finite number within `range` (integers as numbers).
inline CLI::Validator number_in(Range range) {
  const std::string allowed = range.interval_text();
  return CLI::Validator(
      [range, allowed](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(begin, &end);
        if (end == begin || *end != '\0')
          return fmt::format("'{}' is not a number; allowed: a finite number {}", text, allowed);
        if (!std::isfinite(x) || errno == ERANGE)
          return fmt::format("{} is not a finite number; allowed: {}", text, allowed);
        if (!range.contains(x)) return fmt::format("{} is out of range; allowed: {}", text, allowed);
        return {};
      },
      "NUMBER " + allowed, "number_in");
}

inline CLI::Validator positive() { return number_in({.lo = 0, .lo_open = true}); }
inline CLI::Validator non_negative() { return number_in({.lo = 0}); }
/// lo <= x <= hi.
inline CLI::Validator in_range(double lo, double hi) { return number_in({.lo = lo, .hi = hi}); }
/// lo < x < hi.
inline CLI::Validator in_open_range(double lo, double hi) {
  return number_in({.lo = lo, .lo_open = true, .hi = hi, .hi_open = true});
}
/// lo < x <= hi.
inline CLI::Validator above_up_to(double lo, double hi) {
  return number_in({.lo = lo, .lo_open = true, .hi = hi});
}

} // namespace piezoflag::cli

namespace piezoflag::commands {
// The validators every subcommand's options use, by their short names.
using cli::above_up_to;
using cli::in_open_range;
using cli::in_range;
using cli::non_negative;
using cli::positive;
} // namespace piezoflag::commands
